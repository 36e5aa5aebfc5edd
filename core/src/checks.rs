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

/// Beyond any accelerometer a belt-worn logger carries, g (Axivity AX3/AX6 ±16 g, most
/// wearable IMUs ±16 g at most): a value this large is a corrupt field or a wrong unit.
pub const ACC_RANGE_MAX_G: f64 = 64.0;
/// Beyond any wearable gyroscope's range, °/s (AX6 and most MEMS gyroscopes ±2000 °/s, a few
/// ±4000): a trunk in °/s declared as rad/s reads 57× its 50–200 °/s turns, far above this.
pub const GYRO_RANGE_MAX_DPS: f64 = 4000.0;
/// Beyond any wearable magnetometer's range, µT (AK09916 ±4 900 µT): the Earth's field is ~50.
pub const MAG_RANGE_MAX_UT: f64 = 10_000.0;
/// Samples whose largest |gyro| reaches [`GYRO_MAX_LOOKS_LIKE_RAD_DPS`] that a recording with
/// movement must have, as a share of its samples, not to look like rad/s: walking alone gives
/// percents (trunk pitch and roll sway at ±20–30 °/s), while in rad/s only glitches exceed 8.
/// A count rather than the maximum, so that one stray value cannot hide the wrong unit.
pub const GYRO_FAST_SHARE_MIN: f64 = 1e-4;
/// ... and at least this many of them, whatever the recording's length.
pub const GYRO_FAST_MIN_SAMPLES: u64 = 3;

/// Longest span one recording may cover, s (31 days; Axivity loggers record up to ~2 weeks).
/// A time jump beyond it is a corrupt timestamp, and would make the decimated heading series
/// (which covers gaps) grow without bound.
pub const MAX_RECORDING_SPAN_S: f64 = 31.0 * 86_400.0;
/// Why a recording reaching `t_s` (after a sample at `prev_s`; the first at `first_s`) cannot
/// be analysed: beyond [`MAX_RECORDING_SPAN_S`], by a jump (a corrupt timestamp) or by going on
/// too long. `None` within the span. The pipeline and the server's upload check both use it.
pub fn span_problem(prev_s: f64, t_s: f64, first_s: f64) -> Option<String> {
    if t_s - first_s <= MAX_RECORDING_SPAN_S {
        return None;
    }
    let days = readable(((t_s - first_s) / 86_400.0).round());
    let limit = MAX_RECORDING_SPAN_S / 86_400.0;
    Some(if t_s - prev_s > MAX_RECORDING_SPAN_S / 2.0 {
        format!(
            "the time jumps from {} s to {} s, {days} days after the first sample: beyond the {limit:.0} days one recording may span (a corrupt timestamp?)",
            readable(prev_s),
            readable(t_s)
        )
    } else {
        format!(
            "the recording goes on past {days} days (t = {} s): beyond the {limit:.0} days one recording may span (a corrupt timestamp, or split it)",
            readable(t_s)
        )
    })
}

/// Fastest plausible mean sample rate, Hz: a time column in hours or ms·10⁻³ labelled `t_s`
/// gives absurd rates, and a filter integrating microsecond steps would see no rotation.
pub const MAX_SAMPLE_RATE_HZ: f64 = 10_000.0;
/// Relative slack on the gap limit: a time step is a gap when it exceeds `max_gap_s` by more
/// than rounding. Timestamps written in decimal are not exact binary fractions: at 10 Hz half
/// the steps of `0, 0.1, 0.2, …` come out above 0.1 (0.7 − 0.6 = 0.10000000000000009), and
/// each was taken for a gap (the filter restarted, the counters reset).
pub const GAP_RELATIVE_SLACK: f64 = 1e-6;

/// The step above which two samples are separated by a gap, for a gap limit of `max_gap_s`
/// (the pipeline and the walking detector compare with the same).
#[inline]
pub fn gap_limit_s(max_gap_s: f64) -> f64 {
    max_gap_s * (1.0 + GAP_RELATIVE_SLACK)
}

/// Intervals a recording needs before its time column is judged by the rate checks.
pub const TIME_CHECK_MIN_INTERVALS: u64 = 100;

/// A number for a message: plain below 10⁹, in scientific notation above (a corrupt
/// timestamp of 1e300 s would otherwise print 300 digits).
pub fn readable(x: f64) -> String {
    if x.abs() < 1e9 {
        format!("{}", (x * 1e6).round() / 1e6)
    } else {
        format!("{x:.3e}")
    }
}

