//! The quality report of a calibration session: residuals per step, blocks used, and a
//! pass/fail verdict with machine-readable reasons. It is stored in the profile's `quality`
//! field, so every profile carries the evidence it was made from.

use super::accel::Misalignment;
use super::blocks::{Axis, Block, Face};
use super::check::{RepeatStep, TimelineEntry};
use super::gyro::{GyroBiasFit, TurnCheck};
use super::mag::{Coverage, EllipsoidFit, SphereFit};
use super::session::CalibrationOptions;
use crate::sample::Vec3;
use serde::{Deserialize, Serialize};

/// Which sensor a finding concerns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sensor {
    Session,
    Accelerometer,
    Gyroscope,
    Magnetometer,
}

/// Stable codes of the findings (documented in docs/calibration.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReasonCode {
    /// No static block at all.
    NoStaticBlocks,
    /// One of the six faces has no static block.
    MissingFace,
    /// A static block far from every face axis (on an edge, in the hand): not used for the
    /// accelerometer.
    FaceTilted,
    /// A face block's |g| after calibration is off 1 g by more than the tolerance.
    GResidual,
    /// The recording's gyroscope channels are all zero.
    NoGyroscope,
    /// An axis lacks a usable rotation block in one direction.
    MissingRotation,
    /// A rotation block's turns are not the expected count (lost count).
    TurnCount,
    /// A rotation block's calibrated angle is off the expected whole turns by more than the
    /// tolerance.
    TurnResidual,
    /// A rotation block turned against its declared direction.
    WrongDirection,
    /// A rotation block's rotation axis is far from the sensor axis (sensor askew on the cube).
    RotationAxisTilt,
    /// A rotation block disagrees with the other blocks of its axis and one of its edges is not
    /// at a rest (the cube was handled right before or after it): it is left out, the axis'
    /// scale comes from the other blocks (a warning, not fatal).
    DoubtfulBlock,
    /// A rotation block whose edge is next to handling was cut at a stop inside it, which made
    /// it agree with the other blocks of its axis (a note: the block is used, cut).
    BlockCut,
    /// The face blocks' |g| residual (RMS) after calibration is above its limit: gravity was not
    /// on the sensor axes (table not level, a cube face not flat, the sensor not flat on the
    /// cube), so the accelerometer's scale is off.
    FaceResidual,
    /// The static blocks' mean rates disagree by more than the tolerance (bias drifted).
    BiasUnstable,
    /// An explicit block does not match the data (wrong axis or face).
    BlockMismatch,
    /// No free rotation found: the magnetometer could not be calibrated.
    NoFreeRotation,
    /// Too few magnetometer samples in the free rotation.
    MagTooFewSamples,
    /// The free rotation does not cover the sphere well enough.
    MagCoverage,
    /// Field strength outside the Earth's range.
    MagFieldStrength,
    /// The readings are far from a sphere (soft iron or a disturbed field).
    MagFitResidual,
    /// The sphere fit had no solution (degenerate data).
    MagFitFailed,
    /// The requested soft-iron ellipsoid fit failed; the sphere fit is used.
    SoftIronFailed,
}

/// One finding of the checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reason {
    pub code: ReasonCode,
    pub sensor: Sensor,
    /// True when the finding makes the session fail (no profile without `--force`).
    pub fatal: bool,
    /// Index of the block concerned, where there is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub block: Option<usize>,
    /// The sensor axis concerned, where there is one (rotation findings).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    pub message: String,
}

impl Reason {
    /// A finding that makes the session fail.
    pub fn fatal(code: ReasonCode, sensor: Sensor, block: Option<usize>, message: String) -> Self {
        Self {
            code,
            sensor,
            fatal: true,
            block,
            axis: None,
            message,
        }
    }

    /// A finding that does not make the session fail.
    pub fn note(code: ReasonCode, sensor: Sensor, block: Option<usize>, message: String) -> Self {
        Self {
            fatal: false,
            ..Self::fatal(code, sensor, block, message)
        }
    }

    /// The same finding about `axis`.
    pub fn about(self, axis: Axis) -> Self {
        Self {
            axis: Some(axis),
            ..self
        }
    }
}

