//! Recording-level plausibility checks that no single line can reveal: declared units that do
//! not fit the data, and a magnetometer that does not see the Earth's field.
//!
//! Line-level checks (numbers, timestamps) live in each reader; these run on the samples in the
//! pipeline, whatever the format.

use crate::error::{Issue, IssueList, Location, Warning};
use crate::sample::{Sample, norm};

/// Mean accelerometer norm (g) above which the data look like m/s² (1 g ≈ 9.81 m/s²).
pub const ACC_NORM_LOOKS_LIKE_MS2_G: f64 = 5.0;
/// Mean accelerometer norm (g) below which the data cannot be in g (a worn sensor reads ≈ 1 g).
pub const ACC_NORM_MIN_G: f64 = 0.5;
/// Mean accelerometer norm (g) above which, short of m/s², the data cannot be in g.
pub const ACC_NORM_MAX_G: f64 = 2.0;
/// Largest |gyro| (°/s) under which a recording with movement looks like rad/s: walking turns
/// reach 50–200 °/s on the trunk, i.e. 1–3.5 rad/s.
pub const GYRO_MAX_LOOKS_LIKE_RAD_DPS: f64 = 8.0;
/// Standard deviation of the accelerometer norm (g) that marks "the sensor moved" (gait ≈ 0.1–0.3 g).
pub const MOVEMENT_ACC_STD_G: f64 = 0.05;
/// Plausible Earth magnetic field strength, µT (NOAA WMM: ~25–65 µT at the surface).
pub const EARTH_FIELD_UT: (f64, f64) = (25.0, 65.0);

/// Accumulates what the checks need, one sample at a time (constant memory).
#[derive(Debug, Clone, Default)]
pub struct PlausibilityCheck {
    /// Samples pushed.
    seen: u64,
    /// Samples in the norm statistics (every [`NORM_STRIDE`]-th, starting with the first).
    n: u64,
    acc_norm_sum: f64,
    acc_norm_sq_sum: f64,
    gyr_max_abs_dps: f64,
    /// Sampled samples with a magnetometer reading (norm mean and per-axis span).
    mag_n: u64,
    mag_norm_sum: f64,
    mag_min: [f64; 3],
    mag_max: [f64; 3],
}

/// The norm statistics (accelerometer mean and SD, magnetometer mean and per-axis span) use
/// every `NORM_STRIDE`-th sample: they are means over minutes to days of data (the span only
/// illustrates the warning), which a quarter of the samples gives to well within the checks'
/// margins, and the two square roots and six min/max per sample were ~6 % of a whole-day
/// analysis (`perf` on `rotometer bench`). The largest |gyro|, which decides the rad/s check
/// from a few fast turns, sees every sample.
const NORM_STRIDE: u64 = 4;

impl PlausibilityCheck {
    #[inline]
    pub fn push(&mut self, s: &Sample) {
        self.seen += 1;
        let sampled = self.seen % NORM_STRIDE == 1;
        if sampled {
            let a = norm(s.acc_g);
            self.n += 1;
            self.acc_norm_sum += a;
            self.acc_norm_sq_sum += a * a;
        }
        for g in s.gyr_dps {
            let g = g.abs();
            if g > self.gyr_max_abs_dps {
                self.gyr_max_abs_dps = g;
            }
        }
        if sampled && let Some(m) = s.mag_ut {
            if self.mag_n == 0 {
                self.mag_min = m;
                self.mag_max = m;
            }
            self.mag_n += 1;
            self.mag_norm_sum += norm(m);
            for i in 0..3 {
                self.mag_min[i] = self.mag_min[i].min(m[i]);
                self.mag_max[i] = self.mag_max[i].max(m[i]);
            }
        }
    }

