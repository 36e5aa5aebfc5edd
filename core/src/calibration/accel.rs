//! Accelerometer bias and scale from the static faces (ALGORITHM.md §2, step 1).
//!
//! Model `a_m = K · a_t + b` with K diagonal. On face ±i the true reading is ±1 g on axis i, so
//! each axis is a straight-line least-squares fit of the blocks' mean on that axis against ±1:
//! slope K_ii, intercept b_i. Only the blocks lying on that axis' two faces enter, because on the
//! other four faces axis i reads ~0 g *plus the table's tilt* — using them would turn a 1° tilt
//! into a 17 mg bias error, whereas on the axis' own faces a tilt α only costs cos α (0.015 % at
//! 1°). Cross-axis misalignment (a full 3×3 K) is estimated separately and only reported: with a
//! hand-levelled cube it cannot be told apart from the cube's own tilt, so applying it would
//! trade a real error for a guessed one.

use super::blocks::{Axis, Face};
use super::linalg::{diag, sub};
use super::profile::{LinearCalibration, invert3, mat_vec};
use crate::sample::{Vec3, norm};
use serde::{Deserialize, Serialize};

/// One static block's mean reading with the face it lay on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelObservation {
    /// Index of the block in the session's block list.
    pub block: usize,
    pub face: Face,
    pub mean_acc_g: Vec3,
}

/// The result of [`fit_accelerometer`].
#[derive(Debug, Clone, PartialEq)]
pub struct AccelFit {
    /// Diagonal K and b; an axis without both faces stays K = 1, b = 0.
    pub calibration: LinearCalibration,
    /// Per observation (same order): |K⁻¹(a − b)| − 1, g.
    pub residuals_g: Vec<f64>,
    /// Faces with no static block.
    pub missing_faces: Vec<Face>,
}

/// Cross-axis fit `a = K · r + b` with a full K over the six faces (reported, never applied).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Misalignment {
    pub k: [[f64; 3]; 3],
    pub b_g: Vec3,
    /// Largest cross-axis term as an angle, atan(K_ij / K_jj) for i ≠ j, degrees.
    pub max_cross_axis_deg: f64,
    /// RMS of the fit's residual vectors, g.
    pub residual_rms_g: f64,
}

/// Fits diagonal scale and bias from static observations.
pub fn fit_accelerometer(obs: &[AccelObservation]) -> AccelFit {
    let mut k = [1.0; 3];
    let mut b = [0.0; 3];
    let missing_faces: Vec<Face> = Face::ALL
        .into_iter()
        .filter(|f| !obs.iter().any(|o| o.face == *f))
        .collect();
    for axis in Axis::ALL {
        let i = axis.index();
        let pts: Vec<(f64, f64)> = obs
            .iter()
            .filter(|o| o.face.axis == axis)
            .map(|o| (o.face.sign(), o.mean_acc_g[i]))
            .collect();
        let has_both = pts.iter().any(|p| p.0 > 0.0) && pts.iter().any(|p| p.0 < 0.0);
        if !has_both {
            continue;
        }
        let n = pts.len() as f64;
        let sx = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let sy = pts.iter().map(|p| p.1).sum::<f64>() / n;
        let sxx: f64 = pts.iter().map(|p| (p.0 - sx) * (p.0 - sx)).sum();
        let sxy: f64 = pts.iter().map(|p| (p.0 - sx) * (p.1 - sy)).sum();
        k[i] = sxy / sxx;
        b[i] = sy - k[i] * sx;
    }
    let calibration = LinearCalibration { k: diag(k), b };
    let residuals_g = obs
        .iter()
        .map(|o| norm(correct(&calibration, o.mean_acc_g)) - 1.0)
        .collect();
    AccelFit {
        calibration,
        residuals_g,
        missing_faces,
    }
}

/// `K⁻¹ (a − b)` for a diagonal-or-full calibration (identity when K is singular).
pub fn correct(cal: &LinearCalibration, a: Vec3) -> Vec3 {
    let kinv = invert3(&cal.k).unwrap_or(super::profile::IDENTITY3);
    mat_vec(&kinv, sub(a, cal.b))
}

/// Full affine fit over observations covering all six faces; `None` when a face is missing.
pub fn fit_misalignment(obs: &[AccelObservation]) -> Option<Misalignment> {
    if Face::ALL.iter().any(|f| !obs.iter().any(|o| o.face == *f)) {
        return None;
    }
    let n = obs.len();
    let x = nalgebra::DMatrix::from_fn(n, 4, |r, c| if c < 3 { obs[r].face.reference_g()[c] } else { 1.0 });
    let y = nalgebra::DMatrix::from_fn(n, 3, |r, c| obs[r].mean_acc_g[c]);
    let beta = x.clone().svd(true, true).solve(&y, 1e-12).ok()?;
    // beta is 4×3: rows 0..3 = Kᵀ, row 3 = bᵀ.
    let mut k = [[0.0; 3]; 3];
    for (r, row) in k.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = beta[(c, r)];
        }
    }
    let b_g = [beta[(3, 0)], beta[(3, 1)], beta[(3, 2)]];
    let resid = &y - &x * &beta;
    let residual_rms_g = (resid.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let mut max_cross_axis_deg: f64 = 0.0;
    for (i, row) in k.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            if i != j {
                max_cross_axis_deg = max_cross_axis_deg.max((v / k[j][j]).atan().to_degrees().abs());
            }
        }
    }
    Some(Misalignment {
        k,
        b_g,
        max_cross_axis_deg,
        residual_rms_g,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn six_faces(k: Vec3, b: Vec3) -> Vec<AccelObservation> {
        Face::ALL
            .iter()
            .enumerate()
            .map(|(block, &face)| {
                let r = face.reference_g();
                AccelObservation {
                    block,
                    face,
                    mean_acc_g: [k[0] * r[0] + b[0], k[1] * r[1] + b[1], k[2] * r[2] + b[2]],
                }
            })
            .collect()
    }

    #[test]
    fn recovers_exact_scale_and_bias() {
        let obs = six_faces([1.02, 0.97, 1.005], [0.03, -0.02, 0.05]);
        let fit = fit_accelerometer(&obs);
        assert!(fit.missing_faces.is_empty());
        for i in 0..3 {
            assert!((fit.calibration.k[i][i] - [1.02, 0.97, 1.005][i]).abs() < 1e-12);
            assert!((fit.calibration.b[i] - [0.03, -0.02, 0.05][i]).abs() < 1e-12);
        }
        assert!(fit.residuals_g.iter().all(|r| r.abs() < 1e-12));
        let m = fit_misalignment(&obs).unwrap();
        assert!(m.max_cross_axis_deg < 1e-9 && m.residual_rms_g < 1e-12);
    }

    #[test]
    fn missing_face_leaves_axis_uncalibrated_and_is_listed() {
        let mut obs = six_faces([1.02, 0.97, 1.005], [0.03, -0.02, 0.05]);
        obs.retain(|o| o.face != Face::new(Axis::Y, false));
        let fit = fit_accelerometer(&obs);
        assert_eq!(fit.missing_faces, vec![Face::new(Axis::Y, false)]);
        assert_eq!(fit.calibration.k[1][1], 1.0);
        assert_eq!(fit.calibration.b[1], 0.0);
        assert!(fit_misalignment(&obs).is_none());
    }
}
