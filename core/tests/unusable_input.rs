//! Recordings and parameters no analysis can use are refused with the reason, not analysed
//! into a misleading result (or an unbounded one): found by an adversarial review.

use rotometer_core::pipeline::{AnalysisConfig, AnalysisError, NoObserver, Observer, analyze};
use rotometer_core::recording::RecordingMeta;
use rotometer_core::sample::Sample;
use rotometer_core::source::VecSource;

/// `n` samples at `rate_hz` of a sensor upright and walking in place (gait bounce, some sway).
fn walking(n: usize, rate_hz: f64, time_of: impl Fn(usize) -> f64) -> Vec<Sample> {
    (0..n)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let bounce = 0.2 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
            Sample {
                t_s: time_of(i),
                acc_g: [1.0 + bounce, 0.05, 0.02],
                gyr_dps: [20.0 * (std::f64::consts::PI * t).sin(), 15.0 * (2.0 * t).cos(), 3.0],
                mag_ut: None,
            }
        })
        .collect()
}

fn run(samples: Vec<Sample>, config: &AnalysisConfig) -> Result<rotometer_core::AnalysisReport, AnalysisError> {
    let meta = RecordingMeta {
        source: "r.csv".into(),
        has_gyroscope: true,
        ..RecordingMeta::default()
    };
    analyze(&mut VecSource::new(meta, samples), config, &mut NoObserver)
}

fn unusable_reason(r: Result<rotometer_core::AnalysisReport, AnalysisError>) -> String {
    match r {
        Err(AnalysisError::Unusable { file, reason }) => {
            assert_eq!(file, "r.csv");
            reason
        }
        other => panic!("expected an unusable recording, got {other:?}"),
    }
}

/// A corrupt timestamp 10¹² s ahead: the heading series (which covers gaps at 5 Hz) would
/// have needed 40 TB; the recording is refused with the jump instead.
#[test]
fn a_time_jump_beyond_the_longest_recording_is_refused() {
    let samples = walking(20_000, 100.0, |i| {
        let t = i as f64 / 100.0;
        if i >= 7_000 { t + 1e12 } else { t }
    });
    let reason = unusable_reason(run(samples, &AnalysisConfig::default()));
    assert!(reason.contains("from 69.99 s to 1.000e12 s"), "{reason}");
    assert!(reason.contains("31 days"), "{reason}");

    // A gap of three days stays a gap (a logger taken off over a weekend).
    let samples = walking(20_000, 100.0, |i| {
        let t = i as f64 / 100.0;
        if i >= 7_000 { t + 3.0 * 86_400.0 } else { t }
    });
    let report = run(samples, &AnalysisConfig::default()).unwrap();
    assert_eq!(report.input.gaps.len(), 1);
}

/// The observer sees no sample after the jump: nothing past it was processed.
#[test]
fn nothing_after_the_jump_is_processed() {
    #[derive(Default)]
    struct Last(f64);
    impl Observer for Last {
        fn heading(&mut self, t_s: f64, _: f64) {
            self.0 = t_s;
        }
    }
    let samples = walking(40_000, 100.0, |i| {
        let t = i as f64 / 100.0;
        if i >= 35_000 { t + 1e9 } else { t }
    });
    let meta = RecordingMeta {
        source: "r.csv".into(),
        has_gyroscope: true,
        ..RecordingMeta::default()
    };
    let mut last = Last::default();
    let r = analyze(
        &mut VecSource::new(meta, samples),
        &AnalysisConfig::default(),
        &mut last,
    );
    assert!(matches!(r, Err(AnalysisError::Unusable { .. })));
    assert!(last.0 < 350.0, "last heading at {} s", last.0);
}

/// Milliseconds or a sample index labelled `t_s`: every interval is a "gap"; and a time column
/// in hours: microsecond steps. Both are refused, naming the time column.
#[test]
fn time_columns_not_in_seconds_are_refused() {
    let ms = unusable_reason(run(
        walking(5_000, 100.0, |i| i as f64 * 10.0),
        &AnalysisConfig::default(),
    ));
    assert!(ms.contains("milliseconds or a sample index"), "{ms}");
    let index = unusable_reason(run(walking(5_000, 100.0, |i| i as f64), &AnalysisConfig::default()));
    assert!(
        index.contains("sample intervals are longer than the 0.1 s gap limit"),
        "{index}"
    );
    let hours = unusable_reason(run(
        walking(5_000, 100.0, |i| i as f64 / 100.0 / 3600.0),
        &AnalysisConfig::default(),
    ));
    assert!(hours.contains("faster than any logger"), "{hours}");
    // The same samples in seconds are fine.
    assert!(run(walking(5_000, 100.0, |i| i as f64 / 100.0), &AnalysisConfig::default()).is_ok());
}