/// The problem with a recording's timestamps once more of its sample intervals are gaps than
/// not (a time column in ms or a sample index labelled `t_s`, or a rate far below what the
/// method needs); `None` while they are plausible. Judged from
/// [`TIME_CHECK_MIN_INTERVALS`] intervals on.
pub fn mostly_gaps(gaps: u64, intervals: u64, max_gap_s: f64) -> Option<String> {
    (gaps >= TIME_CHECK_MIN_INTERVALS && gaps > intervals).then(|| {
        format!(
            "{gaps} of the first {} sample intervals are longer than the {} s gap limit: the time column does not look like seconds at a sensor's rate (milliseconds or a sample index labelled t_s?), or the rate is at or below 1/{} Hz (then raise --max-gap-s)",
            gaps + intervals,
            readable(max_gap_s),
            readable(max_gap_s)
        )
    })
}

/// The problem with a recording whose samples come faster than any logger's, `None` if none.
pub fn too_fast(intervals: u64, integrated_s: f64) -> Option<String> {
    if intervals < TIME_CHECK_MIN_INTERVALS {
        return None;
    }
    let rate = intervals as f64 / integrated_s;
    (rate > MAX_SAMPLE_RATE_HZ || rate.is_nan()).then(|| {
        format!(
            "the timestamps advance {:.3e} s per sample ({} Hz), faster than any logger's {MAX_SAMPLE_RATE_HZ} Hz: the time column does not look like seconds",
            integrated_s / intervals as f64,
            readable(rate.round())
        )
    })
}

/// A sample value beyond the range of every sensor of its kind: its first occurrence.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OutOfRange {
    t_s: f64,
    value: f64,
}

/// First out-of-range value of one sensor, and how many samples had one.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct RangeTally {
    first: Option<OutOfRange>,
    samples: u64,
}

impl RangeTally {
    /// Counts a sample with some |component| above `max` (±inf too; NaN never gets here).
    /// The test is three compares on the per-sample path; the tally itself is out of line.
    #[inline(always)]
    fn check(&mut self, t_s: f64, v: [f64; 3], max: f64) {
        let [x, y, z] = v.map(f64::abs);
        if (x > max) | (y > max) | (z > max) {
            self.count(t_s, x.max(y).max(z));
        }
    }

    #[cold]
    #[inline(never)]
    fn count(&mut self, t_s: f64, worst: f64) {
        self.samples += 1;
        self.first.get_or_insert(OutOfRange { t_s, value: worst });
    }
}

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
    /// Samples whose largest |gyro| reached [`GYRO_MAX_LOOKS_LIKE_RAD_DPS`].
    gyr_fast: u64,
    acc_range: RangeTally,
    gyr_range: RangeTally,
    mag_range: RangeTally,
}

/// The norm statistics (accelerometer mean and SD, magnetometer mean and per-axis span) use
/// every `NORM_STRIDE`-th sample: they are means over minutes to days of data (the span only
/// illustrates the warning), which a quarter of the samples gives to well within the checks'
/// margins, and the two square roots and six min/max per sample were ~6 % of a whole-day
/// analysis (`perf` on `rotometer bench`). The largest |gyro|, which decides the rad/s check
/// from a few fast turns, sees every sample.
const NORM_STRIDE: u64 = 4;

