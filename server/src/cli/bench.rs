//! `rotometer bench`: throughput per stage and end to end, and peak memory, on a generated
//! 24-hour, 50 Hz, 10-channel recording (≈ 310 MB of canonical CSV).
//!
//! A bench subcommand rather than criterion: the figures of interest (whole-day wall time and
//! the peak resident memory of a real `analyze` process) need a separate process and a file of
//! realistic size; criterion's per-iteration sampling suits the micro-benchmarks in
//! `core/benches/` instead.

use super::input::open_recording;
use anyhow::Context;
use rotometer_core::calibration::CalibrationProfile;
use rotometer_core::counter::{CounterParams, TurnCounters};
use rotometer_core::heading::HeadingTracker;
use rotometer_core::mounting::detect_vertical;
use rotometer_core::orientation::{Method, OrientationFilter, dps_to_rad};
use rotometer_core::sample::Sample;
use rotometer_core::source::SampleSource;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `rotometer bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The day-long recording to use; generated with `rotometer simulate --preset day24h` when missing.
    #[arg(long, default_value = "target/bench/day24h-50hz.csv")]
    pub file: PathBuf,
    /// Samples used for the in-memory per-stage figures.
    #[arg(long, default_value_t = 2_000_000)]
    pub stage_samples: usize,
    /// Times each in-memory stage and each whole-day analysis is run; the figures are the
    /// median, with the range beside it.
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Internal: run one analysis of FILE in this process ("same" or "threaded" reader) and print
    /// its time and peak memory; "parse" only reads FILE and prints the parse rate; "check"
    /// runs the upload check's read (samples counted, values validated, not kept).
    #[arg(long, hide = true)]
    pub child: Option<String>,
}

#[derive(Debug, Serialize)]
struct Figures {
    file: String,
    file_mb: f64,
    samples: u64,
    parse_mb_per_s: f64,
    parse_msamples_per_s: f64,
    /// The upload check's read of the same file (`SampleSource::skim_block`).
    check_mb_per_s: f64,
    /// Median of `--repeat` passes per stage.
    stages_msamples_per_s: Vec<(String, f64)>,
    /// The same passes: median, min, max.
    stages_range_msamples_per_s: Vec<(String, Rate)>,
    /// The run with the median time (its peak RSS is the largest of all runs).
    analyze_single_thread: ChildFigures,
    analyze_threaded_reader: ChildFigures,
    /// Every run's time, s, in the order run (single and threaded alternate).
    analyze_single_thread_runs_s: Vec<f64>,
    analyze_threaded_reader_runs_s: Vec<f64>,
}

#[derive(Debug, Serialize, serde::Deserialize)]
struct ChildFigures {
    elapsed_s: f64,
    peak_rss_mb: f64,
    turns: usize,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(mode) = &args.child {
        return child(mode, &args.file);
    }
    ensure_file(&args.file)?;
    let file_mb = std::fs::metadata(&args.file)?.len() as f64 / 1e6;

    // Parse only.
    let t = Instant::now();
    let samples = count_through(&args.file, false)?;
    let parse_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let checked = count_through(&args.file, true)?;
    let check_s = t.elapsed().as_secs_f64();
    anyhow::ensure!(
        checked == samples,
        "the check counted {checked} samples, the read {samples}"
    );

    // In-memory stages on the first samples.
    let mut src = open_recording(&args.file)?;
    let mut mem: Vec<Sample> = Vec::with_capacity(args.stage_samples);
    while mem.len() < args.stage_samples && src.read_block(&mut mem, 8192)? > 0 {}
    mem.truncate(args.stage_samples);
    // At least one pass, whatever `--repeat` says.
    let reps = args.repeat.max(1);
    let stages = stage_figures(&mem, reps);

    let (mut single, mut threaded) = (Vec::new(), Vec::new());
    for _ in 0..reps {
        single.push(run_child("single", &args.file)?);
        threaded.push(run_child("threaded", &args.file)?);
    }
    let f = Figures {
        file: args.file.display().to_string(),
        file_mb,
        samples,
        parse_mb_per_s: file_mb / parse_s,
        parse_msamples_per_s: samples as f64 / parse_s / 1e6,
        check_mb_per_s: file_mb / check_s,
        stages_msamples_per_s: stages.iter().map(|(n, r)| (n.clone(), r.median)).collect(),
        stages_range_msamples_per_s: stages,
        analyze_single_thread_runs_s: single.iter().map(|c| c.elapsed_s).collect(),
        analyze_threaded_reader_runs_s: threaded.iter().map(|c| c.elapsed_s).collect(),
        analyze_single_thread: median_run(single),
        analyze_threaded_reader: median_run(threaded),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&f)?);
    } else {
        println!("recording: {} ({:.0} MB, {} samples)", f.file, f.file_mb, f.samples);
        println!(
            "parse canonical CSV: {:.0} MB/s = {:.1} M samples/s",
            f.parse_mb_per_s, f.parse_msamples_per_s
        );
        println!("upload check of the same file: {:.0} MB/s", f.check_mb_per_s);
        println!("median of {reps} passes (range):");
        for (name, r) in &f.stages_range_msamples_per_s {
            println!("{name:<44} {:>7.1} M samples/s ({:.1}–{:.1})", r.median, r.min, r.max);
        }
        for (name, c, runs) in [
            (
                "analyze, reader on the same thread",
                &f.analyze_single_thread,
                &f.analyze_single_thread_runs_s,
            ),
            (
                "analyze, reader on a second thread",
                &f.analyze_threaded_reader,
                &f.analyze_threaded_reader_runs_s,
            ),
        ] {
            let (lo, hi) = runs
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
            println!(
                "{name:<44} {:>7.3} s ({lo:.3}–{hi:.3}), peak RSS {:.1} MB, {} turn events",
                c.elapsed_s, c.peak_rss_mb, c.turns
            );
        }
    }
    Ok(())
}

/// Generates the day with the simulator (a separate process: its memory is not counted).
fn ensure_file(path: &Path) -> anyhow::Result<()> {
    if path.exists() {
        return Ok(());
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    eprintln!("generating {} (24 h at 50 Hz, once)…", path.display());
    let exe = std::env::current_exe()?;
    let tmp = path.with_extension("csv.partial");
    let status = std::process::Command::new(exe)
        .args(["simulate", "--preset", "day24h", "--rate-hz", "50", "--out"])
        .arg(&tmp)
        .status()
        .context("running rotometer simulate")?;
    anyhow::ensure!(status.success(), "rotometer simulate failed");
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// A throughput measured `reps` times: the median and the range (M samples/s).
#[derive(Debug, Clone, Copy, Serialize)]
struct Rate {
    median: f64,
    min: f64,
    max: f64,
}

/// Runs `f` (one pass over `n` samples) `reps` times. Why repeated: this machine's speed
/// drifts by tens of percent from one second to the next, so a single pass measures the
/// moment as much as the code; the median of several is the typical pass, the range says how
/// much the moment moved.
fn time_per_sample(n: usize, reps: usize, mut f: impl FnMut()) -> Rate {
    let mut v: Vec<f64> = (0..reps.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            n as f64 / t.elapsed().as_secs_f64() / 1e6
        })
        .collect();
    v.sort_by(f64::total_cmp);
    Rate {
        median: v[v.len() / 2],
        min: v[0],
        max: v[v.len() - 1],
    }
}

fn stage_figures(mem: &[Sample], reps: usize) -> Vec<(String, Rate)> {
    let n = mem.len();
    let mut out = Vec::new();
    let mut profile = CalibrationProfile::identity();
    profile.gyroscope.k = [[1.01, 0.002, 0.0], [0.0, 0.99, 0.0], [0.0, 0.0, 1.005]];
    profile.gyroscope.b = [0.4, -0.2, 0.1];
    let applier = profile.applier().expect("identity-like profile");
    let mut calibrated = Vec::with_capacity(n);
    out.push((
        "calibrate (K⁻¹(s − b), 3 sensors)".into(),
        time_per_sample(n, reps, || {
            calibrated.clear();
            calibrated.extend(mem.iter().map(|s| applier.apply(s)));
        }),
    ));
    let mounting = detect_vertical(mem.first().map(|s| s.acc_g).unwrap_or([0.0, 0.0, 1.0]));
    let body: Vec<Sample> = calibrated.iter().map(|s| mounting.apply(s)).collect();
    let dt = |i: usize| if i == 0 { 0.02 } else { body[i].t_s - body[i - 1].t_s };
    let mut quats = Vec::with_capacity(n);
    for method in [Method::Imu, Method::Marg] {
        let v = time_per_sample(n, reps, || {
            let mut f = OrientationFilter::new(method, 0.03);
            f.initialise(body[0].acc_g, body[0].mag_ut);
            quats.clear();
            for (i, s) in body.iter().enumerate() {
                quats.push(f.update(s, dps_to_rad(s.gyr_dps), dt(i)));
            }
        });
        out.push((format!("filter {method}"), v));
    }
    let mut heading = Vec::with_capacity(n);
    out.push((
        "heading (12 vectors)".into(),
        time_per_sample(n, reps, || {
            let mut h = HeadingTracker::new();
            heading.clear();
            heading.extend(quats.iter().map(|q| h.update(q)));
        }),
    ));
    let mut events = Vec::new();
    out.push((
        "counters (8)".into(),
        time_per_sample(n, reps, || {
            let mut c = TurnCounters::new(&CounterParams::default());
            events.clear();
            for (s, &h) in body.iter().zip(&heading) {
                c.push(s.t_s, h, &mut events);
            }
        }),
    ));
    for method in [Method::Imu, Method::Marg] {
        let mut events = Vec::new();
        let v = time_per_sample(n, reps, || {
            let mut f = OrientationFilter::new(method, 0.03);
            f.initialise(body[0].acc_g, body[0].mag_ut);
            let mut h = HeadingTracker::new();
            let mut c = TurnCounters::new(&CounterParams::default());
            events.clear();
            for (i, s) in body.iter().enumerate() {
                let q = f.update(s, dps_to_rad(s.gyr_dps), dt(i));
                c.push(s.t_s, h.update(&q), &mut events);
            }
        });
        out.push((format!("fusion {method} + heading + counters, in step"), v));
        // As `analyze` runs them: heading and counters LAG samples behind the filter, so they
        // overlap with its dependency chain (core/src/pipeline/lag.rs).
        const LAG: usize = 8;
        let v = time_per_sample(n, reps, || {
            let mut f = OrientationFilter::new(method, 0.03);
            f.initialise(body[0].acc_g, body[0].mag_ut);
            let mut h = HeadingTracker::new();
            let mut c = TurnCounters::new(&CounterParams::default());
            let mut ring = [(0.0, rotometer_core::orientation::Quaternion::IDENTITY); LAG];
            events.clear();
            for (i, s) in body.iter().enumerate() {
                let q = f.update(s, dps_to_rad(s.gyr_dps), dt(i));
                let slot = &mut ring[i % LAG];
                if i >= LAG {
                    c.push(slot.0, h.update(&slot.1), &mut events);
                }
                *slot = (s.t_s, q);
            }
            for i in n.saturating_sub(LAG)..n {
                let (t, q) = ring[i % LAG];
                c.push(t, h.update(&q), &mut events);
            }
        });
        out.push((format!("fusion {method} + heading + counters, lag {LAG}"), v));
    }
    out
}

/// The run with the median time, carrying the largest peak RSS of all runs (memory does not
/// drift with the machine's speed; the largest is the figure to hold against the target).
fn median_run(mut runs: Vec<ChildFigures>) -> ChildFigures {
    let peak = runs.iter().map(|c| c.peak_rss_mb).fold(0.0, f64::max);
    runs.sort_by(|a, b| a.elapsed_s.total_cmp(&b.elapsed_s));
    let mut m = runs.swap_remove(runs.len() / 2);
    m.peak_rss_mb = peak;
    m
}

fn run_child(mode: &str, file: &Path) -> anyhow::Result<ChildFigures> {
    let exe = std::env::current_exe()?;
    let out = std::process::Command::new(exe)
        .args(["bench", "--child", mode, "--file"])
        .arg(file)
        .output()?;
    anyhow::ensure!(
        out.status.success(),
        "bench child failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(serde_json::from_slice(&out.stdout)?)
}

/// Reads a recording to its end and counts its samples: with the full read (the parse-only
/// figure) or, with `skim`, the upload check's read (`SampleSource::skim_block`).
fn count_through(file: &Path, skim: bool) -> anyhow::Result<u64> {
    let mut src = open_recording(file)?;
    let mut buf = Vec::with_capacity(8192);
    let mut samples = 0u64;
    loop {
        let n = if skim {
            src.skim_block(&mut buf, 8192)?.samples
        } else {
            buf.clear();
            src.read_block(&mut buf, 8192)?
        };
        if n == 0 {
            return Ok(samples);
        }
        samples += n as u64;
    }
}

/// One whole analysis, as `rotometer analyze` runs it, then its peak resident memory.
fn child(mode: &str, file: &Path) -> anyhow::Result<()> {
    let t = Instant::now();
    if mode == "parse" || mode == "check" {
        // Parsing alone (for profiling the reader): `bench --child parse --file F`; the
        // upload check's read: `--child check`.
        let samples = count_through(file, mode == "check")?;
        let elapsed_s = t.elapsed().as_secs_f64();
        let mb = std::fs::metadata(file)?.len() as f64 / 1e6;
        println!(
            "{}",
            serde_json::json!({"elapsed_s": elapsed_s, "samples": samples, "mb_per_s": mb / elapsed_s})
        );
        return Ok(());
    }
    let src = open_recording(file)?;
    let config = rotometer_core::AnalysisConfig::default();
    let report = if mode == "threaded" {
        let mut s = rotometer_core::source_thread::ThreadedSource::spawn(src);
        rotometer_core::analyze(&mut s, &config, &mut rotometer_core::pipeline::NoObserver)?
    } else {
        let mut s = src;
        rotometer_core::analyze(&mut s, &config, &mut rotometer_core::pipeline::NoObserver)?
    };
    let json = serde_json::to_vec(&report)?;
    let elapsed_s = t.elapsed().as_secs_f64();
    std::hint::black_box(json);
    let f = ChildFigures {
        elapsed_s,
        peak_rss_mb: peak_rss_kb()? as f64 / 1024.0,
        turns: report.turns.len(),
    };
    println!("{}", serde_json::to_string(&f)?);
    Ok(())
}

/// Peak resident set size of this process (VmHWM), kB.
fn peak_rss_kb() -> anyhow::Result<u64> {
    let status = std::fs::read_to_string("/proc/self/status")?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .context("VmHWM not found in /proc/self/status")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(elapsed_s: f64, peak_rss_mb: f64) -> ChildFigures {
        ChildFigures {
            elapsed_s,
            peak_rss_mb,
            turns: 563,
        }
    }

    /// The reported run is the one with the median time; its memory is the largest of all.
    #[test]
    fn median_run_takes_the_middle_time_and_the_largest_memory() {
        let m = median_run(vec![
            run(1.3, 19.0),
            run(0.8, 21.5),
            run(0.9, 19.2),
            run(1.0, 19.1),
            run(0.7, 19.3),
        ]);
        assert_eq!(m.elapsed_s, 0.9);
        assert_eq!(m.peak_rss_mb, 21.5);
        assert_eq!(median_run(vec![run(2.0, 1.0)]).elapsed_s, 2.0);
    }

    /// Every pass is timed: the median lies within the range, and `f` runs `reps` times.
    #[test]
    fn rates_are_the_median_and_range_of_every_pass() {
        let mut calls = 0;
        let r = time_per_sample(1000, 7, || {
            calls += 1;
            std::thread::sleep(std::time::Duration::from_micros(200 * calls));
        });
        assert_eq!(calls, 7);
        assert!(r.min <= r.median && r.median <= r.max, "{r:?}");
        assert!(r.max > r.min, "{r:?}");
    }
}
