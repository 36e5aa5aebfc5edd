//! Real data: walking segments of the whole pipeline (IMU, ambulation on) on the shared
//! Mobilise-D lower-back recordings against the INDIP and Stereophoto references, the
//! reference turns the counters find inside them, and walking found in the AX3 walk of 610
//! steps.
//!
//! The figures are produced in full by
//! `cargo run --release -p rotometer-core --example walking_eval`; the bounds asserted are the
//! measured figures rounded down (docs/ambulation.md, where the figures before the adaptive
//! detector are given too).

#[path = "support/corpus.rs"]
mod corpus;
#[path = "support/mobilised.rs"]
mod mobilised;

use rotometer_core::ambulation::evaluation::report::{EvaluationOptions, evaluate_report};
use rotometer_core::ambulation::evaluation::{SampleScores, TurnScores};
use rotometer_core::ambulation::{AmbulationParams, detect_segments};

fn scores(group: &str, standard: &str) -> (SampleScores, TurnScores) {
    let config = corpus::config(&AmbulationParams::default());
    let mut pooled = SampleScores {
        tp_s: 0.0,
        fp_s: 0.0,
        fn_s: 0.0,
    };
    let mut turns = TurnScores::default();
    for a in corpus::ANNOTATED.iter().filter(|a| a.group == group) {
        let reference = corpus::reference(a, Some(standard));
        if reference.walking_bouts.is_empty() {
            continue; // the standard did not cover this walking trial (HA_002 Test 5)
        }
        let report = corpus::analyse(a.file, a.mapping, &config);
        let e = evaluate_report(&report, &reference, EvaluationOptions::default());
        println!(
            "{} vs {standard}: P {:.3} R {:.3} F1 {:.3}; turns {:?}",
            a.name, e.sample_wise.precision, e.sample_wise.recall, e.sample_wise.f1, e.turns
        );
        // Every detected segment carries steps, at a plausible cadence.
        for seg in &report.segments {
            let cadence = seg.steps.unwrap_or(0) as f64 / (seg.end_s - seg.start_s);
            assert!(
                (0.5..=3.0).contains(&cadence),
                "{}: {seg:?} cadence {cadence:.2}/s",
                a.name
            );
        }
        pooled = pooled.add(&SampleScores {
            tp_s: e.sample_wise.tp_s,
            fp_s: e.sample_wise.fp_s,
            fn_s: e.sample_wise.fn_s,
        });
        turns = turns.add(&e.turns.unwrap_or_default());
    }
    println!(
        "{group} pooled vs {standard}: P {:.3} R {:.3} F1 {:.3}",
        pooled.precision(),
        pooled.recall(),
        pooled.f1()
    );
    (pooled, turns)
}

/// HA_001 (three recordings) against INDIP. Measured: recall 0.908 (0.883 before), precision
/// 0.656, F1 0.762 (0.827 before). The segments are longer than INDIP's bouts by design: a walk
/// that sets off with a turn starts at the turn, short walks of 5–6 clear steps that INDIP leaves
/// out are walking, and in Test 5 the subject walks on past the reference's coverage
/// (docs/ambulation.md).
#[test]
fn ha001_walking_is_found() {
    let (s, _) = scores("HA_001", "INDIP");
    assert!(s.recall() >= 0.90, "recall {:.3}", s.recall());
    assert!(s.precision() >= 0.65, "precision {:.3}", s.precision());
    assert!(s.f1() >= 0.75, "F1 {:.3}", s.f1());
    let (s, turns) = scores("HA_001", "Stereophoto");
    assert!(s.recall() >= 0.99, "recall vs Stereophoto {:.3}", s.recall());
    // Every Stereophoto turn of at least 80° gets a quarter turn of its direction with
    // ambulation on (measured 6 of 6; 4 of 6 before: the segment started after the turn).
    assert_eq!((turns.found, turns.reference), (6, 6), "{turns:?}");
}

