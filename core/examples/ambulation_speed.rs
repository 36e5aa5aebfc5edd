//! CPU cost of walking detection per sample. Reports process CPU time (user + system, from
//! /proc/self/stat where available) as well as wall-clock time, because on a shared machine the
//! wall clock includes other processes' time slices. The criterion bench
//! (`cargo bench -p rotometer-core --bench ambulation`) measures the same loops by wall clock.
//!
//! `cargo run --release -p rotometer-core --example ambulation_speed`

use rotometer_core::sim::day;

use rotometer_core::ambulation::{Ambulation, AmbulationMode, AmbulationParams, WalkingDetector};
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::recording::RecordingMeta;
use rotometer_core::source::VecSource;
use std::hint::black_box;
use std::time::Instant;

/// CPU seconds of this process (utime + stime), if /proc tells.
fn cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

fn measure(name: &str, n: usize, reps: usize, mut f: impl FnMut()) {
    let (c0, t0) = (cpu_s(), Instant::now());
    for _ in 0..reps {
        f();
    }
    let wall = t0.elapsed().as_secs_f64();
    let total = (reps * n) as f64;
    match (c0, cpu_s()) {
        (Some(a), Some(b)) => println!(
            "{name}: {:.1} ns/sample CPU, {:.1} ns/sample wall clock",
            (b - a) * 1e9 / total,
            wall * 1e9 / total
        ),
        _ => println!("{name}: {:.1} ns/sample wall clock", wall * 1e9 / total),
    }
}

fn main() {
    // 50 Hz is the paper's rate and the whole-day benchmark's (`rotometer bench`): the cost per
    // 50 ms bin weighs more per sample there.
    for rate_hz in [100.0, 50.0] {
        run(rate_hz);
    }
}

fn run(rate_hz: f64) {
    let (samples, _) = day::day(rate_hz, 3);
    println!("{} samples (synthetic day at {rate_hz} Hz)", samples.len());
    measure("detector", samples.len(), 60, || {
        let mut det = WalkingDetector::new(AmbulationParams::default()).unwrap();
        for s in &samples {
            det.push(s.t_s, s.acc_g, s.gyr_dps);
            while let Some(ev) = det.pop_event() {
                black_box(ev);
            }
        }
        det.finish();
        black_box(det.decided_until_s());
    });
    measure("detector + gate", samples.len(), 60, || {
        let mut amb = Ambulation::new(AmbulationParams::default()).unwrap();
        let mut inside = 0u64;
        for s in &samples {
            amb.push(s.t_s, s.acc_g, s.gyr_dps, s.t_s);
            while let Some(g) = amb.pop() {
                inside += g.inside as u64;
            }
        }
        amb.finish();
        while let Some(g) = amb.pop() {
            inside += g.inside as u64;
        }
        black_box(inside);
    });
    let meta = RecordingMeta {
        source: "synthetic-day".into(),
        has_gyroscope: true,
        ..RecordingMeta::default()
    };
    for mode in [AmbulationMode::Off, AmbulationMode::On] {
        let config = AnalysisConfig {
            method: Some(rotometer_core::orientation::Method::Imu),
            ambulation: mode,
            ..AnalysisConfig::default()
        };
        measure(
            &format!("whole pipeline, ambulation {mode:?}"),
            samples.len(),
            10,
            || {
                let mut src = VecSource::new(meta.clone(), samples.clone());
                black_box(analyze(&mut src, &config, &mut NoObserver).unwrap());
            },
        );
    }
}
