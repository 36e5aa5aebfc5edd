//! Simulated calibration sessions: a sensor with known errors on a cube, handled by an
//! imperfect human operator (ALGORITHM.md §2's protocol).
//!
//! It lives in `calibration/` rather than `sim/` so it stays self-contained (it needs only
//! [`Quaternion`] and the profile types); [`crate::sim`] holds the walking simulator.
//!
//! What is imperfect, and why it matters:
//! - the **table is not level** (tilt ~1°, fixed for the session) and the **sensor is glued
//!   askew** on the cube (~1°): gravity is not exactly on a sensor axis, and rotation blocks
//!   turn about an axis slightly off the sensor axis;
//! - the operator **times** everything by hand: rests of 3–6 s, rotation in strokes of
//!   120–240° at uneven speed with short re-grips, and ends each rotation block up to about a
//!   degree off the edge it started from;
//! - the free rotation is a smooth random tumble, with the hand's linear acceleration;
//! - white noise on every channel and a few-microsecond-scale timestamp jitter.
//!
//! Sensor model: `s_m = K s_t + b` for accelerometer and gyroscope (K with cross-axis terms),
//! `m_m = S m_t + b` for the magnetometer (S soft iron). The truth is returned as a
//! [`CalibrationProfile`] so tests compare like with like.

use super::blocks::{Axis, BlockKind, Face, RotationDirection};
use super::linalg::{add, cross, dot, scale, transpose};
use super::profile::{CalibrationProfile, LinearCalibration, MagnetometerCalibration, invert3, mat_vec};
use crate::orientation::Quaternion;
use crate::recording::RecordingMeta;
use crate::sample::{Sample, Vec3, norm};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The sensor's true errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorErrors {
    pub acc_k: [[f64; 3]; 3],
    pub acc_b_g: Vec3,
    pub gyr_k: [[f64; 3]; 3],
    pub gyr_b_dps: Vec3,
    /// Linear drift of the gyroscope bias, °/s per second (0 = constant bias).
    pub gyr_b_drift_dps_per_s: Vec3,
    pub mag_b_ut: Vec3,
    /// Soft iron: `m_m = S m_t + b`. Identity = none.
    pub mag_s: [[f64; 3]; 3],
    /// White-noise standard deviations per sample.
    pub acc_noise_g: f64,
    pub gyr_noise_dps: f64,
    pub mag_noise_ut: f64,
}

impl Default for SensorErrors {
    /// A consumer MEMS IMU: gyroscope scale and bias as the paper's Table 1 (0.56–0.89 %,
    /// 2.38 / −0.99 / −0.09 °/s), accelerometer scale errors of 0.7–1.5 % and biases of
    /// 20–40 mg, small cross-axis terms, an uncalibrated magnetometer's tens of µT of hard iron.
    fn default() -> Self {
        Self {
            acc_k: [[1.012, 0.002, -0.001], [0.0015, 0.991, 0.002], [-0.002, 0.001, 1.007]],
            acc_b_g: [0.025, -0.018, 0.040],
            gyr_k: [
                [1.0056, 0.001, -0.0008],
                [0.0005, 1.0060, 0.001],
                [-0.001, 0.0007, 1.0089],
            ],
            gyr_b_dps: [2.38, -0.99, -0.09],
            gyr_b_drift_dps_per_s: [0.0; 3],
            mag_b_ut: [-18.0, 32.0, -7.0],
            mag_s: super::profile::IDENTITY3,
            acc_noise_g: 0.003,
            gyr_noise_dps: 0.07,
            mag_noise_ut: 0.4,
        }
    }
}

impl SensorErrors {
    /// A perfect sensor (K = I, b = 0), noise kept.
    pub fn ideal() -> Self {
        Self {
            acc_k: super::profile::IDENTITY3,
            acc_b_g: [0.0; 3],
            gyr_k: super::profile::IDENTITY3,
            gyr_b_dps: [0.0; 3],
            mag_b_ut: [0.0; 3],
            ..Self::default()
        }
    }

