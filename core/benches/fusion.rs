//! Throughput of the per-sample science: Madgwick IMU and MARG, the twelve-vector heading, the
//! eight turn counters, and the three together, on a synthetic one-million-sample stream
//! (50 Hz walking with turns, gait sway and sensor noise — about 5.6 hours).
//!
//! The stream is a 16 384-sample walk (5.5 min, 1.4 MB) repeated 61 times with continuing
//! timestamps (and headings, for the counter stage), so the inputs stay in cache as they do in
//! the streaming pipeline, which parses into a small reused block: the figures are the cost of
//! the arithmetic, not of re-reading 90 MB from memory shared with other processes.
//!
//! Run: `cargo bench -p rotometer-core --bench fusion`. Criterion reports elements/s, i.e.
//! samples per second on one core. Issue 2 targets ≥ 10 million samples/s for
//! fusion + heading + counters.
//!
//! Clock: the CPU time of the benchmarking thread (Linux `/proc/thread-self/schedstat`,
//! nanoseconds on the CPU), because the build machines are shared and wall time there mostly
//! measures the other processes. Where that file is missing, or with
//! `ROTOMETER_BENCH_CLOCK=wall`, wall time is used.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotometer_core::counter::{CounterParams, TurnCounters, TurnEvent};
use rotometer_core::heading::HeadingTracker;
use rotometer_core::orientation::{Method, OrientationFilter, Quaternion, dps_to_rad};
use rotometer_core::sample::Sample;
use std::hint::black_box;
use std::time::Duration;

/// Length of the synthetic walk that is repeated, samples.
const BLOCK: usize = 1 << 14;
/// Repetitions: `BLOCK · REPS` ≈ one million samples per benchmark iteration.
const REPS: usize = 61;
/// Samples per benchmark iteration.
const N: usize = BLOCK * REPS;
/// Samples per block handed to `HeadingTracker::track` (a reader's block size).
const BATCH: usize = 1024;
/// Sample rate of the synthetic stream, Hz.
const RATE_HZ: f64 = 50.0;

/// A walk: straight bouts of 4–12 s and turns of ±(30–400)° at 40–200°/s, trunk yaw sway of
/// ±4° at stride frequency, pitch/roll sway at step frequency, gait accelerations, gyroscope,
/// accelerometer and magnetometer noise, timestamp jitter.
fn stream() -> Vec<Sample> {
    let mut rng = ChaCha8Rng::seed_from_u64(2015);
    let dt = 1.0 / RATE_HZ;
    let inc = 64f64.to_radians();
    let m_earth = [48.0 * inc.cos(), 0.0, -48.0 * inc.sin()];
    let mut yaw_deg = 0.0;
    let mut turn_left_deg = 0.0f64;
    let mut turn_rate_dps = 0.0;
    let mut straight_s: f64 = 6.0;
    let mut prev_q = Quaternion::IDENTITY;
    let mut t_s = 0.0;
    let mut out = Vec::with_capacity(BLOCK);
    for i in 0..BLOCK {
        let t = i as f64 * dt;
        if turn_left_deg.abs() > 0.0 {
            let step = (turn_rate_dps * dt).min(turn_left_deg.abs()) * turn_left_deg.signum();
            yaw_deg += step;
            turn_left_deg -= step;
        } else {
            straight_s -= dt;
            if straight_s <= 0.0 {
                straight_s = rng.random_range(4.0..12.0);
                turn_left_deg = rng.random_range(30.0..400.0) * if rng.random::<bool>() { 1.0 } else { -1.0 };
                turn_rate_dps = rng.random_range(40.0..200.0);
            }
        }
        let sway_yaw = 4.0 * (2.0 * std::f64::consts::PI * 0.9 * t).sin();
        let pitch = 5.0 + 2.0 * (2.0 * std::f64::consts::PI * 1.8 * t).sin();
        let roll = 2.0 * (2.0 * std::f64::consts::PI * 0.9 * t).cos();
        let q = Quaternion::from_axis_angle([0.0, 0.0, 1.0], (yaw_deg + sway_yaw).to_radians())
            .mul(&Quaternion::from_axis_angle([0.0, 1.0, 0.0], pitch.to_radians()))
            .mul(&Quaternion::from_axis_angle([1.0, 0.0, 0.0], roll.to_radians()));
        let d = prev_q.conjugate().mul(&q);
        prev_q = q;
        let k = (2.0 / dt * d.w.signum()).to_degrees();
        let inv = q.conjugate();
        let g = inv.rotate([0.0, 0.0, 1.0]);
        let m = inv.rotate(m_earth);
        let mut noise = |s: f64| rng.random_range(-s..s);
        let step = 2.0 * std::f64::consts::PI * 1.8 * t;
        out.push(Sample {
            t_s,
            acc_g: [
                g[0] + 0.15 * step.sin() + noise(0.01),
                g[1] + noise(0.01),
                g[2] + 0.25 * step.cos() + noise(0.01),
            ],
            gyr_dps: [d.x * k + noise(0.3), d.y * k + noise(0.3), d.z * k + noise(0.3)],
            mag_ut: Some([m[0] + noise(0.5), m[1] + noise(0.5), m[2] + noise(0.5)]),
        });
        t_s += dt * (1.0 + noise(0.02));
    }
    out
}

