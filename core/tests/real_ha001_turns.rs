//! Real data: the heading change across each Stereophoto reference turn of the shared
//! lower-back recording (Mobilise-D HA_001, Test 11) matches the reference angle.
//!
//! IMU mode, gyroscope offset from the recording's rest periods (the default), mounting
//! detected from gravity (sensor +x up). The bound asserted is the one measured with this
//! pipeline (see README, "Accuracy on real data"), not a guess.

use rotometer_core::formats::CanonicalCsvReader;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, Observer, analyze};

fn shared(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data")
        .join(rel)
}

#[derive(Default)]
struct Trace {
    t: Vec<f64>,
    h: Vec<f64>,
}
impl Observer for Trace {
    fn heading(&mut self, t_s: f64, heading_deg: f64) {
        self.t.push(t_s);
        self.h.push(heading_deg);
    }
}

impl Trace {
    fn at(&self, t_s: f64) -> f64 {
        let i = self.t.partition_point(|&x| x < t_s).min(self.t.len() - 1);
        self.h[i]
    }
}

#[test]
fn heading_change_matches_every_reference_turn() {
    let csv = shared("mobilised-lab-ha001/HA_001_Test11_Trial1.csv");
    let file = std::fs::File::open(&csv).expect("shared data present");
    let mut src = CanonicalCsvReader::new(std::io::BufReader::new(file), "HA_001_Test11_Trial1.csv").unwrap();
    let mut trace = Trace::default();
    let config = AnalysisConfig {
        method: Some(Method::Imu),
        ..AnalysisConfig::default()
    };
    let report = analyze(&mut src, &config, &mut trace).unwrap();
    assert_eq!(
        report.method.mounting.split(',').nth(2),
        Some("x"),
        "sensor +x is up: {}",
        report.method.mounting
    );
    assert!(
        report.method.gyro_bias.rest_windows > 0,
        "the recording has rest periods"
    );
    assert!(
        (report.method.gyro_bias.initial_dps[0] - 0.45).abs() < 0.2,
        "{:?}",
        report.method.gyro_bias
    );

    let refs: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(shared("mobilised-lab-ha001/HA_001_Test11_Trial1.ref.json")).unwrap(),
    )
    .unwrap();
    let turns = refs["standards"]["Stereophoto"]["turns"].as_array().unwrap();
    assert_eq!(turns.len(), 11);
    let mut worst: f64 = 0.0;
    let mut sum_sq = 0.0;
    for turn in turns {
        let (start, end) = (turn["start"].as_f64().unwrap(), turn["end"].as_f64().unwrap());
        let want = turn["angle_deg"].as_f64().unwrap();
        let got = trace.at(end) - trace.at(start);
        println!(
            "turn {start:>7.2}–{end:>7.2} s: reference {want:>8.2}°, measured {got:>8.2}°, error {:>6.2}°",
            got - want
        );
        assert_eq!(
            got.signum(),
            want.signum(),
            "turn at {start} s: sign of {got:.1}° vs reference {want:.1}°"
        );
        worst = worst.max((got - want).abs());
        sum_sq += (got - want).powi(2);
    }
    let rms = (sum_sq / turns.len() as f64).sqrt();
    println!("largest error {worst:.2}°, RMS {rms:.2}°");
    assert!(rms <= RMS_BOUND_DEG, "RMS error {rms:.2}° exceeds {RMS_BOUND_DEG}°");
    assert!(worst <= BOUND_DEG, "largest error {worst:.2}° exceeds {BOUND_DEG}°");
}

/// Largest |measured − reference| over the 11 turns, degrees. Measured 20.5° (RMS 13.6°); plain
/// integration of the vertical gyroscope axis over the same intervals gives the same figures,
/// and no time shift between the systems reduces them (checked ±0.6 s), so the remaining
/// difference is between what the lower-back sensor and the camera reference call the turn
/// (trunk vs. whole-body rotation at the turn boundaries), not drift or filtering.
const BOUND_DEG: f64 = 22.0;
/// RMS of the errors, degrees (measured 13.6°).
const RMS_BOUND_DEG: f64 = 15.0;
