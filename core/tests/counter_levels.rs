//! Counter levels other than the paper's four reach the report's counts (and so the laterality
//! statistics), and levels that were not configured are not reported.
//!
//! `count_levels` built the counts from the fixed 90/180/270/360 list, so the
//! turns of a configured 45° level were in `turns` but not in `counts`, and a 90°-only analysis
//! was shown zeros for three levels it never counted.

use rotometer_core::counter::{CounterParams, Direction, LevelParams};
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::sim::presets::walk;
use rotometer_core::sim::{MagneticParams, SensorErrors, SimOptions, SimSource};
use rotometer_core::stats::RecordingCounts;

fn analyse_walk(levels: Vec<LevelParams>) -> rotometer_core::report::AnalysisReport {
    let mut sc = walk();
    sc.sensor = SensorErrors::ideal();
    sc.magnetic = MagneticParams::undisturbed();
    let config = AnalysisConfig {
        counter: CounterParams { levels },
        ..AnalysisConfig::default()
    };
    let mut src = SimSource::new(&sc, SimOptions::default()).unwrap();
    analyze(&mut src, &config, &mut NoObserver).unwrap()
}

#[test]
fn configured_levels_are_the_counted_levels() {
    let report = analyse_walk(vec![
        LevelParams {
            level_deg: 45,
            threshold_deg: 40.0,
            hysteresis_deg: 10.0,
        },
        LevelParams {
            level_deg: 90,
            threshold_deg: 80.0,
            hysteresis_deg: 20.0,
        },
    ]);
    let keys: Vec<&str> = report.counts.keys().map(String::as_str).collect();
    assert_eq!(keys, ["45", "90"], "only the configured levels are reported");
    for (level, key) in [(45, "45"), (90, "90")] {
        let n = |d| {
            report
                .turns
                .iter()
                .filter(|t| t.level_deg == level && t.direction == d)
                .count() as u64
        };
        let c = &report.counts[key];
        assert_eq!(
            (c.left, c.right),
            (n(Direction::Left), n(Direction::Right)),
            "level {level}"
        );
    }
    let c45 = &report.counts["45"];
    let c90 = &report.counts["90"];
    assert!(c45.left + c45.right > 0, "the walk has turns: {c45:?}");
    // Every 90° turn passes 40° at least once, so the 45° counter counts at least as many.
    assert!(c45.left + c45.right >= c90.left + c90.right, "{c45:?} vs {c90:?}");
    // The statistics read the counts: the 45° level reaches them.
    let rc = RecordingCounts::from_report("walk", &report).unwrap();
    assert_eq!(rc.levels[&45].left + rc.levels[&45].right, c45.left + c45.right);
}

#[test]
fn a_level_without_events_is_reported_with_zero_counts() {
    let report = analyse_walk(vec![LevelParams {
        level_deg: 720,
        threshold_deg: 710.0,
        hysteresis_deg: 160.0,
    }]);
    let keys: Vec<&str> = report.counts.keys().map(String::as_str).collect();
    assert_eq!(keys, ["720"]);
    assert_eq!((report.counts["720"].left, report.counts["720"].right), (0, 0));
    assert_eq!(report.counts["720"].laterality_index, None);
}
