//! The cube's motion as a sequence of timed segments (orientation, body rate and angular
//! acceleration at any instant), and the quaternion helpers that build them.

use crate::calibration::linalg::{cross, dot, scale};
use crate::orientation::Quaternion;
use crate::sample::{Vec3, norm};

/// One stroke of an angle profile about a fixed body axis: raised-cosine rate, so the rate
/// starts and ends at zero like a hand's.
#[derive(Debug, Clone, Copy)]
pub(super) struct Stroke {
    pub t0: f64,
    pub dur: f64,
    pub angle_rad: f64,
}

impl Stroke {
    /// (angle so far, rate, rate's derivative) at local time `t` from the segment's start.
    fn eval(&self, t: f64) -> (f64, f64, f64) {
        let s = t - self.t0;
        if s <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if s >= self.dur {
            return (self.angle_rad, 0.0, 0.0);
        }
        let a = self.angle_rad / self.dur;
        let w = 2.0 * std::f64::consts::PI / self.dur;
        (
            a * (s - (w * s).sin() / w),
            a * (1.0 - (w * s).cos()),
            a * w * (w * s).sin(),
        )
    }
}

/// A motion segment of the cube (cube → earth orientation over time).
#[derive(Debug, Clone)]
pub(super) enum Segment {
    Rest {
        q: Quaternion,
    },
    /// Rotation about a body-fixed unit axis `u` through strokes; `hand_g`: amplitude of the
    /// hand's linear acceleration while it moves the cube through space, g (0 on the table).
    Axis {
        q0: Quaternion,
        u: Vec3,
        strokes: Vec<Stroke>,
        hand_g: f64,
    },
    /// Tumbling in the hand: orientation on a fine grid, rate from sinusoids.
    Free {
        grid_dt: f64,
        qs: Vec<Quaternion>,
        tumble: Tumble,
        hand_g: f64,
    },
}

/// Body rates of the free rotation: a sum of three sinusoids per axis.
#[derive(Debug, Clone, Copy)]
pub(super) struct Tumble {
    pub amp: [[f64; 3]; 3],
    pub freq: [[f64; 3]; 3],
    pub phase: [[f64; 3]; 3],
}

impl Tumble {
    pub fn rate(&self, t: f64) -> Vec3 {
        let mut w = [0.0; 3];
        for (i, wi) in w.iter_mut().enumerate() {
            for k in 0..3 {
                *wi += self.amp[i][k] * (2.0 * std::f64::consts::PI * self.freq[i][k] * t + self.phase[i][k]).sin();
            }
        }
        w
    }

    fn rate_derivative(&self, t: f64) -> Vec3 {
        let mut w = [0.0; 3];
        for (i, wi) in w.iter_mut().enumerate() {
            for k in 0..3 {
                let om = 2.0 * std::f64::consts::PI * self.freq[i][k];
                *wi += self.amp[i][k] * om * (om * t + self.phase[i][k]).cos();
            }
        }
        w
    }
}

/// A segment placed on the session's time line.
pub(super) struct Timed {
    pub t0: f64,
    pub dur: f64,
    pub seg: Segment,
}

/// The cube's state at one instant.
pub(super) struct State {
    pub q: Quaternion,
    /// Body rate, rad/s.
    pub w: Vec3,
    /// Body angular acceleration, rad/s².
    pub alpha: Vec3,
    /// Amplitude of the hand's linear acceleration, g (0: on the table).
    pub hand_g: f64,
}

impl Segment {
    /// The state at local time `t`.
    pub fn eval(&self, t: f64) -> State {
        match self {
            Segment::Rest { q } => State {
                q: *q,
                w: [0.0; 3],
                alpha: [0.0; 3],
                hand_g: 0.0,
            },
            Segment::Axis { q0, u, strokes, hand_g } => {
                let (mut angle, mut rate, mut acc) = (0.0, 0.0, 0.0);
                for s in strokes {
                    let (a, r, d) = s.eval(t);
                    angle += a;
                    rate += r;
                    acc += d;
                }
                State {
                    q: q0.mul(&Quaternion::from_axis_angle(*u, angle)),
                    w: scale(*u, rate),
                    alpha: scale(*u, acc),
                    hand_g: *hand_g,
                }
            }
            Segment::Free {
                grid_dt,
                qs,
                tumble,
                hand_g,
            } => {
                let k = ((t / grid_dt).floor() as usize).min(qs.len() - 1);
                let rest = t - k as f64 * grid_dt;
                let q = qs[k]
                    .mul(&exp_rotation(tumble.rate(k as f64 * grid_dt + rest / 2.0), rest))
                    .normalized();
                State {
                    q,
                    w: tumble.rate(t),
                    alpha: tumble.rate_derivative(t),
                    hand_g: *hand_g,
                }
            }
        }
    }

    pub fn end(&self, dur: f64) -> Quaternion {
        self.eval(dur).q
    }
}

/// The rotation of body rate `w` (rad/s) held for `dt` seconds.
pub(super) fn exp_rotation(w: Vec3, dt: f64) -> Quaternion {
    let n = norm(w);
    if n == 0.0 {
        return Quaternion::IDENTITY;
    }
    Quaternion::from_axis_angle(w, n * dt)
}

/// Axis–angle of a unit quaternion (shortest way), axis unit, angle rad in [0, π].
pub(super) fn to_axis_angle(q: Quaternion) -> (Vec3, f64) {
    let q = if q.w < 0.0 {
        Quaternion::new(-q.w, -q.x, -q.y, -q.z)
    } else {
        q
    };
    let s = (1.0 - q.w * q.w).max(0.0).sqrt();
    if s < 1e-12 {
        return ([0.0, 0.0, 1.0], 0.0);
    }
    ([q.x / s, q.y / s, q.z / s], 2.0 * q.w.clamp(-1.0, 1.0).acos())
}

/// Quaternion turning unit vector `a` onto unit vector `b`.
pub(super) fn rotation_between(a: Vec3, b: Vec3) -> Quaternion {
    let c = dot(a, b);
    if c < -0.999_999 {
        // Opposite: any perpendicular axis.
        let perp = if a[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        return Quaternion::from_axis_angle(cross(a, perp), std::f64::consts::PI);
    }
    let ax = cross(a, b);
    Quaternion::from_axis_angle(ax, c.clamp(-1.0, 1.0).acos())
}
