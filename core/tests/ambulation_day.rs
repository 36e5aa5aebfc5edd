//! A synthetic day (tests/support/day.rs): turns in the car and of the sensor on the table are
//! excluded, walking turns (and a turn on the spot between two walks) are kept, segment
//! boundaries are within a stated tolerance, and the streaming gate is exact and bounded.

#[path = "support/day.rs"]
mod day;

use rotometer_core::ambulation::{Ambulation, AmbulationMode, AmbulationParams, detect_segments};
use rotometer_core::counter::Direction;
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::recording::RecordingMeta;
use rotometer_core::source::VecSource;

/// Segment starts/ends within this of the first/last step of each walk, s.
const BOUNDARY_TOLERANCE_S: f64 = 1.0;
const RATE_HZ: f64 = 50.0;

fn report(mode: AmbulationMode) -> (rotometer_core::AnalysisReport, day::Truth) {
    let (samples, truth) = day::day(RATE_HZ, 7);
    let meta = RecordingMeta {
        source: "synthetic-day".into(),
        has_gyroscope: true,
        ..RecordingMeta::default()
    };
    let mut src = VecSource::new(meta, samples);
    let config = AnalysisConfig {
        method: Some(rotometer_core::orientation::Method::Imu),
        ambulation: mode,
        ..AnalysisConfig::default()
    };
    (analyze(&mut src, &config, &mut NoObserver).unwrap(), truth)
}

/// The walks as the detector must see them: the first walk, the turn on the spot and the
/// second walk form one segment (pause 2 s < merge gap 3 s).
fn expected_segments(truth: &day::Truth) -> Vec<(f64, f64)> {
    let w = &truth.walking;
    vec![(w[0].0, w[1].1), w[2], w[3]]
}

#[test]
fn segments_match_the_walks_within_tolerance() {
    let (samples, truth) = day::day(RATE_HZ, 7);
    let segs = detect_segments(&samples, AmbulationParams::default()).unwrap();
    let want = expected_segments(&truth);
    assert_eq!(segs.len(), want.len(), "{segs:?}");
    for (s, (a, b)) in segs.iter().zip(&want) {
        assert!((s.start_s - a).abs() <= BOUNDARY_TOLERANCE_S, "start {s:?} vs {a}");
        assert!((s.end_s - b).abs() <= BOUNDARY_TOLERANCE_S, "end {s:?} vs {b}");
    }
    let steps: u64 = segs.iter().map(|s| s.steps).sum();
    let err = (steps as f64 - truth.steps as f64).abs() / truth.steps as f64;
    assert!(err <= 0.03, "{steps} steps detected, {} taken", truth.steps);
}

