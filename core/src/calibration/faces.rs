//! The static blocks of a session → the accelerometer fit and its findings (ALGORITHM.md §2,
//! step 1), and the rests' statistics the gyroscope bias uses.
//!
//! **The face residual.** After calibration every face block should read |g| = 1. What is
//! left — its RMS over the face blocks — is noise (a rest's mean: ~0.2 mg) plus gravity lying
//! off the sensor axis by an angle θ, which reads 1/cos θ − 1 ≈ θ²/2: the table's tilt, a cube
//! face that is not flat, the sensor not flat on the cube. The same θ shrinks the fitted scale
//! by 1 − cos θ ≈ θ²/2, so **the residual is about the scale error it causes**. Good sessions
//! (1° table, 1° askew sensor; ≤ 2° in all) read 0.1–0.5 mg; a 5° table 4.4 mg with a 0.49 %
//! scale error. The limit, 1 mg (θ ≈ 2.6°), keeps the scale error from tilt at 0.1 %, half the
//! accelerometer's documented accuracy (0.2 %), and sits twice above the good sessions' worst and
//! four times below the 5° table. A noisy accelerometer raises the limit to three times its
//! noise floor so that noise alone never fails a session.

use super::accel::{AccelObservation, fit_accelerometer, fit_misalignment};
use super::blocks::{Block, BlockKind, Face, StaticStats, face_tilt_deg, static_stats};
use super::linalg::angle_deg;
use super::quality::{AccelQuality, Reason, ReasonCode, Sensor, StaticBlockCheck};
use super::session::CalibrationOptions;
use crate::calibration::LinearCalibration;
use crate::sample::Sample;

/// What the static blocks gave.
pub(super) struct Faces {
    /// The rests' statistics (for the gyroscope bias), in block order.
    pub statics: Vec<StaticStats>,
    pub calibration: LinearCalibration,
    pub quality: AccelQuality,
}

/// Fits the accelerometer to the static blocks; findings go to `reasons`.
pub(super) fn fit_faces(
    samples: &[Sample],
    blocks: &[Block],
    opts: &CalibrationOptions,
    reasons: &mut Vec<Reason>,
) -> Faces {
    let mut statics = Vec::new();
    let mut checks = Vec::new();
    let mut obs = Vec::new();
    // Per observation: the standard error of its mean along the face axis, g.
    let mut se = Vec::new();
    for (i, b) in blocks.iter().enumerate().filter(|(_, b)| b.kind == BlockKind::Static) {
        let st = static_stats(samples, b.first, b.last);
        let nearest = Face::nearest(st.mean_acc_g);
        let up = b.up.unwrap_or(nearest);
        let tilt_deg = face_tilt_deg(st.mean_acc_g, up);
        let used = tilt_deg <= opts.max_face_tilt_deg && up == nearest;
        if up != nearest {
            reasons.push(Reason::fatal(
                ReasonCode::BlockMismatch,
                Sensor::Accelerometer,
                Some(i),
                format!(
                    "static block {i} ({:.1}–{:.1} s) is declared {up} up, but the data say {nearest} ({tilt_deg:.0}° off)",
                    b.start_s, b.end_s
                ),
            ));
        } else if !used {
            reasons.push(Reason::note(
                ReasonCode::FaceTilted,
                Sensor::Accelerometer,
                Some(i),
                format!(
                    "static block {i} ({:.1}–{:.1} s) is {tilt_deg:.0}° from the {up} axis: not lying on a face, not used for the accelerometer",
                    b.start_s, b.end_s
                ),
            ));
        }
        if used {
            obs.push(AccelObservation {
                block: i,
                face: up,
                mean_acc_g: st.mean_acc_g,
            });
            se.push(st.std_acc_g[up.axis.index()] / (st.n as f64).sqrt());
        }
        checks.push(StaticBlockCheck {
            block: i,
            up,
            mean_acc_g: st.mean_acc_g,
            mean_gyr_dps: st.mean_gyr_dps,
            tilt_deg,
            g_residual_g: None,
            off_axis_deg: None,
            used,
        });
        statics.push(st);
    }
    if statics.is_empty() {
        reasons.push(Reason::fatal(
            ReasonCode::NoStaticBlocks,
            Sensor::Session,
            None,
            "no static block found (motionless for at least 2 s): is this a calibration session?".into(),
        ));
    }
    let fit = fit_accelerometer(&obs);
    for f in &fit.missing_faces {
        reasons.push(Reason::fatal(
            ReasonCode::MissingFace,
            Sensor::Accelerometer,
            None,
            format!(
                "no static block with {f} up (the cube's {} face down): the {} axis' scale and bias cannot be fitted",
                Face::new(f.axis, !f.positive),
                f.axis
            ),
        ));
    }
    let mut res = Vec::new();
    for (o, r) in obs.iter().zip(&fit.residuals_g) {
        if let Some(c) = checks.iter_mut().find(|c| c.block == o.block) {
            c.g_residual_g = Some(*r);
            c.off_axis_deg = Some(angle_deg(
                super::accel::correct(&fit.calibration, o.mean_acc_g),
                o.face.reference_g(),
            ));
        }
        res.push(*r);
        if r.abs() > opts.max_g_residual_g && fit.missing_faces.is_empty() {
            reasons.push(Reason::fatal(
                ReasonCode::GResidual,
                Sensor::Accelerometer,
                Some(o.block),
                format!(
                    "static block {} ({} up) reads |g| = {:.4} g after calibration (tolerance ±{} g): the cube moved, or the sensor is not linear",
                    o.block,
                    o.face,
                    1.0 + r,
                    opts.max_g_residual_g
                ),
            ));
        }
    }
    let rms_g = rms(&res);
    let noise_g = rms(&se);
    let limit_g = opts.max_face_residual_rms_g.max(3.0 * noise_g);
    let off_axis_rms_deg = (1.0 / (1.0 + rms_g.max(0.0))).acos().to_degrees();
    if fit.missing_faces.is_empty() && !obs.is_empty() && rms_g > limit_g {
        reasons.push(face_residual_reason(&obs, &res, rms_g, limit_g, off_axis_rms_deg));
    }
    let quality = AccelQuality {
        blocks_used: obs.len(),
        statics: checks,
        g_residual_rms_g: rms_g,
        g_residual_max_g: res.iter().map(|r| r.abs()).fold(0.0, f64::max),
        g_residual_rms_limit_g: limit_g,
        g_residual_noise_g: noise_g,
        off_axis_rms_deg,
        misalignment: fit_misalignment(&obs),
    };
    Faces {
        statics,
        calibration: fit.calibration,
        quality,
    }
}

