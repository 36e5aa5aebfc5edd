//! Madgwick's gradient-descent orientation filter (Madgwick, Harrison, Vaidyanathan 2011).
//!
//! Written by hand rather than taken from the `ahrs` crate: the product needs a per-sample `dt`
//! (real timestamps jitter and have gaps; `ahrs` fixes the sample period at construction),
//! explicit initialisation, a "skip the correction" rule for unusable accelerometer or
//! magnetometer samples (`ahrs` returns an error and does not integrate the gyroscope at all),
//! and plain `f64` arithmetic in the hot loop. `ahrs` 0.8 stays as a dev-dependency test oracle:
//! `core/tests/madgwick_oracle.rs` checks this filter against it to 1e-9 on the same inputs.
//!
//! The magnetometer step follows the published derivation (and `ahrs`), *not* Madgwick's
//! widely copied C code: that code stores `|h_xy|` in a variable named `_2bx` and then uses it
//! as if it were `2·b_x`, so its magnetic objective function compares the measurement with half
//! the reference field. The first version of this file had inherited that slip; the oracle test
//! caught it.
//!
//! Notation: `q = w + xi + yj + zk` rotates body vectors into the earth frame (z up),
//! `R` is its rotation matrix, `a`, `m` the normalised accelerometer and magnetometer readings.
//! The objective is `f(q) = [Rᵀe_z − a; Rᵀb − m]` with the earth reference field
//! `b = [b_x, 0, b_z]` taken from the measurement itself (`b_x = |h_xy|`, `b_z = h_z`,
//! `h = R m`). One gradient step `∇f = Jᵀf` is normalised and subtracted from the gyroscope's
//! quaternion rate with gain β, then the quaternion is integrated over `dt` and renormalised.

use super::quaternion::Quaternion;
use crate::sample::Vec3;

/// The 2011 reference filter. `q` rotates body-frame vectors into the earth frame (z up).
#[derive(Debug, Clone, Copy)]
pub struct Madgwick {
    /// Current orientation estimate.
    pub q: Quaternion,
    /// Gain of the gradient-descent correction (rad/s): the assumed gyroscope error.
    /// The paper (after Madgwick) uses 0.03; larger values trust accelerometer and
    /// magnetometer more (MAG mode uses 1.0).
    pub beta: f64,
}

/// `1/|v|` when `|v|²` is positive and finite (NaN fails both comparisons), else `None`.
#[inline(always)]
fn inv_norm3(v: Vec3) -> Option<f64> {
    let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    (n2 > 0.0 && n2 < f64::INFINITY).then(|| 1.0 / n2.sqrt())
}

impl Madgwick {
    /// A filter at the identity orientation (body axes = earth axes).
    pub fn new(beta: f64) -> Self {
        Self {
            q: Quaternion::IDENTITY,
            beta,
        }
    }

    /// A filter starting at `q` (normalised; identity if `q` has no usable norm).
    pub fn with_quaternion(q: Quaternion, beta: f64) -> Self {
        Self {
            q: q.normalized(),
            beta,
        }
    }

    /// Quaternion rate from the gyroscope alone: `½ q ⊗ [0, ω]`.
    #[inline(always)]
    fn gyro_rate(q: Quaternion, g: Vec3) -> [f64; 4] {
        let Quaternion { w, x, y, z } = q;
        [
            0.5 * (-x * g[0] - y * g[1] - z * g[2]),
            0.5 * (w * g[0] + y * g[2] - z * g[1]),
            0.5 * (w * g[1] - x * g[2] + z * g[0]),
            0.5 * (w * g[2] + x * g[1] - y * g[0]),
        ]
    }

