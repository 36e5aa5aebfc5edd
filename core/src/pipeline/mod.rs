//! The whole method on one recording, streaming: samples → calibration → mounting → gyro bias →
//! orientation → heading → segments → counters → report.
//!
//! Memory is bounded: only the first minutes (the *prefix*, used to choose the mounting, the
//! starting gyroscope offset and the initial orientation) are buffered; everything after streams
//! through, and the heading kept for the report is decimated.

pub mod choices;
pub use choices::AnalysisChoices;
mod lag;
pub mod prefix;
pub mod rest;
mod run;

use crate::calibration::CalibrationProfile;
use crate::counter::CounterParams;
use crate::error::ReadError;
use crate::mounting::MountingSpec;
use crate::orientation::Method;
use crate::report::AnalysisReport;
use crate::source::SampleSource;
use serde::{Deserialize, Serialize};

/// How the gyroscope zero-rate offset is handled at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GyroBiasMode {
    /// Estimated from the recording's motionless periods (on top of the profile's bias).
    Auto,
    /// Only the profile's bias (if any) is removed.
    Off,
    /// Re-estimated at each rest period and interpolated between them
    /// ([`crate::calibration::GyroBiasTracker`]); heading comes out with the tracker's
    /// look-ahead delay (120 s), results are the same otherwise.
    Track,
}

/// Everything that decides an analysis' result. Stored with every server job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnalysisConfig {
    /// `None` = the paper's advice: MARG with a calibration profile whose magnetometer passed,
    /// else IMU.
    pub method: Option<Method>,
    /// Madgwick gain; `None` = the method's default (0.03, MAG 1.0).
    pub beta: Option<f64>,
    pub calibration: Option<CalibrationProfile>,
    pub mounting: MountingSpec,
    /// `None` = auto, except for RAW (which means raw: no calibration, no offset estimation).
    pub gyro_bias: Option<GyroBiasMode>,
    pub counter: CounterParams,
    /// Rate of the heading series kept in the report, Hz (the full rate goes to the observer).
    pub heading_rate_hz: f64,
    /// A time step longer than this is a gap (nothing integrated across it), s.
    pub max_gap_s: f64,
    /// `on` (default): count turns only inside walking segments; `off`: over all data.
    #[serde(default)]
    pub ambulation: crate::ambulation::AmbulationMode,
    /// Walking-detector parameters (used when `ambulation` is on). Its `max_gap_s` is replaced
    /// by the pipeline's, so both agree on what a gap is.
    #[serde(default)]
    pub ambulation_params: crate::ambulation::AmbulationParams,
    /// Thresholds of the whole-turn list (`turn_list` of the report).
    #[serde(default)]
    pub turn_list: crate::turn_list::TurnListParams,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        Self {
            method: None,
            beta: None,
            calibration: None,
            mounting: MountingSpec::Auto,
            gyro_bias: None,
            counter: CounterParams::default(),
            heading_rate_hz: 5.0,
            max_gap_s: 0.1,
            ambulation: crate::ambulation::AmbulationMode::On,
            ambulation_params: crate::ambulation::AmbulationParams::default(),
            turn_list: crate::turn_list::TurnListParams::default(),
        }
    }
}

/// Receives what is too large for the report: the full-rate heading, and progress.
pub trait Observer {
    /// One full-rate heading sample (unwrapped, degrees, positive = left).
    fn heading(&mut self, _t_s: f64, _heading_deg: f64) {}
    /// Fraction of the input processed, 0..=1, called now and then.
    fn progress(&mut self, _fraction: f64) {}
}

/// An observer that ignores everything.
#[derive(Debug, Default)]
pub struct NoObserver;
impl Observer for NoObserver {}

/// Why an analysis failed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(transparent)]
    Profile(#[from] crate::calibration::ProfileError),
    #[error("{file}: {reason}")]
    Unusable { file: String, reason: String },
    #[error(transparent)]
    Ambulation(#[from] crate::ambulation::ParamError),
    /// A parameter of the analysis itself is out of range (not the recording's fault).
    #[error("invalid analysis parameter: {0}")]
    InvalidParameter(String),
}

/// Analyses one recording. Memory stays bounded whatever the recording's length.
///
/// A recording rejected by its reader (or by the plausibility checks) yields an error and no
/// report: nothing computed from a bad file is returned.
pub fn analyze<S: SampleSource + ?Sized>(
    src: &mut S,
    config: &AnalysisConfig,
    observer: &mut dyn Observer,
) -> Result<AnalysisReport, AnalysisError> {
    run::run(src, config, observer)
}

/// Largest Madgwick gain accepted. β is the filter's step towards the accelerometer (and
/// magnetometer) per second, in rad/s: the paper uses 0.03 (1 for the gyro-less MAG mode), and
/// at 10 the filter follows every step's acceleration spike; 1e308 is a typo, not a setting.
pub const MAX_BETA: f64 = 10.0;

/// Fastest heading-series rate a report may ask for, Hz: the series is a decimation, and no
/// logger this reads samples faster than the CWA reader's 3 200 Hz cap.
pub const MAX_HEADING_RATE_HZ: f64 = 3200.0;

impl AnalysisConfig {
    /// Refuses parameters no analysis can use, with the parameter's name: a `NaN` β would
    /// freeze the filter (zero turns), a negative one swap its correction, an infinite
    /// heading rate ask for an unbounded series. The CLI and the server both run it (through
    /// [`analyze`]), so both refuse the same values.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |m: String| Err(AnalysisError::InvalidParameter(m));
        if let Some(b) = self.beta
            && !(b.is_finite() && b > 0.0 && b <= MAX_BETA)
        {
            return bad(format!(
                "beta must be above 0 and at most {MAX_BETA} (the paper uses 0.03, and 1 for MAG), got {b}"
            ));
        }
        let r = self.heading_rate_hz;
        if !(r.is_finite() && r > 0.0 && r <= MAX_HEADING_RATE_HZ) {
            return bad(format!(
                "heading rate must be above 0 and at most {MAX_HEADING_RATE_HZ} Hz, got {r}"
            ));
        }
        self.turn_list.validate().map_err(AnalysisError::InvalidParameter)?;
        let g = self.max_gap_s;
        if !(g.is_finite() && g > 0.0) {
            return bad(format!("max gap must be a positive number of seconds, got {g}"));
        }
        Ok(())
    }

    /// The method to use and why: the user's choice, else MARG when a calibration profile with a
    /// passing magnetometer calibration is given and the recording has a magnetometer, else IMU
    /// (the paper's advice: the magnetometer is easily disturbed indoors).
    pub fn resolve_method(&self, has_magnetometer: bool) -> (Method, String) {
        if let Some(m) = self.method {
            return (m, "chosen by the user".into());
        }
        let mag_ok = self
            .calibration
            .as_ref()
            .map(|p| p.magnetometer_passed())
            .unwrap_or(false);
        if mag_ok && has_magnetometer {
            (
                Method::Marg,
                "calibration profile with a passing magnetometer calibration".into(),
            )
        } else if !has_magnetometer {
            (Method::Imu, "recording has no magnetometer".into())
        } else if self.calibration.is_some() {
            (
                Method::Imu,
                "the calibration profile's magnetometer did not pass (or is missing)".into(),
            )
        } else {
            (
                Method::Imu,
                "no calibration profile: the magnetometer is not trusted".into(),
            )
        }
    }

    pub fn resolve_gyro_bias(&self, method: Method) -> GyroBiasMode {
        self.gyro_bias.unwrap_or(if method == Method::Raw {
            GyroBiasMode::Off
        } else {
            GyroBiasMode::Auto
        })
    }
}
