//! A calibration session → a device profile with its quality report ([`calibrate`]).

use super::blocks::{BiasTimeline, Block, BlockKind, DetectionParams, Edge, detect_blocks};
use super::faces::{fit_faces, rms};
use super::gyro::{GyroScaleParams, fit_gyro_bias};
use super::linalg::diag;
use super::mag::{coverage, fit_ellipsoid, fit_sphere};
use super::profile::{CalibrationProfile, LinearCalibration, MagnetometerCalibration, PROFILE_SCHEMA_VERSION};
use super::quality::{GyroQuality, MagQuality, QualityReport, Reason, ReasonCode, Sensor, Verdict};
use super::turns::fit_turns;
use crate::recording::RecordingMeta;
use crate::sample::{Sample, Vec3};
use serde::{Deserialize, Serialize};

/// Version string written into every profile.
pub const TOOL_VERSION: &str = concat!("rotometer-core ", env!("CARGO_PKG_VERSION"), " / calibration 1");

/// Magnetometer checks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MagParams {
    /// Plausible Earth field strength, µT. Defaults 25 and 65 µT (the geomagnetic range).
    pub min_field_ut: f64,
    pub max_field_ut: f64,
    /// Smallest share of the 26 direction bins covered. Default 0.5.
    pub min_coverage: f64,
    /// Smallest eigenvalue of the direction scatter (1/3 = uniform). Default 0.05.
    pub min_eigenvalue: f64,
    /// Largest fit RMS as a fraction of the field strength. Default 0.05 (5 %): beyond it the
    /// readings are not a sphere (soft iron, or a disturbed field near steel).
    pub max_rms_fraction: f64,
    /// Fewest samples for a fit. Default 100 (1 s at 100 Hz; the protocol gives 15–20 s).
    pub min_samples: usize,
}

impl Default for MagParams {
    fn default() -> Self {
        Self {
            min_field_ut: 25.0,
            max_field_ut: 65.0,
            min_coverage: 0.5,
            min_eigenvalue: 0.05,
            max_rms_fraction: 0.05,
            min_samples: 100,
        }
    }
}

/// Everything that decides a calibration's result (stored in the quality report). Fields
/// missing from a stored report take their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CalibrationOptions {
    pub detection: DetectionParams,
    /// Whole turns per rotation block in the protocol. Default 10.
    pub expected_turns: u32,
    pub gyro: GyroScaleParams,
    /// Largest angle between a static block's gravity and its face axis for the block to count
    /// as that face, degrees. Default 15°.
    pub max_face_tilt_deg: f64,
    /// Largest | |a_calibrated| − 1 g | of a face block, g. Default 0.01 g (10 mg).
    pub max_g_residual_g: f64,
    /// Largest RMS of the face blocks' |g| residual, g (raised to three times the noise floor
    /// for a noisy accelerometer). Default 0.001 g (1 mg): gravity ≈ 2.6° off the axes, a
    /// scale error of ≈ 0.1 % (the reasoning is in [`super::faces`]).
    pub max_face_residual_rms_g: f64,
    /// Largest spread of the static blocks' mean rates before a (non-fatal) note, °/s.
    /// Default 0.2 °/s.
    pub max_bias_spread_dps: f64,
    pub mag: MagParams,
    /// Fit a soft-iron ellipsoid and use it in the profile when it passes.
    pub soft_iron: bool,
    /// Make magnetometer findings fatal (by default they only mark the magnetometer as not
    /// passed, so MARG is not the default, and the accelerometer/gyroscope profile stands).
    pub require_magnetometer: bool,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            detection: DetectionParams::default(),
            expected_turns: 10,
            gyro: GyroScaleParams::default(),
            max_face_tilt_deg: 15.0,
            max_g_residual_g: 0.01,
            max_face_residual_rms_g: 0.001,
            max_bias_spread_dps: 0.2,
            mag: MagParams::default(),
            soft_iron: false,
            require_magnetometer: false,
        }
    }
}

/// A computed calibration: the profile (with the report inside) and the report itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub profile: CalibrationProfile,
    pub report: QualityReport,
}

impl Calibration {
    pub fn passed(&self) -> bool {
        self.report.verdict.passed
    }
}

/// Why a session could not be processed at all (as opposed to a session that fails its checks,
/// which yields a [`Calibration`] with a failing verdict).
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    #[error("{file}: a calibration session needs at least two samples, found {n}")]
    TooShort { file: String, n: usize },
}

