//! Gaits of the people turning-bias studies are about, for the walking detector: step by step,
//! in the body frame (body z up when upright, x forward, y left), with ground truth.
//!
//! The path simulator's subject ([`super::Subject`]) walks like a healthy adult. Here each
//! step has its own duration and height, so slow, shuffling, asymmetric, frozen and
//! walking-aid gaits can be written down directly. A step's vertical acceleration is one
//! period of `A (sin 2πu + ⅓ sin(4πu + ½))`, u ∈ [0, 1) within the step; forward `0.6 A cos
//! 2πu`; the lateral sway and the pelvic yaw and roll run at stride frequency (once per two
//! steps), the pitch at step frequency. A turn adds a raised-cosine rate about the vertical.
//!
//! The figures of [`GaitSpec::preset`] and where they come from:
//!
//! | gait | cadence | vertical step amplitude | trunk sway yaw / roll | other | source |
//! |---|---|---|---|---|---|
//! | healthy | 1.85 Hz | 0.22 g | ±5° / ±4° | CV 2 % | lower-back RMS ≈ 0.15–0.2 g at preferred speed (Moe-Nilssen & Helbostad 2004); pelvic rotation (Perry & Burnfield 2010) |
//! | elderly | 1.7 Hz | 0.12 g | ±4° / ±3° | CV 4 % | slower, smaller trunk accelerations with age (Menz et al. 2003) |
//! | slow, 0.4 m/s | 1.0 Hz | 0.05 g | ±3° / ±3° | CV 6 % | trunk acceleration falls steeply with speed; 60 steps/min at 0.4 m/s |
//! | shuffling (Parkinsonian) | 1.9 Hz | 0.045 g | ±1.5° / ±2° | 15° forward lean, CV 6 % | short steps, reduced and en-bloc trunk rotation |
//! | freezing episodes | shuffling | | | two 2.5 s freezes: 5 Hz trembling, no progression | freezing of gait (trembling in place, 3–8 Hz) |
//! | rollator | 1.5 Hz | 0.045 g | ±2.5° / ±2° | 25° forward lean, CV 5 % | the frame takes load: damped vertical acceleration |
//! | asymmetric (stroke, MS) | 0.65 / 1.0 s steps | 0.12 / 0.04 g | ±4° / ±4° | CV 8 % | paretic-side steps longer and weaker |
//! | severe MS (EDSS 6–7) | 0.8 Hz | 0.035 g | ±3° / ±3° | 10° lean, CV 12 % | 20 m in 76–123 s |
//!
//! These are model choices informed by the cited orders of magnitude, not fits to data.

use super::noise::normal as gauss;
use crate::sample::{Sample, Vec3};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// One gait, step by step.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitSpec {
    /// Mean duration of the two alternating steps, s (equal for a symmetric gait).
    pub step_s: [f64; 2],
    /// Vertical acceleration amplitude of the two alternating steps, g.
    pub amplitude_g: [f64; 2],
    /// Coefficient of variation of each step's duration and height.
    pub cv: f64,
    /// Pelvic yaw and roll sway amplitudes (±) at stride frequency, degrees.
    pub yaw_sway_deg: f64,
    pub roll_sway_deg: f64,
    /// Pelvic pitch sway (±) at step frequency, degrees.
    pub pitch_sway_deg: f64,
    /// Static forward lean of the trunk, degrees.
    pub lean_deg: f64,
    /// Step height factor during a turn (en-bloc turning: many small steps).
    pub turn_amplitude_factor: f64,
}

