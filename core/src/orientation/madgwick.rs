//! Madgwick's gradient-descent orientation filter (Madgwick, Harrison, Vaidyanathan 2011).
//!
//! Written by hand rather than taken from the `ahrs` crate: the product needs per-sample `dt`
//! (real timestamps jitter and have gaps), explicit initialisation, and plain `f64` arrays in
//! the hot loop; `ahrs` is kept as a dev-dependency test oracle.

use super::quaternion::Quaternion;
use crate::sample::Vec3;

/// The 2011 reference filter. `q` rotates body-frame vectors into the earth frame (z up).
#[derive(Debug, Clone, Copy)]
pub struct Madgwick {
    /// Current orientation estimate.
    pub q: Quaternion,
    /// Gain of the gradient-descent correction (rad/s): the assumed gyroscope error.
    /// The paper (after Madgwick) uses 0.03; larger values trust accelerometer and
    /// magnetometer more.
    pub beta: f64,
}

#[inline]
fn finite_nonzero(v: Vec3) -> Option<f64> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (n > 0.0 && n.is_finite()).then_some(n)
}

impl Madgwick {
    pub fn new(beta: f64) -> Self {
        Self {
            q: Quaternion::IDENTITY,
            beta,
        }
    }

    pub fn with_quaternion(q: Quaternion, beta: f64) -> Self {
        Self {
            q: q.normalized(),
            beta,
        }
    }

    /// Quaternion rate from the gyroscope alone: `½ q ⊗ [0, ω]`.
    #[inline]
    fn gyro_rate(&self, g: Vec3) -> [f64; 4] {
        let Quaternion {
            w: q0,
            x: q1,
            y: q2,
            z: q3,
        } = self.q;
        [
            0.5 * (-q1 * g[0] - q2 * g[1] - q3 * g[2]),
            0.5 * (q0 * g[0] + q2 * g[2] - q3 * g[1]),
            0.5 * (q0 * g[1] - q1 * g[2] + q3 * g[0]),
            0.5 * (q0 * g[2] + q1 * g[1] - q2 * g[0]),
        ]
    }

