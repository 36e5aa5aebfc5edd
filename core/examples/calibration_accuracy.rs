//! How well `calibrate` recovers known sensor errors from simulated hand-made sessions.
//!
//! `cargo run -p rotometer-core --release --example calibration_accuracy [SEEDS]`
//! (default 20 seeds). Prints the worst error over all seeds and axes for each parameter,
//! next to the tolerance.

use rotometer_core::calibration::sim_session::{SessionConfig, simulate_session};
use rotometer_core::calibration::{CalibrationOptions, calibrate};

fn main() {
    let seeds: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let (mut gs, mut gb, mut asc, mut ab, mut mb): (f64, f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut failed = 0;
    for seed in 1..=seeds {
        let sim = simulate_session(&SessionConfig {
            seed,
            ..SessionConfig::default()
        });
        let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).expect("session readable");
        if !cal.passed() || !cal.report.verdict.magnetometer_passed {
            failed += 1;
            eprintln!("seed {seed} failed:\n{}", cal.report.summary());
        }
        let (p, t) = (&cal.profile, &sim.truth);
        for i in 0..3 {
            gs = gs.max((p.gyroscope.k[i][i] / t.gyroscope.k[i][i] - 1.0).abs() * 100.0);
            gb = gb.max((p.gyroscope.b[i] - t.gyroscope.b[i]).abs());
            asc = asc.max((p.accelerometer.k[i][i] / t.accelerometer.k[i][i] - 1.0).abs() * 100.0);
            ab = ab.max((p.accelerometer.b[i] - t.accelerometer.b[i]).abs() * 1000.0);
            if let (Some(pm), Some(tm)) = (p.magnetometer, t.magnetometer) {
                mb = mb.max((pm.b_ut[i] - tm.b_ut[i]).abs());
            }
        }
    }
    println!("{seeds} simulated sessions, {failed} failed their checks");
    println!("worst error over seeds and axes     measured   tolerance");
    println!("gyroscope scale, %                  {gs:>8.4}   0.1");
    println!("gyroscope bias, °/s                 {gb:>8.4}   0.02");
    println!("accelerometer scale, %              {asc:>8.4}   0.2");
    println!("accelerometer bias, mg              {ab:>8.4}   2");
    println!("magnetometer hard iron, µT          {mb:>8.4}   1");
}
