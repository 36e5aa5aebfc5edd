//! Sensor errors: the paper's model `s_m = K · s_t + b` (eq. 1) plus white noise, an optional
//! slow bias drift, saturation and quantisation — applied in the sensor frame, after the
//! mounting, exactly where a real device makes them.
//!
//! Order per sample and axis: `K · s_t + b + drift + noise`, clipped to ± range, rounded to
//! the resolution (an ADC quantises what it sees, saturated).
//!
//! Default "ReSense-like" device ([`SensorErrors::resense`]), with sources:
//!
//! | sensor | figure | value | source |
//! |---|---|---|---|
//! | gyroscope | bias | (2.28, −0.64, −0.13) °/s | the paper's Table 1, rate-table method (ReSense, ITG-3050) |
//! | gyroscope | scale error | (0.55, 0.64, 1.00) % | the paper's Table 1, rate-table method |
//! | gyroscope | cross-axis | ≤ 0.5 % | within the ±2 % cross-axis sensitivity MEMS gyroscope datasheets state (e.g. InvenSense ITG-3200/3050) |
//! | gyroscope | noise | 0.1 °/s RMS | order of the ITG-30x0 datasheet total RMS noise at this bandwidth |
//! | gyroscope | resolution, range | 1/16.4 °/s, ±2000 °/s | ITG-3050 datasheet (16.4 LSB/(°/s) at ±2000 °/s) |
//! | gyroscope | bias drift | 0.03 °/s SD, τ = 600 s | model choice: bias instability of consumer MEMS gyroscopes is 0.001–0.01 °/s, warm-up and temperature add more; kept below the paper's worst residual (one turn in 17 min ≈ 0.35 °/s) |
//! | accelerometer | bias | ≤ 40 mg | ADXL345 datasheet 0 g offset (typ. ±35–40 mg x/y) |
//! | accelerometer | scale | ≤ 2 % | ADXL345 datasheet sensitivity tolerance |
//! | accelerometer | cross-axis | ≤ 1 % | ADXL345 datasheet (±1 %) |
//! | accelerometer | noise, resolution, range | 4 mg RMS, 3.9 mg, ±16 g | ADXL345 datasheet (≈1 LSB RMS noise at 3.9 mg/LSB full resolution) |
//! | magnetometer | hard iron | tens of µT | typical board-level offsets; ENGINEERING-NOTES: real belt sensors show offsets of tens of µT |
//! | magnetometer | soft iron | ≤ 3 % | model choice (small, a belt device has little soft iron) |
//! | magnetometer | noise, resolution, range | 0.25 µT RMS, 0.1 µT, ±1000 µT | MAG3110 datasheet |

use super::noise::{GaussMarkov, Stream, normal, rng};
use super::scenario::{ScenarioError, non_negative};
use crate::calibration::profile::{IDENTITY3, invert3, mat_vec};
use crate::calibration::{CalibrationProfile, LinearCalibration, MagnetometerCalibration};
use crate::sample::Vec3;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Errors of one triaxial sensor, in its own unit (g, °/s, µT).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TriaxialErrors {
    /// K: measured = K · true + b. Diagonal = 1 + scale error; off-diagonal = cross-axis
    /// sensitivity (for the magnetometer: soft iron). Default identity.
    pub k: [[f64; 3]; 3],
    /// b, the bias (magnetometer: hard iron). Default 0.
    pub b: Vec3,
    /// White noise, standard deviation per sample and axis. Default 0.
    pub noise_sd: f64,
    /// Stationary SD of a slow Gauss–Markov bias drift (per axis). Default 0 (none).
    pub bias_drift_sd: f64,
    /// Correlation time of the bias drift, s. Default 600.
    pub bias_drift_time_s: f64,
    /// Quantisation step (1 LSB). 0 = none (default).
    pub resolution: f64,
    /// Full-scale range (±). 0 = unlimited (default).
    pub range: f64,
}

impl Default for TriaxialErrors {
    fn default() -> Self {
        Self {
            k: IDENTITY3,
            b: [0.0; 3],
            noise_sd: 0.0,
            bias_drift_sd: 0.0,
            bias_drift_time_s: 600.0,
            resolution: 0.0,
            range: 0.0,
        }
    }
}

impl TriaxialErrors {
    fn validate(&self, name: &str) -> Result<(), ScenarioError> {
        let f = |n: &str| format!("sensor.{name}.{n}");
        if !self.k.iter().flatten().chain(self.b.iter()).all(|v| v.is_finite()) {
            return Err(ScenarioError::new(f("k"), "k and b must be finite"));
        }
        if invert3(&self.k).is_none() {
            return Err(ScenarioError::new(f("k"), "scale matrix is singular"));
        }
        non_negative(f("noise_sd"), self.noise_sd)?;
        non_negative(f("bias_drift_sd"), self.bias_drift_sd)?;
        non_negative(f("resolution"), self.resolution)?;
        non_negative(f("range"), self.range)?;
        if self.bias_drift_sd > 0.0 {
            super::scenario::positive(f("bias_drift_time_s"), self.bias_drift_time_s)?;
        }
        Ok(())
    }

