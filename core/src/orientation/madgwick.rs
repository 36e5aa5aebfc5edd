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
//!
//! # Why the code looks different from the textbook form (speed, same arithmetic)
//!
//! The filter is a chain: every step needs the previous step's result, so its speed is the
//! *latency* of one step, not the number of operations. The textbook step has four square
//! roots and three divisions on that chain (`b_x`, `|∇f|`, `|q|`, plus `1/|q|` before the next
//! step can use `q`). Three algebraic rearrangements, exact up to rounding, shorten it:
//!
//! 1. **Deferred normalisation.** The state kept between steps is the integrated quaternion
//!    `r = q + q̇·dt` *before* normalisation, with `n² = |r|²`. Every term of `f` and `J` is a
//!    quadratic or linear form of the unit quaternion `r/√n²`, so the next step multiplies the
//!    measurements by powers of `n²` instead of dividing the quaternion by `√n²`: the gradient
//!    comes out scaled by a positive factor, which its normalisation removes. `1/√n²` is still
//!    needed for the gyroscope prediction and for the published `q`, but nothing waits for it.
//! 2. **`n²` without summing squares.** `|p − cŝ|² = |p|² − 2c p·ŝ + c²` (p the gyroscope
//!    prediction, c = β·dt, ŝ the unit step), whose parts are ready before the step is.
//! 3. **MARG: `b_x` off the chain.** The gradient is `A + b_x·B` with `A`, `B` computed from
//!    `b_x² = h_x² + h_y²` only, so the square root `b_x` runs in parallel with them.
//!
//! The result agrees with `ahrs` to ~1e-15 per step (rounding); the oracle test bounds the
//! difference over hundreds of steps at 1e-9. `core/benches/fusion.rs` measures the gain.

use super::quaternion::Quaternion;
use crate::sample::Vec3;

/// The 2011 reference filter. `q` rotates body-frame vectors into the earth frame (z up).
#[derive(Debug, Clone, Copy)]
pub struct Madgwick {
    /// Current orientation estimate (unit). Assigning a new value restarts the filter there.
    pub q: Quaternion,
    /// Gain of the gradient-descent correction (rad/s): the assumed gyroscope error.
    /// The paper (after Madgwick) uses 0.03; larger values trust accelerometer and
    /// magnetometer more (MAG mode uses 1.0).
    pub beta: f64,
    /// The integrated quaternion before normalisation (`q = raw/√raw_n2`), see the module
    /// documentation.
    raw: [f64; 4],
    /// `|raw|²`.
    raw_n2: f64,
    /// `1/√raw_n2` (computed when `q` is published, reused by the next prediction).
    raw_k: f64,
    /// The `q` published together with `raw`: if `q` differs, the caller assigned it.
    published: Quaternion,
}

/// Above this |β·dt| the next `|r|²` is summed directly instead of expanded (rearrangement 2),
/// keeping its relative rounding error below ~1e-15 (`|r|² ≥ (1 − |β·dt|)²`). Real steps are
/// far below: β = 1, dt = 0.1 s gives 0.1.
const MAX_EXPANDED_STEP: f64 = 0.5;

/// `|v|²` when it is positive and finite (NaN fails both comparisons), else `None`.
#[inline(always)]
fn norm2_3(v: Vec3) -> Option<f64> {
    let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    (n2 > 0.0 && n2 < f64::INFINITY).then_some(n2)
}

/// `|v|` when `|v|²` is positive and finite, else `None`.
#[inline(always)]
fn norm3(v: Vec3) -> Option<f64> {
    norm2_3(v).map(f64::sqrt)
}

#[inline(always)]
fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    (a[0] * b[0] + a[1] * b[1]) + (a[2] * b[2] + a[3] * b[3])
}

/// `G·v` for quaternion `q = (w, x, y, z)`: half the transposed Jacobian of the gravity
/// objective `Rᵀe_z` (rows w, x, y, z), applied to a body-frame 3-vector.
#[inline(always)]
fn g_t(q: &[f64; 4], v: [f64; 3]) -> [f64; 4] {
    let [w, x, y, z] = *q;
    [
        -y * v[0] + x * v[1],
        z * v[0] + w * v[1] - 2.0 * x * v[2],
        -w * v[0] + z * v[1] - 2.0 * y * v[2],
        x * v[0] + y * v[1],
    ]
}