/// β and the heading rate are checked before anything is read (the server refused these with
/// 400 while `analyze --beta NaN` ran and reported zero turns).
#[test]
fn parameters_no_analysis_can_use_are_refused() {
    let bad = [
        AnalysisConfig {
            beta: Some(f64::NAN),
            ..AnalysisConfig::default()
        },
        AnalysisConfig {
            beta: Some(-1.0),
            ..AnalysisConfig::default()
        },
        AnalysisConfig {
            beta: Some(f64::INFINITY),
            ..AnalysisConfig::default()
        },
        AnalysisConfig {
            heading_rate_hz: 0.0,
            ..AnalysisConfig::default()
        },
        AnalysisConfig {
            heading_rate_hz: f64::INFINITY,
            ..AnalysisConfig::default()
        },
        AnalysisConfig {
            heading_rate_hz: 1e9,
            ..AnalysisConfig::default()
        },
        AnalysisConfig {
            max_gap_s: f64::NAN,
            ..AnalysisConfig::default()
        },
        AnalysisConfig {
            max_gap_s: 0.0,
            ..AnalysisConfig::default()
        },
    ];
    for c in bad {
        match run(walking(1_000, 100.0, |i| i as f64 / 100.0), &c) {
            Err(e @ AnalysisError::InvalidParameter(_)) => {
                let text = e.to_string();
                assert!(text.starts_with("invalid analysis parameter: "), "{text}");
            }
            other => panic!("{c:?}: expected InvalidParameter, got {other:?}"),
        }
    }
    let fine = AnalysisConfig {
        beta: Some(0.1),
        heading_rate_hz: 50.0,
        ..AnalysisConfig::default()
    };
    assert!(run(walking(1_000, 100.0, |i| i as f64 / 100.0), &fine).is_ok());
}

/// A given mounting under which gravity does not point up is warned about (the
/// shared sample with `--mounting x,y,z` gave 0 walking and 0 turns without a word); the
/// right one, and automatic detection, are not.
#[test]
fn a_given_mounting_against_gravity_is_warned_about() {
    use rotometer_core::mounting::MountingSpec;
    let warned = |mounting: &str| {
        let config = AnalysisConfig {
            mounting: mounting.parse::<MountingSpec>().unwrap(),
            ..AnalysisConfig::default()
        };
        let report = run(walking(3_000, 100.0, |i| i as f64 / 100.0), &config).unwrap();
        report
            .input
            .warnings
            .iter()
            .filter(|w| w.kind == "mounting_contradicts_gravity")
            .count()
    };
    // The samples have gravity on sensor +x.
    assert_eq!(warned("x,y,z"), 1);
    assert_eq!(warned("-z,y,x"), 0);
    assert_eq!(warned("auto"), 0);
}

/// Second review of the checks above: 10 Hz timestamps written in decimal are not "mostly
/// gaps" (0.7 − 0.6 > 0.1 in binary: half the steps had been gaps); a recording that goes on
/// past 31 days is refused with or without a gap after day 31 (as the upload check refuses
/// it); a correct mounting of a recording that starts lying still is not warned about.
#[test]
fn second_review_of_the_input_checks() {
    let ten_hz = walking(2_000, 10.0, |i| format!("{:.1}", i as f64 / 10.0).parse().unwrap());
    let report = run(ten_hz, &AnalysisConfig::default()).unwrap();
    assert!(report.input.gaps.is_empty(), "{} gaps", report.input.gaps.len());

    let day_s = 86_400.0;
    let long = walking(3_000, 100.0, |i| {
        let t = i as f64 / 100.0;
        if i >= 1_000 { t + 31.0 * day_s - 15.0 } else { t }
    });
    let reason = unusable_reason(run(long, &AnalysisConfig::default()));
    assert!(reason.contains("goes on past 31 days"), "{reason}");

    let mut samples: Vec<Sample> = (0..30_000)
        .map(|i| Sample {
            t_s: i as f64 / 100.0,
            acc_g: [0.0, 1.0, 0.0],
            gyr_dps: [0.0; 3],
            mag_ut: None,
        })
        .collect();
    samples.extend(walking(6_000, 100.0, |i| 300.0 + i as f64 / 100.0));
    let config = AnalysisConfig {
        mounting: "-z,y,x".parse().unwrap(),
        ..AnalysisConfig::default()
    };
    let report = run(samples, &config).unwrap();
    assert!(
        !report
            .input
            .warnings
            .iter()
            .any(|w| w.kind == "mounting_contradicts_gravity"),
        "{:?}",
        report.input.warnings
    );
}