    fn linear(&self) -> LinearCalibration {
        LinearCalibration { k: self.k, b: self.b }
    }

    /// Whether this sensor is error-free (the drift time does not matter without drift).
    pub fn is_ideal(&self) -> bool {
        Self {
            bias_drift_time_s: Self::default().bias_drift_time_s,
            ..*self
        } == Self::default()
            && self.bias_drift_sd == 0.0
    }
}

/// The errors of a whole device.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorErrors {
    /// In g.
    pub accelerometer: TriaxialErrors,
    /// In °/s.
    pub gyroscope: TriaxialErrors,
    /// In µT.
    pub magnetometer: TriaxialErrors,
}

impl SensorErrors {
    /// No errors at all (the default).
    pub fn ideal() -> Self {
        Self::default()
    }

    /// A device like the paper's ReSense module (see the module docs for the source of each
    /// figure).
    pub fn resense() -> Self {
        Self {
            accelerometer: TriaxialErrors {
                k: [[1.012, 0.004, -0.006], [-0.003, 0.991, 0.005], [0.007, -0.002, 1.015]],
                b: [0.021, -0.017, 0.034],
                noise_sd: 0.004,
                resolution: 0.0039,
                range: 16.0,
                ..TriaxialErrors::default()
            },
            gyroscope: TriaxialErrors {
                k: [
                    [1.0055, 0.003, -0.002],
                    [-0.004, 1.0064, 0.005],
                    [0.002, -0.003, 1.0100],
                ],
                b: [2.28, -0.64, -0.13],
                noise_sd: 0.1,
                bias_drift_sd: 0.03,
                bias_drift_time_s: 600.0,
                resolution: 1.0 / 16.4,
                range: 2000.0,
            },
            magnetometer: TriaxialErrors {
                k: [[1.02, 0.01, -0.005], [0.01, 0.985, 0.008], [-0.005, 0.008, 1.01]],
                b: [12.5, -24.0, 8.3],
                noise_sd: 0.25,
                resolution: 0.1,
                range: 1000.0,
                ..TriaxialErrors::default()
            },
        }
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.accelerometer.validate("accelerometer")?;
        self.gyroscope.validate("gyroscope")?;
        self.magnetometer.validate("magnetometer")
    }

    /// The calibration profile that exactly undoes the deterministic errors (K and b; noise and
    /// drift cannot be calibrated away). The magnetometer's soft-iron entry is `K⁻¹`, because a
    /// profile applies `soft_iron · (m − b)`.
    pub fn to_profile(&self) -> CalibrationProfile {
        let mut p = CalibrationProfile::identity();
        p.device_id = None;
        p.accelerometer = self.accelerometer.linear();
        p.gyroscope = self.gyroscope.linear();
        let m = &self.magnetometer;
        p.magnetometer = Some(MagnetometerCalibration {
            b_ut: m.b,
            soft_iron: (m.k != IDENTITY3).then(|| invert3(&m.k).unwrap_or(IDENTITY3)),
            passed: true,
        });
        p.tool_version = Some(concat!("rotometer-core ", env!("CARGO_PKG_VERSION"), " simulator (true errors)").into());
        p
    }

    /// The same device for the calibration-session simulator
    /// ([`crate::calibration::sim_session`]): K (scale and cross-axis, soft iron for the
    /// magnetometer), b (hard iron for the magnetometer) and the white noise. The session model
    /// has no Gauss–Markov drift, quantisation or range; the session lasts minutes, so the
    /// drift (a bias wander over ~10 min) is left out rather than frozen at some value.
    pub fn session_errors(&self) -> crate::calibration::sim_session::SensorErrors {
        let (a, g, m) = (&self.accelerometer, &self.gyroscope, &self.magnetometer);
        crate::calibration::sim_session::SensorErrors {
            acc_k: a.k,
            acc_b_g: a.b,
            gyr_k: g.k,
            gyr_b_dps: g.b,
            gyr_b_drift_dps_per_s: [0.0; 3],
            mag_b_ut: m.b,
            mag_s: m.k,
            acc_noise_g: a.noise_sd,
            gyr_noise_dps: g.noise_sd,
            mag_noise_ut: m.noise_sd,
        }
    }

