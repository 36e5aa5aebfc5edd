//! A synthetic day in the body frame (body z up when upright), with ground truth: walking with
//! turns, a turn on the spot between two walks, sitting, a car ride with vehicle turns and road
//! vibration, the sensor lying on a table turned by hand, and a long stretch of non-wear.
//!
//! Used by `tests/ambulation_day.rs` and `benches/ambulation.rs` (included with `#[path]`)
//! until the simulator (`sim`) carries a day scenario of its own.

#![allow(dead_code)]

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotometer_core::sample::Sample;
use std::f64::consts::PI;

/// What the day contains, in seconds from its start.
#[derive(Debug, Default, Clone)]
pub struct Truth {
    /// Walking phases (first to last step), s.
    pub walking: Vec<(f64, f64)>,
    /// Turns made while walking or on the spot between two walks: (start, end, angle°, +left).
    pub walking_turns: Vec<(f64, f64, f64)>,
    /// Turns of the vehicle and of the sensor on the table: must not be counted.
    pub other_turns: Vec<(f64, f64, f64)>,
    /// Steps taken.
    pub steps: u64,
    /// The non-wear stretch.
    pub nonwear: (f64, f64),
}

#[derive(Debug, Clone, Copy)]
enum Phase {
    Stand(f64),
    /// Duration, cadence (steps/s), turns as (offset in phase, duration, angle°).
    Walk(f64, f64, &'static [(f64, f64, f64)]),
    /// A turn on the spot while standing (no steps): duration, angle°.
    TurnOnSpot(f64, f64),
    Sit(f64),
    /// Duration and vehicle turns (offset, duration, angle°).
    Car(f64, &'static [(f64, f64, f64)]),
    /// Sensor lying on its side on a table, turned by hand (offset, duration, angle°).
    Table(f64, &'static [(f64, f64, f64)]),
    /// Motionless and off the body.
    NonWear(f64),
}

const DAY: &[Phase] = &[
    Phase::Stand(20.0),
    Phase::Walk(
        120.0,
        1.8,
        &[
            (20.0, 1.5, 90.0),
            (50.0, 1.5, -90.0),
            (80.0, 2.5, 180.0),
            (105.0, 1.5, -90.0),
        ],
    ),
    Phase::TurnOnSpot(2.0, 180.0),
    Phase::Walk(60.0, 1.7, &[(30.0, 1.5, -90.0)]),
    Phase::Sit(120.0),
    Phase::Car(
        300.0,
        &[
            (20.0, 6.0, 90.0),
            (50.0, 6.0, -90.0),
            (80.0, 6.0, 90.0),
            (110.0, 12.0, 180.0),
            (150.0, 6.0, -90.0),
            (190.0, 6.0, -90.0),
            (230.0, 6.0, 90.0),
            (260.0, 24.0, 360.0),
        ],
    ),
    Phase::Stand(10.0),
    Phase::Walk(60.0, 1.9, &[(25.0, 1.5, 90.0)]),
    Phase::Sit(30.0),
    Phase::Table(
        200.0,
        &[
            (30.0, 2.0, 90.0),
            (70.0, 2.0, -90.0),
            (110.0, 4.0, 180.0),
            (160.0, 2.0, 90.0),
        ],
    ),
    Phase::Stand(10.0),
    Phase::Walk(40.0, 1.6, &[(15.0, 1.5, -90.0)]),
    Phase::Stand(10.0),
    Phase::NonWear(32.0 * 60.0),
];

/// Duration of a posture change, s.
const TRANSITION_S: f64 = 1.0;

/// Trunk pitch of a phase: gravity in the body frame is `[sin φ, 0, cos φ]`.
fn pose_deg(p: &Phase) -> f64 {
    match p {
        Phase::Sit(_) | Phase::Car(..) => -20.0,
        Phase::Table(..) | Phase::NonWear(_) => 90.0,
        _ => 0.0,
    }
}

/// Smooth 0→1 ramp (raised cosine) of a turn's progress at time `u` in `[0, d]`.
fn turn_rate_dps(u: f64, d: f64, angle: f64) -> f64 {
    if !(0.0..=d).contains(&u) {
        return 0.0;
    }
    angle / d * (1.0 - (2.0 * PI * u / d).cos())
}

/// Standard normal by Box–Muller.
fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// A body yawing at `yaw_dps` about earth vertical while upright: gyro on body z.
/// A sensor lying on its side (body x up): the same yaw appears on body x.
pub fn day(rate_hz: f64, seed: u64) -> (Vec<Sample>, Truth) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dt = 1.0 / rate_hz;
    let mut out = Vec::new();
    let mut truth = Truth::default();
    let mut t0 = 0.0;
    // Road bounce: a few random sinusoids in 1–2.5 Hz (the body on the seat suspension).
    let bounce: Vec<(f64, f64, f64)> = (0..4)
        .map(|_| {
            (
                rng.random_range(1.0..2.5),
                rng.random_range(0.008..0.016),
                rng.random_range(0.0..2.0 * PI),
            )
        })
        .collect();
    let mut pose = 0.0;
    for phase in DAY {
        // Posture changes are real rotations (gyro and gravity agree), so the orientation
        // filter follows them as it would on a person.
        let target = pose_deg(phase).to_radians();
        if target != pose {
            let d = TRANSITION_S;
            let n = (d * rate_hz).round() as usize;
            for k in 0..n {
                let u = k as f64 * dt;
                let frac = 0.5 - 0.5 * (PI * u / d).cos();
                let phi = pose + (target - pose) * frac;
                let rate = (target - pose) * 0.5 * PI / d * (PI * u / d).sin();
                let e = [0.01 * gauss(&mut rng), 0.01 * gauss(&mut rng), 0.01 * gauss(&mut rng)];
                out.push(Sample {
                    t_s: t0 + u,
                    acc_g: [phi.sin() + e[0], e[1], phi.cos() + e[2]],
                    gyr_dps: [0.0, -rate.to_degrees(), 0.0],
                    mag_ut: None,
                });
            }
            t0 += n as f64 * dt;
            pose = target;
        }
        let dur = match *phase {
            Phase::Stand(d) | Phase::Sit(d) | Phase::NonWear(d) | Phase::TurnOnSpot(d, _) => d,
            Phase::Walk(d, _, _) | Phase::Car(d, _) | Phase::Table(d, _) => d,
        };
        let n = (dur * rate_hz).round() as usize;
        match *phase {
            Phase::Walk(_, cadence, turns) => {
                truth.walking.push((t0, t0 + dur));
                truth.steps += (dur * cadence).floor() as u64;
                for &(o, d, a) in turns {
                    truth.walking_turns.push((t0 + o, t0 + o + d, a));
                }
            }
            Phase::TurnOnSpot(d, a) => truth.walking_turns.push((t0, t0 + d, a)),
            Phase::Car(_, turns) | Phase::Table(_, turns) => {
                for &(o, d, a) in turns {
                    truth.other_turns.push((t0 + o, t0 + o + d, a));
                }
            }
            Phase::NonWear(d) => truth.nonwear = (t0, t0 + d),
            _ => {}
        }
        for k in 0..n {
            let u = k as f64 * dt;
            let t = t0 + u;
            let noise = |rng: &mut ChaCha8Rng, s: f64| [s * gauss(rng), s * gauss(rng), s * gauss(rng)];
            let (acc, gyr) = match *phase {
                Phase::Stand(_) => {
                    let e = noise(&mut rng, 0.004);
                    let sway = 0.01 * (2.0 * PI * 0.3 * t).sin();
                    ([sway + e[0], e[1], 1.0 + e[2]], noise(&mut rng, 0.3))
                }
                Phase::Sit(_) => {
                    let e = noise(&mut rng, 0.003);
                    // Pelvis tilted back ~20° on a chair; breathing.
                    let (s, c) = (20f64.to_radians().sin(), 20f64.to_radians().cos());
                    let br = 0.005 * (2.0 * PI * 0.25 * t).sin();
                    ([-s + e[0] + br, e[1], c + e[2]], noise(&mut rng, 0.3))
                }
                Phase::TurnOnSpot(d, a) => {
                    let e = noise(&mut rng, 0.01);
                    let mut g = noise(&mut rng, 0.5);
                    g[2] += turn_rate_dps(u, d, a);
                    ([e[0], e[1], 1.0 + 0.02 * (2.0 * PI * 1.0 * u).sin() + e[2]], g)
                }
                Phase::Walk(_, f, turns) => {
                    let w = 2.0 * PI * f * u;
                    let e = noise(&mut rng, 0.02);
                    let vert = 0.22 * w.sin() + 0.07 * (2.0 * w + 0.8).sin();
                    let fwd = 0.12 * (w + 1.2).sin();
                    let lat = 0.06 * (0.5 * w).sin();
                    let mut g = noise(&mut rng, 1.0);
                    g[0] += 6.0 * (0.5 * w).sin(); // roll at stride frequency
                    g[1] += 8.0 * (w + 0.5).sin(); // pitch at step frequency
                    g[2] += 10.0 * (0.5 * w + 0.3).sin(); // pelvic yaw
                    for &(o, d, a) in turns {
                        g[2] += turn_rate_dps(u - o, d, a);
                    }
                    ([fwd + e[0], lat + e[1], 1.0 + vert + e[2]], g)
                }
                Phase::Car(_, turns) => {
                    let e = noise(&mut rng, 0.03); // engine and road vibration, broadband
                    let b: f64 = bounce.iter().map(|&(f, a, p)| a * (2.0 * PI * f * t + p).sin()).sum();
                    let mut yaw = 0.0;
                    for &(o, d, a) in turns {
                        yaw += turn_rate_dps(u - o, d, a);
                    }
                    // Centripetal acceleration at 10 m/s, seated 20° reclined.
                    let lat_g = 10.0 * yaw.to_radians() / 9.80665;
                    let (s, c) = (20f64.to_radians().sin(), 20f64.to_radians().cos());
                    let mut g = noise(&mut rng, 0.5);
                    g[2] += yaw * c;
                    g[0] -= yaw * s;
                    ([-s + e[0], lat_g + e[1], c + b + e[2]], g)
                }
                Phase::Table(_, turns) => {
                    let mut yaw = 0.0;
                    let mut handling = 0.0;
                    for &(o, d, a) in turns {
                        yaw += turn_rate_dps(u - o, d, a);
                        if (o - 0.5..o + d + 0.5).contains(&u) {
                            handling = 0.03;
                        }
                    }
                    let e = noise(&mut rng, 0.002 + handling);
                    let mut g = noise(&mut rng, 0.2);
                    g[0] += yaw; // body x points up: the yaw is about body x
                    ([1.0 + e[0], e[1], e[2]], g)
                }
                Phase::NonWear(_) => {
                    let e = noise(&mut rng, 0.002);
                    ([1.0 + e[0], e[1], e[2]], noise(&mut rng, 0.1))
                }
            };
            out.push(Sample {
                t_s: t,
                acc_g: acc,
                gyr_dps: gyr,
                mag_ut: None,
            });
        }
        t0 += n as f64 * dt;
    }
    (out, truth)
}