/// The repeated walk: samples, and the time one repetition adds to the timestamps.
struct Stream {
    block: Vec<Sample>,
    period_s: f64,
}

impl Stream {
    fn new() -> Self {
        let block = stream();
        let period_s = block[BLOCK - 1].t_s - block[0].t_s + 1.0 / RATE_HZ;
        Self { block, period_s }
    }

    /// Calls `f(t_s, sample)` for all `N` samples in order.
    #[inline(always)]
    fn for_each(&self, mut f: impl FnMut(f64, &Sample)) {
        for rep in 0..REPS {
            let offset_s = rep as f64 * self.period_s;
            for s in &self.block {
                f(s.t_s + offset_s, s);
            }
        }
    }
}

/// Filter over the stream; returns the final orientation.
#[inline(never)]
fn run_filter(stream: &Stream, method: Method) -> Quaternion {
    let mut f = OrientationFilter::new(method, method.default_beta());
    f.initialise_from_samples(&stream.block);
    let mut prev_t = stream.block[0].t_s;
    stream.for_each(|t_s, s| {
        f.update(s, dps_to_rad(s.gyr_dps), t_s - prev_t);
        prev_t = t_s;
    });
    f.quaternion()
}

#[inline(never)]
fn run_heading(qs: &[Quaternion]) -> f64 {
    let mut h = HeadingTracker::new();
    let mut last = 0.0;
    for _ in 0..REPS {
        for q in qs {
            last = h.update(q);
        }
    }
    last
}

/// Counters over the repeated heading block; each repetition continues where the last ended.
#[inline(never)]
fn run_counters(t_s: &[f64], heading_deg: &[f64], period_s: f64, out: &mut Vec<TurnEvent>) -> usize {
    out.clear();
    let mut c = TurnCounters::new(&CounterParams::default());
    let step_deg = heading_deg[heading_deg.len() - 1] - heading_deg[0];
    for rep in 0..REPS {
        let (dt, dh) = (rep as f64 * period_s, rep as f64 * step_deg);
        for (&t, &h) in t_s.iter().zip(heading_deg) {
            c.push(t + dt, h + dh, out);
        }
    }
    out.len()
}

/// Fusion + heading + counters alternating sample by sample (the straightforward loop).
#[inline(never)]
fn run_all(stream: &Stream, method: Method, out: &mut Vec<TurnEvent>) -> usize {
    out.clear();
    let mut f = OrientationFilter::new(method, method.default_beta());
    f.initialise_from_samples(&stream.block);
    let mut h = HeadingTracker::new();
    let mut c = TurnCounters::new(&CounterParams::default());
    let mut prev_t = stream.block[0].t_s;
    stream.for_each(|t_s, s| {
        let q = f.update(s, dps_to_rad(s.gyr_dps), t_s - prev_t);
        prev_t = t_s;
        c.push(t_s, h.update(&q), out);
    });
    out.len()
}

/// CPU time of the calling thread in ns, or `None` where the kernel does not report it.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Criterion measurement: thread CPU time (see the module documentation), or wall time.
struct Clock {
    cpu: bool,
    epoch: std::time::Instant,
}

impl Clock {
    fn new() -> Self {
        let wall = std::env::var("ROTOMETER_BENCH_CLOCK").is_ok_and(|v| v == "wall");
        let cpu = !wall && thread_cpu_ns().is_some_and(|n| n > 0);
        eprintln!("clock: {}", if cpu { "thread CPU time" } else { "wall time" });
        Self {
            cpu,
            epoch: std::time::Instant::now(),
        }
    }
    fn now_ns(&self) -> u64 {
        if self.cpu {
            thread_cpu_ns().unwrap_or(0)
        } else {
            self.epoch.elapsed().as_nanos() as u64
        }
    }
}

impl Measurement for Clock {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        self.now_ns()
    }
    fn end(&self, start: u64) -> u64 {
        self.now_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NsFormatter
    }
}

/// Formats nanoseconds as ms and element throughput as million elements per second.
struct NsFormatter;

