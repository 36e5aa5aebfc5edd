//! From a full-rate measured heading to a time mapping onto the reference path.
//!
//! 1. [`HeadingDecimator`] (a pipeline [`Observer`]) averages the full-rate heading in bins of
//!    `1/rate_hz` s — a box filter before down-sampling, so the output is not aliased gait sway.
//! 2. [`align`] runs banded DTW onto the reference profile. By default on the **turn rate**
//!    (°/s, a central difference over ±[`DEFAULT_TURN_RATE_HALF_WINDOW_S`]) rather than the
//!    heading itself — derivative DTW (Keogh & Pazzani 2001, "Derivative Dynamic Time
//!    Warping"): a measured heading is offset from the map by the sensor's start direction,
//!    drifts slowly (IMU) or is bent by indoor magnetic disturbances (MARG), and carries door
//!    rotations and cut corners; on heading *values* DTW pays for those offsets by warping time
//!    (measured on the simulated campaign: 6 of 78 true 90° events of one subject mapped more
//!    than 3 s from their reference event, where the true heading itself matches within
//!    0.4 s), while turn rates are offset-free and line turns up with turns. The heading offset
//!    is then the median residual along the warping path (for `mean_abs_diff_deg`).
//!    [`AlignFeature::Heading`] keeps the value alignment: offset from the first seconds, DTW,
//!    the offset refined once by the median residual, DTW again.
//! 3. [`Alignment::to_reference_s`] maps any recording time to reference time by linear
//!    interpolation between decimated samples.

use super::dtw::{DEFAULT_ALIGN_RATE_HZ, DEFAULT_BAND_FRACTION, DtwError, band_radius, dtw};
use super::path::ReferenceProfile;
use crate::pipeline::Observer;
use serde::{Deserialize, Serialize};

/// Length of the start of the recording whose mean heading is matched to the reference's start
/// heading before the first alignment, s.
pub const DEFAULT_OFFSET_WINDOW_S: f64 = 2.0;

/// Half-width of the central difference that turns the decimated heading into a turn rate for
/// [`AlignFeature::TurnRate`], s. ±0.4 s at 5 Hz (two samples each side) smooths the residual
/// gait sway without blurring a 90° turn of 1–2 s; 0.2 s and 1.0 s gave the same alignment on
/// the simulated campaign.
pub const DEFAULT_TURN_RATE_HALF_WINDOW_S: f64 = 0.4;

/// What DTW compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AlignFeature {
    /// The turn rate (derivative DTW): insensitive to heading offsets and drift. The default.
    #[default]
    TurnRate,
    /// The heading values after removing the offset (classic DTW).
    Heading,
}

/// How the alignment is computed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlignParams {
    /// Rate both headings are decimated to, Hz (default [`DEFAULT_ALIGN_RATE_HZ`]).
    pub rate_hz: f64,
    /// Sakoe–Chiba band half-width, fraction of the longer series (default
    /// [`DEFAULT_BAND_FRACTION`]).
    pub band_fraction: f64,
    /// See [`DEFAULT_OFFSET_WINDOW_S`].
    pub offset_window_s: f64,
    /// What DTW compares (default the turn rate); older reports without it aligned headings.
    #[serde(default = "heading_feature")]
    pub feature: AlignFeature,
}

/// Reports written before `feature` existed aligned heading values.
fn heading_feature() -> AlignFeature {
    AlignFeature::Heading
}

impl Default for AlignParams {
    fn default() -> Self {
        Self {
            rate_hz: DEFAULT_ALIGN_RATE_HZ,
            band_fraction: DEFAULT_BAND_FRACTION,
            offset_window_s: DEFAULT_OFFSET_WINDOW_S,
            feature: AlignFeature::default(),
        }
    }
}

/// A heading series at a fixed rate: sample k is the mean over `[t0 + k/rate, t0 + (k+1)/rate)`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DecimatedHeading {
    pub t0_s: f64,
    pub rate_hz: f64,
    pub deg: Vec<f64>,
}

