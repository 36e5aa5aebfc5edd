//! Cost of walking detection per sample: the detector alone, detector + gate (what the
//! pipeline adds per sample with ambulation on), and the whole pipeline with ambulation off
//! and on. Input: the synthetic day of
//! tests/support/day.rs at 100 Hz (walking, sitting, car, table, non-wear).
//!
//! `cargo bench -p rotometer-core --bench ambulation`

#[path = "../tests/support/day.rs"]
mod day;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rotometer_core::ambulation::{Ambulation, AmbulationMode, AmbulationParams, WalkingDetector};
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::recording::RecordingMeta;
use rotometer_core::source::VecSource;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (samples, _) = day::day(100.0, 3);
    let mut g = c.benchmark_group("ambulation");
    g.throughput(Throughput::Elements(samples.len() as u64));
    g.sample_size(20);
    g.bench_function("detector", |b| {
        b.iter(|| {
            let mut det = WalkingDetector::new(AmbulationParams::default()).unwrap();
            for s in &samples {
                det.push(s.t_s, s.acc_g, s.gyr_dps);
                while let Some(ev) = det.pop_event() {
                    black_box(ev);
                }
            }
            det.finish();
            black_box(det.decided_until_s())
        })
    });
    g.bench_function("detector_and_gate", |b| {
        b.iter(|| {
            let mut amb = Ambulation::new(AmbulationParams::default()).unwrap();
            let mut inside = 0u64;
            for s in &samples {
                amb.push(s.t_s, s.acc_g, s.gyr_dps, s.t_s);
                while let Some(gs) = amb.pop() {
                    inside += gs.inside as u64;
                }
            }
            amb.finish();
            while let Some(gs) = amb.pop() {
                inside += gs.inside as u64;
            }
            black_box(inside)
        })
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
        g.bench_function(format!("pipeline_ambulation_{mode:?}").to_lowercase(), |b| {
            b.iter(|| {
                let mut src = VecSource::new(meta.clone(), samples.clone());
                black_box(analyze(&mut src, &config, &mut NoObserver).unwrap())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