    /// The truth as a profile (`apply` inverts it exactly, noise aside).
    pub fn as_profile(&self) -> CalibrationProfile {
        let mut p = CalibrationProfile::identity();
        p.accelerometer = LinearCalibration {
            k: self.acc_k,
            b: self.acc_b_g,
        };
        p.gyroscope = LinearCalibration {
            k: self.gyr_k,
            b: self.gyr_b_dps,
        };
        let is_identity = self.mag_s == super::profile::IDENTITY3;
        p.magnetometer = Some(MagnetometerCalibration {
            b_ut: self.mag_b_ut,
            soft_iron: if is_identity { None } else { invert3(&self.mag_s) },
            passed: true,
        });
        p
    }
}

/// How the human operator handles the cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operator {
    /// Tilt of the table from level, degrees (fixed for the session, random azimuth).
    pub table_tilt_deg: f64,
    /// Angle by which the sensor is glued askew on the cube, degrees (random axis).
    pub mount_misalignment_deg: f64,
    /// Rest on each face / after each rotation block, s (uniform in the range).
    pub rest_s: (f64, f64),
    /// Moving the cube to its next face, s.
    pub transition_s: (f64, f64),
    /// One hand stroke of a rotation block, degrees.
    pub stroke_deg: (f64, f64),
    /// Peak rate of a stroke, °/s.
    pub stroke_peak_dps: (f64, f64),
    /// Pause to re-grip between strokes, s.
    pub regrip_s: (f64, f64),
    /// SD of how far off the starting edge a rotation block ends, degrees.
    pub alignment_error_deg: f64,
    /// Typical tumbling rate of the free rotation per axis, °/s.
    pub free_rate_dps: f64,
    /// Hand's linear acceleration while moving the cube, g (amplitude).
    pub hand_accel_g: f64,
}

impl Default for Operator {
    fn default() -> Self {
        Self {
            table_tilt_deg: 1.0,
            mount_misalignment_deg: 1.0,
            rest_s: (3.0, 6.0),
            transition_s: (1.0, 2.0),
            stroke_deg: (120.0, 240.0),
            stroke_peak_dps: (200.0, 400.0),
            regrip_s: (0.05, 0.3),
            alignment_error_deg: 0.5,
            free_rate_dps: 120.0,
            hand_accel_g: 0.05,
        }
    }
}

/// One step of the protocol as the operator performs it. Every step ends with a rest on the
/// table (on the face reached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// Put the cube down with this sensor axis up.
    Place(Face),
    /// Turn the cube on the table about the sensor axis that is up (or down): `turns` whole
    /// turns (fractional to simulate a miscount), sense relative to that sensor axis.
    Rotate { direction: RotationDirection, turns: f64 },
    /// Tumble the cube in space for this long, then put it back on its last face.
    FreeRotation { duration_s: f64 },
}

/// The paper's protocol: for each axis, place it up, ten turns each way, turn the cube over;
/// then 18 s of free rotation.
pub fn protocol(turns: f64) -> Vec<Step> {
    let mut steps = Vec::new();
    for axis in [Axis::Z, Axis::X, Axis::Y] {
        steps.push(Step::Place(Face::new(axis, true)));
        steps.push(Step::Rotate {
            direction: RotationDirection::Positive,
            turns,
        });
        steps.push(Step::Rotate {
            direction: RotationDirection::Negative,
            turns,
        });
        steps.push(Step::Place(Face::new(axis, false)));
    }
    steps.push(Step::FreeRotation { duration_s: 18.0 });
    steps
}

/// A simulated session's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionConfig {
    pub seed: u64,
    /// Nominal sample rate, Hz. Default 100.
    pub rate_hz: f64,
    /// Timestamp jitter (uniform ±), s. Default 0.5 ms.
    pub jitter_s: f64,
    pub errors: SensorErrors,
    pub operator: Operator,
    pub steps: Vec<Step>,
    /// Earth field strength, µT, and inclination (dip), degrees. Defaults 48 µT, 63° (Zurich).
    pub field_ut: f64,
    pub inclination_deg: f64,
    /// Record a magnetometer. Default true.
    pub magnetometer: bool,
}

