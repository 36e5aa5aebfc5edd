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
//! # Why the code looks different from the textbook form (speed; the same result up to rounding)
//!
//! The filter is a chain: every step needs the previous step's result, so its speed is the
//! *latency* of one step, not the number of operations. The textbook step has four square
//! roots and three divisions on that chain (`b_x`, `|∇f|`, `|q|`, plus `1/|q|` before the next
//! step can use `q`). Three algebraic rearrangements, exact up to rounding, take every division
//! off it and leave one square root on it (two for MARG):
//!
//! 1. **No normalisation on the chain.** The state kept between steps is a positive multiple
//!    `r` of the unit quaternion `q̂ = r/|r|`, with `n² = |r|²`. Every term of `f` and `J` is a
//!    quadratic or linear form of `q̂`, so the step multiplies the measurements by powers of
//!    `n²` instead of dividing `r` by `|r|`: the gradient `s` comes out scaled by a positive
//!    factor. The textbook update `q̂ + ½q̂⊗[0, ω]·dt − β·dt·s/|s|` is, multiplied by the
//!    positive `|r|·|s|`, `|s|·P − β·dt·|r|·s` with `P = r + ½r⊗[0, ω]·dt` (the gyroscope
//!    prediction of the unscaled state): no division at all, and the two square roots `|s|`,
//!    `|r|` run side by side. `1/|r|` is still computed for the published `q`, but nothing
//!    waits for it.
//! 2. **Exact rescaling.** That product is of a higher degree in the state's scale than the
//!    state (`|s|` grows with `|r|³`), so each step also multiplies by a power of two taken from
//!    the exponents of `|s|²` and `n²` (exact: only the exponent changes), which keeps `n²`
//!    within a few powers of two of 1 (`f²·|s|²·n² ∈ [1, 8)`, times `|P|²/n² ≈ 1`).
//! 3. **MARG: `b_x` off the chain.** The gradient is `A + b_x·B` with `A`, `B` computed from
//!    `b_x² = h_x² + h_y²` only, so the square root `b_x` runs in parallel with them.
//!
//! The result agrees with `ahrs` to ~1e-15 per step (rounding); the oracle test bounds the
//! difference over hundreds of steps at 1e-9. Session 5, the IMU step alone over the first
//! million samples of the bench day (a throwaway probe, the old and the new arithmetic
//! alternating 15 times): median 56 → 42 ns per sample; the division `β·dt/|s|` and the
//! normalisation `1/|r|` had been two square-root-and-division pairs in series on the chain.
//! On the whole `analyze` of the day the change is within the noise (the loop there is bound by
//! its instruction count, not by this chain). `core/benches/fusion.rs` measures the filter.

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
    /// The state: a positive multiple of `q` (`q = raw/√raw_n2`), see the module documentation.
    raw: [f64; 4],
    /// `|raw|²`, kept within a few powers of two of 1 by exact power-of-two rescaling.
    raw_n2: f64,
    /// The `q` published together with `raw`: if `q` differs, the caller assigned it.
    published: Quaternion,
}

/// `floor(log2 x)` of a positive finite `x` read from its exponent bits (−1023 for subnormals,
/// which is all the rescaling needs: a factor that brings the state near 1).
#[inline(always)]
fn exponent(x: f64) -> i64 {
    ((x.to_bits() >> 52) & 0x7ff) as i64 - 1023
}

