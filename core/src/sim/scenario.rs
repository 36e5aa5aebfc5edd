//! The scenario: everything that decides a simulated recording, as serde JSON.
//!
//! A scenario is a *path* (an ordered list of [`PathElement`]s: straight legs, turns, pauses,
//! doors, stairs, postures), a *subject* who walks it ([`Subject`]), a *device* with its errors
//! ([`SensorErrors`]) mounted on the belt in some orientation ([`SimMounting`]), an Earth
//! magnetic field with indoor disturbances ([`MagneticParams`]) and a seed. The same scenario
//! and seed always give the same bytes.
//!
//! JSON uses `deny_unknown_fields` everywhere: a typo in a field name is an error, not a
//! silently ignored setting.

use super::gait::Subject;
use super::magnetic::MagneticParams;
use super::sensor_errors::{CalibrationResiduals, SensorErrors};
use crate::mounting::{Mounting, MountingSpec};
use serde::{Deserialize, Serialize};

/// Version of the scenario JSON schema.
pub const SCENARIO_SCHEMA_VERSION: u32 = 1;

/// Default sampling rate, Hz: the paper's ReSense module recorded at 50 Hz.
pub const DEFAULT_RATE_HZ: f64 = 50.0;

/// A complete description of one simulated recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default = "schema_version")]
    pub schema_version: u32,
    /// Short label (used as the recording's source name and device id prefix).
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Seed of every random choice (gait variability, corner cutting, door rotations, magnetic
    /// anomalies, sensor noise, timestamp jitter). Independent streams are derived from it, so
    /// changing the sensor errors does not change the motion.
    pub seed: u64,
    /// Sampling rate, Hz (default 50).
    #[serde(default = "default_rate_hz")]
    pub rate_hz: f64,
    /// Total length, s. `None` = the path's own length; a longer value repeats the path, a
    /// shorter one cuts it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Standard deviation of the sample instants around the nominal grid, s (default 0).
    /// Clipped to ±¼ sample period so timestamps stay strictly increasing. The recorded
    /// timestamp is the true instant, so `dt` per sample is honest (ALGORITHM.md §1).
    #[serde(default)]
    pub timestamp_jitter_s: f64,
    /// Heading of the subject at t = 0, degrees from earth x (magnetic north), positive = left.
    #[serde(default)]
    pub start_heading_deg: f64,
    /// Whether the recording has magnetometer channels (default true).
    #[serde(default = "yes")]
    pub magnetometer: bool,
    #[serde(default)]
    pub subject: Subject,
    #[serde(default)]
    pub sensor: SensorErrors,
    /// How far the calibration profile in the ground truth (`estimated_calibration_profile`)
    /// is from the true errors, as a realistic calibration session leaves it.
    #[serde(default)]
    pub calibration_residuals: CalibrationResiduals,
    #[serde(default)]
    pub mounting: SimMounting,
    #[serde(default)]
    pub magnetic: MagneticParams,
    pub path: Vec<PathElement>,
}

fn schema_version() -> u32 {
    SCENARIO_SCHEMA_VERSION
}
fn default_rate_hz() -> f64 {
    DEFAULT_RATE_HZ
}
fn yes() -> bool {
    true
}

/// Body posture while not walking. The belt-worn sensor follows the pelvis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Posture {
    /// Upright (the default).
    #[default]
    Stand,
    /// Seated: the pelvis tilts backwards by [`Subject::sit_pelvic_tilt_deg`].
    Sit,
    /// Lying on the back: the body's vertical axis is horizontal (pelvis pitched back 90°).
    Lie,
}

/// One element of a path. Angles are signed: **positive = left** (counter-clockwise seen from
/// above), negative = right.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathElement {
    /// Straight walking, given either by duration or by distance (at the subject's speed).
    Walk {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f64>,
    },
    /// A turn. `on_spot = false` (default): a walking turn (a corner, with corner cutting);
    /// `on_spot = true`: a standing turn (stepping round on the spot, no forward motion).
    /// Its duration is given, or follows from `rate_dps` (mean rate), or from the subject's
    /// default turn rate.
    Turn {
        angle_deg: f64,
        #[serde(default)]
        on_spot: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rate_dps: Option<f64>,
    },
    /// Standing (or sitting, lying) still, with small postural yaw fidgeting.
    Pause {
        duration_s: f64,
        #[serde(default)]
        posture: Posture,
    },
    /// Opening a door: the subject stops, the trunk rotates towards the door by an angle
    /// (positive = left) and back, then walking resumes. `angle_deg` defaults to a draw from the
    /// subject's door-rotation distribution in the direction of `side`.
    Door {
        side: Side,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle_deg: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f64>,
    },
    /// A flight of stairs: slower cadence, larger vertical acceleration, forward lean.
    Stairs {
        steps: u32,
        #[serde(default = "yes")]
        up: bool,
    },
    /// From here on the subject is inside a building (indoor magnetic anomalies).
    Indoors,
    /// From here on the subject is outside.
    Outdoors,
}

/// Which way a door opening rotates the trunk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 for left, −1 for right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// How the device sits on the body: the same signed-axes notation as `analyze --mounting`
/// (`"X,Y,Z"` = the sensor axes that point along body x forward, y left, z up), plus an optional
/// small misalignment (a belt clip is never exactly vertical).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimMounting {
    /// Signed sensor axes for body x, y, z, e.g. `"-z,y,x"` (sensor +x up). Default `"x,y,z"`.
    pub axes: String,
    /// Extra rotation of the sensor relative to the body, applied after the permutation, as
    /// roll (about body x), pitch (about body y) and yaw (about body z), degrees. Default 0.
    #[serde(default)]
    pub misalignment_deg: [f64; 3],
}