/// The outcome of all checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// No fatal finding: the profile can be trusted for accelerometer and gyroscope.
    pub passed: bool,
    /// The magnetometer calibration passed its own checks (MARG becomes analyze's default).
    pub magnetometer_passed: bool,
    /// No fatal finding about the accelerometer (or the session as a whole).
    #[serde(default)]
    pub accelerometer_passed: bool,
    /// No fatal finding about the gyroscope (or the session as a whole).
    #[serde(default)]
    pub gyroscope_passed: bool,
    pub reasons: Vec<Reason>,
}

/// One static block as the accelerometer fit saw it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticBlockCheck {
    pub block: usize,
    pub up: Face,
    /// Trimmed mean reading, g.
    pub mean_acc_g: Vec3,
    /// Trimmed mean rate, °/s.
    pub mean_gyr_dps: Vec3,
    /// Angle between the mean reading and the face axis, degrees.
    pub tilt_deg: f64,
    /// |K⁻¹(a − b)| − 1 after calibration, g (absent for blocks not used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub g_residual_g: Option<f64>,
    /// Angle between the calibrated reading and the face axis, degrees (absent for blocks not
    /// used): the table's tilt plus the cube's and the sensor's own, as gravity saw them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub off_axis_deg: Option<f64>,
    /// True when the block entered the accelerometer fit.
    pub used: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AccelQuality {
    pub blocks_used: usize,
    pub statics: Vec<StaticBlockCheck>,
    /// RMS of the |g| residuals of the blocks used, g.
    pub g_residual_rms_g: f64,
    /// Largest |g| residual, g.
    pub g_residual_max_g: f64,
    /// The limit `g_residual_rms_g` is held to, g: the larger of the option
    /// `max_face_residual_rms_g` and three times the noise floor.
    #[serde(default)]
    pub g_residual_rms_limit_g: f64,
    /// What noise alone gives `g_residual_rms_g`: RMS over the face blocks of their reading's
    /// standard error along the face axis, g.
    #[serde(default)]
    pub g_residual_noise_g: f64,
    /// The off-axis angle equivalent to `g_residual_rms_g` (|g| = 1/cos θ), degrees.
    #[serde(default)]
    pub off_axis_rms_deg: f64,
    /// Full 3×3 fit, reported only (never applied).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub misalignment: Option<Misalignment>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroQuality {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<GyroBiasFit>,
    pub rotation_blocks_used: usize,
    /// K_ii − 1 per axis, percent.
    pub scale_error_pct: Vec3,
    pub turns: Vec<TurnCheck>,
    /// RMS of the used blocks' `error_deg`, degrees.
    pub turn_error_rms_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MagQuality {
    /// Magnetometer samples in the free rotation.
    pub samples: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<SphereFit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ellipsoid: Option<EllipsoidFit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ellipsoid_error: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<Coverage>,
    /// "sphere" or "ellipsoid": which fit the profile holds.
    pub applied: String,
    /// Field strength of the applied fit, µT.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_ut: Option<f64>,
    pub passed: bool,
}

/// Everything the session's checks found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QualityReport {
    pub verdict: Verdict,
    /// Samples in the session and its duration, s.
    pub samples: usize,
    pub duration_s: f64,
    pub blocks: Vec<Block>,
    pub accelerometer: AccelQuality,
    pub gyroscope: GyroQuality,
    /// Absent when the recording has no magnetometer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnetometer: Option<MagQuality>,
    /// The thresholds used.
    pub options: CalibrationOptions,
    /// Every block on a time line with its verdict (what `rotometer calibrate --check` lists).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub timeline: Vec<TimelineEntry>,
    /// The protocol steps to repeat, and why (empty when nothing needs repeating).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub repeat: Vec<RepeatStep>,
}