impl GaitSpec {
    /// The named gaits of the module table: `healthy`, `elderly`, `slow`, `shuffling`,
    /// `rollator`, `asymmetric`, `severe-ms`.
    pub fn preset(name: &str) -> Option<GaitSpec> {
        let sym = |cadence_hz: f64, a: f64| ([1.0 / cadence_hz; 2], [a; 2]);
        let g = |(step_s, amplitude_g): ([f64; 2], [f64; 2]), cv, yaw, roll, lean| GaitSpec {
            step_s,
            amplitude_g,
            cv,
            yaw_sway_deg: yaw,
            roll_sway_deg: roll,
            pitch_sway_deg: 1.5,
            lean_deg: lean,
            turn_amplitude_factor: 0.8,
        };
        Some(match name {
            "healthy" => g(sym(1.85, 0.22), 0.02, 5.0, 4.0, 0.0),
            "elderly" => g(sym(1.7, 0.12), 0.04, 4.0, 3.0, 5.0),
            "slow" => g(sym(1.0, 0.05), 0.06, 3.0, 3.0, 5.0),
            "shuffling" => GaitSpec {
                turn_amplitude_factor: 0.6,
                ..g(sym(1.9, 0.045), 0.06, 1.5, 2.0, 15.0)
            },
            "rollator" => g(sym(1.5, 0.045), 0.05, 2.5, 2.0, 25.0),
            "asymmetric" => g(([0.65, 1.0], [0.12, 0.04]), 0.08, 4.0, 4.0, 5.0),
            "severe-ms" => g(sym(0.8, 0.035), 0.12, 3.0, 3.0, 10.0),
            _ => return None,
        })
    }

    /// The names [`preset`](Self::preset) knows.
    pub const NAMES: [&'static str; 7] = [
        "healthy",
        "elderly",
        "slow",
        "shuffling",
        "rollator",
        "asymmetric",
        "severe-ms",
    ];
}

/// A turn within a walk: start offset from the walk's start, duration, signed angle (+ left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkTurn {
    pub at_s: f64,
    pub duration_s: f64,
    pub angle_deg: f64,
}

/// Raised-cosine rate of a turn of `angle` over `d` seconds, at `u` seconds into it, °/s.
pub(crate) fn turn_rate_dps(u: f64, d: f64, angle: f64) -> f64 {
    if !(0.0..=d).contains(&u) || d <= 0.0 {
        return 0.0;
    }
    angle / d * (1.0 - (2.0 * PI * u / d).cos())
}

/// The body's up direction (gravity's specific force) with the trunk leaning forward by
/// `lean_deg`: `[−sin λ, 0, cos λ]` (forward lean tips body z forward, so up leans back).
pub(crate) fn up_vector(lean_deg: f64) -> Vec3 {
    let l = lean_deg.to_radians();
    [-l.sin(), 0.0, l.cos()]
}

/// What a walk does: how long, its turns, and its `(offset, duration)` stretches of freezing
/// (trembling in place).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WalkPlan<'a> {
    pub duration_s: f64,
    pub turns: &'a [WalkTurn],
    pub freezes: &'a [(f64, f64)],
}