impl Default for SessionConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            rate_hz: 100.0,
            jitter_s: 0.0005,
            errors: SensorErrors::default(),
            operator: Operator::default(),
            steps: protocol(10.0),
            field_ut: 48.0,
            inclination_deg: 63.0,
            magnetometer: true,
        }
    }
}

/// A generated session with its ground truth.
#[derive(Debug, Clone)]
pub struct SimulatedSession {
    pub samples: Vec<Sample>,
    pub meta: RecordingMeta,
    /// The true sensor errors as a profile.
    pub truth: CalibrationProfile,
    /// The parts as performed: kind, start and end time (s); rests are `Static`.
    pub parts: Vec<(BlockKind, f64, f64)>,
}

/// One stroke of an angle profile about a fixed body axis: raised-cosine rate.
#[derive(Debug, Clone, Copy)]
struct Stroke {
    t0: f64,
    dur: f64,
    angle_rad: f64,
}

impl Stroke {
    /// (angle so far, rate) at local time `t` from the profile's start.
    fn eval(&self, t: f64) -> (f64, f64) {
        let s = t - self.t0;
        if s <= 0.0 {
            return (0.0, 0.0);
        }
        if s >= self.dur {
            return (self.angle_rad, 0.0);
        }
        let a = self.angle_rad / self.dur;
        let w = 2.0 * std::f64::consts::PI / self.dur;
        (a * (s - (w * s).sin() / w), a * (1.0 - (w * s).cos()))
    }
}

/// A motion segment of the cube (cube → earth orientation over time).
#[derive(Debug, Clone)]
enum Segment {
    Rest {
        q: Quaternion,
    },
    /// Rotation about a body-fixed unit axis `u` through strokes.
    Axis {
        q0: Quaternion,
        u: Vec3,
        strokes: Vec<Stroke>,
        hand: bool,
    },
    /// Tumbling: orientation on a fine grid, rate from sinusoids.
    Free {
        grid_dt: f64,
        qs: Vec<Quaternion>,
        tumble: Tumble,
    },
}

#[derive(Debug, Clone, Copy)]
struct Tumble {
    amp: [[f64; 3]; 3],
    freq: [[f64; 3]; 3],
    phase: [[f64; 3]; 3],
}

impl Tumble {
    fn rate(&self, t: f64) -> Vec3 {
        let mut w = [0.0; 3];
        for (i, wi) in w.iter_mut().enumerate() {
            for k in 0..3 {
                *wi += self.amp[i][k] * (2.0 * std::f64::consts::PI * self.freq[i][k] * t + self.phase[i][k]).sin();
            }
        }
        w
    }
}

struct Timed {
    t0: f64,
    dur: f64,
    seg: Segment,
    kind: BlockKind,
}

impl Segment {
    /// Orientation and body rate (rad/s) at local time `t`.
    fn eval(&self, t: f64) -> (Quaternion, Vec3, bool) {
        match self {
            Segment::Rest { q } => (*q, [0.0; 3], false),
            Segment::Axis { q0, u, strokes, hand } => {
                let (mut angle, mut rate) = (0.0, 0.0);
                for s in strokes {
                    let (a, r) = s.eval(t);
                    angle += a;
                    rate += r;
                }
                (q0.mul(&Quaternion::from_axis_angle(*u, angle)), scale(*u, rate), *hand)
            }
            Segment::Free { grid_dt, qs, tumble } => {
                let k = ((t / grid_dt).floor() as usize).min(qs.len() - 1);
                let rest = t - k as f64 * grid_dt;
                let w = tumble.rate(t);
                let q = qs[k]
                    .mul(&exp_rotation(tumble.rate(k as f64 * grid_dt + rest / 2.0), rest))
                    .normalized();
                (q, w, true)
            }
        }
    }

    fn end(&self, dur: f64) -> Quaternion {
        self.eval(dur).0
    }
}