/// Bin-averages the full-rate heading the pipeline reports. Empty bins (a gap in the
/// recording) repeat the previous value, so the series stays on its time grid.
#[derive(Debug, Clone)]
pub struct HeadingDecimator {
    out: DecimatedHeading,
    started: bool,
    bin: usize,
    sum: f64,
    count: u32,
}

impl HeadingDecimator {
    pub fn new(rate_hz: f64) -> Self {
        let rate_hz = if rate_hz.is_finite() && rate_hz > 0.0 {
            rate_hz
        } else {
            DEFAULT_ALIGN_RATE_HZ
        };
        Self {
            out: DecimatedHeading {
                t0_s: 0.0,
                rate_hz,
                deg: Vec::new(),
            },
            started: false,
            bin: 0,
            sum: 0.0,
            count: 0,
        }
    }

    /// Adds one sample (times increasing).
    pub fn push(&mut self, t_s: f64, heading_deg: f64) {
        if !self.started {
            self.out.t0_s = t_s;
            self.started = true;
        }
        let bin = ((t_s - self.out.t0_s) * self.out.rate_hz).floor().max(0.0) as usize;
        while bin > self.bin {
            self.close_bin();
        }
        self.sum += heading_deg;
        self.count += 1;
    }

    fn close_bin(&mut self) {
        let v = if self.count > 0 {
            self.sum / self.count as f64
        } else {
            self.out.deg.last().copied().unwrap_or(0.0)
        };
        self.out.deg.push(v);
        self.bin += 1;
        self.sum = 0.0;
        self.count = 0;
    }

    /// The series, with the last (possibly partial) bin closed.
    pub fn finish(mut self) -> DecimatedHeading {
        if self.count > 0 {
            self.close_bin();
        }
        self.out
    }
}

impl Observer for HeadingDecimator {
    fn heading(&mut self, t_s: f64, heading_deg: f64) {
        self.push(t_s, heading_deg);
    }
}

/// The measured recording's time mapped onto the reference path's time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Alignment {
    /// Start and rate of the measured decimated series.
    pub measured_t0_s: f64,
    pub measured_rate_hz: f64,
    /// Rate of the reference profile.
    pub reference_rate_hz: f64,
    /// Offset subtracted from the measured heading before the final alignment, degrees.
    pub offset_deg: f64,
    /// Band radius used, reference samples.
    pub band_radius: usize,
    /// Mean |measured − reference| heading along the warping path, degrees: how well the walk
    /// matches the path (large values mean the wrong path or a broken heading).
    pub mean_abs_diff_deg: f64,
    /// For each measured decimated sample, the (fractional) reference sample it aligns to.
    #[serde(skip)]
    pub reference_index: Vec<f64>,
}

impl Alignment {
    /// Reference time (s) of recording time `t_s`.
    pub fn to_reference_s(&self, t_s: f64) -> f64 {
        let r = &self.reference_index;
        if r.is_empty() {
            return f64::NAN;
        }
        let x = ((t_s - self.measured_t0_s) * self.measured_rate_hz).clamp(0.0, (r.len() - 1) as f64);
        let k = x.floor() as usize;
        let idx = if k + 1 < r.len() {
            r[k] + (r[k + 1] - r[k]) * (x - k as f64)
        } else {
            r[k]
        };
        idx / self.reference_rate_hz
    }
}