impl ValueFormatter for NsFormatter {
    fn scale_values(&self, _typical_ns: f64, values: &mut [f64]) -> &'static str {
        values.iter_mut().for_each(|v| *v *= 1e-6);
        "ms"
    }
    fn scale_throughputs(&self, _typical: f64, throughput: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match *throughput {
            Throughput::Elements(n) | Throughput::ElementsAndBytes { elements: n, .. } => n as f64,
            Throughput::Bytes(n) | Throughput::BytesDecimal(n) => n as f64,
            Throughput::Bits(n) => n as f64,
        };
        values.iter_mut().for_each(|v| *v = n * 1e3 / *v);
        "Melem/s"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

/// Fusion + heading through `HeadingTracker::track` in blocks of `B` samples (as the streaming
/// pipeline receives them), then the counters over each block's headings.
#[inline(never)]
fn run_all_blocks<const B: usize>(stream: &Stream, method: Method, out: &mut Vec<TurnEvent>) -> usize {
    out.clear();
    let mut f = OrientationFilter::new(method, method.default_beta());
    f.initialise_from_samples(&stream.block);
    let mut h = HeadingTracker::new();
    let mut c = TurnCounters::new(&CounterParams::default());
    let mut prev_t = stream.block[0].t_s;
    let mut buf: Vec<Sample> = Vec::with_capacity(B);
    let mut heading = Vec::with_capacity(B);
    let mut flush = |buf: &mut Vec<Sample>, prev_t: &mut f64, out: &mut Vec<TurnEvent>| {
        heading.clear();
        h.track(&mut f, buf, *prev_t, &mut heading);
        for (s, &hd) in buf.iter().zip(&heading) {
            c.push(s.t_s, hd, out);
        }
        *prev_t = buf[buf.len() - 1].t_s;
        buf.clear();
    };
    stream.for_each(|t_s, s| {
        buf.push(Sample { t_s, ..*s });
        if buf.len() == B {
            flush(&mut buf, &mut prev_t, out);
        }
    });
    if !buf.is_empty() {
        flush(&mut buf, &mut prev_t, out);
    }
    out.len()
}

fn bench(c: &mut Criterion<Clock>) {
    let stream = Stream::new();
    // Inputs of the later stages, from one MARG pass over the block.
    let mut f = OrientationFilter::new(Method::Marg, 0.03);
    f.initialise_from_samples(&stream.block);
    let mut prev_t = stream.block[0].t_s;
    let qs: Vec<Quaternion> = stream
        .block
        .iter()
        .map(|s| {
            let q = f.update(s, dps_to_rad(s.gyr_dps), s.t_s - prev_t);
            prev_t = s.t_s;
            q
        })
        .collect();
    let mut h = HeadingTracker::new();
    let heading: Vec<f64> = qs.iter().map(|q| h.update(q)).collect();
    let t_s: Vec<f64> = stream.block.iter().map(|s| s.t_s).collect();
    let mut events = Vec::with_capacity(1 << 16);
    eprintln!(
        "synthetic stream: {N} samples ({BLOCK} × {REPS}), {} turn events",
        run_all(&stream, Method::Marg, &mut events)
    );
    let per_sample = run_all(&stream, Method::Marg, &mut events);
    assert_eq!(run_all_blocks::<BATCH>(&stream, Method::Marg, &mut events), per_sample);

    let mut g = c.benchmark_group("per_sample");
    g.throughput(Throughput::Elements(N as u64))
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    g.bench_function("madgwick_imu", |b| {
        b.iter(|| run_filter(black_box(&stream), Method::Imu))
    });
    g.bench_function("madgwick_marg", |b| {
        b.iter(|| run_filter(black_box(&stream), Method::Marg))
    });
    g.bench_function("heading", |b| b.iter(|| run_heading(black_box(&qs))));
    g.bench_function("counters", |b| {
        b.iter(|| run_counters(black_box(&t_s), black_box(&heading), stream.period_s, &mut events))
    });
    g.bench_function("imu+heading+counters per sample", |b| {
        b.iter(|| run_all(black_box(&stream), Method::Imu, &mut events))
    });
    g.bench_function("marg+heading+counters per sample", |b| {
        b.iter(|| run_all(black_box(&stream), Method::Marg, &mut events))
    });
    g.bench_function("imu+heading+counters", |b| {
        b.iter(|| run_all_blocks::<BATCH>(black_box(&stream), Method::Imu, &mut events))
    });
    g.bench_function("marg+heading+counters", |b| {
        b.iter(|| run_all_blocks::<BATCH>(black_box(&stream), Method::Marg, &mut events))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(Clock::new());
    targets = bench
}
criterion_main!(benches);
