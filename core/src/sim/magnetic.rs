//! The magnetic field along the path: the Earth's field plus localised disturbances.
//!
//! The Earth's field in the earth frame (x = magnetic north when the declination is 0, z up) is
//! `F · (cos I cos D, cos I sin D, −sin I)` — it points down into the ground in the northern
//! hemisphere. Defaults are the field at the paper's site (ETH Zurich, 47.4° N 8.5° E) from the
//! World Magnetic Model / IGRF for 2014: total intensity ≈ 47.6 µT, inclination ≈ 63.4°,
//! declination ≈ 2° (set to 0 here so that heading 0 is magnetic north; a non-zero declination
//! only offsets absolute headings, never turns).
//!
//! Disturbances are spatial, not temporal: each *anomaly* is a fixed earth-frame field vector
//! that fades with a Gaussian profile of width `w` around a position `s` along the walked path
//! (distance walked, m). Standing still — or turning on the spot — therefore sees a constant
//! (but wrong) field, as next to a radiator or a steel column. Anomalies are placed at random
//! (exponential spacing) along indoor and outdoor stretches, plus any listed explicitly.
//!
//! Strength. Inside buildings the field magnitude commonly varies between roughly 25 and
//! 75 µT along corridors — deviations of 10–25 µT from the Earth's field, stronger near
//! steel columns, radiators, elevators and electrical installations — over distances of
//! about a metre (indoor magnetic-positioning surveys: Le Grand & Thrun 2012, "3-axis magnetic
//! field mapping and fusion for indoor localization"; Li et al. 2012, "How feasible is the use of
//! magnetic field alone for indoor positioning?"). Outdoors, cars, lamp posts and reinforced
//! concrete add weaker anomalies. The defaults (indoor RMS 15 µT every ~4 m, width 1.5 m;
//! outdoor RMS 4 µT every ~25 m, width 2 m) are chosen inside those ranges; figures are
//! approximate (not re-measured for this product) and stay fixed while the algorithm is tuned.

use super::noise::{Stream, normal, rng};
use super::scenario::{ScenarioError, non_negative, positive};
use crate::sample::Vec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// The field model's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MagneticParams {
    /// Total intensity of the Earth's field, µT (default 47.6).
    pub field_ut: f64,
    /// Inclination (dip) below the horizontal, degrees (default 63.4).
    pub inclination_deg: f64,
    /// Declination of magnetic north from earth x, degrees, positive = towards +y (default 0).
    pub declination_deg: f64,
    /// Mean spacing of random anomalies along indoor stretches, m (default 4; 0 = none).
    pub indoor_spacing_m: f64,
    /// RMS magnitude of an indoor anomaly's field vector, µT (default 15).
    pub indoor_strength_ut: f64,
    /// Gaussian width (SD) of an indoor anomaly along the path, m (default 1.5).
    pub indoor_width_m: f64,
    /// Mean spacing of outdoor anomalies, m (default 25; 0 = none).
    pub outdoor_spacing_m: f64,
    /// RMS magnitude of an outdoor anomaly, µT (default 4).
    pub outdoor_strength_ut: f64,
    /// Gaussian width of an outdoor anomaly, m (default 2).
    pub outdoor_width_m: f64,
    /// Extra anomalies at given positions.
    pub anomalies: Vec<Anomaly>,
}

impl Default for MagneticParams {
    fn default() -> Self {
        Self {
            field_ut: 47.6,
            inclination_deg: 63.4,
            declination_deg: 0.0,
            indoor_spacing_m: 4.0,
            indoor_strength_ut: 15.0,
            indoor_width_m: 1.5,
            outdoor_spacing_m: 25.0,
            outdoor_strength_ut: 4.0,
            outdoor_width_m: 2.0,
            anomalies: Vec::new(),
        }
    }
}

