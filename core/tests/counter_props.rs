//! Property tests of the eight turn counters (ALGORITHM.md §5, issue 2): mirror symmetry, a
//! full turn at any speed yields 4/2/1/1 events, sway below the hysteresis yields none,
//! events come in time order, and `reset` forgets turns in progress.

use proptest::prelude::*;
use rotometer_core::counter::{CounterParams, Direction, TurnCounters, TurnEvent, count_turns};

/// Sample times with jitter: strictly increasing, 5–30 ms apart.
fn times(n: usize, jitter: &[f64]) -> Vec<f64> {
    let mut t = 0.0;
    (0..n)
        .map(|i| {
            t += 0.005 + 0.025 * jitter[i % jitter.len()];
            t
        })
        .collect()
}

/// A random heading walk: steps of up to ±`max_step`°, biased so long turns happen.
fn walk(steps: &[f64], bias: f64, start: f64) -> Vec<f64> {
    let mut h = start;
    steps
        .iter()
        .map(|s| {
            h += s + bias;
            h
        })
        .collect()
}

fn mirrored(e: &TurnEvent) -> TurnEvent {
    TurnEvent {
        direction: e.direction.opposite(),
        angle_deg: -e.angle_deg,
        ..*e
    }
}

fn sort_key(e: &TurnEvent) -> (u64, u32, Direction) {
    (e.end_s.to_bits(), e.level_deg, e.direction)
}

fn counts(events: &[TurnEvent], d: Direction) -> [usize; 4] {
    let mut c = [0; 4];
    for e in events.iter().filter(|e| e.direction == d) {
        c[(e.level_deg / 90 - 1) as usize] += 1;
    }
    c
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Negating the heading swaps left and right exactly: same events, same times, angles
    /// negated.
    #[test]
    fn mirror_symmetry(
        steps in prop::collection::vec(-15.0f64..15.0, 1..1500),
        bias in -3.0f64..3.0,
        start in -1000.0f64..1000.0,
        jitter in prop::collection::vec(0.0f64..1.0, 1..50),
    ) {
        let h = walk(&steps, bias, start);
        let t = times(h.len(), &jitter);
        let neg: Vec<f64> = h.iter().map(|x| -x).collect();
        let p = CounterParams::default();
        let mut a: Vec<TurnEvent> = count_turns(&t, &h, &p).iter().map(mirrored).collect();
        let mut b = count_turns(&t, &neg, &p);
        a.sort_by_key(sort_key);
        b.sort_by_key(sort_key);
        prop_assert_eq!(a, b);
    }

    /// A full left (or right) turn at any speed up to 10° per sample — 500°/s at 50 Hz —
    /// with any speed profile, counts exactly 4 × 90°, 2 × 180°, 1 × 270°, 1 × 360° in the
    /// turn's direction and nothing in the other. (Faster is impossible in general: each
    /// event restarts its counter where the threshold was crossed, so four overshoots of
    /// 10° would leave the fourth 90° event short.)
    #[test]
    fn full_turn_at_any_speed_counts_4_2_1_1(
        speeds in prop::collection::vec(0.05f64..1.0, 1..200),
        samples in prop_oneof![37usize..120, 120usize..3000],
        start in -720.0f64..720.0,
        left in any::<bool>(),
        lead_in in 0usize..50,
    ) {
        // The turn takes `samples` steps with the (cycled) speed profile, scaled so that it
        // ends at exactly 360°.
        let profile: Vec<f64> = speeds.iter().cycle().take(samples).copied().collect();
        let total: f64 = profile.iter().sum();
        let mut cum = 0.0;
        let mut rel: Vec<f64> = profile.iter().map(|s| { cum += s; cum / total }).collect();
        *rel.last_mut().unwrap() = 1.0;
        let max_step = profile.iter().fold(0.0f64, |m, s| m.max(*s)) / total * 360.0;
        prop_assume!(max_step <= 9.99);
        let d = if left { 1.0 } else { -1.0 };
        let mut h: Vec<f64> = std::iter::repeat_n(start, lead_in + 1).collect();
        h.extend(rel.iter().map(|r| start + d * 360.0 * r));
        let t: Vec<f64> = (0..h.len()).map(|i| i as f64 * 0.02).collect();
        let ev = count_turns(&t, &h, &CounterParams::default());
        let (dir, other) = if left { (Direction::Left, Direction::Right) } else { (Direction::Right, Direction::Left) };
        prop_assert_eq!(counts(&ev, dir), [4, 2, 1, 1]);
        prop_assert_eq!(counts(&ev, other), [0, 0, 0, 0]);
    }

    /// Sway whose peak-to-peak amplitude stays below the smallest hysteresis (20°), around a
    /// constant heading, counts nothing — however long and however jagged.
    #[test]
    fn sway_below_the_hysteresis_counts_nothing(
        sway in prop::collection::vec(-9.99f64..9.99, 1..3000),
        centre in -5000.0f64..5000.0,
    ) {
        let h: Vec<f64> = sway.iter().map(|s| centre + s).collect();
        let t: Vec<f64> = (0..h.len()).map(|i| i as f64 * 0.02).collect();
        prop_assert!(count_turns(&t, &h, &CounterParams::default()).is_empty());
    }

    /// Events come in time order; each one starts no later than it ends; per counter they do
    /// not overlap (the next starts no earlier than the previous ended).
    #[test]
    fn events_are_in_time_order(
        steps in prop::collection::vec(-20.0f64..20.0, 1..2000),
        bias in -4.0f64..4.0,
        jitter in prop::collection::vec(0.0f64..1.0, 1..50),
    ) {
        let h = walk(&steps, bias, 0.0);
        let t = times(h.len(), &jitter);
        let ev = count_turns(&t, &h, &CounterParams::default());
        for w in ev.windows(2) {
            prop_assert!(w[0].end_s <= w[1].end_s, "{:?} then {:?}", w[0], w[1]);
        }
        for e in &ev {
            prop_assert!(e.start_s <= e.end_s);
            prop_assert!(e.direction.sign() * e.angle_deg >= e.level_deg as f64 - 10.0);
        }
        for level in [90, 180, 270, 360] {
            for d in [Direction::Left, Direction::Right] {
                let mine: Vec<_> = ev.iter().filter(|e| e.level_deg == level && e.direction == d).collect();
                for w in mine.windows(2) {
                    prop_assert!(w[0].end_s <= w[1].start_s);
                }
            }
        }
    }

    /// After `reset`, the counters behave exactly like fresh ones: whatever was in progress
    /// before is forgotten.
    #[test]
    fn reset_forgets_turns_in_progress(
        steps in prop::collection::vec(-15.0f64..15.0, 2..1500),
        bias in -3.0f64..3.0,
        split_frac in 0.0f64..1.0,
    ) {
        let h = walk(&steps, bias, 0.0);
        let t: Vec<f64> = (0..h.len()).map(|i| i as f64 * 0.02).collect();
        let split = ((h.len() as f64 * split_frac) as usize).min(h.len() - 1);
        let p = CounterParams::default();
        let mut c = TurnCounters::new(&p);
        let mut before = Vec::new();
        for i in 0..split {
            c.push(t[i], h[i], &mut before);
        }
        prop_assert_eq!(&before, &count_turns(&t[..split], &h[..split], &p));
        c.reset();
        let mut after = Vec::new();
        for i in split..h.len() {
            c.push(t[i], h[i], &mut after);
        }
        prop_assert_eq!(after, count_turns(&t[split..], &h[split..], &p));
    }
}

