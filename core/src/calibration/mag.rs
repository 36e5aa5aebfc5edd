//! Magnetometer hard-iron (and optional soft-iron) calibration from the free rotation
//! (ALGORITHM.md §2, step 3).
//!
//! **Sphere fit** (Freescale/NXP AN4246, Ozyagcilar 2012): a hard-iron offset b moves the
//! sphere of readings `|m − b| = B` off the origin. Expanding gives
//! `|m|² = 2 b·m + (B² − |b|²)`, linear in `(b, B² − |b|²)`, solved by least squares.
//!
//! **Ellipsoid fit** (soft iron, `--soft-iron`): the general quadric
//! `mᵀ A m + 2 gᵀ m + d = 0` fitted algebraically (smallest singular vector of the design
//! matrix); centre `c = −A⁻¹ g`; the correction `W = (A/k)^{1/2}` scaled to det W = 1 maps the
//! ellipsoid onto a sphere of the same volume, so the field strength stays as measured. It is
//! reported with its own residual and never silently replaces the sphere fit.
//!
//! Both fits centre and scale the data first (for conditioning) and map the result back.
//! **Coverage**: a fit from readings that span only a circle (the cube turned about one axis)
//! is undetermined along that axis, so the directions of `m − b` are binned on the 26
//! directions of a cube's faces, edges and corners, and the smallest eigenvalue of the unit
//! vectors' scatter matrix is reported (1/3 for a uniform sphere, ~0 for a circle).

use super::linalg::{dot, scale, sub};
use crate::sample::{Vec3, norm};
use nalgebra::{DMatrix, Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

/// Result of the AN4246 sphere fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SphereFit {
    /// Hard-iron offset b, µT.
    pub center_ut: Vec3,
    /// Field strength B (sphere radius), µT.
    pub radius_ut: f64,
    /// RMS of `|m − b| − B` over the samples, µT.
    pub rms_ut: f64,
    pub samples: usize,
}

/// Least-squares sphere through `points` (µT); `None` with fewer than 4 points or a degenerate
/// (coplanar or collinear) set.
pub fn fit_sphere(points: &[Vec3]) -> Option<SphereFit> {
    if points.len() < 4 {
        return None;
    }
    let (mean, s) = normaliser(points);
    let n = points.len();
    let p: Vec<Vec3> = points.iter().map(|m| scale(sub(*m, mean), 1.0 / s)).collect();
    let a = DMatrix::from_fn(n, 4, |r, c| if c < 3 { p[r][c] } else { 1.0 });
    let y = DMatrix::from_fn(n, 1, |r, _| dot(p[r], p[r]));
    let svd = a.svd(true, true);
    // A rank-deficient design (all points on a plane) has no unique sphere.
    let sv = &svd.singular_values;
    if sv.min() <= 1e-9 * sv.max() {
        return None;
    }
    let beta = svd.solve(&y, 1e-12).ok()?;
    let c = [beta[0] / 2.0, beta[1] / 2.0, beta[2] / 2.0];
    let r2 = beta[3] + dot(c, c);
    if r2 <= 0.0 || !r2.is_finite() {
        return None;
    }
    let center_ut = [mean[0] + c[0] * s, mean[1] + c[1] * s, mean[2] + c[2] * s];
    let radius_ut = r2.sqrt() * s;
    let rms_ut = rms(points.iter().map(|m| norm(sub(*m, center_ut)) - radius_ut));
    Some(SphereFit {
        center_ut,
        radius_ut,
        rms_ut,
        samples: n,
    })
}

/// Result of the soft-iron ellipsoid fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EllipsoidFit {
    /// Hard-iron offset (ellipsoid centre), µT.
    pub center_ut: Vec3,
    /// Soft-iron correction W (symmetric, det 1): `m_true = W (m − b)`.
    pub soft_iron: [[f64; 3]; 3],
    /// Field strength after correction (geometric mean of the semi-axes), µT.
    pub field_ut: f64,
    /// Longest over shortest semi-axis: 1 for a sphere.
    pub axis_ratio: f64,
    /// RMS of `|W (m − b)| − field` over the samples, µT.
    pub rms_ut: f64,
    pub samples: usize,
}

/// Why an ellipsoid fit gave nothing usable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EllipsoidError {
    #[error("too few samples for an ellipsoid fit ({0}, need at least 10)")]
    TooFew(usize),
    #[error("the readings do not lie on an ellipsoid (the fitted quadric is not positive definite): poor coverage?")]
    NotEllipsoid,
}