impl MagneticParams {
    /// A clean field: the Earth's only, no anomalies.
    pub fn undisturbed() -> Self {
        Self {
            indoor_spacing_m: 0.0,
            outdoor_spacing_m: 0.0,
            ..Self::default()
        }
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        let f = |n: &str| format!("magnetic.{n}");
        positive(f("field_ut"), self.field_ut)?;
        for (n, v) in [
            ("inclination_deg", self.inclination_deg),
            ("declination_deg", self.declination_deg),
        ] {
            if !v.is_finite() || v.abs() > 180.0 {
                return Err(ScenarioError::new(
                    f(n),
                    format!("must be a finite angle within ±180°, got {v}"),
                ));
            }
        }
        for (n, v) in [
            ("indoor_spacing_m", self.indoor_spacing_m),
            ("indoor_strength_ut", self.indoor_strength_ut),
            ("outdoor_spacing_m", self.outdoor_spacing_m),
            ("outdoor_strength_ut", self.outdoor_strength_ut),
        ] {
            non_negative(f(n), v)?;
        }
        positive(f("indoor_width_m"), self.indoor_width_m)?;
        positive(f("outdoor_width_m"), self.outdoor_width_m)?;
        for (i, a) in self.anomalies.iter().enumerate() {
            non_negative(format!("magnetic.anomalies[{i}].at_m"), a.at_m)?;
            positive(format!("magnetic.anomalies[{i}].width_m"), a.width_m)?;
            if !a.field_ut.iter().all(|v| v.is_finite()) {
                return Err(ScenarioError::new(
                    format!("magnetic.anomalies[{i}].field_ut"),
                    "must be finite",
                ));
            }
        }
        Ok(())
    }

    /// The Earth's field in the earth frame, µT.
    pub fn earth_field_ut(&self) -> Vec3 {
        let (i, d) = (self.inclination_deg.to_radians(), self.declination_deg.to_radians());
        [
            self.field_ut * i.cos() * d.cos(),
            self.field_ut * i.cos() * d.sin(),
            -self.field_ut * i.sin(),
        ]
    }
}

/// One localised disturbance: an earth-frame field vector fading with distance along the path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Anomaly {
    /// Position along the walked path (distance walked since the start), m.
    pub at_m: f64,
    /// Gaussian width (SD), m.
    pub width_m: f64,
    /// Field added at the centre, earth frame, µT.
    pub field_ut: Vec3,
}

/// Anomalies further than this many widths away are ignored (their weight is < 1e-4).
const CUTOFF_WIDTHS: f64 = 4.3;

/// The field along the path, ready to evaluate.
#[derive(Debug, Clone)]
pub(crate) struct MagneticField {
    earth_ut: Vec3,
    /// Sorted by position.
    pub anomalies: Vec<Anomaly>,
    /// Largest width, for the search window.
    max_width_m: f64,
    /// First anomaly that may still matter (positions only increase).
    cursor: usize,
}

impl MagneticField {
    /// Places the random anomalies along `ranges` (`from_m, to_m, indoor`) of the path.
    pub fn new(p: &MagneticParams, ranges: &[(f64, f64, bool)], seed: u64) -> Self {
        let mut r = rng(seed, Stream::Magnetic);
        let mut anomalies = p.anomalies.clone();
        for &(from, to, indoor) in ranges {
            let (spacing, strength, width) = if indoor {
                (p.indoor_spacing_m, p.indoor_strength_ut, p.indoor_width_m)
            } else {
                (p.outdoor_spacing_m, p.outdoor_strength_ut, p.outdoor_width_m)
            };
            if spacing <= 0.0 || strength <= 0.0 || to <= from {
                continue;
            }
            let mut s = from;
            loop {
                // Exponential spacing: a Poisson process along the path.
                let u: f64 = r.random::<f64>();
                s += -spacing * (1.0 - u).ln();
                if s >= to {
                    break;
                }
                // Isotropic Gaussian vector with RMS magnitude `strength`.
                let k = strength / 3f64.sqrt();
                let v = [k * normal(&mut r), k * normal(&mut r), k * normal(&mut r)];
                anomalies.push(Anomaly {
                    at_m: s,
                    width_m: width,
                    field_ut: v,
                });
            }
        }
        anomalies.sort_by(|a, b| a.at_m.total_cmp(&b.at_m));
        let max_width_m = anomalies.iter().map(|a| a.width_m).fold(0.0, f64::max);
        Self {
            earth_ut: p.earth_field_ut(),
            anomalies,
            max_width_m,
            cursor: 0,
        }
    }