/// Computes a profile from one raw session. `blocks`: an explicit block list (already resolved
/// against `samples`), or `None` to detect the blocks.
pub fn calibrate(
    samples: &[Sample],
    meta: &RecordingMeta,
    blocks: Option<Vec<Block>>,
    opts: &CalibrationOptions,
) -> Result<Calibration, CalibrationError> {
    if samples.len() < 2 {
        return Err(CalibrationError::TooShort {
            file: meta.source.clone(),
            n: samples.len(),
        });
    }
    let detection = DetectionParams {
        expected_turns: opts.expected_turns,
        max_scale_error: opts.gyro.max_scale_error,
        ..opts.detection
    };
    let mut blocks = blocks.unwrap_or_else(|| detect_blocks(samples, &detection));
    let mut reasons = Vec::new();

    // --- Static blocks: accelerometer, and the rests for the gyroscope bias.
    let faces = fit_faces(samples, &blocks, opts, &mut reasons);

    // --- Gyroscope bias and scale.
    let has_gyro = samples.iter().any(|s| s.gyr_dps != [0.0; 3]);
    if !has_gyro {
        reasons.push(Reason::fatal(
            ReasonCode::NoGyroscope,
            Sensor::Gyroscope,
            None,
            "the gyroscope channels are all zero (an accelerometer-only device?): no gyroscope calibration".into(),
        ));
    }
    let bias = fit_gyro_bias(&faces.statics);
    if let Some(b) = bias
        && b.spread_dps > opts.max_bias_spread_dps
    {
        reasons.push(Reason::note(
            ReasonCode::BiasUnstable,
            Sensor::Gyroscope,
            None,
            format!(
                "the static blocks' mean rates differ by up to {:.3} °/s (tolerance {} °/s): the bias drifted during the session (warming up?); rotation blocks use the rests beside them",
                b.spread_dps, opts.max_bias_spread_dps
            ),
        ));
    }
    let timeline = BiasTimeline::new(faces.statics.iter().map(|s| (s.t_mid_s, s.mean_gyr_dps)).collect());
    let scale_fit = fit_turns(samples, &blocks, &timeline, has_gyro, opts, &mut reasons);
    // Blocks cut at a stop (see `gyro::BlockCut`) end there in the report.
    for c in &scale_fit.checks {
        if let (Some(cut), Some(b)) = (c.cut, blocks.get_mut(c.block)) {
            if cut.first != b.first {
                b.start_edge = Some(Edge::Stop);
            }
            if cut.last != b.last {
                b.end_edge = Some(Edge::Stop);
            }
            (b.first, b.last, b.start_s, b.end_s) = (cut.first, cut.last, cut.start_s, cut.end_s);
        }
    }
    let used_turns: Vec<f64> = scale_fit
        .checks
        .iter()
        .filter(|c| c.used)
        .map(|c| c.error_deg)
        .collect();
    let gyroscope = GyroQuality {
        bias,
        rotation_blocks_used: used_turns.len(),
        scale_error_pct: scale_fit.k_diag.map(|k| (k - 1.0) * 100.0),
        turns: scale_fit.checks.clone(),
        turn_error_rms_deg: rms(&used_turns),
    };

    // --- Magnetometer.
    let has_mag = samples.iter().any(|s| s.mag_ut.is_some());
    let mut mag_reasons = Vec::new();
    let (magnetometer, mag_cal) = if has_mag {
        let points: Vec<Vec3> = blocks
            .iter()
            .filter(|b| b.kind == BlockKind::FreeRotation)
            .flat_map(|b| samples[b.first..=b.last].iter().filter_map(|s| s.mag_ut))
            .collect();
        let (q, cal) = calibrate_magnetometer(
            &points,
            blocks.iter().any(|b| b.kind == BlockKind::FreeRotation),
            opts,
            &mut mag_reasons,
        );
        (Some(q), cal)
    } else {
        (None, None)
    };
    let magnetometer_passed = has_mag && mag_reasons.is_empty() && mag_cal.is_some();
    for mut r in mag_reasons {
        r.fatal = opts.require_magnetometer;
        reasons.push(r);
    }
    let fails = |sensor: Sensor| {
        !reasons
            .iter()
            .any(|r| r.fatal && (r.sensor == sensor || r.sensor == Sensor::Session))
    };
    let verdict = Verdict {
        passed: !reasons.iter().any(|r| r.fatal),
        magnetometer_passed,
        accelerometer_passed: fails(Sensor::Accelerometer),
        gyroscope_passed: fails(Sensor::Gyroscope),
        reasons,
    };
    let mut report = QualityReport {
        verdict,
        samples: samples.len(),
        duration_s: samples[samples.len() - 1].t_s - samples[0].t_s,
        blocks,
        accelerometer: faces.quality,
        gyroscope,
        magnetometer: magnetometer.map(|mut m| {
            m.passed = magnetometer_passed;
            m
        }),
        options: CalibrationOptions { detection, ..*opts },
        timeline: Vec::new(),
        repeat: Vec::new(),
    };
    report.timeline = super::check::timeline(&report);
    report.repeat = super::check::repeat_steps(&report);
    let profile = CalibrationProfile {
        schema_version: PROFILE_SCHEMA_VERSION,
        device_id: meta.device_id.clone(),
        // The session's start, where the file has one the profile's readers can place.
        calibrated_at: meta
            .start_time
            .clone()
            .filter(|t| crate::formats::timefmt::is_readable_instant(t.trim())),
        created_at: None,
        accelerometer: faces.calibration,
        gyroscope: LinearCalibration {
            k: diag(scale_fit.k_diag),
            b: bias.map(|b| b.bias_dps).unwrap_or([0.0; 3]),
        },
        magnetometer: mag_cal.map(|mut m| {
            m.passed = magnetometer_passed;
            m
        }),
        quality: serde_json::to_value(&report).ok(),
        tool_version: Some(TOOL_VERSION.to_string()),
    };
    Ok(Calibration { profile, report })
}

