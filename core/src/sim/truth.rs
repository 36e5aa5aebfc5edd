//! The ground truth of a simulated recording, collected while the samples stream out.
//!
//! The true heading is the paper's tilt-robust 12-vector heading (ALGORITHM.md §4,
//! [`crate::heading::HeadingTracker`]) of the true body orientation `q = Rz(ψ)·Ry(θ)·Rx(φ)`
//! (ψ = path yaw + gait sway + wander), unwrapped, degrees, positive = left. It differs from ψ
//! itself by less than a degree (the second-order effect of pelvic tilt). The true turn events
//! are what the eight counters ([`crate::counter`], the same code as `count_turns`) make of that
//! heading — the best any orientation filter could do on this recording.

use super::path::{Activity, PathTurn};
use super::scenario::Scenario;
use super::sensor_errors::SensorErrors;
use crate::calibration::CalibrationProfile;
use crate::counter::{CounterParams, TurnCounters, TurnEvent};
use crate::report::{HeadingSeries, LevelCounts, count_levels};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Version of the ground-truth JSON schema.
pub const TRUTH_SCHEMA_VERSION: u32 = 1;

/// Everything known about a simulated recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    pub schema_version: u32,
    /// Tool that generated the recording.
    pub generator: String,
    /// The scenario exactly as simulated (after CLI overrides).
    pub scenario: Scenario,
    pub samples: u64,
    /// Time of the last sample, s.
    pub duration_s: f64,
    pub rate_hz: f64,
    /// The sensor → body mounting as signed axes (or a matrix when misaligned), and its matrix
    /// (`v_body = M · v_sensor`).
    pub mounting: String,
    pub mounting_matrix: [[f64; 3]; 3],
    /// The device's true errors.
    pub sensor_errors: SensorErrors,
    /// The profile that exactly undoes the true K and b.
    pub calibration_profile: CalibrationProfile,
    /// The profile a realistic calibration session would produce (true values perturbed by
    /// `scenario.calibration_residuals`).
    pub estimated_calibration_profile: CalibrationProfile,
    /// Counter parameters used for `events` (the defaults of ALGORITHM.md §5).
    pub counter: CounterParams,
    /// True turn events: the counters run on the true heading at full rate.
    pub events: Vec<TurnEvent>,
    /// Keys "90", "180", "270", "360".
    pub counts: BTreeMap<String, LevelCounts>,
    /// The true heading (unwrapped, degrees, positive = left), every `1/rate_hz` s from `t0_s`.
    pub heading: HeadingSeries,
    /// The path's turns as walked (map angle and the angle actually turned).
    pub path_turns: Vec<PathTurn>,
    /// What the subject did when (walking, turning, standing, sitting, doors, stairs).
    pub activities: Vec<Activity>,
    /// Total time stepping (walk, turns, stairs), s.
    pub ambulatory_s: f64,
    /// Distance walked, m.
    pub distance_m: f64,
    /// Number of magnetic anomalies along the path.
    pub magnetic_anomalies: usize,
}

impl GroundTruth {
    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

/// Collects the heading series and the counter events as samples are generated.
#[derive(Debug, Clone)]
pub(crate) struct TruthBuilder {
    counters: TurnCounters,
    pub params: CounterParams,
    pub events: Vec<TurnEvent>,
    /// Keep every `decimation`-th heading sample.
    decimation: u64,
    pub heading: HeadingSeries,
    pub samples: u64,
    pub last_t_s: f64,
}

impl TruthBuilder {
    pub fn new(rate_hz: f64, heading_rate_hz: Option<f64>) -> Self {
        let decimation = heading_rate_hz
            .filter(|r| r.is_finite() && *r > 0.0 && *r < rate_hz)
            .map(|r| (rate_hz / r).round().max(1.0) as u64)
            .unwrap_or(1);
        let params = CounterParams::default();
        Self {
            counters: TurnCounters::new(&params),
            params,
            events: Vec::new(),
            decimation,
            heading: HeadingSeries {
                t0_s: 0.0,
                rate_hz: rate_hz / decimation as f64,
                deg: Vec::new(),
            },
            samples: 0,
            last_t_s: 0.0,
        }
    }

    #[inline]
    pub fn push(&mut self, t_s: f64, heading_deg: f64) {
        if self.samples.is_multiple_of(self.decimation) {
            self.heading.deg.push(heading_deg);
        }
        self.counters.push(t_s, heading_deg, &mut self.events);
        self.samples += 1;
        self.last_t_s = t_s;
    }

    pub fn counts(&self) -> BTreeMap<String, LevelCounts> {
        count_levels(&self.events)
    }
}
