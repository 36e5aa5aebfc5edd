//! Simulated calibration sessions: a sensor with known errors on a cube, handled by an
//! imperfect human operator (ALGORITHM.md §2's protocol).
//!
//! It lives in `calibration/` rather than `sim/` so it stays self-contained (it needs only
//! [`Quaternion`] and the profile types); [`crate::sim`] holds the walking simulator.
//!
//! What is imperfect, and why it matters:
//! - the **table is not level** (tilt ~1°, fixed for the session; [`Operator::table_tilt_deg`])
//!   and the **sensor is glued askew** on the cube (~1°): gravity is not exactly on a sensor
//!   axis, and rotation blocks turn about an axis slightly off the sensor axis;
//! - the operator **times** everything by hand: rests of 3–6 s, rotation in strokes of
//!   120–240° at uneven speed with short re-grips, and ends each rotation block up to about a
//!   degree off the edge it started from;
//! - the free rotation is a smooth random tumble, with the hand's linear acceleration;
//! - white noise on every channel and a few-microsecond-scale timestamp jitter.
//!
//! Habits of real operators that detection must survive (issue 25; off by default, see
//! [`Operator::hurried`] and [`cases`]): re-grips with the hand on the cube, slow and fast
//! strokes in one block, a pause inside a block, the cube lifted and set down at an angle right
//! before or after a block ([`Step::Handle`]), and the sensor off the cube's turning point
//! (centripetal acceleration).
//!
//! Sensor model: `s_m = K s_t + b` for accelerometer and gyroscope (K with cross-axis terms),
//! `m_m = S m_t + b` for the magnetometer (S soft iron). The truth is returned as a
//! [`CalibrationProfile`] so tests compare like with like.

pub mod cases;
mod motion;
mod operator;

pub use operator::{Handling, Operator, Step, handled_protocol, protocol};

use super::blocks::{Axis, BlockKind, Face, RotationDirection};
use super::linalg::{add, cross, scale, transpose};
use super::profile::{CalibrationProfile, LinearCalibration, MagnetometerCalibration, invert3, mat_vec};
use crate::orientation::Quaternion;
use crate::recording::RecordingMeta;
use crate::sample::{Sample, Vec3, norm};
use motion::{Segment, Stroke, Timed, Tumble, exp_rotation, rotation_between, to_axis_angle};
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

/// A rotation block as the operator performed it (the truth the detection is checked against).
#[derive(Debug, Clone, PartialEq)]
pub struct PerformedRotation {
    /// The sensor axis turned about, and the sense about it.
    pub axis: Axis,
    pub direction: RotationDirection,
    /// The angle really turned, degrees (the whole turns plus the alignment error).
    pub angle_deg: f64,
    /// From the start of the first stroke to the end of the re-grip after the last (re-grip
    /// pauses and pauses inside the block included), s.
    pub start_s: f64,
    pub end_s: f64,
    /// When the last stroke ended, s (`end_s` less the last re-grip).
    pub last_stroke_end_s: f64,
    /// Pauses inside the block (hands off), start and end, s.
    pub pauses_s: Vec<(f64, f64)>,
    /// How long the cube lay still right before and right after the block, s (a rest, or the
    /// short stop before or after handling).
    pub still_before_s: f64,
    pub still_after_s: f64,
}

/// A generated session with its ground truth.
#[derive(Debug, Clone)]
pub struct SimulatedSession {
    pub samples: Vec<Sample>,
    pub meta: RecordingMeta,
    /// The true sensor errors as a profile.
    pub truth: CalibrationProfile,
    /// The parts as performed: kind, start and end time (s); rests are `Static`, handling is
    /// `Transition`, and a rotation block is one part from its first stroke to the end of its
    /// last re-grip.
    pub parts: Vec<(BlockKind, f64, f64)>,
    /// The rotation blocks as performed, in time order.
    pub rotations: Vec<PerformedRotation>,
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

/// Standard gravity, m/s², to turn the sensor's kinematic acceleration into g.
const G_MPS2: f64 = 9.806_65;

/// The session's motion, built step by step.
struct Builder<'a> {
    op: &'a Operator,
    rng: ChaCha8Rng,
    segs: Vec<Timed>,
    parts: Vec<(BlockKind, f64, f64)>,
    rotations: Vec<PerformedRotation>,
    t: f64,
    q: Quaternion,
    up_face: Face,
    /// The table's normal in the earth frame.
    normal: Vec3,
}