/// `2^e` for `−1022 ≤ e ≤ 1023`, built from its exponent bits (exact; one integer shift
/// instead of a call to `powi`).
#[inline(always)]
fn pow2(e: i64) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// The power of two `f` with `f²·2^e ∈ {1, 2}`: for `e` the exponent of `x` (or the sum of
/// the exponents of `x` and `y`), `f²·x ∈ [1, 4)` (or `f²·x·y ∈ [1, 8)`).
#[inline(always)]
fn rescale_for(e: i64) -> f64 {
    // `e` is the sum of one or two exponents in [−1023, 1023]: `−e/2` stays in range.
    pow2(-(e >> 1))
}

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
            published: q,
        }
    }

    /// The state to start a step from: the raw quaternion and its squared norm, re-seeded from
    /// `q` if the caller has assigned `q` since the last step.
    #[inline(always)]
    fn state(&mut self) -> ([f64; 4], f64) {
        if self.q != self.published {
            let q = self.q.normalized();
            self.q = q;
            self.published = q;
            self.raw = [q.w, q.x, q.y, q.z];
            self.raw_n2 = dot4(&self.raw, &self.raw);
        }
        (self.raw, self.raw_n2)
    }

    /// Gyroscope prediction of the raw state: `P = r + ½ r ⊗ [0, ω] · dt` (`|r|·p` for the
    /// textbook prediction `p` of the unit quaternion).
    #[inline(always)]
    fn predict(r: &[f64; 4], g: Vec3, dt_s: f64) -> [f64; 4] {
        let [w, x, y, z] = *r;
        let h = 0.5 * dt_s;
        [
            w + h * (-x * g[0] - y * g[1] - z * g[2]),
            x + h * (w * g[0] + y * g[2] - z * g[1]),
            y + h * (w * g[1] - x * g[2] + z * g[0]),
            z + h * (w * g[2] + x * g[1] - y * g[0]),
        ]
    }

    /// `r ← f·(|s|·P − β·dt·|r|·s)`, the textbook `p − β·dt·s/|s|` times the positive
    /// `f·|r|·|s|` (`n2 = |r|²`, `f` a power of two that keeps the new `|r|²` near 1). The
    /// correction is skipped when `|s|` is zero or not finite, as when the estimate already
    /// agrees exactly with the measurement. Then publishes.
    #[inline(always)]
    fn correct(&mut self, pr: [f64; 4], n2: f64, s: [f64; 4], dt_s: f64) {
        let ss = dot4(&s, &s);
        if !(ss > 0.0 && ss < f64::INFINITY) {
            self.publish_rescaled(pr);
            return;
        }
        let f = rescale_for(exponent(ss) + exponent(n2));
        let pf = [pr[0] * f, pr[1] * f, pr[2] * f, pr[3] * f];
        let cs = self.beta * dt_s * n2.sqrt() * f;
        let rs = ss.sqrt();
        let r = [
            rs * pf[0] - cs * s[0],
            rs * pf[1] - cs * s[1],
            rs * pf[2] - cs * s[2],
            rs * pf[3] - cs * s[3],
        ];
        self.publish(r, dot4(&r, &r));
    }

    /// [`Self::publish`] for a state whose scale is not yet normalised (the prediction alone).
    #[inline(always)]
    fn publish_rescaled(&mut self, r: [f64; 4]) {
        let n2 = dot4(&r, &r);
        if n2 > 0.0 && n2 < f64::INFINITY {
            let f = rescale_for(exponent(n2));
            let r = [r[0] * f, r[1] * f, r[2] * f, r[3] * f];
            self.publish(r, n2 * f * f);
        }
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
            self.q = q;
            self.published = q;
        }
    }

    /// Gyroscope-only update (rad/s): pure integration, no correction.
    #[inline]
    pub fn update_gyro(&mut self, gyr_rad_s: Vec3, dt_s: f64) {
        let (r, _) = self.state();
        self.publish_rescaled(Self::predict(&r, gyr_rad_s, dt_s));
    }

    /// IMU update: gyroscope (rad/s) and accelerometer (any unit; only its direction is used).
    /// An accelerometer sample of zero or non-finite norm skips the correction (the gyroscope
    /// is still integrated).
    /// Always inlined (see `OrientationFilter::update`).
    #[inline(always)]
    pub fn update_imu(&mut self, gyr_rad_s: Vec3, acc: Vec3, dt_s: f64) {
        let (r, n2) = self.state();
        let pr = Self::predict(&r, gyr_rad_s, dt_s);
        let Some(an) = norm3(acc) else {
            self.publish_rescaled(pr);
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
        self.correct(pr, n2, s, dt_s);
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
        let (r, n2) = self.state();
        let pr = Self::predict(&r, gyr_rad_s, dt_s);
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
        self.correct(pr, n2, s, dt_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A vector with components uniform in `(−r, r)`.
    fn uniform3(rng: &mut ChaCha8Rng, r: f64) -> Vec3 {
        [
            rng.random_range(-r..r),
            rng.random_range(-r..r),
            rng.random_range(-r..r),
        ]
    }

    /// The state's scale (rearrangement 2) stays near 1 however the steps go: corrections of
    /// every size, gyroscope-only steps at the largest rates (no rescaling by the correction),
    /// MARG steps, and steps where the estimate already agrees with the measurement.
    #[test]
    fn state_scale_stays_near_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut f = Madgwick::new(0.1);
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..200_000 {
            let rate = if i % 1000 < 500 { 35.0 } else { 0.5 };
            let g = uniform3(&mut rng, rate);
            let a = uniform3(&mut rng, 2.0);
            let m = uniform3(&mut rng, 50.0);
            let dt = rng.random_range(0.001..0.1);
            match i % 7 {
                0 => f.update_gyro(g, dt),
                1 => f.update_imu(g, [0.0; 3], dt),
                2 => f.update_marg(g, a, m, dt),
                3 => {
                    // The measurement equals the estimate's own gravity direction: ∇f ≈ 0.
                    let q = f.q;
                    let up = q.conjugate().rotate([0.0, 0.0, 1.0]);
                    f.update_imu([0.0; 3], up, dt)
                }
                _ => f.update_imu(g, a, dt),
            }
            lo = lo.min(f.raw_n2);
            hi = hi.max(f.raw_n2);
            let n = f.q.norm();
            assert!((n - 1.0).abs() < 1e-12, "step {i}: |q| = {n}");
        }
        assert!(lo >= 0.25 && hi <= 64.0, "|raw|² ranged over [{lo}, {hi}]");
    }

    /// One step against the textbook form `q̂ + ½q̂⊗ω·dt − β·dt·ŝ` (normalised), written
    /// plainly: the rearranged arithmetic gives the same quaternion up to rounding.
    #[test]
    fn imu_step_matches_the_textbook_form() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..10_000 {
            let q0 = Quaternion::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalized();
            let g = uniform3(&mut rng, 5.0);
            let a = uniform3(&mut rng, 2.0);
            let (beta, dt) = (0.1, 0.01);
            let mut f = Madgwick::with_quaternion(q0, beta);
            f.update_imu(g, a, dt);

            // Textbook (Madgwick 2011, eq. 25–33): f_g = Rᵀe_z − â, ∇ = Jᵀf_g.
            let [w, x, y, z] = [q0.w, q0.x, q0.y, q0.z];
            let an = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let [ax, ay, az] = [a[0] / an, a[1] / an, a[2] / an];
            let fg = [
                2.0 * (x * z - w * y) - ax,
                2.0 * (w * x + y * z) - ay,
                2.0 * (0.5 - x * x - y * y) - az,
            ];
            let grad = [
                -2.0 * y * fg[0] + 2.0 * x * fg[1],
                2.0 * z * fg[0] + 2.0 * w * fg[1] - 4.0 * x * fg[2],
                -2.0 * w * fg[0] + 2.0 * z * fg[1] - 4.0 * y * fg[2],
                2.0 * x * fg[0] + 2.0 * y * fg[1],
            ];
            let gn = dot4(&grad, &grad).sqrt();
            let qd = [
                0.5 * (-x * g[0] - y * g[1] - z * g[2]) - beta * grad[0] / gn,
                0.5 * (w * g[0] + y * g[2] - z * g[1]) - beta * grad[1] / gn,
                0.5 * (w * g[1] - x * g[2] + z * g[0]) - beta * grad[2] / gn,
                0.5 * (w * g[2] + x * g[1] - y * g[0]) - beta * grad[3] / gn,
            ];
            let want = Quaternion::new(w + qd[0] * dt, x + qd[1] * dt, y + qd[2] * dt, z + qd[3] * dt).normalized();
            let got = f.q;
            for (u, v) in [(got.w, want.w), (got.x, want.x), (got.y, want.y), (got.z, want.z)] {
                assert!((u - v).abs() < 1e-13, "{got:?} vs {want:?}");
            }
        }
    }
}