/// Aligns a measured heading onto the reference profile (both at `params.rate_hz`; a measured
/// series at another rate is aligned as it is, its own rate is used for time conversion).
pub fn align(
    measured: &DecimatedHeading,
    reference: &ReferenceProfile,
    params: &AlignParams,
) -> Result<Alignment, DtwError> {
    let x = &measured.deg;
    let y = &reference.heading_deg;
    if x.is_empty() || y.is_empty() {
        return Err(DtwError::Empty { n: x.len(), m: y.len() });
    }
    let radius = band_radius(x.len(), y.len(), params.band_fraction);
    let shifted = |off: f64| -> Vec<f64> { x.iter().map(|v| v - off).collect() };
    let (warp, offset) = match params.feature {
        AlignFeature::TurnRate => {
            let half_s = DEFAULT_TURN_RATE_HALF_WINDOW_S;
            let warp = dtw(
                &turn_rate_dps(x, measured.rate_hz, half_s),
                &turn_rate_dps(y, reference.rate_hz, half_s),
                radius,
            )?;
            let offset = median_residual(x, y, &warp.path, 0.0);
            (warp, offset)
        }
        AlignFeature::Heading => {
            let start_n = ((params.offset_window_s * measured.rate_hz).round() as usize).clamp(1, x.len());
            let start_mean = x[..start_n].iter().sum::<f64>() / start_n as f64;
            let mut offset = start_mean - y[0];
            let first = dtw(&shifted(offset), y, radius)?;
            offset += median_residual(x, y, &first.path, offset);
            (dtw(&shifted(offset), y, radius)?, offset)
        }
    };
    let mean_abs_diff_deg = warp
        .path
        .iter()
        .map(|&(i, j)| (x[i as usize] - offset - y[j as usize]).abs())
        .sum::<f64>()
        / warp.path.len() as f64;
    Ok(Alignment {
        measured_t0_s: measured.t0_s,
        measured_rate_hz: measured.rate_hz,
        reference_rate_hz: reference.rate_hz,
        offset_deg: offset,
        band_radius: warp.radius,
        mean_abs_diff_deg,
        reference_index: warp.reference_index_per_row(),
    })
}

/// Median of `x[i] − offset − y[j]` along a warping path, degrees.
fn median_residual(x: &[f64], y: &[f64], path: &[(u32, u32)], offset: f64) -> f64 {
    let mut r: Vec<f64> = path
        .iter()
        .map(|&(i, j)| x[i as usize] - offset - y[j as usize])
        .collect();
    r.sort_by(f64::total_cmp);
    r[r.len() / 2]
}