/// Generates a walk at `rate_hz` from `t0_s`, appending to `out`. Returns the steps taken.
pub(crate) fn walk(
    out: &mut Vec<Sample>,
    rng: &mut ChaCha8Rng,
    spec: &GaitSpec,
    t0_s: f64,
    rate_hz: f64,
    plan: &WalkPlan,
) -> u64 {
    let WalkPlan {
        duration_s,
        turns,
        freezes,
    } = *plan;
    let dt = 1.0 / rate_hz;
    let n = (duration_s * rate_hz).round() as usize;
    let up = up_vector(spec.lean_deg);
    let draw = |rng: &mut ChaCha8Rng, side: usize| {
        let d = spec.step_s[side] * (1.0 + spec.cv * gauss(rng)).clamp(0.6, 1.4);
        let a = spec.amplitude_g[side] * (1.0 + spec.cv * gauss(rng)).clamp(0.5, 1.5);
        (d, a)
    };
    let mut side = 0usize;
    let (mut step_d, mut step_a) = draw(rng, side);
    let mut u_step = 0.0f64; // time into the current step, s
    let mut stride_phase = 0.0f64; // radians, advances π per step
    let mut steps = 0u64;
    for k in 0..n {
        let u = k as f64 * dt;
        let frozen = freezes.iter().any(|&(o, d)| (o..o + d).contains(&u));
        let turn_rate: f64 = turns
            .iter()
            .map(|t| turn_rate_dps(u - t.at_s, t.duration_s, t.angle_deg))
            .sum();
        let turning = turns.iter().any(|t| (t.at_s..t.at_s + t.duration_s).contains(&u));
        let ramp = (u / 1.0).min((duration_s - u) / 1.0).clamp(0.0, 1.0); // gait initiation/termination
        let mut acc = [up[0], up[1], up[2]];
        let mut gyr = [0.0; 3];
        if frozen {
            // Trembling in place: 5 Hz, small, little trunk rotation; no steps.
            let w = 2.0 * PI * 5.0 * u;
            acc[2] += 0.04 * w.sin();
            acc[0] += 0.015 * (w + 1.0).sin();
            gyr[1] += 2.0 * (w + 0.5).sin();
        } else {
            let a = step_a * ramp * if turning { spec.turn_amplitude_factor } else { 1.0 };
            let x = u_step / step_d;
            let w = 2.0 * PI * x;
            acc[2] += a * (w.sin() + (2.0 * w + 0.5).sin() / 3.0);
            acc[0] += 0.6 * a * w.cos();
            acc[1] += -0.4 * a.max(0.03 * ramp) * stride_phase.sin();
            // Sway rates: d/dt of amplitude·sin(phase).
            let stride_w = PI / step_d; // rad/s of the stride phase during this step
            let sway = ramp * if turning { 0.7 } else { 1.0 };
            gyr[2] += sway * spec.yaw_sway_deg * stride_w * stride_phase.cos();
            gyr[0] += sway * spec.roll_sway_deg * stride_w * (-stride_phase.sin());
            gyr[1] += sway * spec.pitch_sway_deg * (2.0 * PI / step_d) * (w + 1.0).cos();
            u_step += dt;
            stride_phase += PI * dt / step_d;
            if u_step >= step_d {
                u_step -= step_d;
                steps += 1;
                side = 1 - side;
                (step_d, step_a) = draw(rng, side);
            }
        }
        // A turn about the earth vertical is seen along the body's up direction.
        for i in 0..3 {
            gyr[i] += turn_rate * up[i];
        }
        for v in &mut acc {
            *v += 0.01 * gauss(rng);
        }
        for v in &mut gyr {
            *v += 0.5 * gauss(rng);
        }
        out.push(Sample {
            t_s: t0_s + u,
            acc_g: acc,
            gyr_dps: gyr,
            mag_ut: None,
        });
    }
    steps
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn presets_exist_and_a_walk_takes_its_steps() {
        for name in GaitSpec::NAMES {
            assert!(GaitSpec::preset(name).is_some(), "{name}");
        }
        assert!(GaitSpec::preset("moonwalk").is_none());
        let spec = GaitSpec::preset("slow").unwrap();
        let mut out = Vec::new();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let plan = |duration_s, turns| WalkPlan {
            duration_s,
            turns,
            freezes: &[],
        };
        let steps = walk(&mut out, &mut rng, &spec, 0.0, 100.0, &plan(60.0, &[]));
        assert_eq!(out.len(), 6000);
        assert!((steps as f64 - 60.0).abs() <= 4.0, "{steps} steps at 1 Hz for 60 s");
        // A 90° left turn integrates to 90° about the vertical.
        let mut out = Vec::new();
        let turn = WalkTurn {
            at_s: 5.0,
            duration_s: 3.0,
            angle_deg: 90.0,
        };
        walk(&mut out, &mut rng, &spec, 0.0, 100.0, &plan(12.0, &[turn]));
        let up = up_vector(spec.lean_deg);
        let yaw: f64 = out
            .iter()
            .map(|s| (s.gyr_dps[0] * up[0] + s.gyr_dps[1] * up[1] + s.gyr_dps[2] * up[2]) * 0.01)
            .sum();
        assert!((yaw - 90.0).abs() < 3.0, "{yaw}");
    }
}