    /// The profile a realistic calibration session would produce: the true K and b perturbed
    /// by `residuals` (deterministic for a seed).
    pub fn estimated_profile(&self, residuals: &CalibrationResiduals, seed: u64) -> CalibrationProfile {
        let mut r = rng(seed, Stream::Calibration);
        let mut p = self.to_profile();
        perturb(
            &mut p.accelerometer,
            residuals.acc_scale_sd,
            residuals.acc_bias_sd_g,
            &mut r,
        );
        perturb(
            &mut p.gyroscope,
            residuals.gyro_scale_sd,
            residuals.gyro_bias_sd_dps,
            &mut r,
        );
        if let Some(m) = p.magnetometer.as_mut() {
            for v in &mut m.b_ut {
                *v += residuals.mag_bias_sd_ut * normal(&mut r);
            }
        }
        p.tool_version = Some(
            concat!(
                "rotometer-core ",
                env!("CARGO_PKG_VERSION"),
                " simulator (estimated calibration)"
            )
            .into(),
        );
        p
    }
}

fn perturb(c: &mut LinearCalibration, scale_sd: f64, bias_sd: f64, r: &mut ChaCha8Rng) {
    for i in 0..3 {
        c.k[i][i] *= 1.0 + scale_sd * normal(r);
        c.b[i] += bias_sd * normal(r);
    }
}

/// How far a realistic calibration's estimates are from the true errors (one standard
/// deviation per axis).
///
/// Defaults from the paper: manual gyroscope calibration repeated six times had a scale SD of
/// up to 0.122 % and differed from the rate table by up to 0.22 % in scale and 0.35 °/s in bias
/// (Table 1); the residual bias "would add up to one full turn in 17 min" (≈ 0.35 °/s) in the
/// worst case. Accelerometer six-position calibration: a few mg, 0.1–0.2 % (model choice).
/// Magnetometer sphere fit: ~1 µT (model choice).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrationResiduals {
    /// Gyroscope bias error, °/s (default 0.2).
    pub gyro_bias_sd_dps: f64,
    /// Gyroscope scale error, fraction (default 0.0012).
    pub gyro_scale_sd: f64,
    /// Accelerometer bias error, g (default 0.003).
    pub acc_bias_sd_g: f64,
    /// Accelerometer scale error, fraction (default 0.0015).
    pub acc_scale_sd: f64,
    /// Magnetometer hard-iron error, µT (default 1.0).
    pub mag_bias_sd_ut: f64,
}

impl Default for CalibrationResiduals {
    fn default() -> Self {
        Self {
            gyro_bias_sd_dps: 0.2,
            gyro_scale_sd: 0.0012,
            acc_bias_sd_g: 0.003,
            acc_scale_sd: 0.0015,
            mag_bias_sd_ut: 1.0,
        }
    }
}

impl CalibrationResiduals {
    /// A perfect calibration.
    pub fn none() -> Self {
        Self {
            gyro_bias_sd_dps: 0.0,
            gyro_scale_sd: 0.0,
            acc_bias_sd_g: 0.0,
            acc_scale_sd: 0.0,
            mag_bias_sd_ut: 0.0,
        }
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        for (n, v) in [
            ("gyro_bias_sd_dps", self.gyro_bias_sd_dps),
            ("gyro_scale_sd", self.gyro_scale_sd),
            ("acc_bias_sd_g", self.acc_bias_sd_g),
            ("acc_scale_sd", self.acc_scale_sd),
            ("mag_bias_sd_ut", self.mag_bias_sd_ut),
        ] {
            non_negative(format!("calibration_residuals.{n}"), v)?;
        }
        Ok(())
    }
}

/// One sensor's errors while running: drift state and noise generator.
#[derive(Debug, Clone)]
struct TriaxialState {
    e: TriaxialErrors,
    drift: [GaussMarkov; 3],
}

impl TriaxialState {
    fn new(e: &TriaxialErrors, r: &mut ChaCha8Rng) -> Self {
        // With a zero SD the process draws nothing and stays at 0.
        let drift = [(); 3].map(|_| GaussMarkov::new(e.bias_drift_sd, e.bias_drift_time_s, r));
        Self { e: *e, drift }
    }

    #[inline]
    fn apply(&mut self, v: Vec3, dt_s: f64, r: &mut ChaCha8Rng) -> Vec3 {
        let e = &self.e;
        let mut m = mat_vec(&e.k, v);
        for (i, x) in m.iter_mut().enumerate() {
            *x += e.b[i];
            if e.bias_drift_sd > 0.0 {
                *x += self.drift[i].step(dt_s, r);
            }
            if e.noise_sd > 0.0 {
                *x += e.noise_sd * normal(r);
            }
            if e.range > 0.0 {
                *x = x.clamp(-e.range, e.range);
            }
            if e.resolution > 0.0 {
                *x = (*x / e.resolution).round() * e.resolution;
            }
        }
        m
    }