/// Turn rate of a heading series sampled at `rate_hz`: central difference over ±`half_s`
/// (one-sided at the ends), °/s.
pub fn turn_rate_dps(heading_deg: &[f64], rate_hz: f64, half_s: f64) -> Vec<f64> {
    let n = heading_deg.len();
    let half = ((half_s * rate_hz).round() as usize).max(1);
    (0..n)
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half).min(n.saturating_sub(1));
            if b > a {
                (heading_deg[b] - heading_deg[a]) * rate_hz / (b - a) as f64
            } else {
                0.0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counter::CounterParams;
    use crate::validation::path::{PathElement, ReferencePath};

    /// A leg of `d` s (no angle) or a turn of `a` degrees taking `d` s.
    fn el(d: f64, a: Option<f64>) -> PathElement {
        match a {
            None => PathElement::Leg {
                duration_s: Some(d),
                distance_m: None,
                label: None,
            },
            Some(a) => PathElement::Turn {
                angle_deg: a,
                duration_s: Some(d),
                label: None,
            },
        }
    }

    #[test]
    fn turn_rate_of_a_ramp_is_its_slope_everywhere() {
        // 30 °/s at 5 Hz: 6° per sample.
        let h: Vec<f64> = (0..20).map(|k| 6.0 * k as f64).collect();
        let r = turn_rate_dps(&h, 5.0, 0.4);
        assert!(r.iter().all(|v| (v - 30.0).abs() < 1e-9), "{r:?}");
        assert_eq!(turn_rate_dps(&[3.0], 5.0, 0.4), vec![0.0]);
    }

    /// A heading drifting away from the map (an IMU's residual bias, 0.05 °/s, i.e. 45° over
    /// the 15 minutes) does not pull the turn-rate alignment off its turns.
    #[test]
    fn turn_rate_alignment_ignores_slow_drift() {
        let mut elements = Vec::new();
        for k in 0..30 {
            elements.push(el(25.0, None));
            elements.push(el(1.5, Some(if k % 3 == 0 { -90.0 } else { 90.0 })));
        }
        elements.push(el(20.0, None));
        let reference = ReferencePath {
            schema_version: 1,
            name: "r".into(),
            description: String::new(),
            walking_speed_m_s: 1.2,
            turn_rate_dps: 60.0,
            start_heading_deg: 0.0,
            elements,
        };
        let params = AlignParams::default();
        let rp = reference.profile(params.rate_hz, &CounterParams::default());
        let mut dec = HeadingDecimator::new(params.rate_hz);
        for (k, h) in rp.heading_deg.iter().enumerate() {
            let t = k as f64 / params.rate_hz;
            dec.push(t, h + 0.05 * t);
        }
        let measured = dec.finish();
        let a = align(&measured, &rp, &params).unwrap();
        for t in rp.turns.iter().map(|t| t.start_s + 0.75) {
            assert!(
                (a.to_reference_s(t) - t).abs() < 0.5,
                "turn at {t} s mapped to {}",
                a.to_reference_s(t)
            );
        }
    }

    #[test]
    fn decimator_averages_bins_and_holds_over_gaps() {
        let mut d = HeadingDecimator::new(2.0);
        // 10 Hz for 1 s: bins [0, 0.5) and [0.5, 1.0).
        for k in 0..10 {
            d.push(10.0 + k as f64 * 0.1, k as f64);
        }
        // Gap, then one sample at t = 11.6 (bin 3): bin 2 is empty and holds bin 1's value.
        d.push(11.6, 50.0);
        let out = d.finish();
        assert_eq!(out.t0_s, 10.0);
        assert_eq!(out.deg.len(), 4);
        assert!((out.deg[0] - 2.0).abs() < 1e-12);
        assert!((out.deg[1] - 7.0).abs() < 1e-12);
        assert!((out.deg[2] - 7.0).abs() < 1e-12);
        assert_eq!(out.deg[3], 50.0);
    }

    /// A walk of the reference path at another pace, with an offset: the alignment recovers the
    /// time mapping.
    #[test]
    fn alignment_recovers_a_slower_walk() {
        let reference = ReferencePath {
            schema_version: 1,
            name: "r".into(),
            description: String::new(),
            walking_speed_m_s: 1.2,
            turn_rate_dps: 60.0,
            start_heading_deg: 0.0,
            elements: vec![
                el(10.0, None),
                el(2.0, Some(90.0)),
                el(20.0, None),
                el(2.0, Some(-90.0)),
                el(15.0, None),
                el(3.0, Some(180.0)),
                el(10.0, None),
            ],
        };
        // The subject: legs take 1.5× as long (turns as long as the map says), heading offset 37°.
        let mut walked = reference.clone();
        for e in &mut walked.elements {
            if let PathElement::Leg {
                duration_s: Some(d), ..
            } = e
            {
                *d *= 1.5;
            }
        }
        walked.start_heading_deg = 37.0;
        let params = AlignParams::default();
        let rp = reference.profile(params.rate_hz, &CounterParams::default());
        let wp = walked.profile(50.0, &CounterParams::default());
        let mut dec = HeadingDecimator::new(params.rate_hz);
        for (k, h) in wp.heading_deg.iter().enumerate() {
            dec.push(k as f64 / 50.0, *h);
        }
        let measured = dec.finish();
        for feature in [AlignFeature::TurnRate, AlignFeature::Heading] {
            let a = align(&measured, &rp, &AlignParams { feature, ..params }).unwrap();
            assert!(
                (a.offset_deg - 37.0).abs() < 2.0,
                "{feature:?}: offset {}",
                a.offset_deg
            );
            // Middle of the 180° turn: walked at 15 + 2 + 30 + 2 + 22.5 + 1.5 = 73 s, reference
            // at 10 + 2 + 20 + 2 + 15 + 1.5 = 50.5 s.
            let r = a.to_reference_s(73.0);
            assert!((r - 50.5).abs() < 0.5, "{feature:?}: {r}");
            // Middle of the first turn: 16 s walked, 11 s reference.
            assert!((a.to_reference_s(16.0) - 11.0).abs() < 0.5, "{feature:?}");
            assert!(a.mean_abs_diff_deg < 2.0, "{feature:?}: {}", a.mean_abs_diff_deg);
        }
    }
}
