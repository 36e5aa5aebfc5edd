//! Tilt-robust heading from the paper's twelve heading vectors (ALGORITHM.md §4).
//!
//! # The rule
//!
//! Twelve body-frame vectors `h_n = [cos nφ, sin nφ, 0]` (φ = 30°) lie in the body's transverse
//! plane. Rotated into the earth frame, the one closest to horizontal (smallest |z|) has a
//! well-conditioned azimuth whatever the tilt: its horizontal projection is never shorter than
//! `cos 15°`. The heading *increment* from sample t−1 to t is the change of azimuth of the
//! vector chosen at t−1, evaluated at t−1 and at t, so switching vectors never injects the
//! `nφ` offset as a jump. Increments are accumulated without wrapping (degrees, unbounded).
//!
//! Vectors `n` and `n + 6` are antipodal: same |z|, same azimuth change, offsets differing by
//! exactly 180°. Only `n = 0..5` are therefore examined; the result is identical to searching
//! all twelve.
//!
//! # What the heading measures, and the upside-down sign rule
//!
//! For an exactly horizontal vector the azimuth rate equals the earth-vertical component of
//! the angular velocity, so the heading is (up to the chosen vector's small elevation) the
//! integral of the rotation about **earth z**: counter-clockwise seen from above is positive,
//! a left turn, at every tilt. A yaw about earth z at any fixed tilt — upright, lying face
//! down, upside down — gives increments exactly equal to the yaw.
//!
//! The paper (and ALGORITHM.md §4) warns that beyond ±90° of tilt "the direction of rotation
//! is reversed" and asks for the sign of the body z axis's earth z component. That reversal
//! concerns angles read in the *body* frame: with the body upside down, a rotation about
//! body +z is a clockwise rotation seen from above, and the paper's absolute formula
//! `atan2(h_y, h_x) − nφ` mixes a body-frame offset `nφ` with an earth-frame azimuth. Here the
//! increments are measured in the earth frame, so left/right stay correct by construction and
//! no sign flip is applied to them (applying one would turn a counter-clockwise rotation of an
//! inverted body into a "right" turn). The sign rule is applied where the body frame does
//! enter: the absolute starting heading `azimuth(h_n) − sign(z_z)·nφ`, which is the azimuth of
//! the body's forward axis for tilts about body x or y, upright or inverted.
//! `core/tests/heading_rotations.rs` checks all of this against analytic rotations.

use crate::orientation::{OrientationFilter, Quaternion, dps_to_rad};
use crate::sample::Sample;

/// Spacing of the body-frame heading vectors, 30° (the paper's φ), in radians.
pub const PHI_RAD: f64 = std::f64::consts::PI / 6.0;

/// `(cos nφ, sin nφ)` for n = 0..5 (n = 6..11 are their negatives).
const HALF_TABLE: [(f64, f64); 6] = [
    (1.0, 0.0),
    (0.866_025_403_784_438_6, 0.5),
    (0.5, 0.866_025_403_784_438_6),
    (0.0, 1.0),
    (-0.5, 0.866_025_403_784_438_6),
    (-0.866_025_403_784_438_6, 0.5),
];

/// Below this |tan Δ| an increment's angle is evaluated by its Taylor series (8 terms, error
/// < 1e-18 rad) instead of `atan2`: 0.1 ≈ 5.7° per sample, i.e. 285°/s at 50 Hz. Larger
/// increments take `atan2`. The series is several times cheaper than libm's `atan2`.
const SERIES_MAX_TAN: f64 = 0.1;

/// `atan2(cross, dot)` — the signed angle between two vectors — fast for small angles.
#[inline(always)]
fn small_angle(cross: f64, dot: f64) -> f64 {
    if dot > 0.0 && cross.abs() <= SERIES_MAX_TAN * dot {
        let r = cross / dot;
        let r2 = r * r;
        // atan r = r − r³/3 + r⁵/5 − … − r¹⁵/15, as r + r·r²·P(r²) with P of degree 6
        // evaluated by Estrin's scheme (pairs, then r⁴ and r⁸): three multiply-add levels
        // instead of Horner's six. The heading waits for the filter's quaternion and the next
        // sample's filter step waits (in-order retirement) for the heading, so its latency,
        // not its operation count, is what costs.
        let r4 = r2 * r2;
        let r8 = r4 * r4;
        let p01 = -1.0 / 3.0 + r2 * (1.0 / 5.0);
        let p23 = -1.0 / 7.0 + r2 * (1.0 / 9.0);
        let p45 = -1.0 / 11.0 + r2 * (1.0 / 13.0);
        let p6 = -1.0 / 15.0;
        let p = (p01 + r4 * p23) + r8 * (p45 + r4 * p6);
        r + r * r2 * p
    } else {
        cross.atan2(dot)
    }
}

/// Accumulates a continuous (unwrapped) heading in degrees, positive = left (counter-clockwise
/// seen from above). See the module documentation for the rule.
#[derive(Debug, Clone)]
pub struct HeadingTracker {
    /// Index 0..5 of the vector chosen at the previous sample.
    chosen: usize,
    /// Earth-frame (x, y) of that vector at the previous sample; `None` before the first
    /// sample and after [`HeadingTracker::break_continuity`].
    prev_xy: Option<(f64, f64)>,
    /// Whether the absolute starting heading has been set.
    anchored: bool,
    /// Accumulated heading, radians (converted on output: one multiply per sample).
    heading_rad: f64,
}