    #[inline]
    fn integrate(&mut self, mut qdot: [f64; 4], step: Option<[f64; 4]>, dt_s: f64) {
        if let Some(s) = step {
            let n = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3]).sqrt();
            if n > 0.0 && n.is_finite() {
                for i in 0..4 {
                    qdot[i] -= self.beta * s[i] / n;
                }
            }
        }
        let q = Quaternion::new(
            self.q.w + qdot[0] * dt_s,
            self.q.x + qdot[1] * dt_s,
            self.q.y + qdot[2] * dt_s,
            self.q.z + qdot[3] * dt_s,
        );
        let n = q.norm();
        if n > 0.0 && n.is_finite() {
            self.q = Quaternion::new(q.w / n, q.x / n, q.y / n, q.z / n);
        }
    }

    /// Gradient of the gravity objective `q̄ ⊗ [0,0,0,1] ⊗ q − â` (unnormalised).
    #[inline]
    fn gravity_step(&self, a: Vec3) -> [f64; 4] {
        let Quaternion {
            w: q0,
            x: q1,
            y: q2,
            z: q3,
        } = self.q;
        let (ax, ay, az) = (a[0], a[1], a[2]);
        let (q0q0, q1q1, q2q2, q3q3) = (q0 * q0, q1 * q1, q2 * q2, q3 * q3);
        [
            4.0 * q0 * q2q2 + 2.0 * q2 * ax + 4.0 * q0 * q1q1 - 2.0 * q1 * ay,
            4.0 * q1 * q3q3 - 2.0 * q3 * ax + 4.0 * q0q0 * q1 - 2.0 * q0 * ay - 4.0 * q1
                + 8.0 * q1 * q1q1
                + 8.0 * q1 * q2q2
                + 4.0 * q1 * az,
            4.0 * q0q0 * q2 + 2.0 * q0 * ax + 4.0 * q2 * q3q3 - 2.0 * q3 * ay - 4.0 * q2
                + 8.0 * q2 * q1q1
                + 8.0 * q2 * q2q2
                + 4.0 * q2 * az,
            4.0 * q1q1 * q3 - 2.0 * q1 * ax + 4.0 * q2q2 * q3 - 2.0 * q2 * ay,
        ]
    }

    /// IMU update: gyroscope (rad/s) and accelerometer (any unit; only its direction is used).
    /// An accelerometer sample of zero or non-finite norm skips the correction.
    pub fn update_imu(&mut self, gyr_rad_s: Vec3, acc: Vec3, dt_s: f64) {
        let qdot = self.gyro_rate(gyr_rad_s);
        let step = finite_nonzero(acc).map(|n| self.gravity_step([acc[0] / n, acc[1] / n, acc[2] / n]));
        self.integrate(qdot, step, dt_s);
    }

    /// MARG update: gyroscope (rad/s), accelerometer and magnetometer (directions only).
    /// Falls back to the IMU update when the magnetometer norm is zero or not finite; skips
    /// the correction altogether when the accelerometer norm is.
    pub fn update_marg(&mut self, gyr_rad_s: Vec3, acc: Vec3, mag: Vec3, dt_s: f64) {
        let (Some(an), Some(mn)) = (finite_nonzero(acc), finite_nonzero(mag)) else {
            self.update_imu(gyr_rad_s, acc, dt_s);
            return;
        };
        let qdot = self.gyro_rate(gyr_rad_s);
        let (ax, ay, az) = (acc[0] / an, acc[1] / an, acc[2] / an);
        let (mx, my, mz) = (mag[0] / mn, mag[1] / mn, mag[2] / mn);
        let Quaternion {
            w: q0,
            x: q1,
            y: q2,
            z: q3,
        } = self.q;

        let _2q0mx = 2.0 * q0 * mx;
        let _2q0my = 2.0 * q0 * my;
        let _2q0mz = 2.0 * q0 * mz;
        let _2q1mx = 2.0 * q1 * mx;
        let (_2q0, _2q1, _2q2, _2q3) = (2.0 * q0, 2.0 * q1, 2.0 * q2, 2.0 * q3);
        let _2q0q2 = 2.0 * q0 * q2;
        let _2q2q3 = 2.0 * q2 * q3;
        let (q0q0, q0q1, q0q2, q0q3) = (q0 * q0, q0 * q1, q0 * q2, q0 * q3);
        let (q1q1, q1q2, q1q3) = (q1 * q1, q1 * q2, q1 * q3);
        let (q2q2, q2q3, q3q3) = (q2 * q2, q2 * q3, q3 * q3);

        // Reference direction of Earth's magnetic field in the earth frame.
        let hx =
            mx * q0q0 - _2q0my * q3 + _2q0mz * q2 + mx * q1q1 + _2q1 * my * q2 + _2q1 * mz * q3 - mx * q2q2 - mx * q3q3;
        let hy =
            _2q0mx * q3 + my * q0q0 - _2q0mz * q1 + _2q1mx * q2 - my * q1q1 + my * q2q2 + _2q2 * mz * q3 - my * q3q3;
        let _2bx = (hx * hx + hy * hy).sqrt();
        let _2bz =
            -_2q0mx * q2 + _2q0my * q1 + mz * q0q0 + _2q1mx * q3 - mz * q1q1 + _2q2 * my * q3 - mz * q2q2 + mz * q3q3;
        let _4bx = 2.0 * _2bx;
        let _4bz = 2.0 * _2bz;

        let fgx = 2.0 * q1q3 - _2q0q2 - ax;
        let fgy = 2.0 * q0q1 + _2q2q3 - ay;
        let fgz = 1.0 - 2.0 * q1q1 - 2.0 * q2q2 - az;
        let fbx = _2bx * (0.5 - q2q2 - q3q3) + _2bz * (q1q3 - q0q2) - mx;
        let fby = _2bx * (q1q2 - q0q3) + _2bz * (q0q1 + q2q3) - my;
        let fbz = _2bx * (q0q2 + q1q3) + _2bz * (0.5 - q1q1 - q2q2) - mz;

        let s0 = -_2q2 * fgx + _2q1 * fgy - _2bz * q2 * fbx + (-_2bx * q3 + _2bz * q1) * fby + _2bx * q2 * fbz;
        let s1 = _2q3 * fgx + _2q0 * fgy - 4.0 * q1 * fgz
            + _2bz * q3 * fbx
            + (_2bx * q2 + _2bz * q0) * fby
            + (_2bx * q3 - _4bz * q1) * fbz;
        let s2 = -_2q0 * fgx + _2q3 * fgy - 4.0 * q2 * fgz
            + (-_4bx * q2 - _2bz * q0) * fbx
            + (_2bx * q1 + _2bz * q3) * fby
            + (_2bx * q0 - _4bz * q2) * fbz;
        let s3 =
            _2q1 * fgx + _2q2 * fgy + (-_4bx * q3 + _2bz * q1) * fbx + (-_2bx * q0 + _2bz * q2) * fby + _2bx * q1 * fbz;
        self.integrate(qdot, Some([s0, s1, s2, s3]), dt_s);
    }
}