/// ALGORITHM.md §5 transcribed literally, one counter at a time: the oracle for the
/// optimised bank implementation.
fn reference(t_s: &[f64], h: &[f64], params: &CounterParams) -> Vec<TurnEvent> {
    struct C {
        d: f64,
        t: f64,
        hy: f64,
        level: u32,
        dir: Direction,
        o: f64,
        ot: f64,
        p: f64,
    }
    let mut cs: Vec<C> = params
        .levels
        .iter()
        .flat_map(|l| {
            [Direction::Left, Direction::Right].map(|dir| C {
                d: dir.sign(),
                t: l.threshold_deg,
                hy: l.hysteresis_deg,
                level: l.level_deg,
                dir,
                o: h[0],
                ot: t_s[0],
                p: 0.0,
            })
        })
        .collect();
    let mut out = Vec::new();
    for (&t, &theta) in t_s.iter().zip(h).skip(1) {
        for c in &mut cs {
            let a = c.d * (theta - c.o);
            if a < 0.0 {
                c.o = theta;
                c.ot = t;
                c.p = 0.0;
            }
            c.p = c.p.max(a);
            if a >= c.t {
                out.push(TurnEvent {
                    level_deg: c.level,
                    direction: c.dir,
                    start_s: c.ot,
                    end_s: t,
                    angle_deg: theta - c.o,
                });
                c.o = theta;
                c.ot = t;
                c.p = 0.0;
            } else if c.p - a >= c.hy {
                c.o = theta;
                c.ot = t;
                c.p = 0.0;
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The optimised counters equal the literal transcription of the rule, for any number of
    /// levels (several banks) and any thresholds and hystereses.
    #[test]
    fn matches_the_literal_rule(
        steps in prop::collection::vec(-25.0f64..25.0, 2..1500),
        bias in -4.0f64..4.0,
        levels in prop::collection::vec((1u32..720, 1.0f64..700.0, 0.5f64..200.0), 1..7),
    ) {
        let params = CounterParams {
            levels: levels
                .iter()
                .enumerate()
                .map(|(i, &(l, t, hy))| rotometer_core::counter::LevelParams {
                    level_deg: l * 10 + i as u32,
                    threshold_deg: t,
                    hysteresis_deg: hy,
                })
                .collect(),
        };
        let h = walk(&steps, bias, 0.0);
        let t: Vec<f64> = (0..h.len()).map(|i| i as f64 * 0.02).collect();
        prop_assert_eq!(count_turns(&t, &h, &params), reference(&t, &h, &params));
    }
}
