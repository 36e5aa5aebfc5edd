//! The walking detector on the path simulator's own walks (`sim` presets `walk` and
//! `paper-path`, the simulator's gait model and sensor errors): detected segments against the
//! simulator's ambulatory activities, and the counts with ambulation on against the true counts.

use rotometer_core::ambulation::AmbulationMode;
use rotometer_core::ambulation::evaluation::sample_wise;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::sim::{SimOptions, SimSource, preset};

fn run(name: &str, mode: AmbulationMode) -> (rotometer_core::AnalysisReport, rotometer_core::sim::GroundTruth) {
    let scenario = preset(name).expect("preset exists");
    let mut src = SimSource::new(&scenario, SimOptions::default()).unwrap();
    let config = AnalysisConfig {
        method: Some(Method::Imu),
        ambulation: mode,
        ..AnalysisConfig::default()
    };
    let report = analyze(&mut src, &config, &mut NoObserver).unwrap();
    (report, src.into_truth())
}

/// `max_count_diff`: largest |counted − true| per level and direction with ambulation on.
fn check(name: &str, min_recall: f64, min_precision: f64, max_count_diff: u64) {
    let (on, truth) = run(name, AmbulationMode::On);
    let det: Vec<(f64, f64)> = on.segments.iter().map(|s| (s.start_s, s.end_s)).collect();
    let reference: Vec<(f64, f64)> = truth
        .activities
        .iter()
        .filter(|a| a.ambulatory)
        .map(|a| (a.start_s, a.end_s))
        .collect();
    let s = sample_wise(&det, &reference);
    println!(
        "{name}: precision {:.3} recall {:.3} F1 {:.3}; {} segments",
        s.precision(),
        s.recall(),
        s.f1(),
        det.len()
    );
    for level in ["90", "180", "270", "360"] {
        let (c, t) = (on.counts[level], truth.counts[level]);
        println!("  {level}: counted {c:?}, true {t:?}");
        assert!(
            c.left.abs_diff(t.left) <= max_count_diff && c.right.abs_diff(t.right) <= max_count_diff,
            "{name} {level}: counted {c:?}, true {t:?}"
        );
    }
    assert!(s.recall() >= min_recall, "{name}: recall {:.3}", s.recall());
    assert!(s.precision() >= min_precision, "{name}: precision {:.3}", s.precision());
}

/// Measured: precision 0.996, recall 0.996; every count equal to the truth.
#[test]
fn walk_preset_is_walking() {
    check("walk", 0.98, 0.98, 0);
}

/// Measured: precision 0.975 (segments run through short stops at doors), recall 1.000; counts
/// equal to the truth except one extra right quarter turn (the IMU heading, not the gating:
/// the whole path is one segment).
#[test]
fn paper_path_is_walking() {
    check("paper-path", 0.99, 0.95, 1);
}