    /// The bias currently in effect (b + drift), for the ground truth.
    fn bias(&self) -> Vec3 {
        let mut b = self.e.b;
        if self.e.bias_drift_sd > 0.0 {
            for (i, v) in b.iter_mut().enumerate() {
                *v += self.drift[i].x;
            }
        }
        b
    }
}

/// The device's errors while a recording is generated.
#[derive(Debug, Clone)]
pub(crate) struct ErrorState {
    rng: ChaCha8Rng,
    acc: TriaxialState,
    gyr: TriaxialState,
    mag: TriaxialState,
}

impl ErrorState {
    pub fn new(e: &SensorErrors, seed: u64) -> Self {
        let mut rng = rng(seed, Stream::SensorNoise);
        let acc = TriaxialState::new(&e.accelerometer, &mut rng);
        let gyr = TriaxialState::new(&e.gyroscope, &mut rng);
        let mag = TriaxialState::new(&e.magnetometer, &mut rng);
        Self { rng, acc, gyr, mag }
    }

    /// Measured (acc g, gyr °/s, mag µT) from true sensor-frame values.
    #[inline]
    pub fn apply(&mut self, acc: Vec3, gyr: Vec3, mag: Option<Vec3>, dt_s: f64) -> (Vec3, Vec3, Option<Vec3>) {
        let a = self.acc.apply(acc, dt_s, &mut self.rng);
        let g = self.gyr.apply(gyr, dt_s, &mut self.rng);
        let m = mag.map(|m| self.mag.apply(m, dt_s, &mut self.rng));
        (a, g, m)
    }

    /// The gyroscope bias in effect now, °/s (constant bias + drift).
    pub fn gyro_bias_dps(&self) -> Vec3 {
        self.gyr.bias()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_undoes_scale_and_bias() {
        let mut e = SensorErrors::resense();
        for s in [&mut e.accelerometer, &mut e.gyroscope, &mut e.magnetometer] {
            s.noise_sd = 0.0;
            s.bias_drift_sd = 0.0;
            s.resolution = 0.0;
        }
        let mut st = ErrorState::new(&e, 1);
        let truth = ([0.1, -0.2, 0.97], [30.0, -12.0, 85.0], [20.0, -3.0, -42.0]);
        let (a, g, m) = st.apply(truth.0, truth.1, Some(truth.2), 0.02);
        let ap = e.to_profile().applier().unwrap();
        let back = ap.apply(&crate::sample::Sample {
            t_s: 0.0,
            acc_g: a,
            gyr_dps: g,
            mag_ut: m,
        });
        for i in 0..3 {
            assert!((back.acc_g[i] - truth.0[i]).abs() < 1e-12);
            assert!((back.gyr_dps[i] - truth.1[i]).abs() < 1e-12);
            assert!((back.mag_ut.unwrap()[i] - truth.2[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn quantisation_saturation_and_noise_behave() {
        let e = SensorErrors {
            gyroscope: TriaxialErrors {
                noise_sd: 0.5,
                resolution: 0.25,
                range: 100.0,
                ..TriaxialErrors::default()
            },
            ..SensorErrors::ideal()
        };
        let mut st = ErrorState::new(&e, 2);
        let mut sum = 0.0;
        let mut sq = 0.0;
        let n = 20_000;
        for _ in 0..n {
            let (_, g, _) = st.apply([0.0; 3], [10.0, 500.0, -500.0], None, 0.02);
            assert_eq!((g[0] / 0.25).fract(), 0.0, "multiples of the resolution");
            assert_eq!(g[1], 100.0);
            assert_eq!(g[2], -100.0);
            sum += g[0];
            sq += g[0] * g[0];
        }
        let mean = sum / n as f64;
        let sd = (sq / n as f64 - mean * mean).sqrt();
        assert!((mean - 10.0).abs() < 0.02, "{mean}");
        // Noise 0.5 plus uniform quantisation noise 0.25/√12.
        let expect = (0.25f64 + 0.25 * 0.25 / 12.0).sqrt();
        assert!((sd - expect).abs() < 0.02, "{sd} vs {expect}");
    }

    #[test]
    fn estimated_profile_differs_by_about_the_residuals() {
        let e = SensorErrors::resense();
        let exact = e.to_profile();
        let est = e.estimated_profile(&CalibrationResiduals::default(), 5);
        assert_ne!(exact, est);
        for i in 0..3 {
            let d = (est.gyroscope.b[i] - exact.gyroscope.b[i]).abs();
            assert!(d < 1.0, "bias residual {d} °/s is beyond 5 SD");
        }
        let none = e.estimated_profile(&CalibrationResiduals::none(), 5);
        assert_eq!(none.gyroscope, exact.gyroscope);
        assert_eq!(none.accelerometer, exact.accelerometer);
    }
}