/// Algebraic least-squares ellipsoid through `points` (µT).
pub fn fit_ellipsoid(points: &[Vec3]) -> Result<EllipsoidFit, EllipsoidError> {
    let n = points.len();
    if n < 10 {
        return Err(EllipsoidError::TooFew(n));
    }
    let (mean, s) = normaliser(points);
    let p: Vec<Vec3> = points.iter().map(|m| scale(sub(*m, mean), 1.0 / s)).collect();
    // Columns: x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z, 1.
    let d = DMatrix::from_fn(n, 10, |r, c| {
        let [x, y, z] = p[r];
        match c {
            0 => x * x,
            1 => y * y,
            2 => z * z,
            3 => 2.0 * x * y,
            4 => 2.0 * x * z,
            5 => 2.0 * y * z,
            6 => 2.0 * x,
            7 => 2.0 * y,
            8 => 2.0 * z,
            _ => 1.0,
        }
    });
    // The smallest eigenvector of DᵀD minimises |D v| with |v| = 1.
    let eig = SymmetricEigen::new(d.transpose() * &d);
    let imin = eig.eigenvalues.imin();
    let mut v: Vec<f64> = eig.eigenvectors.column(imin).iter().copied().collect();
    if v[0] + v[1] + v[2] < 0.0 {
        v.iter_mut().for_each(|x| *x = -*x);
    }
    let a = Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2]);
    let g = Vector3::new(v[6], v[7], v[8]);
    let ainv = a.try_inverse().ok_or(EllipsoidError::NotEllipsoid)?;
    let c = -(ainv * g);
    let k = (c.transpose() * a * c)[(0, 0)] - v[9];
    if k <= 0.0 || !k.is_finite() {
        return Err(EllipsoidError::NotEllipsoid);
    }
    let e = SymmetricEigen::new(a / k);
    if e.eigenvalues.iter().any(|&l| l <= 0.0 || !l.is_finite()) {
        return Err(EllipsoidError::NotEllipsoid);
    }
    // W1 = (A/k)^{1/2} maps the ellipsoid onto the unit sphere; its semi-axes are 1/sqrt(λ).
    let sqrt_l = e.eigenvalues.map(f64::sqrt);
    let w1 = e.eigenvectors * Matrix3::from_diagonal(&sqrt_l) * e.eigenvectors.transpose();
    let det = sqrt_l.iter().product::<f64>();
    let field_norm = det.powf(-1.0 / 3.0);
    let w = w1 * field_norm;
    let axis_ratio = sqrt_l.max() / sqrt_l.min();
    let center_ut = [mean[0] + c[0] * s, mean[1] + c[1] * s, mean[2] + c[2] * s];
    let field_ut = field_norm * s;
    let mut soft_iron = [[0.0; 3]; 3];
    for (r, row) in soft_iron.iter_mut().enumerate() {
        for (col, x) in row.iter_mut().enumerate() {
            *x = w[(r, col)];
        }
    }
    let rms_ut = rms(points.iter().map(|m| {
        let corrected = super::profile::mat_vec(&soft_iron, sub(*m, center_ut));
        norm(corrected) - field_ut
    }));
    Ok(EllipsoidFit {
        center_ut,
        soft_iron,
        field_ut,
        axis_ratio,
        rms_ut,
        samples: n,
    })
}

/// How well readings cover the sphere around `center`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Coverage {
    /// Share of the 26 direction bins (a cube's faces, edges and corners) holding at least one
    /// reading, 0..=1.
    pub fraction: f64,
    /// Smallest eigenvalue of the mean outer product of the unit directions (1/3 uniform,
    /// ~0 when the readings lie on one circle).
    pub min_eigenvalue: f64,
}

/// Direction coverage of `points` seen from `center`.
pub fn coverage(points: &[Vec3], center: Vec3) -> Coverage {
    let dirs = bin_directions();
    let mut hit = [false; 26];
    let mut scatter = Matrix3::zeros();
    let mut n = 0usize;
    for m in points {
        let d = sub(*m, center);
        let len = norm(d);
        if len == 0.0 || !len.is_finite() {
            continue;
        }
        let u = scale(d, 1.0 / len);
        let best = (0..26)
            .max_by(|&a, &b| dot(u, dirs[a]).total_cmp(&dot(u, dirs[b])))
            .unwrap_or(0);
        hit[best] = true;
        let uv = Vector3::new(u[0], u[1], u[2]);
        scatter += uv * uv.transpose();
        n += 1;
    }
    if n == 0 {
        return Coverage {
            fraction: 0.0,
            min_eigenvalue: 0.0,
        };
    }
    let min_eigenvalue = SymmetricEigen::new(scatter / n as f64).eigenvalues.min().max(0.0);
    Coverage {
        fraction: hit.iter().filter(|h| **h).count() as f64 / 26.0,
        min_eigenvalue,
    }
}

