//! Recordings of one gait or one non-walking activity each, with ground truth, for scoring the
//! walking detector ([`cases`]): the gaits of [`super::gaits`] walked with turns (including
//! en-bloc turns and turns on the spot between two walks) between stretches of standing, and
//! the activities that must not be walking — car and tram rides, desk work, chair transfers,
//! bending, lying, a sensor on a table and one carried in a bag.
//!
//! Like [`super::day`], generated directly in the body frame at 100 Hz, error-free apart from
//! white noise (0.01 g, 0.5 °/s; a few mg while still).

use super::gaits::{GaitSpec, WalkPlan, WalkTurn, turn_rate_dps, up_vector, walk};
use super::noise::normal as gauss;
use crate::sample::Sample;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Sampling rate of the cases, Hz.
pub const RATE_HZ: f64 = 100.0;

/// What one case contains, s from its start.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CaseTruth {
    /// Walking bouts (first to last step; a turn on the spot or a freeze shorter than 3 s
    /// between two walks is inside the bout, as in the Mobilise-D bout definition).
    pub walking: Vec<(f64, f64)>,
    /// Turns made while walking: (start, end, signed angle°, + left).
    pub turns: Vec<(f64, f64, f64)>,
    /// Steps taken.
    pub steps: u64,
}

/// One simulated recording.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: &'static str,
    /// `gait` or `non-walking`.
    pub group: &'static str,
    pub samples: Vec<Sample>,
    pub truth: CaseTruth,
}

/// The pieces a case is made of.
#[derive(Debug, Clone, Copy)]
enum Piece {
    /// Standing still (postural sway) for a duration, trunk leaning forward by degrees.
    Stand(f64, f64),
    /// A walk of the case's gait: duration, turns, freezes (offset, duration).
    Walk(f64, &'static [WalkTurn], &'static [(f64, f64)]),
    /// A walk of another gait preset (the same person walking differently): preset, duration,
    /// turns.
    WalkAs(&'static str, f64, &'static [WalkTurn]),
    /// A turn on the spot while standing, with a few small shuffling steps: duration, angle.
    SpotTurn(f64, f64),
    Car(f64),
    Tram(f64),
    Desk(f64),
    Transfers(u32),
    Bending(u32),
    Lying(f64),
    Table(f64),
    Bag(f64),
}

const fn turn(at_s: f64, duration_s: f64, angle_deg: f64) -> WalkTurn {
    WalkTurn {
        at_s,
        duration_s,
        angle_deg,
    }
}

/// Turns of a walk of 60 s: quarter turns both ways and a 180°.
const TURNS: &[WalkTurn] = &[turn(10.0, 2.5, 90.0), turn(25.0, 3.0, -90.0), turn(40.0, 4.0, 180.0)];
/// En-bloc turns: slow (30 °/s), many small steps.
const EN_BLOC: &[WalkTurn] = &[turn(10.0, 6.0, 180.0), turn(30.0, 3.0, -90.0), turn(45.0, 6.0, -180.0)];
const FREEZES: &[(f64, f64)] = &[(18.0, 2.5), (38.0, 2.5)];

fn gait_pieces(spot_turn: bool) -> Vec<Piece> {
    let mut v = vec![Piece::Stand(10.0, 0.0), Piece::Walk(60.0, TURNS, &[])];
    if spot_turn {
        v.push(Piece::SpotTurn(2.5, -180.0));
        v.push(Piece::Walk(20.0, &[], &[]));
    }
    v.push(Piece::Stand(10.0, 0.0));
    v
}

