//! Recording metadata: what a reader knows about a file besides its samples.

use serde::{Deserialize, Serialize};

/// The file format a recording was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// `t_s,acc_x_g,…` — the product's own CSV layout.
    CanonicalCsv,
    /// A foreign CSV read through a column mapping.
    MappedCsv,
    /// Axivity AX3/AX6 `.cwa`.
    Cwa,
}

impl Format {
    /// The format's name as JSON and the server's `recordings.format` write it.
    pub fn name(self) -> &'static str {
        match self {
            Format::CanonicalCsv => "canonical_csv",
            Format::MappedCsv => "mapped_csv",
            Format::Cwa => "cwa",
        }
    }
}

/// Metadata of one recording. Fields a format does not carry stay `None`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RecordingMeta {
    /// File name (or another label) used in every error and warning.
    pub source: String,
    pub format: Option<Format>,
    /// Nominal sampling rate in Hz as declared by the file; `None` when only timestamps tell.
    pub nominal_rate_hz: Option<f64>,
    /// Absolute start time, ISO-8601 (UTC offset included where known).
    pub start_time: Option<String>,
    /// Logger serial / device id as the device reports it (the server matches calibrations by it).
    pub device_id: Option<String>,
    /// Recording session id, where the format has one (CWA).
    pub session_id: Option<String>,
    /// True when the recording has magnetometer channels.
    pub has_magnetometer: bool,
    /// True when the recording has gyroscope channels (AX3 has none: zeros are delivered).
    pub has_gyroscope: bool,
    /// Accelerometer range in g, where the format declares it.
    pub accel_range_g: Option<f64>,
    /// Gyroscope range in °/s, where the format declares it.
    pub gyro_range_dps: Option<f64>,
    /// Free-form annotations from the file (CWA metadata, CSV header comments).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub annotations: std::collections::BTreeMap<String, String>,
}

#[cfg(test)]
mod format_name_tests {
    use super::Format;

    #[test]
    fn names_are_the_serde_names() {
        for f in [Format::CanonicalCsv, Format::MappedCsv, Format::Cwa] {
            assert_eq!(serde_json::to_value(f).unwrap(), f.name());
        }
    }
}