/// The rotation of body rate `w` (rad/s) held for `dt` seconds.
fn exp_rotation(w: Vec3, dt: f64) -> Quaternion {
    let n = norm(w);
    if n == 0.0 {
        return Quaternion::IDENTITY;
    }
    Quaternion::from_axis_angle(w, n * dt)
}

/// Axis–angle of a unit quaternion (shortest way), axis unit, angle rad in [0, π].
fn to_axis_angle(q: Quaternion) -> (Vec3, f64) {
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
fn rotation_between(a: Vec3, b: Vec3) -> Quaternion {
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

fn uniform(rng: &mut ChaCha8Rng, r: (f64, f64)) -> f64 {
    if r.1 > r.0 { rng.random_range(r.0..r.1) } else { r.0 }
}

fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    let n = Normal::new(0.0, 1.0).expect("valid normal");
    loop {
        let v = [n.sample(rng), n.sample(rng), n.sample(rng)];
        let l = norm(v);
        if l > 1e-6 {
            return scale(v, 1.0 / l);
        }
    }
}

/// Generates a session.
pub fn simulate_session(cfg: &SessionConfig) -> SimulatedSession {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let op = cfg.operator;
    let deg = std::f64::consts::PI / 180.0;
    // Table normal (earth frame) and the sensor's mounting on the cube.
    let az = rng.random_range(0.0..2.0 * std::f64::consts::PI);
    let tilt = op.table_tilt_deg * deg;
    let normal = [tilt.sin() * az.cos(), tilt.sin() * az.sin(), tilt.cos()];
    let mount = Quaternion::from_axis_angle(random_unit(&mut rng), op.mount_misalignment_deg * deg);
    let mount_r = mount.rotation_matrix(); // v_cube = mount_r · v_sensor

    // Where the sensor axis should point when a face is "up": the cube axis whose direction
    // (seen from the sensor) is that sensor axis, i.e. the cube face nearest to it.
    let cube_axis_for = |f: Face| -> Vec3 { scale(f.axis.unit(), f.sign()) };

    let mut segs: Vec<Timed> = Vec::new();
    let mut t = 0.0;
    let mut q = Quaternion::from_axis_angle(random_unit(&mut rng), rng.random_range(0.0..3.0));
    let mut up_face = Face::new(Axis::Z, true);
    let push_rest = |segs: &mut Vec<Timed>, t: &mut f64, q: Quaternion, rng: &mut ChaCha8Rng| {
        let dur = uniform(rng, op.rest_s);
        segs.push(Timed {
            t0: *t,
            dur,
            seg: Segment::Rest { q },
            kind: BlockKind::Static,
        });
        *t += dur;
    };
    // Moves from q to the orientation with `face` up on the table, random yaw.
    let place = |segs: &mut Vec<Timed>, t: &mut f64, q: &mut Quaternion, face: Face, rng: &mut ChaCha8Rng| {
        let a = cube_axis_for(face);
        let align = rotation_between(q.rotate(a), normal).mul(q);
        let yaw = Quaternion::from_axis_angle(normal, rng.random_range(-1.0..1.0));
        let target = yaw.mul(&align).normalized();
        let (u, angle) = to_axis_angle(q.conjugate().mul(&target));
        let dur = uniform(rng, op.transition_s);
        let seg = Segment::Axis {
            q0: *q,
            u,
            strokes: vec![Stroke {
                t0: 0.0,
                dur,
                angle_rad: angle,
            }],
            hand: true,
        };
        *q = seg.end(dur);
        segs.push(Timed {
            t0: *t,
            dur,
            seg,
            kind: BlockKind::Transition,
        });
        *t += dur;
    };

    for step in &cfg.steps {
        match *step {
            Step::Place(face) => {
                place(&mut segs, &mut t, &mut q, face, &mut rng);
                up_face = face;
                push_rest(&mut segs, &mut t, q, &mut rng);
            }
            Step::Rotate { direction, turns } => {
                // Body-fixed axis: the cube axis of the face up; sense relative to the sensor
                // axis (which is that cube axis up to the mounting error).
                let u = scale(up_face.axis.unit(), direction.sign());
                let total = (turns * 360.0
                    + op.alignment_error_deg * Normal::new(0.0, 1.0).expect("normal").sample(&mut rng))
                    * deg;
                let mut strokes = Vec::new();
                let (mut done, mut local) = (0.0, 0.0);
                while done < total - 1e-9 {
                    let mut angle = uniform(&mut rng, op.stroke_deg) * deg;
                    if total - done < angle * 1.5 {
                        angle = total - done;
                    }
                    let peak = uniform(&mut rng, op.stroke_peak_dps) * deg;
                    let dur = (2.0 * angle / peak).max(0.05);
                    strokes.push(Stroke {
                        t0: local,
                        dur,
                        angle_rad: angle,
                    });
                    done += angle;
                    local += dur + uniform(&mut rng, op.regrip_s);
                }
                let seg = Segment::Axis {
                    q0: q,
                    u,
                    strokes,
                    hand: false,
                };
                q = seg.end(local);
                segs.push(Timed {
                    t0: t,
                    dur: local,
                    seg,
                    kind: BlockKind::Rotation,
                });
                t += local;
                push_rest(&mut segs, &mut t, q, &mut rng);
            }
            Step::FreeRotation { duration_s } => {
                let mut tumble = Tumble {
                    amp: [[0.0; 3]; 3],
                    freq: [[0.0; 3]; 3],
                    phase: [[0.0; 3]; 3],
                };
                for i in 0..3 {
                    for k in 0..3 {
                        tumble.amp[i][k] = op.free_rate_dps * deg * rng.random_range(0.4..1.0);
                        tumble.freq[i][k] = rng.random_range(0.05..0.6);
                        tumble.phase[i][k] = rng.random_range(0.0..std::f64::consts::TAU);
                    }
                }
                let grid_dt = 0.001;
                let n = (duration_s / grid_dt).ceil() as usize + 1;
                let mut qs = Vec::with_capacity(n);
                let mut qq = q;
                for k in 0..n {
                    qs.push(qq);
                    let mid = tumble.rate((k as f64 + 0.5) * grid_dt);
                    qq = qq.mul(&exp_rotation(mid, grid_dt)).normalized();
                }
                let seg = Segment::Free { grid_dt, qs, tumble };
                q = seg.end(duration_s);
                segs.push(Timed {
                    t0: t,
                    dur: duration_s,
                    seg,
                    kind: BlockKind::FreeRotation,
                });
                t += duration_s;
                place(&mut segs, &mut t, &mut q, up_face, &mut rng);
                push_rest(&mut segs, &mut t, q, &mut rng);
            }
        }
    }

    // Sample the segments.
    let e = cfg.errors;
    let incl = cfg.inclination_deg * deg;
    let field_earth = [cfg.field_ut * incl.cos(), 0.0, -cfg.field_ut * incl.sin()];
    let n_acc = Normal::new(0.0, e.acc_noise_g.max(0.0)).expect("normal");
    let n_gyr = Normal::new(0.0, e.gyr_noise_dps.max(0.0)).expect("normal");
    let n_mag = Normal::new(0.0, e.mag_noise_ut.max(0.0)).expect("normal");
    let mount_t = transpose(&mount_r);
    let hand_phase: Vec3 = [
        rng.random_range(0.0..std::f64::consts::TAU),
        rng.random_range(0.0..std::f64::consts::TAU),
        rng.random_range(0.0..std::f64::consts::TAU),
    ];
    let period = 1.0 / cfg.rate_hz;
    let total = t;
    let n = (total / period).floor() as usize;
    let mut samples = Vec::with_capacity(n);
    let mut j = 0;
    let noisy = |v: Vec3, d: &Normal<f64>, rng: &mut ChaCha8Rng| {
        [v[0] + d.sample(rng), v[1] + d.sample(rng), v[2] + d.sample(rng)]
    };
    for k in 0..n {
        let ts = k as f64 * period
            + if cfg.jitter_s > 0.0 && k > 0 {
                rng.random_range(-cfg.jitter_s..cfg.jitter_s)
            } else {
                0.0
            };
        while j + 1 < segs.len() && ts >= segs[j].t0 + segs[j].dur {
            j += 1;
        }
        let s = &segs[j];
        let (q_cube, w_cube, hand) = s.seg.eval((ts - s.t0).clamp(0.0, s.dur));
        // Sensor frame: v_cube = M v_sensor, so body quantities map by Mᵀ.
        let r = q_cube.rotation_matrix(); // v_earth = R v_cube
        let to_sensor = |v_earth: Vec3| mat_vec(&mount_t, mat_vec(&transpose(&r), v_earth));
        let mut f_earth = [0.0, 0.0, 1.0];
        if hand {
            for (i, f) in f_earth.iter_mut().enumerate() {
                *f +=
                    op.hand_accel_g * (2.0 * std::f64::consts::PI * (0.7 + 0.3 * i as f64) * ts + hand_phase[i]).sin();
            }
        }
        let acc_t = to_sensor(f_earth);
        let gyr_t = scale(mat_vec(&mount_t, w_cube), 1.0 / deg);
        let mag_t = to_sensor(field_earth);
        let gyr_b = add(e.gyr_b_dps, scale(e.gyr_b_drift_dps_per_s, ts));
        samples.push(Sample {
            t_s: ts,
            acc_g: noisy(add(mat_vec(&e.acc_k, acc_t), e.acc_b_g), &n_acc, &mut rng),
            gyr_dps: noisy(add(mat_vec(&e.gyr_k, gyr_t), gyr_b), &n_gyr, &mut rng),
            mag_ut: cfg
                .magnetometer
                .then(|| noisy(add(mat_vec(&e.mag_s, mag_t), e.mag_b_ut), &n_mag, &mut rng)),
        });
    }
    let parts = segs.iter().map(|s| (s.kind, s.t0, s.t0 + s.dur)).collect();
    let meta = RecordingMeta {
        source: format!("simulated calibration session (seed {})", cfg.seed),
        nominal_rate_hz: Some(cfg.rate_hz),
        device_id: Some("SIM-CUBE-1".into()),
        has_magnetometer: cfg.magnetometer,
        has_gyroscope: true,
        ..RecordingMeta::default()
    };
    let mut truth = e.as_profile();
    truth.device_id = meta.device_id.clone();
    SimulatedSession {
        samples,
        meta,
        truth,
        parts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rests_read_gravity_and_bias_and_rotations_integrate_to_the_turns() {
        let mut cfg = SessionConfig {
            errors: SensorErrors {
                acc_noise_g: 0.0,
                gyr_noise_dps: 0.0,
                mag_noise_ut: 0.0,
                ..SensorErrors::ideal()
            },
            jitter_s: 0.0,
            ..SessionConfig::default()
        };
        cfg.operator.alignment_error_deg = 0.0;
        let s = simulate_session(&cfg);
        let mut rotations = 0;
        for &(kind, t0, t1) in &s.parts {
            let inside: Vec<&Sample> = s.samples.iter().filter(|x| x.t_s >= t0 && x.t_s <= t1).collect();
            match kind {
                BlockKind::Static => {
                    for x in &inside {
                        assert!((norm(x.acc_g) - 1.0).abs() < 1e-9);
                        assert!(norm(x.gyr_dps) < 1e-9);
                        assert!((norm(x.mag_ut.unwrap()) - 48.0).abs() < 1e-9);
                    }
                }
                BlockKind::Rotation => {
                    rotations += 1;
                    let mut total = [0.0; 3];
                    for w in inside.windows(2) {
                        let dt = w[1].t_s - w[0].t_s;
                        total = add(total, scale(add(w[0].gyr_dps, w[1].gyr_dps), 0.5 * dt));
                    }
                    // Ten turns, to the trapezoid rule's accuracy at 100 Hz.
                    assert!((norm(total) - 3600.0).abs() < 0.5, "{total:?}");
                }
                _ => {}
            }
        }
        assert_eq!(rotations, 6);
    }
}
