//! The whole method on one recording, streaming: samples → calibration → mounting → gyro bias →
//! orientation → heading → segments → counters → report.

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
    pub gyro_bias: GyroBiasMode,
    pub counter: CounterParams,
    /// Rate of the heading series kept in the report, Hz (the full rate goes to the observer).
    pub heading_rate_hz: f64,
    /// A time step longer than this is a gap (nothing integrated across it), s.
    pub max_gap_s: f64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        Self {
            method: None,
            beta: None,
            calibration: None,
            mounting: MountingSpec::Auto,
            gyro_bias: GyroBiasMode::Auto,
            counter: CounterParams::default(),
            heading_rate_hz: 5.0,
            max_gap_s: 0.1,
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
}

/// Analyses one recording. Memory stays bounded whatever the recording's length.
pub fn analyze<S: SampleSource + ?Sized>(
    src: &mut S,
    config: &AnalysisConfig,
    observer: &mut dyn Observer,
) -> Result<AnalysisReport, AnalysisError> {
    let _ = (src, config, observer);
    unimplemented!("pipeline being written")
}