/// The finding of a face residual over its limit: the number against the limit, what it means
/// for the scale, and the likely cause — one face standing out (that face of the cube is not
/// flat) or all of them (the table is not level, or the sensor not flat on the cube).
fn face_residual_reason(obs: &[AccelObservation], res: &[f64], rms_g: f64, limit_g: f64, off_axis_deg: f64) -> Reason {
    // RMS per face.
    let mut per_face: Vec<(Face, f64)> = Face::ALL
        .iter()
        .filter_map(|&f| {
            let r: Vec<f64> = obs
                .iter()
                .zip(res)
                .filter(|(o, _)| o.face == f)
                .map(|(_, r)| *r)
                .collect();
            (!r.is_empty()).then(|| (f, rms(&r)))
        })
        .collect();
    per_face.sort_by(|a, b| b.1.total_cmp(&a.1));
    let cause = match per_face.as_slice() {
        [(worst, w), (_, second), ..] if *w > 3.0 * second && *w > limit_g => format!(
            "the {worst}-up blocks read {:.2} mg, the other faces ≤ {:.2} mg: the cube's {} face (the one on the table) is not flat, or something was under it",
            w * 1000.0,
            second * 1000.0,
            Face::new(worst.axis, !worst.positive)
        ),
        _ => "on every face: the table is not level (check it with a spirit level), or the sensor is not flat on the cube".into(),
    };
    let worst_block = per_face
        .first()
        .and_then(|(f, _)| {
            obs.iter()
                .zip(res)
                .filter(|(o, _)| o.face == *f)
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        })
        .map(|(o, _)| o.block);
    Reason::fatal(
        ReasonCode::FaceResidual,
        Sensor::Accelerometer,
        worst_block.filter(|_| !cause.starts_with("on every face")),
        format!(
            "the face blocks read |g| {:.2} mg rms off 1 g after calibration (limit {:.2} mg): gravity lay about {off_axis_deg:.1}° off the sensor axes, which makes the accelerometer's scale about {:.2} % too small — {cause}",
            rms_g * 1000.0,
            limit_g * 1000.0,
            rms_g * 100.0
        ),
    )
}

pub(super) fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }
}