/// Every case: one per gait preset (walk with turns, a turn on the spot, walk again), freezing
/// and en-bloc turns of shuffling gait, and each non-walking activity.
pub fn cases(seed: u64) -> Vec<Case> {
    let mut out = Vec::new();
    for (i, name) in GaitSpec::NAMES.iter().enumerate() {
        let spec = GaitSpec::preset(name).expect("a known preset");
        out.push(build(name, "gait", &spec, &gait_pieces(true), seed + i as u64));
    }
    let shuffling = GaitSpec::preset("shuffling").expect("a known preset");
    out.push(build(
        "freezing",
        "gait",
        &shuffling,
        &[
            Piece::Stand(10.0, 15.0),
            Piece::Walk(60.0, TURNS, FREEZES),
            Piece::Stand(10.0, 15.0),
        ],
        seed + 20,
    ));
    out.push(build(
        "en-bloc-turns",
        "gait",
        &shuffling,
        &[
            Piece::Stand(10.0, 15.0),
            Piece::Walk(60.0, EN_BLOC, &[]),
            Piece::Stand(10.0, 15.0),
        ],
        seed + 21,
    ));
    // The same person strolling slowly after a brisk walk: their step height learnt from the
    // brisk walk must not hide the slow one.
    let healthy = GaitSpec::preset("healthy").expect("a known preset");
    out.push(build(
        "brisk-then-slow",
        "gait",
        &healthy,
        &[
            Piece::Stand(10.0, 0.0),
            Piece::Walk(60.0, TURNS, &[]),
            Piece::Stand(10.0, 0.0),
            Piece::WalkAs("slow", 60.0, TURNS),
            Piece::Stand(10.0, 0.0),
        ],
        seed + 22,
    ));
    let none = healthy;
    let activities: [(&'static str, Piece); 9] = [
        ("car-ride", Piece::Car(300.0)),
        ("tram-ride-standing", Piece::Tram(300.0)),
        ("desk-work", Piece::Desk(300.0)),
        ("chair-transfers", Piece::Transfers(8)),
        ("bending", Piece::Bending(10)),
        ("lying", Piece::Lying(300.0)),
        ("sensor-on-table", Piece::Table(300.0)),
        ("sensor-in-bag", Piece::Bag(300.0)),
        ("standing", Piece::Stand(300.0, 0.0)),
    ];
    for (k, (name, piece)) in activities.into_iter().enumerate() {
        out.push(build(name, "non-walking", &none, &[piece], seed + 40 + k as u64));
    }
    out
}

fn build(name: &'static str, group: &'static str, spec: &GaitSpec, pieces: &[Piece], seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut samples = Vec::new();
    let mut truth = CaseTruth::default();
    let mut t0 = 0.0;
    for p in pieces {
        let n = match *p {
            Piece::Walk(..) | Piece::WalkAs(..) => {
                let (spec, d, turns, freezes) = match *p {
                    Piece::WalkAs(name, d, turns) => {
                        (GaitSpec::preset(name).expect("a known preset"), d, turns, &[][..])
                    }
                    Piece::Walk(d, turns, freezes) => (spec.clone(), d, turns, freezes),
                    _ => unreachable!("matched above"),
                };
                let plan = WalkPlan {
                    duration_s: d,
                    turns,
                    freezes,
                };
                truth.steps += walk(&mut samples, &mut rng, &spec, t0, RATE_HZ, &plan);
                // The bout from the first to the last step (the gait ramps up over 1 s).
                let bout = (t0 + 0.5, t0 + d - 0.5);
                match truth.walking.last_mut() {
                    Some(last) if bout.0 - last.1 <= 3.0 => last.1 = bout.1,
                    _ => truth.walking.push(bout),
                }
                for t in turns {
                    truth.turns.push((t0 + t.at_s, t0 + t.at_s + t.duration_s, t.angle_deg));
                }
                d
            }
            Piece::SpotTurn(d, a) => {
                spot_turn(&mut samples, &mut rng, t0, d, a, spec.lean_deg);
                truth.turns.push((t0, t0 + d, a));
                if let Some(last) = truth.walking.last_mut() {
                    last.1 = t0 + d; // joined to the walks around it
                }
                d
            }
            Piece::Stand(d, lean) => still(&mut samples, &mut rng, t0, d, up_vector(lean), 0.004, 0.3),
            Piece::Car(d) => vehicle(&mut samples, &mut rng, t0, d, false),
            Piece::Tram(d) => vehicle(&mut samples, &mut rng, t0, d, true),
            Piece::Desk(d) => desk(&mut samples, &mut rng, t0, d),
            Piece::Transfers(k) => transfers(&mut samples, &mut rng, t0, k),
            Piece::Bending(k) => bending(&mut samples, &mut rng, t0, k),
            Piece::Lying(d) => lying(&mut samples, &mut rng, t0, d),
            Piece::Table(d) => table(&mut samples, &mut rng, t0, d),
            Piece::Bag(d) => bag(&mut samples, &mut rng, t0, d),
        };
        t0 += (n * RATE_HZ).round() / RATE_HZ;
    }
    Case {
        name,
        group,
        samples,
        truth,
    }
}

fn push(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t: f64, acc: [f64; 3], gyr: [f64; 3], acc_sd: f64, gyr_sd: f64) {
    out.push(Sample {
        t_s: t,
        acc_g: [
            acc[0] + acc_sd * gauss(rng),
            acc[1] + acc_sd * gauss(rng),
            acc[2] + acc_sd * gauss(rng),
        ],
        gyr_dps: [
            gyr[0] + gyr_sd * gauss(rng),
            gyr[1] + gyr_sd * gauss(rng),
            gyr[2] + gyr_sd * gauss(rng),
        ],
        mag_ut: None,
    });
}

fn count(d: f64) -> usize {
    (d * RATE_HZ).round() as usize
}

/// Still in one posture (`up`: the specific force direction in the body frame), with a slow
/// postural sway.
fn still(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64, up: [f64; 3], acc_sd: f64, gyr_sd: f64) -> f64 {
    for k in 0..count(d) {
        let t = t0 + k as f64 / RATE_HZ;
        let sway = 0.01 * (2.0 * PI * 0.3 * t).sin();
        push(out, rng, t, [up[0] + sway, up[1], up[2]], [0.0; 3], acc_sd, gyr_sd);
    }
    d
}

/// Turning on the spot: the trunk turns, the feet shuffle round (small, irregular steps).
fn spot_turn(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64, angle: f64, lean: f64) -> f64 {
    let up = up_vector(lean);
    for k in 0..count(d) {
        let u = k as f64 / RATE_HZ;
        let r = turn_rate_dps(u, d, angle);
        let shuffle = 0.03 * (2.0 * PI * 1.6 * u).sin();
        let gyr = [r * up[0], r * up[1], r * up[2]];
        push(out, rng, t0 + u, [up[0], up[1], up[2] + shuffle], gyr, 0.01, 0.5);
    }
    d
}

/// Seated in a car (20° reclined) or standing in a tram: road bounce of the seat (1–2.5 Hz),
/// broadband vibration, vehicle turns and braking; in the tram rail-joint knocks at a steady
/// 1.2 Hz (a rhythm in the step band) and the standing passenger's balance sway.
fn vehicle(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64, tram: bool) -> f64 {
    let up = if tram { up_vector(0.0) } else { up_vector(-20.0) };
    let bounce: Vec<(f64, f64, f64)> = (0..4)
        .map(|_| {
            (
                rng.random_range(1.0..2.5),
                rng.random_range(0.008..0.016),
                rng.random_range(0.0..2.0 * PI),
            )
        })
        .collect();
    let turns: Vec<(f64, f64, f64)> = (0..(d / 40.0) as usize)
        .map(|i| {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            (
                20.0 + 40.0 * i as f64,
                rng.random_range(5.0..10.0),
                sign * rng.random_range(45.0..120.0),
            )
        })
        .collect();
    for k in 0..count(d) {
        let u = k as f64 / RATE_HZ;
        let b: f64 = bounce.iter().map(|&(f, a, p)| a * (2.0 * PI * f * u + p).sin()).sum();
        let yaw: f64 = turns.iter().map(|&(o, dd, a)| turn_rate_dps(u - o, dd, a)).sum();
        let lat_g = 8.0 * yaw.to_radians() / 9.80665; // centripetal at 8 m/s
        let brake = 0.1 * ((2.0 * PI * u / 37.0).sin()).powi(9); // now and then
        let mut acc = [up[0] + brake, up[1] + lat_g, up[2] + b];
        let mut gyr = [yaw * up[0], yaw * up[1], yaw * up[2]];
        if tram {
            // A knock every 1/1.2 s: a 0.12 g half-sine of 0.12 s.
            let ph = (u * 1.2).fract() / 1.2;
            if ph < 0.12 {
                acc[2] += 0.12 * (PI * ph / 0.12).sin();
            }
            // Balance: slow sway of ±2° at 0.3 Hz, rocking with the car.
            gyr[0] += 2.0 * 2.0 * PI * 0.3 * (2.0 * PI * 0.3 * u).cos();
            gyr[1] += 1.5 * 2.0 * PI * 0.25 * (2.0 * PI * 0.25 * u + 1.0).cos();
            acc[1] += 0.03 * (2.0 * PI * 0.7 * u).sin();
        }
        push(out, rng, t0 + u, acc, gyr, 0.03, 0.8);
    }
    d
}

/// Seated at a desk (15° reclined): typing, reaching to the side and back (±30° of trunk yaw in
/// 2 s), swivelling the chair (±90°), a leg bouncing at 4.5 Hz now and then.
fn desk(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64) -> f64 {
    let up = up_vector(-15.0);
    for k in 0..count(d) {
        let u = k as f64 / RATE_HZ;
        let cycle = u % 30.0;
        let mut yaw = turn_rate_dps(cycle - 5.0, 2.0, 30.0) + turn_rate_dps(cycle - 8.0, 2.0, -30.0);
        yaw += turn_rate_dps(cycle - 15.0, 3.0, 90.0) + turn_rate_dps(cycle - 24.0, 3.0, -90.0);
        let bounce = if (10.0..14.0).contains(&cycle) {
            0.02 * (2.0 * PI * 4.5 * u).sin()
        } else {
            0.0
        };
        let typing = 0.005 * (2.0 * PI * 6.0 * u).sin();
        let acc = [up[0] + typing, up[1], up[2] + bounce];
        let gyr = [yaw * up[0], yaw * up[1] + 3.0 * bounce * 10.0, yaw * up[2]];
        push(out, rng, t0 + u, acc, gyr, 0.006, 0.5);
    }
    d
}

/// Trunk pitch of `from`→`to` degrees over `d` seconds (a raised-cosine move), with a jolt.
fn tilt(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64, from: f64, to: f64, jolt_g: f64) -> f64 {
    for k in 0..count(d) {
        let u = k as f64 / RATE_HZ;
        let frac = 0.5 - 0.5 * (PI * u / d).cos();
        let lean = from + (to - from) * frac;
        let rate = (to - from) * 0.5 * PI / d * (PI * u / d).sin();
        let up = up_vector(lean);
        let j = jolt_g * (2.0 * PI * u / d).sin();
        push(
            out,
            rng,
            t0 + u,
            [up[0] + 0.5 * j, up[1], up[2] + j],
            [0.0, rate, 0.0],
            0.01,
            0.8,
        );
    }
    d
}

/// Sit-to-stand and back, `k` times: seated 6 s (20° reclined), rising in 2 s (the trunk
/// flexes 40° forward, then straightens), standing 3 s, sitting down in 2 s.
fn transfers(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, k: u32) -> f64 {
    let mut t = t0;
    for _ in 0..k {
        t += still(out, rng, t, 6.0, up_vector(-20.0), 0.003, 0.3);
        t += tilt(out, rng, t, 1.0, -20.0, 40.0, 0.15);
        t += tilt(out, rng, t, 1.0, 40.0, 0.0, 0.25);
        t += still(out, rng, t, 3.0, up_vector(0.0), 0.004, 0.3);
        t += tilt(out, rng, t, 1.0, 0.0, 40.0, 0.15);
        t += tilt(out, rng, t, 1.0, 40.0, -20.0, 0.25);
    }
    t - t0
}

/// Bending to pick something up, `k` times: standing 5 s, bending 70° forward in 1.5 s, 1 s
/// down there, up again in 1.5 s, with a weight shift.
fn bending(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, k: u32) -> f64 {
    let mut t = t0;
    for _ in 0..k {
        t += still(out, rng, t, 5.0, up_vector(0.0), 0.004, 0.3);
        t += tilt(out, rng, t, 1.5, 0.0, 70.0, 0.1);
        t += still(out, rng, t, 1.0, up_vector(70.0), 0.01, 1.0);
        t += tilt(out, rng, t, 1.5, 70.0, 0.0, 0.1);
    }
    t - t0
}

/// Lying on the back (body x up), breathing; rolling onto the side and back every 60 s.
fn lying(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64) -> f64 {
    for k in 0..count(d) {
        let u = k as f64 / RATE_HZ;
        let c = u % 60.0;
        let roll = if (30.0..32.0).contains(&c) {
            90.0 * (0.5 - 0.5 * (PI * (c - 30.0) / 2.0).cos())
        } else if (32.0..45.0).contains(&c) {
            90.0
        } else if (45.0..47.0).contains(&c) {
            90.0 * (0.5 + 0.5 * (PI * (c - 45.0) / 2.0).cos())
        } else {
            0.0
        };
        let r = roll.to_radians();
        let breath = 0.005 * (2.0 * PI * 0.25 * u).sin();
        push(out, rng, t0 + u, [r.cos() + breath, r.sin(), 0.0], [0.0; 3], 0.004, 0.4);
    }
    d
}

/// The sensor lying on its side on a table (body x up), turned by hand now and then.
fn table(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64) -> f64 {
    for k in 0..count(d) {
        let u = k as f64 / RATE_HZ;
        let c = u % 40.0;
        let yaw = turn_rate_dps(
            c - 20.0,
            2.0,
            if ((u / 40.0) as u64).is_multiple_of(2) {
                90.0
            } else {
                -90.0
            },
        );
        let handling = if (19.5..22.5).contains(&c) { 0.03 } else { 0.002 };
        push(out, rng, t0 + u, [1.0, 0.0, 0.0], [yaw, 0.0, 0.0], handling, 0.2);
    }
    d
}

/// The sensor in a bag carried by someone walking: lying at 75° in the bag, bounced at the
/// carrier's step frequency (0.12 g) and swinging at half of it (±20 °/s).
fn bag(out: &mut Vec<Sample>, rng: &mut ChaCha8Rng, t0: f64, d: f64) -> f64 {
    let tilt = 75f64.to_radians();
    for k in 0..count(d) {
        let u = k as f64 / RATE_HZ;
        let w = 2.0 * PI * 1.8 * u;
        let v = 0.12 * w.sin();
        let acc = [tilt.sin() * (1.0 + v), 0.05 * (0.5 * w).sin(), tilt.cos() * (1.0 + v)];
        let gyr = [5.0 * (0.5 * w).cos(), 20.0 * (0.5 * w).cos(), 5.0 * w.cos()];
        push(out, rng, t0 + u, acc, gyr, 0.01, 0.5);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_has_samples_in_order_and_gaits_have_truth() {
        let all = cases(3);
        assert_eq!(all.len(), GaitSpec::NAMES.len() + 3 + 9);
        for c in &all {
            assert!(!c.samples.is_empty(), "{}", c.name);
            assert!(c.samples.windows(2).all(|w| w[1].t_s > w[0].t_s), "{} times", c.name);
            match c.group {
                "gait" => {
                    assert!(
                        !c.truth.walking.is_empty() && c.truth.steps > 20,
                        "{}: {:?}",
                        c.name,
                        c.truth
                    );
                    assert!(c.truth.turns.len() >= 3, "{}", c.name);
                }
                _ => assert!(c.truth.walking.is_empty(), "{}", c.name),
            }
        }
        // The walk, the turn on the spot and the second walk are one bout.
        let healthy = &all[0];
        assert_eq!(healthy.truth.walking.len(), 1, "{:?}", healthy.truth.walking);
    }
}
