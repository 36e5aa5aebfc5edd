//! The analysis output: the `rotometer analyze --json` document, which the server stores as is.
//!
//! Field names are a contract (README "Output fields"); add fields, never rename or drop them.

use crate::counter::{Direction, LEVELS_DEG, TurnEvent};
use crate::error::Warning;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Version of the signal pipeline; stored with every result so re-analyses can be told apart.
pub const ALGORITHM_VERSION: &str = concat!("rotometer-core ", env!("CARGO_PKG_VERSION"), " / pipeline 1");

/// The `rotometer analyze --json` document.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct AnalysisReport {
    pub input: InputSummary,
    pub method: MethodSummary,
    /// Ambulation segments (or, with ambulation off, the stretches between gaps).
    pub segments: Vec<Segment>,
    pub turns: Vec<TurnEvent>,
    /// Every whole turn of at least 45° made while walking, one entry per turn (not per
    /// counter level): `crate::turn_list`.
    #[serde(default)]
    pub turn_list: Vec<crate::turn_list::Turn>,
    /// Counts per level, keyed by the level in degrees ("90", "180", "270", "360").
    pub counts: BTreeMap<String, LevelCounts>,
    pub heading: HeadingSeries,
    /// Walking time, wear time, steps, counts per hour of walking and the quality flag;
    /// absent when the analysis ran with ambulation off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "utoipa", schema(nullable = false))]
    pub ambulation: Option<crate::ambulation::AmbulationSummary>,
}

/// The report's `input`: the recording as read.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct InputSummary {
    /// File name as given.
    pub source: String,
    /// `canonical_csv`, `mapped_csv` or `cwa`.
    #[cfg_attr(feature = "utoipa", schema(value_type = Option<String>, required = true))]
    pub format: Option<crate::recording::Format>,
    pub samples: u64,
    pub duration_s: f64,
    /// Effective sampling rate: (samples − 1) / duration, excluding gaps.
    pub rate_hz: f64,
    pub gaps: Vec<Gap>,
    pub warnings: Vec<Warning>,
    /// Absent when the file names no device.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "utoipa", schema(nullable = false))]
    pub device_id: Option<String>,
    /// Absent when the file has no start time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "utoipa", schema(nullable = false))]
    pub start_time: Option<String>,
}

/// A stretch without samples longer than the pipeline's gap limit. The filter is
/// re-initialised and the counters are reset after it: nothing is integrated across a gap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct Gap {
    /// Time of the last sample before the gap, s.
    pub start_s: f64,
    /// Time of the first sample after the gap, s.
    pub end_s: f64,
}

/// The report's `method`: how the heading was computed and the turns counted.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct MethodSummary {
    /// "marg", "imu", "raw" or "mag".
    pub name: String,
    /// Madgwick gain, rad/s.
    pub beta: f64,
    /// The calibration profile applied (device id and schema), or `null`.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub calibration: Option<CalibrationUsed>,
    /// Sensor → body mapping as signed axes (e.g. "-z,y,x"), and how it was chosen.
    pub mounting: String,
    pub mounting_source: String,
    pub algorithm_version: String,
    /// Gyroscope zero-rate offset removed at run time (°/s, sensor frame), and how it was found.
    pub gyro_bias: GyroBiasSummary,
    pub counter: crate::counter::CounterParams,
    /// Largest time step integrated, s; longer steps are gaps.
    pub max_gap_s: f64,
    /// Why the method was chosen when the user did not choose; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "utoipa", schema(nullable = false))]
    pub method_reason: Option<String>,
}

/// The calibration profile an analysis applied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct CalibrationUsed {
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub device_id: Option<String>,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub calibrated_at: Option<String>,
    pub magnetometer_passed: bool,
}

/// The gyroscope offset removed.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct GyroBiasSummary {
    /// "auto", "track" or "off".
    pub mode: String,
    /// The offset removed at the start, °/s (after the profile's bias, if any).
    pub initial_dps: [f64; 3],
    /// Number of 1-second rest windows the estimate used (start and run time); with mode
    /// "track", the number of rest-period estimates.
    pub rest_windows: u64,
    /// Largest run-time offset removed from any sample, °/s (norm, sensor frame). The input is
    /// calibrated first, so with a profile this is how far the offset moved from the profile's
    /// bias; 0 with mode "off".
    #[serde(default)]
    #[cfg_attr(feature = "utoipa", schema(required = true))] // always written; `default` is for old reports
    pub max_drift_dps: f64,
}

/// A walking segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct Segment {
    pub start_s: f64,
    pub end_s: f64,
    /// Steps detected in the segment, where an ambulation detector ran; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "utoipa", schema(nullable = false))]
    pub steps: Option<u64>,
}

/// Counts at one level.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct LevelCounts {
    pub left: u64,
    pub right: u64,
    /// `(R − L) / (R + L)`; `null` when no turn was counted.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub laterality_index: Option<f64>,
}

/// The unwrapped heading (positive = left), decimated for output.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct HeadingSeries {
    /// Time of the first value, s.
    pub t0_s: f64,
    pub rate_hz: f64,
    /// Unwrapped heading, degrees.
    pub deg: Vec<f64>,
}

/// Laterality index `(R − L) / (R + L)`, `None` when both are zero.
pub fn laterality_index(left: u64, right: u64) -> Option<f64> {
    let n = left + right;
    (n > 0).then(|| (right as f64 - left as f64) / n as f64)
}

/// Counts per level and direction at the paper's four levels (reported even without events)
/// and at any other level that occurs in `turns`.
pub fn count_levels(turns: &[TurnEvent]) -> BTreeMap<String, LevelCounts> {
    count_levels_at(LEVELS_DEG, turns)
}

/// Counts per level and direction at each of `levels` — the levels the counters ran with, so a
/// level without events is reported with zero counts — and at any other level in `turns`.
/// Taken from the configuration rather than a fixed list: a study that configures a 45° level
/// must see its turns in the counts, the laterality statistics and the server's summaries, and
/// one that runs only the 90° counters must not be shown zeros for levels it never counted.
pub fn count_levels_at(levels: impl IntoIterator<Item = u32>, turns: &[TurnEvent]) -> BTreeMap<String, LevelCounts> {
    let mut sums: BTreeMap<u32, (u64, u64)> = levels.into_iter().map(|l| (l, (0, 0))).collect();
    for t in turns {
        let (left, right) = sums.entry(t.level_deg).or_default();
        match t.direction {
            Direction::Left => *left += 1,
            Direction::Right => *right += 1,
        }
    }
    sums.into_iter()
        .map(|(level, (left, right))| {
            (
                level.to_string(),
                LevelCounts {
                    left,
                    right,
                    laterality_index: laterality_index(left, right),
                },
            )
        })
        .collect()
}