impl Builder<'_> {
    fn push(&mut self, seg: Segment, dur: f64) {
        let end = seg.end(dur);
        self.segs.push(Timed { t0: self.t, dur, seg });
        self.t += dur;
        self.q = end;
    }

    /// A rest on the table of `dur` seconds.
    fn rest(&mut self, dur: f64) {
        let t0 = self.t;
        self.push(Segment::Rest { q: self.q }, dur);
        self.parts.push((BlockKind::Static, t0, self.t));
    }

    /// The rest a step ends with: the operator's usual one, `usual` when given, or the next
    /// step's handling pause.
    fn end_rest(&mut self, next: Option<&Step>, usual: Option<f64>) {
        let dur = match next {
            Some(Step::Handle(h)) => h.pause_before_s,
            _ => match usual {
                Some(d) => d,
                None => uniform(&mut self.rng, self.op.rest_s),
            },
        };
        if dur > 0.0 {
            self.rest(dur);
        }
    }

    /// Moves the cube to the orientation with `face` up on the table, random yaw.
    fn place(&mut self, face: Face) {
        let a = scale(face.axis.unit(), face.sign());
        let mut normal = self.normal;
        if let Some((f, tilt_deg)) = self.op.uneven_face
            && f == face
        {
            // The cube rocks onto a bump: its up axis leans by the angle, in a random direction.
            let h = cross(normal, random_unit(&mut self.rng));
            normal = Quaternion::from_axis_angle(h, tilt_deg.to_radians()).rotate(normal);
        }
        let align = rotation_between(self.q.rotate(a), normal).mul(&self.q);
        let yaw = Quaternion::from_axis_angle(self.normal, self.rng.random_range(-1.0..1.0));
        let target = yaw.mul(&align).normalized();
        let (u, angle) = to_axis_angle(self.q.conjugate().mul(&target));
        let dur = uniform(&mut self.rng, self.op.transition_s);
        let seg = Segment::Axis {
            q0: self.q,
            u,
            strokes: vec![Stroke {
                t0: 0.0,
                dur,
                angle_rad: angle,
            }],
            hand_g: self.op.hand_accel_g,
        };
        let t0 = self.t;
        self.push(seg, dur);
        self.parts.push((BlockKind::Transition, t0, self.t));
        self.up_face = face;
    }

    /// Whole turns on the table about the sensor axis that is up, in strokes with re-grips.
    fn rotate(&mut self, direction: RotationDirection, turns: f64) {
        let op = *self.op;
        let deg = std::f64::consts::PI / 180.0;
        // Body-fixed axis: the cube axis of the face up; sense relative to the sensor axis
        // (which is that cube axis up to the mounting error).
        let u = scale(self.up_face.axis.unit(), direction.sign());
        let total = (turns * 360.0
            + op.alignment_error_deg * Normal::new(0.0, 1.0).expect("normal").sample(&mut self.rng))
            * deg;
        let pause = op
            .pause_in_block_s
            .map(|r| (self.rng.random_range(0.15..0.85) * total, uniform(&mut self.rng, r)));
        let (t_start, mut pauses_s, mut paused) = (self.t, Vec::new(), false);
        let still_before_s = match self.segs.last() {
            Some(Timed {
                seg: Segment::Rest { .. },
                dur,
                ..
            }) => *dur,
            _ => 0.0,
        };
        let mut done = 0.0;
        let mut last_stroke_end_s = self.t;
        while done < total - 1e-9 {
            let mut angle = uniform(&mut self.rng, op.stroke_deg) * deg;
            if total - done < angle * 1.5 {
                angle = total - done;
            }
            let mut peak = uniform(&mut self.rng, op.stroke_peak_dps) * deg;
            if op.slow_stroke_share > 0.0 && self.rng.random_bool(op.slow_stroke_share.min(1.0)) {
                peak = uniform(&mut self.rng, op.slow_stroke_peak_dps) * deg;
            }
            let dur = (2.0 * angle / peak).max(0.05);
            let stroke = Segment::Axis {
                q0: self.q,
                u,
                strokes: vec![Stroke {
                    t0: 0.0,
                    dur,
                    angle_rad: angle,
                }],
                hand_g: 0.0,
            };
            self.push(stroke, dur);
            last_stroke_end_s = self.t;
            done += angle;
            // The re-grip: the hand lets go, or rocks the cube on the table while it grips.
            let gap = uniform(&mut self.rng, op.regrip_s);
            let regrip = if op.regrip_wobble_deg > 0.0 && gap > 0.05 {
                let v = random_unit(&mut self.rng);
                let a = op.regrip_wobble_deg * deg * self.rng.random_range(0.3..1.0);
                Segment::Axis {
                    q0: self.q,
                    u: v,
                    strokes: vec![
                        Stroke {
                            t0: 0.0,
                            dur: gap / 2.0,
                            angle_rad: a,
                        },
                        Stroke {
                            t0: gap / 2.0,
                            dur: gap / 2.0,
                            angle_rad: -a,
                        },
                    ],
                    hand_g: 0.0,
                }
            } else {
                Segment::Rest { q: self.q }
            };
            self.push(regrip, gap);
            if let Some((at, d)) = pause
                && !paused
                && done >= at
                && done < total - 1e-9
            {
                pauses_s.push((self.t, self.t + d));
                self.push(Segment::Rest { q: self.q }, d);
                paused = true;
            }
        }
        self.parts.push((BlockKind::Rotation, t_start, self.t));
        self.rotations.push(PerformedRotation {
            axis: self.up_face.axis,
            direction,
            angle_deg: total / deg,
            start_s: t_start,
            end_s: self.t,
            last_stroke_end_s,
            pauses_s,
            still_before_s,
            still_after_s: 0.0,
        });
    }

    /// Lift, turn about the vertical while tilted, set down on the same face (see [`Handling`]).
    fn handle(&mut self, h: &Handling) {
        let deg = std::f64::consts::PI / 180.0;
        let e = self.up_face.axis.unit();
        // A horizontal body axis to tilt about.
        let mut p = cross(e, random_unit(&mut self.rng));
        if norm(p) < 1e-3 {
            p = cross(e, [0.3, 0.5, 0.8]);
        }
        let p = scale(p, 1.0 / norm(p));
        let tilt = h.tilt_deg * deg;
        // While tilted by `tilt` about p, the vertical is R(p, −tilt)·e in the body frame:
        // turning about it and tilting back leaves a pure turn about e.
        let b = Quaternion::from_axis_angle(p, -tilt).rotate(e);
        let t0 = self.t;
        let d = h.duration_s.max(0.1);
        let hand_g = h.hand_accel_g.unwrap_or(self.op.hand_accel_g);
        let yaw = h.yaw_deg * deg;
        // Tilt, turn about the vertical, tilt back; or (yaw_first) turn while level, then tilt
        // and set down tilted back.
        let moves = if h.yaw_first {
            [(e, yaw, 0.4 * d), (p, tilt, 0.3 * d), (p, -tilt, 0.3 * d)]
        } else {
            [(p, tilt, 0.3 * d), (b, yaw, 0.4 * d), (p, -tilt, 0.3 * d)]
        };
        for (u, angle, dur) in moves {
            let seg = Segment::Axis {
                q0: self.q,
                u,
                strokes: vec![Stroke {
                    t0: 0.0,
                    dur,
                    angle_rad: angle,
                }],
                hand_g,
            };
            self.push(seg, dur);
        }
        self.parts.push((BlockKind::Transition, t0, self.t));
    }

    /// Tumbling in space for `duration_s`.
    fn tumble(&mut self, duration_s: f64) {
        let deg = std::f64::consts::PI / 180.0;
        let mut tumble = Tumble {
            amp: [[0.0; 3]; 3],
            freq: [[0.0; 3]; 3],
            phase: [[0.0; 3]; 3],
        };
        for i in 0..3 {
            for k in 0..3 {
                tumble.amp[i][k] = self.op.free_rate_dps * deg * self.rng.random_range(0.4..1.0);
                tumble.freq[i][k] = self.rng.random_range(0.05..0.6);
                tumble.phase[i][k] = self.rng.random_range(0.0..std::f64::consts::TAU);
            }
        }
        let grid_dt = 0.001;
        let n = (duration_s / grid_dt).ceil() as usize + 1;
        let mut qs = Vec::with_capacity(n);
        let mut qq = self.q;
        for k in 0..n {
            qs.push(qq);
            let mid = tumble.rate((k as f64 + 0.5) * grid_dt);
            qq = qq.mul(&exp_rotation(mid, grid_dt)).normalized();
        }
        let t0 = self.t;
        let hand_g = self.op.hand_accel_g;
        self.push(
            Segment::Free {
                grid_dt,
                qs,
                tumble,
                hand_g,
            },
            duration_s,
        );
        self.parts.push((BlockKind::FreeRotation, t0, self.t));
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
    let q = Quaternion::from_axis_angle(random_unit(&mut rng), rng.random_range(0.0..3.0));
    let mut b = Builder {
        op: &op,
        rng,
        segs: Vec::new(),
        parts: Vec::new(),
        rotations: Vec::new(),
        t: 0.0,
        q,
        up_face: Face::new(Axis::Z, true),
        normal,
    };
    for (i, step) in cfg.steps.iter().enumerate() {
        let next = cfg.steps.get(i + 1);
        match *step {
            Step::Place(face) => {
                b.place(face);
                b.end_rest(next, None);
            }
            Step::Rotate { direction, turns } => {
                b.rotate(direction, turns);
                let t0 = b.t;
                b.end_rest(next, None);
                if let Some(r) = b.rotations.last_mut() {
                    r.still_after_s = b.t - t0;
                }
            }
            Step::FreeRotation { duration_s } => {
                b.tumble(duration_s);
                let face = b.up_face;
                b.place(face);
                b.end_rest(next, None);
            }
            Step::Handle(h) => {
                b.handle(&h);
                b.end_rest(next, h.rest_after_s);
            }
        }
    }
    let Builder {
        mut rng,
        segs,
        parts,
        rotations,
        t: total,
        ..
    } = b;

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
    let n = (total / period).floor() as usize;
    let mut samples = Vec::with_capacity(n);
    let mut j = 0;
    let noisy = |v: Vec3, d: &Normal<f64>, rng: &mut ChaCha8Rng| {
        [v[0] + d.sample(rng), v[1] + d.sample(rng), v[2] + d.sample(rng)]
    };
    let offset = op.sensor_offset_m;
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
        let st = s.seg.eval((ts - s.t0).clamp(0.0, s.dur));
        // Sensor frame: v_cube = M v_sensor, so body quantities map by Mᵀ.
        let r = st.q.rotation_matrix(); // v_earth = R v_cube
        let to_sensor = |v_earth: Vec3| mat_vec(&mount_t, mat_vec(&transpose(&r), v_earth));
        let mut f_earth = [0.0, 0.0, 1.0];
        if st.hand_g > 0.0 {
            for (i, f) in f_earth.iter_mut().enumerate() {
                *f += st.hand_g * (2.0 * std::f64::consts::PI * (0.7 + 0.3 * i as f64) * ts + hand_phase[i]).sin();
            }
        }
        let mut acc_t = to_sensor(f_earth);
        if offset != [0.0; 3] {
            // The sensor point's acceleration as the cube turns about its centre.
            let a_cube = add(cross(st.w, cross(st.w, offset)), cross(st.alpha, offset));
            acc_t = add(acc_t, scale(mat_vec(&mount_t, a_cube), 1.0 / G_MPS2));
        }
        let gyr_t = scale(mat_vec(&mount_t, st.w), 1.0 / deg);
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
        rotations,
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