    /// Subtracts `β·s/|s|` from the rate (skipped when `|s|` is zero or not finite, as when
    /// the estimate already agrees exactly with the measurement), then integrates.
    #[inline(always)]
    fn correct_and_integrate(&mut self, mut qdot: [f64; 4], s: [f64; 4], dt_s: f64) {
        let s2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3];
        if s2 > 0.0 && s2 < f64::INFINITY {
            let k = self.beta / s2.sqrt();
            for i in 0..4 {
                qdot[i] -= k * s[i];
            }
        }
        self.integrate(qdot, dt_s);
    }

    /// `q ← normalise(q + q̇·dt)`; keeps the old `q` if the result has no usable norm
    /// (non-finite gyroscope or `dt`), so one bad sample cannot turn the state into NaN.
    #[inline(always)]
    fn integrate(&mut self, qdot: [f64; 4], dt_s: f64) {
        let Quaternion { w, x, y, z } = self.q;
        let (w, x, y, z) = (
            w + qdot[0] * dt_s,
            x + qdot[1] * dt_s,
            y + qdot[2] * dt_s,
            z + qdot[3] * dt_s,
        );
        let n2 = w * w + x * x + y * y + z * z;
        if n2 > 0.0 && n2 < f64::INFINITY {
            let k = 1.0 / n2.sqrt();
            self.q = Quaternion::new(w * k, x * k, y * k, z * k);
        }
    }

    /// Gyroscope-only update (rad/s): pure integration, no correction.
    #[inline]
    pub fn update_gyro(&mut self, gyr_rad_s: Vec3, dt_s: f64) {
        let qdot = Self::gyro_rate(self.q, gyr_rad_s);
        self.integrate(qdot, dt_s);
    }

    /// IMU update: gyroscope (rad/s) and accelerometer (any unit; only its direction is used).
    /// An accelerometer sample of zero or non-finite norm skips the correction (the gyroscope
    /// is still integrated).
    #[inline]
    pub fn update_imu(&mut self, gyr_rad_s: Vec3, acc: Vec3, dt_s: f64) {
        let q = self.q;
        let qdot = Self::gyro_rate(q, gyr_rad_s);
        let Some(ka) = inv_norm3(acc) else {
            self.integrate(qdot, dt_s);
            return;
        };
        let (ax, ay, az) = (acc[0] * ka, acc[1] * ka, acc[2] * ka);
        let Quaternion { w, x, y, z } = q;
        // Gravity objective: third row of R (earth z in body coordinates) minus â.
        let f1 = 2.0 * (x * z - w * y) - ax;
        let f2 = 2.0 * (w * x + y * z) - ay;
        let f3 = 1.0 - 2.0 * (x * x + y * y) - az;
        // ½ Jᵀf (the factor is irrelevant: the step is normalised).
        let s = [
            -y * f1 + x * f2,
            z * f1 + w * f2 - 2.0 * x * f3,
            -w * f1 + z * f2 - 2.0 * y * f3,
            x * f1 + y * f2,
        ];
        self.correct_and_integrate(qdot, s, dt_s);
    }

    /// MARG update: gyroscope (rad/s), accelerometer and magnetometer (directions only).
    /// Falls back to the IMU update when the magnetometer norm is zero or not finite; skips
    /// the correction altogether when the accelerometer norm is.
    #[inline]
    pub fn update_marg(&mut self, gyr_rad_s: Vec3, acc: Vec3, mag: Vec3, dt_s: f64) {
        let (Some(ka), Some(km)) = (inv_norm3(acc), inv_norm3(mag)) else {
            self.update_imu(gyr_rad_s, acc, dt_s);
            return;
        };
        let q = self.q;
        let qdot = Self::gyro_rate(q, gyr_rad_s);
        let (ax, ay, az) = (acc[0] * ka, acc[1] * ka, acc[2] * ka);
        let (mx, my, mz) = (mag[0] * km, mag[1] * km, mag[2] * km);
        let Quaternion { w, x, y, z } = q;

        // Rows 0 and 2 of R (q is unit, so w²+x²−y²−z² = 1 − 2(y²+z²) etc.); row 1 only for h.
        let (xx, yy, zz) = (x * x, y * y, z * z);
        let (wx, wy, wz) = (w * x, w * y, w * z);
        let (xy, xz, yz) = (x * y, x * z, y * z);
        let r00 = 1.0 - 2.0 * (yy + zz);
        let r01 = 2.0 * (xy - wz);
        let r02 = 2.0 * (xz + wy);
        let r10 = 2.0 * (xy + wz);
        let r11 = 1.0 - 2.0 * (xx + zz);
        let r12 = 2.0 * (yz - wx);
        let r20 = 2.0 * (xz - wy);
        let r21 = 2.0 * (yz + wx);
        let r22 = 1.0 - 2.0 * (xx + yy);

        // Measured field in the earth frame, h = R m; reference b = [|h_xy|, 0, h_z].
        let hx = r00 * mx + r01 * my + r02 * mz;
        let hy = r10 * mx + r11 * my + r12 * mz;
        let bz = r20 * mx + r21 * my + r22 * mz;
        let bx = (hx * hx + hy * hy).sqrt();

        // Objective: predicted minus measured gravity and field, in body coordinates.
        let f1 = r20 - ax;
        let f2 = r21 - ay;
        let f3 = r22 - az;
        let f4 = bx * r00 + bz * r20 - mx;
        let f5 = bx * r01 + bz * r21 - my;
        let f6 = bx * r02 + bz * r22 - mz;

        // ½ Jᵀf, J the Jacobian of f with respect to (w, x, y, z).
        let s = [
            -y * f1 + x * f2 - bz * y * f4 + (bz * x - bx * z) * f5 + bx * y * f6,
            z * f1 + w * f2 - 2.0 * x * f3 + bz * z * f4 + (bx * y + bz * w) * f5 + (bx * z - 2.0 * bz * x) * f6,
            -w * f1 + z * f2 - 2.0 * y * f3 - (2.0 * bx * y + bz * w) * f4
                + (bx * x + bz * z) * f5
                + (bx * w - 2.0 * bz * y) * f6,
            x * f1 + y * f2 + (bz * x - 2.0 * bx * z) * f4 + (bz * y - bx * w) * f5 + bx * x * f6,
        ];
        self.correct_and_integrate(qdot, s, dt_s);
    }
}