impl QualityReport {
    /// Human-readable summary (the CLI prints it).
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let kinds = |k| self.blocks.iter().filter(|b| b.kind == k).count();
        use super::blocks::BlockKind::*;
        s.push_str(&format!(
            "session: {} samples, {:.1} s; blocks: {} static, {} rotation, {} free rotation, {} transition\n",
            self.samples,
            self.duration_s,
            kinds(Static),
            kinds(Rotation),
            kinds(FreeRotation),
            kinds(Transition)
        ));
        s.push_str(&format!(
            "accelerometer: {} face blocks, |g| residual rms {:.2} mg (limit {:.2} mg; ≈ {:.1}° off the axes), max {:.2} mg\n",
            self.accelerometer.blocks_used,
            self.accelerometer.g_residual_rms_g * 1000.0,
            self.accelerometer.g_residual_rms_limit_g * 1000.0,
            self.accelerometer.off_axis_rms_deg,
            self.accelerometer.g_residual_max_g * 1000.0
        ));
        if let Some(b) = &self.gyroscope.bias {
            s.push_str(&format!(
                "gyroscope: bias [{:.3}, {:.3}, {:.3}] °/s from {} static blocks (spread {:.3} °/s)\n",
                b.bias_dps[0], b.bias_dps[1], b.bias_dps[2], b.blocks_used, b.spread_dps
            ));
        }
        let e = self.gyroscope.scale_error_pct;
        s.push_str(&format!(
            "gyroscope: scale error [{:.3}, {:.3}, {:.3}] % from {} rotation blocks, turn error rms {:.2}°\n",
            e[0], e[1], e[2], self.gyroscope.rotation_blocks_used, self.gyroscope.turn_error_rms_deg
        ));
        for t in &self.gyroscope.turns {
            s.push_str(&format!(
                "  block {:>2} {}{}: {:>8.1}° measured ({:.2} turns), {:>8.1}° calibrated, error {:+.1}°{}\n",
                t.block,
                if t.direction.sign() > 0.0 { '+' } else { '-' },
                t.axis,
                t.measured_deg,
                t.measured_turns,
                t.calibrated_deg,
                t.error_deg,
                match t.problem {
                    Some(p) => format!(
                        "  [{}]",
                        serde_json::to_value(p).unwrap_or_default().as_str().unwrap_or("")
                    ),
                    None => String::new(),
                }
            ));
        }
        match &self.magnetometer {
            None => s.push_str("magnetometer: none in this recording\n"),
            Some(m) => {
                if let Some(sp) = &m.sphere {
                    s.push_str(&format!(
                        "magnetometer: {} samples, sphere fit b [{:.2}, {:.2}, {:.2}] µT, |B| {:.1} µT, rms {:.2} µT\n",
                        m.samples, sp.center_ut[0], sp.center_ut[1], sp.center_ut[2], sp.radius_ut, sp.rms_ut
                    ));
                } else {
                    s.push_str(&format!("magnetometer: {} samples, no sphere fit\n", m.samples));
                }
                if let Some(el) = &m.ellipsoid {
                    s.push_str(&format!(
                        "magnetometer: ellipsoid fit |B| {:.1} µT, axis ratio {:.3}, rms {:.2} µT\n",
                        el.field_ut, el.axis_ratio, el.rms_ut
                    ));
                }
                if let Some(c) = &m.coverage {
                    s.push_str(&format!(
                        "magnetometer: coverage {:.0} % of directions, smallest spread {:.3}; applied: {}; {}\n",
                        c.fraction * 100.0,
                        c.min_eigenvalue,
                        m.applied,
                        if m.passed { "passed" } else { "NOT passed" }
                    ));
                }
            }
        }
        for r in &self.verdict.reasons {
            s.push_str(&format!("{} {}\n", if r.fatal { "FAIL:" } else { "note:" }, r.message));
        }
        let part = |ok: bool| if ok { "passed" } else { "FAILED" };
        s.push_str(&format!(
            "verdict: {} (accelerometer {}, gyroscope {}, magnetometer {})\n",
            if self.verdict.passed { "PASSED" } else { "FAILED" },
            part(self.verdict.accelerometer_passed),
            part(self.verdict.gyroscope_passed),
            match &self.magnetometer {
                None => "none",
                Some(_) if self.verdict.magnetometer_passed => "passed",
                Some(_) => "not passed",
            }
        ));
        for r in &self.repeat {
            s.push_str(&format!("repeat: {}\n", r.message));
        }
        s
    }
}
