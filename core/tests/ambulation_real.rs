//! Real data: walking segments on the shared Mobilise-D lower-back recordings against the
//! INDIP reference bouts, and walking found in the AX3 walk of 610 steps.
//!
//! The figures printed here are produced in full by
//! `cargo run --release -p rotometer-core --example ambulation_eval`; the bounds asserted are
//! the measured figures rounded down (docs/ambulation.md).

#[path = "support/mobilised.rs"]
mod mobilised;

use rotometer_core::ambulation::evaluation::{SampleScores, match_bouts, sample_wise};
use rotometer_core::ambulation::{AmbulationParams, detect_segments};

/// Pooled sample-wise F1 against INDIP over the three recordings (measured 0.827).
const MIN_POOLED_F1: f64 = 0.80;
/// Pooled sample-wise recall (measured 0.883) and precision (measured 0.777).
const MIN_POOLED_RECALL: f64 = 0.85;
const MIN_POOLED_PRECISION: f64 = 0.75;
/// Reference bouts matched one-to-one with IoU ≥ 0.5 (measured 7 of 8).
const MIN_MATCHED_BOUTS: usize = 7;

#[test]
fn segments_agree_with_the_indip_reference_bouts() {
    let mut pooled = SampleScores {
        tp_s: 0.0,
        fp_s: 0.0,
        fn_s: 0.0,
    };
    let mut matched = 0;
    let mut reference = 0;
    for name in mobilised::RECORDINGS {
        let rec = mobilised::load(name);
        let segs = detect_segments(&rec.samples, AmbulationParams::default()).unwrap();
        let det: Vec<(f64, f64)> = segs.iter().map(|s| (s.start_s, s.end_s)).collect();
        let s = sample_wise(&det, &rec.indip_bouts);
        let m = match_bouts(&det, &rec.indip_bouts, 0.5);
        println!(
            "{name}: P {:.3} R {:.3} F1 {:.3}, matched {}/{}",
            s.precision(),
            s.recall(),
            s.f1(),
            m.matched.len(),
            rec.indip_bouts.len()
        );
        // Every detected segment carries steps, at a plausible cadence.
        for seg in &segs {
            let cadence = seg.steps as f64 / seg.duration_s();
            assert!((0.6..=3.0).contains(&cadence), "{name}: {seg:?} cadence {cadence:.2}/s");
        }
        pooled = pooled.add(&s);
        matched += m.matched.len();
        reference += rec.indip_bouts.len();
    }
    println!(
        "pooled: P {:.3} R {:.3} F1 {:.3}, bouts matched {matched}/{reference}",
        pooled.precision(),
        pooled.recall(),
        pooled.f1()
    );
    assert!(pooled.f1() >= MIN_POOLED_F1, "F1 {:.3}", pooled.f1());
    assert!(pooled.recall() >= MIN_POOLED_RECALL, "recall {:.3}", pooled.recall());
    assert!(
        pooled.precision() >= MIN_POOLED_PRECISION,
        "precision {:.3}",
        pooled.precision()
    );
    assert!(matched >= MIN_MATCHED_BOUTS, "{matched} bouts matched");
}

/// The AX3 file (accelerometer only, placement unknown), read by the product's CWA reader and,
/// as a cross-check, from OpenMovement's converter output (same segments, steps within 3). The
/// walk is found (its two long blocks, ≈ 40–200 s and 395–562 s) and the steps detected are
/// within 5 % of the 610 taken (measured 623, 619 from the converter output: 607 in the two
/// blocks and 16 in two short bouts before them; docs/ambulation.md).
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
        // The reader places samples by the sector's fractional timestamp, the converter does not
        // (and prints ms): bins differ slightly, a step or two may fall either way.
        assert!(a.steps.abs_diff(b.steps) <= 3, "{a:?} vs {b:?}");
    }
    let walking_s: f64 = segs.iter().map(|s| s.duration_s()).sum();
    let steps: u64 = segs.iter().map(|s| s.steps).sum();
    println!("walking {walking_s:.1} s, {steps} steps detected (610 taken)");
    for s in &segs {
        println!("  {:7.2} – {:7.2} s  {:3} steps", s.start_s, s.end_s, s.steps);
    }
    // The two walking blocks are covered (measured 96 % and 100 %; a 9 s break at 136–145 s)...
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