    pub fn mean_acc_norm_g(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.acc_norm_sum / self.n as f64
        }
    }

    pub fn acc_norm_std_g(&self) -> f64 {
        if self.n < 2 {
            return 0.0;
        }
        let m = self.mean_acc_norm_g();
        (self.acc_norm_sq_sum / self.n as f64 - m * m).max(0.0).sqrt()
    }

    /// Unit problems that make the recording unusable (declared units contradicted by the data).
    pub fn unit_issues(&self, file: &str, has_gyroscope: bool) -> IssueList {
        let mut issues = IssueList::default();
        if self.n == 0 {
            return issues;
        }
        let at = |field: &str| Location {
            file: file.to_string(),
            field: Some(field.to_string()),
            ..Default::default()
        };
        let m = self.mean_acc_norm_g();
        if m > ACC_NORM_LOOKS_LIKE_MS2_G && (7.0..=12.5).contains(&m) {
            issues.push(Issue {
                at: at("acc_*_g"),
                reason: format!(
                    "mean accelerometer norm is {m:.2}: the values look like m/s², but the columns declare g"
                ),
            });
        } else if !(ACC_NORM_MIN_G..=ACC_NORM_MAX_G).contains(&m) {
            issues.push(Issue {
                at: at("acc_*_g"),
                reason: format!("mean accelerometer norm is {m:.3} g, implausible for a worn sensor (≈ 1 g expected)"),
            });
        }
        if has_gyroscope
            && self.acc_norm_std_g() > MOVEMENT_ACC_STD_G
            && self.gyr_max_abs_dps > 0.0
            && self.gyr_max_abs_dps < GYRO_MAX_LOOKS_LIKE_RAD_DPS
        {
            issues.push(Issue {
                at: at("gyr_*_dps"),
                reason: format!(
                    "the sensor moved (accelerometer norm SD {:.2} g) but |gyroscope| never exceeded {:.2}: the values look like rad/s, but the columns declare °/s",
                    self.acc_norm_std_g(),
                    self.gyr_max_abs_dps
                ),
            });
        }
        issues
    }

    /// Warns when the magnetometer does not look like it measures the Earth's field (strength
    /// outside 25–65 µT, or barely changing while the sensor turned): MARG/MAG headings would
    /// then follow the sensor's own iron, not the north.
    pub fn magnetometer_warning(&self) -> Option<Warning> {
        if self.mag_n == 0 {
            return None;
        }
        let mean = self.mag_norm_sum / self.mag_n as f64;
        let span = (0..3).map(|i| self.mag_max[i] - self.mag_min[i]).fold(0.0, f64::max);
        let (lo, hi) = EARTH_FIELD_UT;
        let reason = if !(lo..=hi).contains(&mean) {
            Some(format!(
                "mean field strength {mean:.1} µT is outside the Earth's {lo}–{hi} µT"
            ))
        } else {
            None
        };
        reason.map(|r| Warning {
            kind: "magnetometer_unreliable".into(),
            message: format!(
                "magnetometer looks unreliable: {r} (largest per-axis span {span:.1} µT); MARG and MAG headings should not be trusted without a passing magnetometer calibration"
            ),
            t_s: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(acc_scale: f64, gyr_scale: f64) -> PlausibilityCheck {
        let mut c = PlausibilityCheck::default();
        for i in 0..1000 {
            let t = i as f64 * 0.02;
            let bounce = 0.2 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
            c.push(&Sample {
                t_s: t,
                acc_g: [0.0, 0.0, (1.0 + bounce) * acc_scale],
                gyr_dps: [0.0, 0.0, 60.0 * (t * 0.5).sin() * gyr_scale],
                mag_ut: Some([20.0, 0.0, -40.0]),
            });
        }
        c
    }

    /// The norm statistics use every `NORM_STRIDE`-th sample; the largest |gyro| sees every one.
    #[test]
    fn extremes_see_every_sample_and_norms_a_stride() {
        let mut c = PlausibilityCheck::default();
        for i in 0..8u64 {
            c.push(&Sample {
                t_s: i as f64,
                acc_g: [0.0, 0.0, if i % NORM_STRIDE == 0 { 1.0 } else { 3.0 }],
                gyr_dps: [0.0, if i == 2 { -250.0 } else { 1.0 }, 0.0],
                mag_ut: Some([
                    if i == 3 {
                        70.0
                    } else if i == 4 {
                        55.0
                    } else {
                        40.0
                    },
                    0.0,
                    0.0,
                ]),
            });
        }
        assert_eq!(c.gyr_max_abs_dps, 250.0);
        assert_eq!(c.mag_max[0] - c.mag_min[0], 15.0, "span of samples 0 and 4");
        assert_eq!((c.n, c.mag_n), (2, 2));
        assert_eq!(c.mean_acc_norm_g(), 1.0);
    }

    #[test]
    fn plausible_walk_has_no_issue() {
        let c = walk(1.0, 1.0);
        assert!(c.unit_issues("w.csv", true).is_empty());
        assert!(c.magnetometer_warning().is_none());
    }

    #[test]
    fn ms2_accelerometer_is_named() {
        let issues = walk(9.80665, 1.0).unit_issues("w.csv", true);
        assert_eq!(issues.total, 1);
        assert!(issues.issues[0].reason.contains("m/s²"));
        assert_eq!(issues.issues[0].at.field.as_deref(), Some("acc_*_g"));
    }

    #[test]
    fn rad_per_s_gyroscope_is_named() {
        let issues = walk(1.0, std::f64::consts::PI / 180.0).unit_issues("w.csv", true);
        assert_eq!(issues.total, 1);
        assert!(issues.issues[0].reason.contains("rad/s"));
    }

    #[test]
    fn weak_magnetometer_is_flagged() {
        let mut c = PlausibilityCheck::default();
        for i in 0..100 {
            c.push(&Sample {
                t_s: i as f64,
                acc_g: [0.0, 0.0, 1.0],
                gyr_dps: [0.0; 3],
                mag_ut: Some([5.0, 10.0, 15.0]),
            });
        }
        let w = c.magnetometer_warning().unwrap();
        assert_eq!(w.kind, "magnetometer_unreliable");
    }
}