/// HA_002, the subject the detector was not developed on (slalom-like walking with weak steps
/// of one leg and many turns). Measured against INDIP: recall 1.000 (0.460 before), F1 0.729
/// (0.530 before); the −185° Stereophoto turn is found.
#[test]
fn ha002_walking_is_found() {
    let (s, _) = scores("HA_002", "INDIP");
    assert!(s.recall() >= 0.99, "recall {:.3}", s.recall());
    assert!(s.f1() >= 0.72, "F1 {:.3}", s.f1());
    let (_, turns) = scores("HA_002", "Stereophoto");
    assert_eq!((turns.found, turns.reference), (1, 1), "{turns:?}");
}

/// The same recording as canonical CSV, as AX6 `.cwa` and as `cwa-convert`'s CSV of that file
/// (values rounded to 10⁻⁶, times to whole milliseconds): the same segments and the same counts.
#[test]
fn the_cwa_and_its_conversions_give_the_same_walking_and_counts() {
    let config = corpus::config(&AmbulationParams::default());
    let files = corpus::ANNOTATED
        .iter()
        .filter(|a| a.name.starts_with("HA_001_Test11"))
        .map(|a| (a.name, corpus::analyse(a.file, a.mapping, &config)))
        .collect::<Vec<_>>();
    assert_eq!(files.len(), 3);
    let (name0, r0) = &files[0];
    for (name, r) in &files[1..] {
        assert_eq!(r.counts, r0.counts, "{name} vs {name0}");
        assert_eq!(
            r.segments.len(),
            r0.segments.len(),
            "{name}: {:?}\nvs {:?}",
            r.segments,
            r0.segments
        );
        for (a, b) in r.segments.iter().zip(&r0.segments) {
            assert!(
                (a.start_s - b.start_s).abs() < 0.05 && (a.end_s - b.end_s).abs() < 0.05,
                "{name}: {a:?} vs {b:?}"
            );
        }
    }
}

/// The AX3 file (accelerometer only, placement unknown: strong steps only), read by the
/// product's CWA reader and, as a cross-check, from OpenMovement's converter output (same
/// segments, steps within 3). The walk is found (its two long blocks, ≈ 40–200 s and
/// 395–562 s) and the steps detected are within 5 % of the 610 taken (measured 618: the
/// blocks and a short bout of moving about before them; docs/ambulation.md).
#[test]
fn the_610_step_ax3_walk_is_found() {
    let (samples, _m) = mobilised::load_610_steps_cwa();
    let segs = detect_segments(&samples, AmbulationParams::default()).unwrap();
    let (conv, _) = mobilised::load_610_steps_convert_csv();
    let conv_segs = detect_segments(&conv, AmbulationParams::default()).unwrap();
    assert_eq!(segs.len(), conv_segs.len(), "{segs:?}\nvs converter {conv_segs:?}");
    for (a, b) in segs.iter().zip(&conv_segs) {
        assert!(
            (a.start_s - b.start_s).abs() < 0.05 && (a.end_s - b.end_s).abs() < 0.05,
            "{a:?} vs {b:?}"
        );
        assert!(a.steps.abs_diff(b.steps) <= 3, "{a:?} vs {b:?}");
    }
    let walking_s: f64 = segs.iter().map(|s| s.duration_s()).sum();
    let steps: u64 = segs.iter().map(|s| s.steps).sum();
    println!("walking {walking_s:.1} s, {steps} steps detected (610 taken)");
    for s in &segs {
        println!("  {:7.2} – {:7.2} s  {:3} steps", s.start_s, s.end_s, s.steps);
    }
    // The two walking blocks are covered (measured 93 % — a 9 s break at 136–145 s — and 96 %)...
    let covered = |a: f64, b: f64| -> f64 { segs.iter().map(|s| (s.end_s.min(b) - s.start_s.max(a)).max(0.0)).sum() };
    assert!(
        covered(40.0, 200.0) >= 0.9 * 160.0,
        "first block {:.1} s",
        covered(40.0, 200.0)
    );
    assert!(
        covered(395.0, 560.0) >= 0.95 * 165.0,
        "second block {:.1} s",
        covered(395.0, 560.0)
    );
    // ...and the motionless minutes between them are not walking.
    assert!(covered(210.0, 385.0) < 1.0, "rest between the blocks taken for walking");
    assert!((steps as f64 - 610.0).abs() <= 0.05 * 610.0, "{steps} steps");
}