#[test]
fn only_walking_turns_are_counted() {
    let (on, truth) = report(AmbulationMode::On);
    let amb = on.ambulation.as_ref().expect("ambulation summary present");
    let walking: f64 = expected_segments(&truth).iter().map(|(a, b)| b - a).sum();
    assert!(
        (amb.walking_s - walking).abs() <= 3.0,
        "walking {} s vs {walking} s",
        amb.walking_s
    );
    assert!(
        amb.walking_too_short,
        "5 min of walking is below the 15 min laterality minimum"
    );
    assert_eq!(on.segments.len(), 3);
    assert!(on.segments.iter().all(|s| s.steps.unwrap_or(0) > 50));
    // Non-wear: the final 32 motionless minutes, and nothing else.
    assert_eq!(amb.nonwear.len(), 1, "{:?}", amb.nonwear);
    let nw = amb.nonwear[0];
    assert!((nw.start_s - truth.nonwear.0).abs() <= 61.0 && (nw.end_s - truth.nonwear.1).abs() <= 61.0);
    let total = on.input.duration_s;
    assert!((amb.wear_s - (total - (truth.nonwear.1 - truth.nonwear.0))).abs() <= 62.0);

    // No counted turn overlaps the car ride or the table.
    for t in &on.turns {
        for &(a, b, _) in &truth.other_turns {
            assert!(
                t.end_s < a || t.start_s > b,
                "{t:?} counted during a non-walking turn {a}–{b}"
            );
        }
    }
    // Every walking turn is counted: k × 90° gives k quarter turns in its direction.
    let quarter = |d: Direction| {
        on.turns
            .iter()
            .filter(|t| t.level_deg == 90 && t.direction == d)
            .count()
    };
    let want_left: usize = truth
        .walking_turns
        .iter()
        .filter(|t| t.2 > 0.0)
        .map(|t| (t.2 / 90.0) as usize)
        .sum();
    let want_right: usize = truth
        .walking_turns
        .iter()
        .filter(|t| t.2 < 0.0)
        .map(|t| (-t.2 / 90.0) as usize)
        .sum();
    assert_eq!(quarter(Direction::Left), want_left, "{:#?}", on.turns);
    assert_eq!(quarter(Direction::Right), want_right, "{:#?}", on.turns);
    // The turn on the spot between the first two walks is among them.
    let spot = truth.walking_turns.iter().find(|t| t.1 - t.0 == 2.0).unwrap();
    assert!(
        on.turns
            .iter()
            .any(|t| t.level_deg == 180 && t.end_s >= spot.0 && t.end_s <= spot.1 + 0.5),
        "turn on the spot not counted"
    );
    let rate = amb.counts_per_walking_hour["90"].unwrap();
    assert!((rate.left_per_h - want_left as f64 / (amb.walking_s / 3600.0)).abs() < 1e-9);

    // With ambulation off, the vehicle and table turns are counted as well.
    let (off, _) = report(AmbulationMode::Off);
    assert!(off.ambulation.is_none());
    let off_q = off.counts["90"];
    let other_left: usize = truth
        .other_turns
        .iter()
        .filter(|t| t.2 > 0.0)
        .map(|t| (t.2 / 90.0) as usize)
        .sum();
    assert!(
        off_q.left as usize >= want_left + other_left - 1,
        "off counts {off_q:?}, walking {want_left}, others {other_left}"
    );
}

#[test]
fn the_gate_releases_every_sample_once_in_order_with_exact_flags_and_bounded_delay() {
    let (samples, _) = day::day(RATE_HZ, 11);
    let mut amb = Ambulation::new(AmbulationParams::default()).unwrap();
    let max_delay = amb.detector().max_delay_s();
    let mut released = Vec::with_capacity(samples.len());
    let mut worst_span: f64 = 0.0;
    for s in &samples {
        amb.push(s.t_s, s.acc_g, s.gyr_dps, -s.t_s);
        while let Some(g) = amb.pop() {
            released.push(g);
        }
        worst_span = worst_span.max(amb.gate().pending_span_s());
    }
    amb.finish();
    while let Some(g) = amb.pop() {
        released.push(g);
    }
    println!("largest pending span {worst_span:.2} s (bound {max_delay:.2} s)");
    assert!(worst_span <= max_delay, "{worst_span} > {max_delay}");
    assert_eq!(released.len(), samples.len());
    for (g, s) in released.iter().zip(&samples) {
        assert_eq!(g.t_s, s.t_s);
        assert_eq!(g.heading_deg, -s.t_s);
    }
    // Flags agree with the final segment list.
    let segs = amb.segments().to_vec();
    assert!(!segs.is_empty());
    let mut starts = 0;
    for g in &released {
        let inside = segs.iter().any(|s| g.t_s >= s.start_s && g.t_s <= s.end_s);
        assert_eq!(g.inside, inside, "sample at {} s", g.t_s);
        if g.segment_start {
            starts += 1;
            let s = segs.iter().find(|s| g.t_s >= s.start_s && g.t_s <= s.end_s).unwrap();
            assert!(g.t_s - s.start_s < 1.0 / RATE_HZ + 1e-9, "start flag late at {}", g.t_s);
        }
    }
    assert_eq!(starts, segs.len());
}