/// Sphere (and optionally ellipsoid) fit with the coverage and plausibility checks; findings go
/// to `reasons` (fatal or not is decided by the caller).
fn calibrate_magnetometer(
    points: &[Vec3],
    has_free_rotation: bool,
    opts: &CalibrationOptions,
    reasons: &mut Vec<Reason>,
) -> (MagQuality, Option<MagnetometerCalibration>) {
    let p = &opts.mag;
    let mut flag = |code, message: String| reasons.push(Reason::note(code, Sensor::Magnetometer, None, message));
    let mut q = MagQuality {
        samples: points.len(),
        sphere: None,
        ellipsoid: None,
        ellipsoid_error: None,
        coverage: None,
        applied: "sphere".into(),
        field_ut: None,
        passed: false,
    };
    if !has_free_rotation {
        flag(
            ReasonCode::NoFreeRotation,
            "no free rotation found (15–20 s of tumbling the cube in space): the magnetometer is not calibrated, MARG will not be the default".into(),
        );
        return (q, None);
    }
    if points.len() < p.min_samples {
        flag(
            ReasonCode::MagTooFewSamples,
            format!(
                "only {} magnetometer samples in the free rotation (need {})",
                points.len(),
                p.min_samples
            ),
        );
        if points.len() < 10 {
            return (q, None);
        }
    }
    let Some(sphere) = fit_sphere(points) else {
        flag(
            ReasonCode::MagFitFailed,
            "the sphere fit has no solution (readings on a plane or a line): tumble the cube about all axes".into(),
        );
        return (q, None);
    };
    q.sphere = Some(sphere);
    let mut center = sphere.center_ut;
    let mut soft_iron = None;
    let mut field = sphere.radius_ut;
    let mut rms_ut = sphere.rms_ut;
    if opts.soft_iron {
        match fit_ellipsoid(points) {
            Ok(e) => {
                q.ellipsoid = Some(e);
                center = e.center_ut;
                soft_iron = Some(e.soft_iron);
                field = e.field_ut;
                rms_ut = e.rms_ut;
                q.applied = "ellipsoid".into();
            }
            Err(err) => {
                q.ellipsoid_error = Some(err.to_string());
                flag(
                    ReasonCode::SoftIronFailed,
                    format!("soft-iron ellipsoid fit failed ({err}); the profile holds the sphere fit"),
                );
            }
        }
    }
    q.field_ut = Some(field);
    let cov = coverage(points, center);
    q.coverage = Some(cov);
    if cov.fraction < p.min_coverage || cov.min_eigenvalue < p.min_eigenvalue {
        flag(
            ReasonCode::MagCoverage,
            format!(
                "the free rotation covers {:.0} % of directions (need {:.0} %) with smallest spread {:.3} (need {}): tumble the cube about all axes",
                cov.fraction * 100.0,
                p.min_coverage * 100.0,
                cov.min_eigenvalue,
                p.min_eigenvalue
            ),
        );
    }
    if !(p.min_field_ut..=p.max_field_ut).contains(&field) {
        flag(
            ReasonCode::MagFieldStrength,
            format!(
                "field strength {field:.1} µT is outside the Earth's {}–{} µT: a disturbed place, or a magnetometer that barely responds",
                p.min_field_ut, p.max_field_ut
            ),
        );
    }
    if rms_ut > p.max_rms_fraction * field {
        flag(
            ReasonCode::MagFitResidual,
            format!(
                "the readings are {rms_ut:.2} µT RMS off the fitted {} (more than {:.0} % of {field:.1} µT): soft iron (try --soft-iron) or a disturbed field",
                q.applied,
                p.max_rms_fraction * 100.0
            ),
        );
    }
    (
        q,
        Some(MagnetometerCalibration {
            b_ut: center,
            soft_iron,
            passed: false,
        }),
    )
}