/// The 26 unit directions towards a cube's faces, edges and corners.
fn bin_directions() -> [Vec3; 26] {
    let mut out = [[0.0; 3]; 26];
    let mut k = 0;
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if x == 0 && y == 0 && z == 0 {
                    continue;
                }
                let v = [x as f64, y as f64, z as f64];
                out[k] = scale(v, 1.0 / norm(v));
                k += 1;
            }
        }
    }
    out
}

/// Mean and RMS distance from the mean: used to centre and scale data before fitting.
fn normaliser(points: &[Vec3]) -> (Vec3, f64) {
    let n = points.len() as f64;
    let mut mean = [0.0; 3];
    for p in points {
        for i in 0..3 {
            mean[i] += p[i] / n;
        }
    }
    let s = (points.iter().map(|p| dot(sub(*p, mean), sub(*p, mean))).sum::<f64>() / n).sqrt();
    (mean, if s > 0.0 && s.is_finite() { s } else { 1.0 })
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        n += 1;
    }
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a sphere from a Fibonacci lattice: even coverage without randomness.
    fn sphere_points(n: usize, center: Vec3, r: f64) -> Vec<Vec3> {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let rho = (1.0 - z * z).sqrt();
                let phi = golden * i as f64;
                [
                    center[0] + r * rho * phi.cos(),
                    center[1] + r * rho * phi.sin(),
                    center[2] + r * z,
                ]
            })
            .collect()
    }

    #[test]
    fn sphere_fit_recovers_offset_and_radius() {
        let pts = sphere_points(500, [-18.0, 32.0, -7.0], 48.0);
        let f = fit_sphere(&pts).unwrap();
        for i in 0..3 {
            assert!((f.center_ut[i] - [-18.0, 32.0, -7.0][i]).abs() < 1e-9);
        }
        assert!((f.radius_ut - 48.0).abs() < 1e-9 && f.rms_ut < 1e-9);
        let c = coverage(&pts, f.center_ut);
        assert_eq!(c.fraction, 1.0);
        assert!((c.min_eigenvalue - 1.0 / 3.0).abs() < 0.01);
    }

    #[test]
    fn a_circle_has_no_sphere_and_no_coverage() {
        let circle: Vec<Vec3> = (0..200)
            .map(|k| {
                let a = k as f64 * 0.0314;
                [10.0 + 40.0 * a.cos(), 40.0 * a.sin(), 5.0]
            })
            .collect();
        assert!(fit_sphere(&circle).is_none());
        let c = coverage(&circle, [10.0, 0.0, 5.0]);
        assert!(c.min_eigenvalue < 1e-9 && c.fraction < 0.5);
    }

    #[test]
    fn ellipsoid_fit_recovers_soft_iron() {
        // Truth: m = S · t + b with S symmetric positive definite, |t| = 50.
        let s = [[1.10, 0.05, 0.0], [0.05, 0.95, 0.02], [0.0, 0.02, 0.97]];
        let b = [12.0, -30.0, 4.0];
        let pts: Vec<Vec3> = sphere_points(800, [0.0; 3], 50.0)
            .into_iter()
            .map(|t| super::super::linalg::add(super::super::profile::mat_vec(&s, t), b))
            .collect();
        let f = fit_ellipsoid(&pts).unwrap();
        for i in 0..3 {
            assert!((f.center_ut[i] - b[i]).abs() < 1e-6, "{:?}", f.center_ut);
        }
        assert!(f.rms_ut < 1e-6, "{}", f.rms_ut);
        // W S must be a multiple of a rotation; for symmetric S it is c·I with c = det(S)^{1/3}.
        let ws = super::super::linalg::mat_mul(&f.soft_iron, &s);
        let c = ws[0][0];
        for (r, row) in ws.iter().enumerate() {
            for (col, v) in row.iter().enumerate() {
                let want = if r == col { c } else { 0.0 };
                assert!((v - want).abs() < 1e-6, "{ws:?}");
            }
        }
        assert!(f.axis_ratio > 1.1);
        // The sphere fit on the same data is visibly worse.
        assert!(fit_sphere(&pts).unwrap().rms_ut > 1.0);
    }
}
