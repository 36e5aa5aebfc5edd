//! CWA decoding throughput (target ≥ 50 million samples/s on one core).
//!
//! Run: `cargo bench -p rotometer-core --bench formats`
//!
//! Inputs are generated with the crate's CWA writer: 2 million samples (5.6 h at 100 Hz) as an
//! AX6 (6-axis 16-bit, 40 samples/sector, 25.6 MB) and as an AX3 (packed, 120 samples/sector).
//! `memory` decodes from a byte slice (pure CPU); `file` opens a file through
//! `formats::open_path` (detection, buffered reads through the OS page cache, progress
//! counting) — the path every subcommand takes.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rotometer_core::formats::cwa::writer::{CwaWriter, CwaWriterConfig};
use rotometer_core::formats::{CwaOptions, CwaReader, open_path};
use rotometer_core::sample::Sample;
use rotometer_core::source::SampleSource;
use std::hint::black_box;
use std::io::Cursor;

/// Samples per generated file.
const SAMPLES: usize = 2_000_000;
/// Samples per `read_block` call (as the pipeline reads).
const BLOCK: usize = 65_536;

fn make(cfg: CwaWriterConfig) -> Vec<u8> {
    let mut w = CwaWriter::new(Vec::with_capacity(SAMPLES * 13), cfg).unwrap();
    for i in 0..SAMPLES {
        let v = |k: usize| (((i * 7919 + k * 104_729) % 4001) as i32 - 2000) as i16;
        w.push([v(0), v(1), v(2), v(3), v(4), v(5), 0, 0, 0]).unwrap();
    }
    w.finish().unwrap()
}

fn drain(src: &mut dyn SampleSource, buf: &mut Vec<Sample>) -> (usize, f64) {
    let mut n = 0;
    let mut acc = 0.0;
    loop {
        buf.clear();
        let k = src.read_block(buf, BLOCK).unwrap();
        if k == 0 {
            return (n, acc);
        }
        n += k;
        acc += buf[k - 1].acc_g[0];
    }
}

fn bench(c: &mut Criterion) {
    let start = jiff::civil::date(2024, 1, 1).at(8, 0, 0, 0);
    let inputs = [
        ("ax6", make(CwaWriterConfig::ax6_100hz(start))),
        ("ax3_packed", make(CwaWriterConfig::ax3_packed_100hz(start))),
    ];
    let mut g = c.benchmark_group("cwa");
    g.sample_size(10);
    g.throughput(Throughput::Elements(SAMPLES as u64));
    let mut buf = Vec::with_capacity(BLOCK + 128);
    for (name, bytes) in &inputs {
        g.bench_function(format!("{name}/memory"), |b| {
            b.iter(|| {
                let mut r = CwaReader::new(Cursor::new(&bytes[..]), "bench", CwaOptions::default()).unwrap();
                let (n, acc) = drain(&mut r, &mut buf);
                assert_eq!(n, SAMPLES);
                black_box(acc)
            })
        });
        let path = std::env::temp_dir().join(format!("rotometer-bench-{name}-{}.cwa", std::process::id()));
        std::fs::write(&path, bytes).unwrap();
        g.bench_function(format!("{name}/file"), |b| {
            b.iter(|| {
                let mut src = open_path(&path, None).unwrap();
                let (n, acc) = drain(&mut *src, &mut buf);
                assert_eq!(n, SAMPLES);
                black_box(acc)
            })
        });
        let _ = std::fs::remove_file(&path);
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