impl Default for HeadingTracker {
    fn default() -> Self {
        Self::new()
    }
}

/// Earth-frame components of the body x and y axes (columns 0 and 1 of R).
#[derive(Debug, Clone, Copy)]
struct Columns {
    xx: f64,
    xy: f64,
    xz: f64,
    yx: f64,
    yy: f64,
    yz: f64,
}

impl Columns {
    #[inline(always)]
    fn of(q: &Quaternion) -> Self {
        let Quaternion { w, x, y, z } = *q;
        Self {
            xx: 1.0 - 2.0 * (y * y + z * z),
            xy: 2.0 * (x * y + w * z),
            xz: 2.0 * (x * z - w * y),
            yx: 2.0 * (x * y - w * z),
            yy: 1.0 - 2.0 * (x * x + z * z),
            yz: 2.0 * (y * z + w * x),
        }
    }

    /// Earth-frame (x, y) of heading vector `n` (0..5).
    #[inline(always)]
    fn horizontal(&self, n: usize) -> (f64, f64) {
        let (c, s) = HALF_TABLE[n];
        (c * self.xx + s * self.yx, c * self.xy + s * self.yy)
    }

    /// Index 0..5 of the vector with the smallest earth-frame |z|.
    ///
    /// `z_n = (cos nφ, sin nφ)·v` with `v` the earth-z components of body x and y, so the
    /// winner is the `h_n` closest (mod 180°) to `v⊥ = (−v_y, v_x)`: folded into the half
    /// plane `X ≥ 0`, `n = round(atan2(Y, X)/30°) mod 6`, found by comparing `|Y|` with
    /// `X·tan 15°`, `X`, `X·tan 75°` — no trigonometry and no branch (which vector wins
    /// changes with every sway; a mispredicted branch here would also flush the filter's
    /// work in flight). `v = 0` (transverse plane horizontal, all vectors equal) and NaN give 0.
    #[inline(always)]
    fn most_horizontal(&self) -> usize {
        const TAN_15: f64 = 0.267_949_192_431_122_7;
        const TAN_75: f64 = 3.732_050_807_568_877;
        /// Index by [Y < 0][number of boundaries |Y| exceeds].
        const PICK: [[usize; 4]; 2] = [[0, 1, 2, 3], [0, 5, 4, 3]];
        let (x, y) = (-self.yz, self.xz);
        let (x, y) = if x < 0.0 { (-x, -y) } else { (x, y) };
        let ay = y.abs();
        let i = (ay > TAN_15 * x) as usize + (ay > x) as usize + (ay > TAN_75 * x) as usize;
        PICK[(y < 0.0) as usize][i]
    }
}

impl HeadingTracker {
    pub fn new() -> Self {
        Self {
            chosen: 0,
            prev_xy: None,
            anchored: false,
            heading_rad: 0.0,
        }
    }

    /// Current unwrapped heading, degrees.
    pub fn heading_deg(&self) -> f64 {
        self.heading_rad.to_degrees()
    }

    /// Forget the previous orientation (after a gap) but keep the accumulated heading, so the
    /// next sample adds no increment (whatever rotation happened inside the gap is not
    /// guessed).
    pub fn break_continuity(&mut self) {
        self.prev_xy = None;
    }

    /// Index 0..5 of the heading vector chosen at the last sample (for tests and diagnostics).
    pub fn chosen_vector(&self) -> usize {
        self.chosen
    }

    /// Advances to orientation `q` (body → earth) and returns the unwrapped heading, degrees.
    /// Inlined always: it sits in the per-sample loop next to the filter step, and as a call it
    /// spills the loop's registers every sample.
    #[inline(always)]
    pub fn update(&mut self, q: &Quaternion) -> f64 {
        let cols = Columns::of(q);
        // The vector chosen at the previous sample, now.
        let b = cols.horizontal(self.chosen);
        match self.prev_xy {
            Some((ax, ay)) => {
                let (bx, by) = b;
                // Signed angle from a to b in the earth horizontal plane, positive CCW.
                let d = small_angle(ax * by - ay * bx, ax * bx + ay * by);
                if d.is_finite() {
                    self.heading_rad += d;
                }
            }
            None if !self.anchored => {
                // First sample: the absolute heading, so MARG output is anchored to magnetic
                // north (IMU output is relative anyway). The body offset nφ counts clockwise
                // when the body's vertical axis points down (the paper's sign rule).
                let n = cols.most_horizontal();
                let (hx, hy) = cols.horizontal(n);
                let up_z = 1.0 - 2.0 * (q.x * q.x + q.y * q.y);
                let offset = if up_z < 0.0 { -(n as f64) } else { n as f64 } * PHI_RAD;
                let h = hy.atan2(hx) - offset;
                if h.is_finite() {
                    let pi = std::f64::consts::PI;
                    self.heading_rad = (h + pi).rem_euclid(2.0 * pi) - pi;
                    self.anchored = true;
                }
            }
            None => {}
        }
        let n = cols.most_horizontal();
        // Usually the same vector stays the most horizontal: reuse its coordinates.
        let xy = if n == self.chosen { b } else { cols.horizontal(n) };
        self.chosen = n;
        self.prev_xy = (xy.0.is_finite() && xy.1.is_finite()).then_some(xy);
        self.heading_deg()
    }
}