/// `Kx·v`: the same for the objective `Rᵀe_x` (the horizontal part of the magnetic one).
#[inline(always)]
fn kx_t(q: &[f64; 4], v: [f64; 3]) -> [f64; 4] {
    let [w, x, y, z] = *q;
    [
        -z * v[1] + y * v[2],
        y * v[1] + z * v[2],
        -2.0 * y * v[0] + x * v[1] + w * v[2],
        -2.0 * z * v[0] - w * v[1] + x * v[2],
    ]
}

impl Madgwick {
    /// A filter at the identity orientation (body axes = earth axes).
    pub fn new(beta: f64) -> Self {
        Self::with_quaternion(Quaternion::IDENTITY, beta)
    }

    /// A filter starting at `q` (normalised; identity if `q` has no usable norm).
    pub fn with_quaternion(q: Quaternion, beta: f64) -> Self {
        let q = q.normalized();
        Self {
            q,
            beta,
            raw: [q.w, q.x, q.y, q.z],
            raw_n2: q.norm() * q.norm(),
            raw_k: 1.0 / q.norm(),
            published: q,
        }
    }

    /// The state to start a step from: the raw quaternion, its squared norm and `1/norm`,
    /// re-seeded from `q` if the caller has assigned `q` since the last step.
    #[inline(always)]
    fn state(&mut self) -> ([f64; 4], f64, f64) {
        if self.q != self.published {
            let q = self.q.normalized();
            self.q = q;
            self.published = q;
            self.raw = [q.w, q.x, q.y, q.z];
            self.raw_n2 = dot4(&self.raw, &self.raw);
            self.raw_k = 1.0 / self.raw_n2.sqrt();
        }
        (self.raw, self.raw_n2, self.raw_k)
    }

    /// Gyroscope prediction from the raw state (`k = 1/|r|`): `p = q̂ + ½ q̂ ⊗ [0, ω] · dt`
    /// with `q̂ = k·r` the unit quaternion, and `|p|²`.
    #[inline(always)]
    fn predict(r: &[f64; 4], k: f64, g: Vec3, dt_s: f64) -> ([f64; 4], f64) {
        let [w, x, y, z] = *r;
        let h = 0.5 * dt_s;
        let kh = k * h;
        let p = [
            k * w + kh * (-x * g[0] - y * g[1] - z * g[2]),
            k * x + kh * (w * g[0] + y * g[2] - z * g[1]),
            k * y + kh * (w * g[1] - x * g[2] + z * g[0]),
            k * z + kh * (w * g[2] + x * g[1] - y * g[0]),
        ];
        (p, dot4(&p, &p))
    }

    /// `r ← p − β·dt·s/|s|` (the correction is skipped when `|s|` is zero or not finite,
    /// as when the estimate already agrees exactly with the measurement), then publishes.
    #[inline(always)]
    fn correct(&mut self, p: [f64; 4], pp: f64, s: [f64; 4], dt_s: f64) {
        let ss = dot4(&s, &s);
        if !(ss > 0.0 && ss < f64::INFINITY) {
            self.publish(p, pp);
            return;
        }
        let c = self.beta * dt_s;
        let cu = c / ss.sqrt();
        let r = [p[0] - cu * s[0], p[1] - cu * s[1], p[2] - cu * s[2], p[3] - cu * s[3]];
        let n2 = if c.abs() < MAX_EXPANDED_STEP {
            pp - 2.0 * cu * dot4(&p, &s) + c * c
        } else {
            dot4(&r, &r)
        };
        self.publish(r, n2);
    }

    /// Stores the new raw state and the unit `q`; keeps the old state if the new one has no
    /// usable norm (non-finite gyroscope or `dt`: `n2` is finite only if every input to it
    /// was), so one bad sample cannot turn the state into NaN.
    #[inline(always)]
    fn publish(&mut self, r: [f64; 4], n2: f64) {
        if n2 > 0.0 && n2 < f64::INFINITY {
            let k = 1.0 / n2.sqrt();
            let q = Quaternion::new(r[0] * k, r[1] * k, r[2] * k, r[3] * k);
            self.raw = r;
            self.raw_n2 = n2;
            self.raw_k = k;
            self.q = q;
            self.published = q;
        }
    }

    /// Gyroscope-only update (rad/s): pure integration, no correction.
    #[inline]
    pub fn update_gyro(&mut self, gyr_rad_s: Vec3, dt_s: f64) {
        let (r, _, k) = self.state();
        let (p, pp) = Self::predict(&r, k, gyr_rad_s, dt_s);
        self.publish(p, pp);
    }

