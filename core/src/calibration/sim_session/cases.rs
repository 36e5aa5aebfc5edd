//! Named simulated sessions "as operators really make them" (issue 25): good sessions with each
//! habit that used to break detection, and broken sessions that must be refused with a given
//! reason. The tests (`calibration::tests_operators`) and the figures in docs/calibration.md
//! (`cargo run -p rotometer-core --release --example calibration_sessions`) use the same list.

use super::SessionConfig;
use super::operator::{Handling, Operator, Step, handled_protocol, protocol};
use crate::calibration::blocks::{Axis, Face, RotationDirection};
use crate::calibration::quality::ReasonCode;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What calibrating a case must give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expect {
    /// Passes, with the true errors recovered.
    Pass,
    /// Refused, with (at least) this fatal reason.
    Fail(ReasonCode),
}

/// One named session.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: &'static str,
    /// What the operator did, in a few words.
    pub what: &'static str,
    pub config: SessionConfig,
    pub expect: Expect,
}

/// The reported session (issue 25): ten whole turns each way about z, but right after the −z
/// block the operator stopped for only a second, then lifted the cube, turned it 59° further in
/// the same sense while tilting it by 10°, and set it down. The true gyroscope z scale error is
/// +0.97 %.
pub fn reported(seed: u64, rate_hz: f64) -> SessionConfig {
    let mut cfg = base(seed, rate_hz);
    cfg.errors.gyr_k[2][2] = 1.0097;
    cfg.steps = handled_protocol(
        10.0,
        |_| None,
        |k| (k == 1).then_some(Handling::after(1.0, -59.0, 10.0)),
    );
    cfg
}

fn base(seed: u64, rate_hz: f64) -> SessionConfig {
    SessionConfig {
        seed,
        rate_hz,
        ..SessionConfig::default()
    }
}

/// Random handling right before and after a block, as a careless operator does it: a stop of
/// 0.4–1.6 s on the table, a turn of 20–70° either way in the hand, a tilt of 3–25°.
fn random_handling(rng: &mut ChaCha8Rng) -> Handling {
    let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    Handling {
        pause_before_s: rng.random_range(0.4..1.6),
        yaw_deg: sign * rng.random_range(20.0..70.0),
        tilt_deg: rng.random_range(3.0..25.0),
        duration_s: rng.random_range(0.8..2.0),
        rest_after_s: Some(rng.random_range(0.4..1.6)),
        yaw_first: false,
        hand_accel_g: None,
    }
}

/// The protocol with random handling before and after every rotation block (the stop after the
/// handling before a block is short, so the block follows without a static rest; the handling
/// after a block ends in the usual rest).
fn handled_everywhere(seed: u64) -> Vec<Step> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4a4e_444c);
    let hs: Vec<(Handling, Handling)> = (0..6)
        .map(|_| {
            let before = random_handling(&mut rng);
            let mut after = random_handling(&mut rng);
            after.rest_after_s = None;
            (before, after)
        })
        .collect();
    handled_protocol(10.0, |k| Some(hs[k].0), |k| Some(hs[k].1))
}

/// Every case at one sample rate and seed.
pub fn cases(seed: u64, rate_hz: f64) -> Vec<Case> {
    let mut out = Vec::new();
    let mut add = |name, what, config, expect| {
        out.push(Case {
            name,
            what,
            config,
            expect,
        })
    };
    add(
        "good",
        "careful operator (the default simulator)",
        base(seed, rate_hz),
        Expect::Pass,
    );
    add(
        "reported",
        "issue 25: 1 s stop after −z, then lifted, turned 59° on, set down",
        reported(seed, rate_hz),
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.operator.regrip_s = (0.1, 1.2);
    c.operator.regrip_wobble_deg = 4.0;
    add(
        "regrips",
        "re-grips up to 1.2 s with the hand rocking the cube ±4°",
        c,
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.steps = handled_everywhere(seed);
    add(
        "handled",
        "lifted, turned 20–70° and set down at an angle before and after every block",
        c,
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.operator.stroke_peak_dps = (150.0, 600.0);
    c.operator.slow_stroke_share = 0.4;
    add(
        "speed",
        "40 % of strokes slow (40–90 °/s), the rest up to 600 °/s",
        c,
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.operator.pause_in_block_s = Some((2.5, 4.0));
    add(
        "pause",
        "a 2.5–4 s pause (hands off) inside every block",
        c,
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.operator = Operator::hurried();
    c.steps = handled_everywhere(seed);
    add(
        "hurried",
        "all of the above at once, sensor 3–4 cm off the turning point",
        c,
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.steps = handled_protocol(
        10.0,
        |_| None,
        |k| {
            (k == 1).then_some(Handling {
                yaw_first: true,
                hand_accel_g: Some(0.0),
                ..Handling::after(1.0, -45.0, 20.0)
            })
        },
    );
    add(
        "gentle_lift",
        "1 s stop after −z, then lifted so gently the accelerometer misses it, turned 45° level, tilted",
        c,
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.steps = handled_protocol(
        10.0,
        |_| None,
        |k| {
            (k == 1).then_some(Handling {
                yaw_first: true,
                hand_accel_g: Some(0.0),
                ..Handling::after(0.0, -45.0, 20.0)
            })
        },
    );
    add(
        "no_stop_lift",
        "as gentle_lift, but no stop at all before the lift: −z left out, z from +z alone",
        c,
        Expect::Pass,
    );
    let mut c = base(seed, rate_hz);
    c.operator.table_tilt_deg = 5.0;
    add(
        "tilted_table",
        "the whole session on a table tilted by 5°",
        c,
        Expect::Fail(ReasonCode::FaceResidual),
    );
    let mut c = base(seed, rate_hz);
    c.operator.uneven_face = Some((Face::new(Axis::Y, false), 6.0));
    add(
        "uneven_face",
        "the cube rocks 6° on one face (a bump under it)",
        c,
        Expect::Fail(ReasonCode::FaceResidual),
    );
    let mut c = base(seed, rate_hz);
    c.steps = protocol(10.0);
    c.steps.retain(|s| *s != Step::Place(Face::new(Axis::Y, false)));
    add(
        "missing_face",
        "the −y face left out",
        c,
        Expect::Fail(ReasonCode::MissingFace),
    );
    let mut c = base(seed, rate_hz);
    c.steps = protocol(10.0);
    if let Some(s) = c.steps.iter_mut().find(|s| {
        matches!(
            s,
            Step::Rotate {
                direction: RotationDirection::Negative,
                ..
            }
        )
    }) {
        *s = Step::Rotate {
            direction: RotationDirection::Negative,
            turns: 9.0,
        };
    }
    add(
        "nine_turns",
        "nine turns instead of ten in the −z block",
        c,
        Expect::Fail(ReasonCode::TurnCount),
    );
    let mut c = base(seed, rate_hz);
    c.steps = protocol(10.0);
    if let Some(s) = c.steps.iter_mut().find(|s| matches!(s, Step::Rotate { .. })) {
        *s = Step::Rotate {
            direction: RotationDirection::Positive,
            turns: 10.0 + 30.0 / 360.0,
        };
    }
    add(
        "off_the_line",
        "the +z block stopped 30° past the line (at rests on both sides)",
        c,
        Expect::Fail(ReasonCode::TurnResidual),
    );
    out
}