impl Default for SimMounting {
    fn default() -> Self {
        Self {
            axes: "x,y,z".into(),
            misalignment_deg: [0.0; 3],
        }
    }
}

impl SimMounting {
    /// The sensor → body rotation `M` (`v_body = M · v_sensor`).
    pub fn mounting(&self) -> Result<Mounting, ScenarioError> {
        let spec: MountingSpec = self
            .axes
            .parse()
            .map_err(|e| ScenarioError::new("mounting.axes", format!("{e}")))?;
        let MountingSpec::Fixed(p) = spec else {
            return Err(ScenarioError::new(
                "mounting.axes",
                "'auto' is not a mounting the simulator can place a device in; give signed axes such as \"-z,y,x\"",
            ));
        };
        for (i, v) in self.misalignment_deg.iter().enumerate() {
            if !v.is_finite() || v.abs() > 180.0 {
                return Err(ScenarioError::new(
                    format!("mounting.misalignment_deg[{i}]"),
                    format!("must be a finite angle within ±180°, got {v}"),
                ));
            }
        }
        let [r, pt, y] = self.misalignment_deg.map(f64::to_radians);
        let mis = mat_mul(&rot_z(y), &mat_mul(&rot_y(pt), &rot_x(r)));
        Ok(Mounting {
            matrix: mat_mul(&mis, &p.matrix),
        })
    }
}

pub(crate) type Mat3 = [[f64; 3]; 3];

pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    m
}

pub(crate) fn transpose(a: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = a[c][r];
        }
    }
    m
}

fn rot_x(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}
fn rot_y(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}
fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// A scenario that cannot be simulated: which field, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("scenario: {field}: {reason}")]
pub struct ScenarioError {
    /// JSON path of the offending field, e.g. `path[3].duration_s`.
    pub field: String,
    pub reason: String,
}

impl ScenarioError {
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Largest recording the simulator agrees to produce, s (31 days): a guard against a typo
/// such as a duration in milliseconds, not a limit of the streaming design.
pub const MAX_DURATION_S: f64 = 31.0 * 86_400.0;

/// Checks that `v` is finite and strictly positive.
pub(crate) fn positive(field: impl Into<String>, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::new(
            field,
            format!("must be a finite number > 0, got {v}"),
        ))
    }
}

/// Checks that `v` is finite and ≥ 0.
pub(crate) fn non_negative(field: impl Into<String>, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::new(
            field,
            format!("must be a finite number ≥ 0, got {v}"),
        ))
    }
}

impl Scenario {
    /// Parses a scenario JSON document; errors carry serde's line and column.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let s: Scenario = serde_json::from_str(text).map_err(|e| e.to_string())?;
        s.validate().map_err(|e| e.to_string())?;
        Ok(s)
    }

    /// A calibration session (docs/calibration.md: the six faces, the turns, the free
    /// rotation) of this scenario's device: its sensor errors ([`SensorErrors::session_errors`]),
    /// its magnetometer or none, the Earth field of [`MagneticParams`] (undisturbed: a
    /// calibration is done away from iron), seeded with the scenario's seed. Calibrating it
    /// gives a profile that fits the recording.
    pub fn calibration_session(&self) -> crate::calibration::sim_session::SessionConfig {
        crate::calibration::sim_session::SessionConfig {
            seed: self.seed,
            errors: self.sensor.session_errors(),
            field_ut: self.magnetic.field_ut,
            inclination_deg: self.magnetic.inclination_deg,
            magnetometer: self.magnetometer,
            ..crate::calibration::sim_session::SessionConfig::default()
        }
    }

    /// Checks the top-level fields; the path, subject, sensor and magnetic parameters are
    /// checked where they are compiled, with the same error type.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.schema_version != SCENARIO_SCHEMA_VERSION {
            return Err(ScenarioError::new(
                "schema_version",
                format!(
                    "unsupported version {} (this build reads {SCENARIO_SCHEMA_VERSION})",
                    self.schema_version
                ),
            ));
        }
        let rate = positive("rate_hz", self.rate_hz)?;
        if !(1.0..=10_000.0).contains(&rate) {
            return Err(ScenarioError::new(
                "rate_hz",
                format!("must be within 1..10000 Hz, got {rate}"),
            ));
        }
        non_negative("timestamp_jitter_s", self.timestamp_jitter_s)?;
        if let Some(d) = self.duration_s {
            positive("duration_s", d)?;
            if d > MAX_DURATION_S {
                return Err(ScenarioError::new(
                    "duration_s",
                    format!("{d} s is longer than the simulator's limit of {MAX_DURATION_S} s (31 days)"),
                ));
            }
        }
        if !self.start_heading_deg.is_finite() {
            return Err(ScenarioError::new("start_heading_deg", "must be finite"));
        }
        if self.path.is_empty() {
            return Err(ScenarioError::new(
                "path",
                "is empty: a scenario needs at least one element",
            ));
        }
        self.subject.validate()?;
        self.sensor.validate()?;
        self.calibration_residuals.validate()?;
        self.magnetic.validate()?;
        self.mounting.mounting()?;
        Ok(())
    }
}
