//! The AX6 CWA version of HA_001 Test 11 gives the same turn events as the canonical CSV of the
//! same recording.
//!
//! The CWA stores the recording quantised to 1/4096 g and 2000/32768 ≈ 0.061 °/s (the CSV has
//! 1e-6 g and 1e-4 °/s), and its sample times come from sector timestamps (converter rule) rather
//! than an exact 0.01 s grid. Rounding a rate to 0.061 °/s is a zero-mean error of at most
//! 0.031 °/s per sample, whose integral over a turn of a few seconds is a few hundredths of a
//! degree; the times differ by well under a sample period. But an event ends at the first
//! sample past its threshold: where the two headings straddle the threshold differently, the
//! end moves by one sample (10 ms), and at turning rates up to 100 °/s its angle by up to 1°.
//! So the events must match one to one (level, direction), with start/end times within
//! [`T_TOL_S`] and angles within [`ANGLE_TOL_DEG`]. Measured: 14 events, times within 0.010 s,
//! angles within 0.54°. The CSV's magnetometer is not used (IMU mode: the AX6 has none).

mod common;

use common::shared_data;
use rotometer_core::counter::TurnEvent;
use rotometer_core::formats::open_path;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::recording::Format;

/// Largest allowed difference of an event's start or end time, s (two sample periods).
const T_TOL_S: f64 = 0.02;
/// Largest allowed difference of an event's angle, degrees (one sample at 100 °/s).
const ANGLE_TOL_DEG: f64 = 1.0;

fn events(rel: &str, format: Format) -> Vec<TurnEvent> {
    let mut src = open_path(&shared_data(rel), None).unwrap();
    assert_eq!(src.meta().format, Some(format));
    let config = AnalysisConfig {
        method: Some(Method::Imu),
        ..AnalysisConfig::default()
    };
    analyze(&mut *src, &config, &mut NoObserver).unwrap().turns
}

#[test]
fn cwa_and_canonical_csv_give_the_same_turns() {
    let csv = events("mobilised-lab-ha001/HA_001_Test11_Trial1.csv", Format::CanonicalCsv);
    let cwa = events("axivity/HA_001_Test11_Trial1.ax6.cwa", Format::Cwa);
    assert!(csv.len() > 10, "the recording has turns: {}", csv.len());
    assert_eq!(cwa.len(), csv.len(), "same number of events");
    let (mut worst_t, mut worst_a) = (0.0f64, 0.0f64);
    for (a, b) in cwa.iter().zip(&csv) {
        assert_eq!((a.level_deg, a.direction), (b.level_deg, b.direction), "{a:?} vs {b:?}");
        worst_t = worst_t
            .max((a.start_s - b.start_s).abs())
            .max((a.end_s - b.end_s).abs());
        worst_a = worst_a.max((a.angle_deg - b.angle_deg).abs());
    }
    eprintln!(
        "{} events; worst time difference {worst_t:.4} s, worst angle difference {worst_a:.4}°",
        csv.len()
    );
    assert!(worst_t <= T_TOL_S, "time difference {worst_t} s");
    assert!(worst_a <= ANGLE_TOL_DEG, "angle difference {worst_a}°");
}
