//! What a user chooses about an analysis, and the one place that turns it into an
//! [`AnalysisConfig`]: `rotometer analyze`'s flags and the server's upload query and
//! re-analysis body both fill an [`AnalysisChoices`], so the same choices give the same
//! configuration (and so the same result) on both, and are refused with the same reasons.

use super::{AnalysisConfig, AnalysisError, GyroBiasMode};
use crate::ambulation::{AmbulationMode, AmbulationParams};
use crate::calibration::CalibrationProfile;
use crate::mounting::MountingSpec;
use crate::orientation::Method;

/// The choices; `None` = the default `rotometer analyze` uses without the flag.
#[derive(Debug, Clone, Default)]
pub struct AnalysisChoices {
    pub method: Option<Method>,
    pub beta: Option<f64>,
    pub calibration: Option<CalibrationProfile>,
    pub mounting: Option<MountingSpec>,
    pub gyro_bias: Option<GyroBiasMode>,
    pub ambulation: Option<AmbulationMode>,
    pub ambulation_params: Option<AmbulationParams>,
    pub heading_rate_hz: Option<f64>,
    pub max_gap_s: Option<f64>,
}

impl AnalysisChoices {
    /// The configuration, checked ([`AnalysisConfig::validate`] and the walking parameters).
    pub fn config(self) -> Result<AnalysisConfig, AnalysisError> {
        let d = AnalysisConfig::default();
        if let Some(p) = &self.ambulation_params {
            p.validate()?;
        }
        let c = AnalysisConfig {
            method: self.method,
            beta: self.beta,
            calibration: self.calibration,
            mounting: self.mounting.unwrap_or(d.mounting.clone()),
            gyro_bias: self.gyro_bias,
            heading_rate_hz: self.heading_rate_hz.unwrap_or(d.heading_rate_hz),
            max_gap_s: self.max_gap_s.unwrap_or(d.max_gap_s),
            ambulation: self.ambulation.unwrap_or(d.ambulation),
            ambulation_params: self.ambulation_params.unwrap_or_default(),
            ..d
        };
        c.validate()?;
        Ok(c)
    }
}

impl std::str::FromStr for GyroBiasMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Self::Auto),
            "off" => Ok(Self::Off),
            "track" => Ok(Self::Track),
            other => Err(format!("gyro bias '{other}': expected auto, track or off")),
        }
    }
}

impl GyroBiasMode {
    /// The name the CLI, the server and the report use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Off => "off",
            Self::Track => "track",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_become_the_defaults_or_are_refused_by_name() {
        let c = AnalysisChoices::default().config().unwrap();
        assert_eq!(c, AnalysisConfig::default());
        let c = AnalysisChoices {
            method: Some(Method::Imu),
            gyro_bias: Some("TRACK".parse().unwrap()),
            ..Default::default()
        }
        .config()
        .unwrap();
        assert_eq!((c.method, c.gyro_bias), (Some(Method::Imu), Some(GyroBiasMode::Track)));
        let e = AnalysisChoices {
            beta: Some(1e308),
            ..Default::default()
        }
        .config()
        .unwrap_err();
        assert!(e.to_string().contains("beta"), "{e}");
        assert!(
            "sometimes"
                .parse::<GyroBiasMode>()
                .unwrap_err()
                .contains("auto, track or off")
        );
        assert_eq!(GyroBiasMode::Off.name(), "off");
    }
}