    /// IMU update: gyroscope (rad/s) and accelerometer (any unit; only its direction is used).
    /// An accelerometer sample of zero or non-finite norm skips the correction (the gyroscope
    /// is still integrated).
    /// Always inlined (see `OrientationFilter::update`).
    #[inline(always)]
    pub fn update_imu(&mut self, gyr_rad_s: Vec3, acc: Vec3, dt_s: f64) {
        let (r, n2, k) = self.state();
        let (p, pp) = Self::predict(&r, k, gyr_rad_s, dt_s);
        let Some(an) = norm3(acc) else {
            self.publish(p, pp);
            return;
        };
        let [_, x, y, _] = r;
        // G·(|a|·R'₂ − n²·a), the gradient scaled by |a|·n²·√n² (no division needed), with
        // the closed form G·R'₂ = 2(x² + y²)·r.
        let ga = g_t(&r, acc);
        let alpha = 2.0 * an * (x * x + y * y);
        let s = [
            alpha * r[0] - n2 * ga[0],
            alpha * r[1] - n2 * ga[1],
            alpha * r[2] - n2 * ga[2],
            alpha * r[3] - n2 * ga[3],
        ];
        self.correct(p, pp, s, dt_s);
    }

    /// MARG update: gyroscope (rad/s), accelerometer and magnetometer (directions only).
    /// Falls back to the IMU update when the magnetometer norm is zero or not finite; skips
    /// the correction altogether when the accelerometer norm is.
    #[inline(always)]
    pub fn update_marg(&mut self, gyr_rad_s: Vec3, acc: Vec3, mag: Vec3, dt_s: f64) {
        let (Some(an), Some(mm)) = (norm3(acc), norm2_3(mag)) else {
            self.update_imu(gyr_rad_s, acc, dt_s);
            return;
        };
        let (r, n2, k) = self.state();
        let (p, pp) = Self::predict(&r, k, gyr_rad_s, dt_s);
        let [w, x, y, z] = r;
        let (xx, yy, zz) = (x * x, y * y, z * z);
        let n4 = n2 * n2;

        // The measured field in the earth frame, h = R'·m with R' = n²·R(q̂) (n²·|m| times the
        // true h); the reference field is b = [|h_xy|, 0, h_z]. R' is n² times a rotation, so
        // b_x² = |h|² − h_z² = n⁴|m|² − b_z²: only the third row of R' is needed.
        let bz = 2.0 * (x * z - w * y) * mag[0] + 2.0 * (y * z + w * x) * mag[1] + (n2 - 2.0 * (xx + yy)) * mag[2];
        let bx2 = (n4 * mm - bz * bz).max(0.0);
        let bx = bx2.sqrt();

        // The gradient, scaled by a positive factor (powers of |a|, |m| and n², irrelevant:
        // the step is normalised), is
        //   |m|²·n⁴·G·(|a|·R'₂ − n²·a) + |a|·(b_x·Kx + b_z·G)(b_x·R'₀ + b_z·R'₂ − n⁴·m)
        // (R'₀, R'₂ rows of R'). With the closed forms
        //   G·R'₂ = 2(x² + y²)·r,  Kx·R'₀ = 2(y² + z²)·r,  Kx·R'₂ + G·R'₀ = −4xz·r
        // it collapses to α·r − G·(|m|²·n⁶·a + |a|·n⁴·b_z·m) − |a|·n⁴·b_x·Kx·m, where only
        // α and the last term wait for the square root b_x.
        let wg = mm * n4;
        let cm = an * n4;
        let (ca, cmz) = (wg * n2, cm * bz);
        let gv = g_t(
            &r,
            [
                ca * acc[0] + cmz * mag[0],
                ca * acc[1] + cmz * mag[1],
                ca * acc[2] + cmz * mag[2],
            ],
        );
        let km = kx_t(&r, mag);
        let alpha = 2.0 * an * ((xx + yy) * (wg + bz * bz) + bx2 * (yy + zz) - 2.0 * bx * bz * (x * z));
        let cmx = cm * bx;
        let mut s = [0.0; 4];
        for i in 0..4 {
            s[i] = alpha * r[i] - gv[i] - cmx * km[i];
        }
        self.correct(p, pp, s, dt_s);
    }
}