    /// The field at distance `s_m` along the path, earth frame, µT. Cheap when `s_m` does not
    /// decrease from call to call.
    pub fn at(&mut self, s_m: f64) -> Vec3 {
        let mut b = self.earth_ut;
        if self.anomalies.is_empty() {
            return b;
        }
        let reach = CUTOFF_WIDTHS * self.max_width_m;
        if self.cursor > 0 && self.anomalies[self.cursor - 1].at_m >= s_m - reach {
            // Moved backwards: search again from the start.
            self.cursor = 0;
        }
        while self.cursor < self.anomalies.len() && self.anomalies[self.cursor].at_m < s_m - reach {
            self.cursor += 1;
        }
        for a in &self.anomalies[self.cursor..] {
            if a.at_m > s_m + reach {
                break;
            }
            let z = (s_m - a.at_m) / a.width_m;
            if z.abs() > CUTOFF_WIDTHS {
                continue;
            }
            let w = (-0.5 * z * z).exp();
            for (bk, fk) in b.iter_mut().zip(a.field_ut) {
                *bk += w * fk;
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn earth_field_has_the_stated_intensity_and_dip() {
        let p = MagneticParams::default();
        let b = p.earth_field_ut();
        let n = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        assert!((n - 47.6).abs() < 1e-9);
        let dip = (-b[2]).atan2(b[0].hypot(b[1])).to_degrees();
        assert!((dip - 63.4).abs() < 1e-9);
        assert!(b[2] < 0.0, "points down in the northern hemisphere");
    }

    #[test]
    fn anomalies_are_placed_indoors_with_the_stated_density_and_strength() {
        let p = MagneticParams::default();
        let f = MagneticField::new(&p, &[(0.0, 4000.0, true), (4000.0, 8000.0, false)], 3);
        let indoor: Vec<_> = f.anomalies.iter().filter(|a| a.at_m < 4000.0).collect();
        let outdoor = f.anomalies.len() - indoor.len();
        // 1000 expected indoors (±~3 SD of a Poisson count), 160 outdoors.
        assert!((900..1100).contains(&indoor.len()), "{}", indoor.len());
        assert!((110..210).contains(&outdoor), "{outdoor}");
        let rms = (indoor
            .iter()
            .map(|a| a.field_ut.iter().map(|v| v * v).sum::<f64>())
            .sum::<f64>()
            / indoor.len() as f64)
            .sqrt();
        assert!((rms - 15.0).abs() < 1.5, "rms {rms}");
    }

    #[test]
    fn field_is_the_earth_field_far_from_anomalies_and_disturbed_near_them() {
        let p = MagneticParams {
            anomalies: vec![Anomaly {
                at_m: 10.0,
                width_m: 1.0,
                field_ut: [20.0, 0.0, 0.0],
            }],
            ..MagneticParams::undisturbed()
        };
        let mut f = MagneticField::new(&p, &[(0.0, 100.0, true)], 1);
        let e = p.earth_field_ut();
        assert_eq!(f.at(0.0), e);
        let c = f.at(10.0);
        assert!((c[0] - e[0] - 20.0).abs() < 1e-12);
        let h = f.at(11.0);
        assert!((h[0] - e[0] - 20.0 * (-0.5f64).exp()).abs() < 1e-12);
        assert_eq!(f.at(50.0), e);
        // Going back finds it again.
        assert!((f.at(10.0)[0] - c[0]).abs() < 1e-12);
    }
}