impl PlausibilityCheck {
    #[inline(always)]
    pub fn push(&mut self, s: &Sample) {
        self.seen += 1;
        let sampled = self.seen % NORM_STRIDE == 1;
        if sampled {
            let a = norm(s.acc_g);
            self.n += 1;
            self.acc_norm_sum += a;
            self.acc_norm_sq_sum += a * a;
        }
        // Compares and branches rather than `f64::max` chains: `max` handles NaN with
        // several instructions each (+3.7 % of the day's instructions in a first version).
        let [x, y, z] = s.gyr_dps.map(f64::abs);
        let mut g = if x > y { x } else { y };
        if z > g {
            g = z;
        }
        if g > self.gyr_max_abs_dps {
            self.gyr_max_abs_dps = g;
        }
        self.gyr_fast += (g >= GYRO_MAX_LOOKS_LIKE_RAD_DPS) as u64;
        if g > GYRO_RANGE_MAX_DPS {
            self.gyr_range.count(s.t_s, g);
        }
        self.acc_range.check(s.t_s, s.acc_g, ACC_RANGE_MAX_G);
        if let Some(m) = s.mag_ut {
            self.mag_range.check(s.t_s, m, MAG_RANGE_MAX_UT);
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
        // Out-of-range values (reported below) would make the mean say nothing.
        if self.acc_range.samples > 0 {
        } else if m > ACC_NORM_LOOKS_LIKE_MS2_G && (7.0..=12.5).contains(&m) {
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
        let fast_needed = GYRO_FAST_MIN_SAMPLES.max((GYRO_FAST_SHARE_MIN * self.seen as f64).ceil() as u64);
        if has_gyroscope
            && self.acc_norm_std_g() > MOVEMENT_ACC_STD_G
            && self.gyr_max_abs_dps > 0.0
            && self.gyr_fast < fast_needed
            && self.gyr_range.samples == 0
        {
            issues.push(Issue {
                at: at("gyr_*_dps"),
                reason: if self.gyr_fast == 0 {
                    format!(
                        "the sensor moved (accelerometer norm SD {:.2} g) but |gyroscope| never exceeded {:.2}: the values look like rad/s, but the columns declare °/s",
                        self.acc_norm_std_g(),
                        self.gyr_max_abs_dps
                    )
                } else {
                    format!(
                        "the sensor moved (accelerometer norm SD {:.2} g) but only {} of {} samples reached {GYRO_MAX_LOOKS_LIKE_RAD_DPS} in |gyroscope| (largest {:.2}): the values look like rad/s, but the columns declare °/s",
                        self.acc_norm_std_g(),
                        self.gyr_fast,
                        self.seen,
                        self.gyr_max_abs_dps
                    )
                },
            });
        }
        let ranges = [
            (&self.acc_range, "acc_*_g", ACC_RANGE_MAX_G, "g", "an accelerometer"),
            (&self.gyr_range, "gyr_*_dps", GYRO_RANGE_MAX_DPS, "°/s", "a gyroscope"),
            (&self.mag_range, "mag_*_ut", MAG_RANGE_MAX_UT, "µT", "a magnetometer"),
        ];
        for (tally, field, max, unit, sensor) in ranges {
            if let Some(first) = tally.first {
                let hint = if field == "gyr_*_dps" {
                    " (°/s data declared as rad/s read 57× too large)"
                } else {
                    ""
                };
                issues.push(Issue {
                    at: at(field),
                    reason: format!(
                        "{} sample(s) beyond ±{max} {unit}, more than {sensor} worn on the body can measure, the first at t = {} s ({} {unit}): corrupt values or a wrong unit{hint}",
                        tally.samples,
                        readable(first.t_s),
                        readable(first.value)
                    ),
                });
            }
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

    /// One stray value of 9 in rad/s data declared as °/s hid the wrong unit when the check
    /// looked at the largest |gyro| only.
    #[test]
    fn one_stray_value_does_not_hide_rad_per_s() {
        let mut c = walk(1.0, std::f64::consts::PI / 180.0);
        c.push(&Sample {
            t_s: 99.0,
            acc_g: [0.0, 0.0, 1.0],
            gyr_dps: [9.0, 0.0, 0.0],
            mag_ut: None,
        });
        let issues = c.unit_issues("w.csv", true);
        assert_eq!(issues.total, 1);
        assert!(
            issues.issues[0].reason.contains("only 1 of 1001 samples"),
            "{:?}",
            issues.issues
        );
        // A real walk in °/s has many samples above 8 °/s and passes.
        assert!(walk(1.0, 1.0).gyr_fast >= GYRO_FAST_MIN_SAMPLES);
    }

    /// Values beyond every sensor's range are refused with the sensor, the count and the first
    /// time — °/s declared as rad/s (57× too large), a corrupt 1e308 — whatever the mean says.
    #[test]
    fn values_beyond_sensor_range_are_named_with_their_time() {
        let mut c = walk(1.0, 100.0);
        c.push(&Sample {
            t_s: 12.5,
            acc_g: [1e308, 0.0, 1.0],
            gyr_dps: [0.0; 3],
            mag_ut: Some([0.0, 2e4, 0.0]),
        });
        let issues = c.unit_issues("w.csv", true);
        let reasons: Vec<&str> = issues.issues.iter().map(|i| i.reason.as_str()).collect();
        assert_eq!(issues.total, 3, "{reasons:?}");
        assert_eq!(issues.issues[0].at.field.as_deref(), Some("acc_*_g"));
        assert!(reasons[0].contains("1 sample(s) beyond ±64 g") && reasons[0].contains("t = 12.5 s"));
        assert_eq!(issues.issues[1].at.field.as_deref(), Some("gyr_*_dps"));
        assert!(reasons[1].contains("beyond ±4000 °/s") && reasons[1].contains("declared as rad/s"));
        assert!(reasons[2].contains("beyond ±10000 µT"));
        // Inside the ranges nothing is said.
        assert!(walk(1.0, 1.0).unit_issues("w.csv", true).is_empty());
    }

    #[test]
    fn time_columns_not_in_seconds_are_named() {
        assert!(mostly_gaps(99, 0, 0.1).is_none(), "too few intervals to judge");
        assert!(mostly_gaps(100, 0, 0.1).unwrap().contains("100 of the first 100"));
        assert!(mostly_gaps(100, 100, 0.1).is_none());
        assert!(mostly_gaps(101, 100, 0.1).is_some());
        assert!(too_fast(1000, 10.0).is_none(), "100 Hz");
        assert!(too_fast(1000, 1e-6).unwrap().contains("1.000e9 Hz"));
        assert!(too_fast(99, 1e-9).is_none());
        assert_eq!(readable(69.99), "69.99");
        assert_eq!(readable(1e300), "1.000e300");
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