/// How many samples the heading runs behind the filter inside [`HeadingTracker::track`].
///
/// The filter is one long dependency chain (each step needs the previous one), the heading is
/// cheap independent work per sample. Computing the heading of sample i − LAG while the filter
/// works on sample i lets the processor do both at once; computing the heading of the sample
/// just filtered makes it wait for the chain (measured: about 1.5× slower for
/// filter + heading + counters, `core/benches/fusion.rs`).
const TRACK_LAG: usize = 8;

impl HeadingTracker {
    /// Runs `filter` over a block of body-frame samples (mounting and calibration applied,
    /// gyroscope in °/s) and appends each sample's heading (degrees, unwrapped) to
    /// `heading_deg`: the same as calling `filter.update` then [`HeadingTracker::update`] per
    /// sample, but about 1.5× faster. `prev_t_s` is the time of the sample before the block
    /// (the first step integrates `samples[0].t_s − prev_t_s`); a block must not span a gap
    /// (split it there and call [`HeadingTracker::break_continuity`]).
    pub fn track(
        &mut self,
        filter: &mut OrientationFilter,
        samples: &[Sample],
        prev_t_s: f64,
        heading_deg: &mut Vec<f64>,
    ) {
        let mut ring = [Quaternion::IDENTITY; TRACK_LAG];
        heading_deg.reserve(samples.len());
        let mut prev_t_s = prev_t_s;
        for (i, s) in samples.iter().enumerate() {
            let q = filter.update(s, dps_to_rad(s.gyr_dps), s.t_s - prev_t_s);
            prev_t_s = s.t_s;
            if i >= TRACK_LAG {
                heading_deg.push(self.update(&ring[i % TRACK_LAG]));
            }
            ring[i % TRACK_LAG] = q;
        }
        let n = samples.len();
        for i in n.saturating_sub(TRACK_LAG)..n {
            heading_deg.push(self.update(&ring[i % TRACK_LAG]));
        }
    }
}

/// Heading of every orientation in `qs`, degrees, unwrapped.
pub fn heading_series(qs: &[Quaternion]) -> Vec<f64> {
    let mut t = HeadingTracker::new();
    qs.iter().map(|q| t.update(q)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series branch agrees with `atan2` to rounding over its whole range, on both sides
    /// of the cut-over, for vectors of any length.
    #[test]
    fn small_angle_matches_atan2() {
        for i in -2000..=2000 {
            let r = i as f64 * 0.15 / 2000.0;
            for len in [1e-3, 0.97, 1.0, 3.0] {
                let (cross, dot) = (r * len, len);
                let got = small_angle(cross, dot);
                let want = cross.atan2(dot);
                assert!(
                    (got - want).abs() <= 4.0 * f64::EPSILON * want.abs().max(1e-300),
                    "{r}: {got} vs {want}"
                );
            }
        }
        // Far from the series range, and behind (dot < 0).
        for (c, d) in [(1.0, 0.5), (0.3, -1.0), (-0.3, -1.0), (-2.0, 0.1), (0.0, -1.0)] {
            assert_eq!(small_angle(c, d), f64::atan2(c, d));
        }
    }

    /// The closed-form choice equals the brute-force argmin of |z| over the six vectors
    /// (up to exact ties).
    #[test]
    fn most_horizontal_is_the_argmin() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for i in 0..200_000 {
            let (xz, yz) = if i % 10 == 0 { (0.0, rnd()) } else { (rnd(), rnd()) };
            let cols = Columns {
                xx: 0.0,
                xy: 0.0,
                xz,
                yx: 0.0,
                yy: 0.0,
                yz,
            };
            let z = |n: usize| (HALF_TABLE[n].0 * xz + HALF_TABLE[n].1 * yz).abs();
            let best = (0..6).map(z).fold(f64::INFINITY, f64::min);
            let n = cols.most_horizontal();
            assert!(z(n) <= best + 1e-15, "{xz} {yz}: chose {n}");
        }
        let zero = Columns {
            xx: 1.0,
            xy: 0.0,
            xz: 0.0,
            yx: 0.0,
            yy: 1.0,
            yz: 0.0,
        };
        assert_eq!(zero.most_horizontal(), 0);
        let nan = Columns { xz: f64::NAN, ..zero };
        assert!(nan.most_horizontal() < 6);
    }

    #[test]
    fn half_table_is_cos_sin_of_n_phi() {
        for (n, &(c, s)) in HALF_TABLE.iter().enumerate() {
            let a = n as f64 * PHI_RAD;
            assert!((c - a.cos()).abs() < 1e-15 && (s - a.sin()).abs() < 1e-15, "{n}");
        }
    }
}
