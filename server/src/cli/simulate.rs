//! `rotometer simulate`: generate a simulated recording (canonical CSV) and its ground truth.
//!
//! The recording streams to disk (constant memory: a 24-hour, 50 Hz, 10-channel day is 311 MB
//! of CSV and needs 7.5 MB peak RSS). Every output is written under a temporary name and renamed when complete,
//! so a failed or interrupted run never leaves a half-written file behind.

use anyhow::{Context, bail};
use rotometer_core::sim::presets::PRESET_NAMES;
use rotometer_core::sim::{Scenario, SensorErrors, SimOptions, preset, write_recording};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Recordings up to this long keep the full-rate heading in the truth JSON by default, s;
/// longer ones keep 1 Hz (a day at full rate would be a ~90 MB JSON array).
const FULL_RATE_TRUTH_MAX_S: f64 = 2.0 * 3600.0;
/// Truth heading rate for long recordings, Hz.
const LONG_TRUTH_RATE_HZ: f64 = 1.0;

/// Arguments of `rotometer simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in scenario: walk (~2.5 min of left/right turns), day24h (a whole day) or
    /// paper-path (the paper's ~1 km validation path). Default walk.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(PRESET_NAMES), conflicts_with = "scenario")]
    pub preset: Option<String>,
    /// Scenario JSON file (see docs/simulator.md; `--print-scenario` shows a preset's).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Seed of all random choices (overrides the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Sampling rate, Hz (overrides the scenario's; default 50).
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Length, s: cuts the path, or repeats it when longer.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Standard deviation of the sample-instant jitter, s.
    #[arg(long)]
    pub jitter_s: Option<f64>,
    /// An error-free device (no bias, scale, noise, drift or quantisation).
    #[arg(long)]
    pub ideal_sensor: bool,
    /// Leave out the magnetometer channels (seven columns, like an AX6).
    #[arg(long)]
    pub no_mag: bool,
    /// The recording to write (canonical CSV).
    #[arg(long, required_unless_present = "print_scenario")]
    pub out: Option<PathBuf>,
    /// Ground-truth JSON to write (true heading, true turn events, true sensor errors, …).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Rate of the true heading series in the truth JSON, Hz. Default: every sample for
    /// recordings up to 2 h, 1 Hz for longer ones. (True events always use every sample.)
    #[arg(long)]
    pub truth_rate_hz: Option<f64>,
    /// Write the calibration profile a realistic calibration session of this device would give
    /// (for `rotometer analyze --calibration`).
    #[arg(long)]
    pub calibration_out: Option<PathBuf>,
    /// Also write a simulated calibration session of the recording's device (canonical CSV,
    /// 100 Hz: the six faces, the turns and the free rotation of docs/calibration.md, with the
    /// scenario's sensor errors — bias, scale, cross-axis, hard and soft iron, noise — and
    /// seed), for `rotometer calibrate` or a session upload to the server: the profile it gives
    /// fits the recording.
    #[arg(long)]
    pub calibration_session_out: Option<PathBuf>,
    /// Device id written in the calibration session's header (default: the recording's,
    /// `sim-<scenario>-<seed>`); the server refuses a session of another device than the one it
    /// is uploaded for.
    #[arg(long, requires = "calibration_session_out")]
    pub session_device_id: Option<String>,
    /// Print the scenario (after overrides) as JSON and exit.
    #[arg(long)]
    pub print_scenario: bool,
}

impl Args {
    /// The scenario these arguments describe.
    pub fn scenario(&self) -> anyhow::Result<Scenario> {
        let mut sc = match (&self.scenario, &self.preset) {
            (Some(path), _) => {
                let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
                Scenario::from_json(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?
            }
            (None, name) => {
                let name = name.as_deref().unwrap_or("walk");
                preset(name).with_context(|| format!("unknown preset '{name}'"))?
            }
        };
        if let Some(s) = self.seed {
            sc.seed = s;
        }
        if let Some(r) = self.rate_hz {
            sc.rate_hz = r;
        }
        if let Some(d) = self.duration_s {
            sc.duration_s = Some(d);
        }
        if let Some(j) = self.jitter_s {
            sc.timestamp_jitter_s = j;
        }
        if self.ideal_sensor {
            sc.sensor = SensorErrors::ideal();
        }
        if self.no_mag {
            sc.magnetometer = false;
        }
        sc.validate()?;
        Ok(sc)
    }
}

/// Creates `<dir>/.<name>.partial` for writing; rename it with [`commit`] when complete.
fn partial(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial"))
}

fn commit(tmp: &Path, path: &Path) -> anyhow::Result<()> {
    std::fs::rename(tmp, path).with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
}

/// Writes `text` to `path` through a temporary file.
fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    let tmp = partial(path);
    let result = std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result?;
    commit(&tmp, path)
}

/// Writes a simulated calibration session of the scenario's device (its own sensor errors,
/// [`Scenario::calibration_session`]), stamped `device_id`, through a temporary file.
fn write_session(path: &Path, sc: &Scenario, device_id: String) -> anyhow::Result<()> {
    use rotometer_core::calibration::sim_session::simulate_session;
    use rotometer_core::formats::canonical_writer::CanonicalCsvWriter;
    let sim = simulate_session(&sc.calibration_session());
    let mut meta = sim.meta.clone();
    meta.device_id = Some(device_id);
    let tmp = partial(path);
    let result = (|| -> anyhow::Result<()> {
        let file = std::io::BufWriter::new(
            std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?,
        );
        let mut w = CanonicalCsvWriter::new(file, &meta, meta.has_magnetometer)?;
        w.write(&sim.samples)?;
        let mut file = w.finish()?;
        file.flush()?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e.context(format!("writing {}", path.display())));
    }
    commit(&tmp, path)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(scenario) = &args.scenario {
        for (flag, out) in [
            ("--out", &args.out),
            ("--truth", &args.truth),
            ("--calibration-out", &args.calibration_out),
            ("--calibration-session-out", &args.calibration_session_out),
        ] {
            if let Some(out) = out {
                super::input::refuse_overwriting_input(flag, out, &[scenario.as_path()])?;
            }
        }
    }
    let sc = args.scenario()?;
    if args.print_scenario {
        let stdout = std::io::stdout();
        let mut out = stdout.lock();
        serde_json::to_writer_pretty(&mut out, &sc)?;
        writeln!(out)?;
        return Ok(());
    }
    let Some(out_path) = args.out.as_deref() else {
        bail!("--out is required (the recording to write)");
    };
    if let Some(r) = args.truth_rate_hz
        && !(r.is_finite() && r > 0.0)
    {
        bail!("--truth-rate-hz must be a positive number, got {r}");
    }
    let sim_probe = rotometer_core::sim::Simulator::new(&sc, SimOptions::default())?;
    let duration_s = sim_probe.duration_s();
    drop(sim_probe);
    let options = SimOptions {
        truth_heading_rate_hz: args
            .truth_rate_hz
            .or((duration_s > FULL_RATE_TRUTH_MAX_S).then_some(LONG_TRUTH_RATE_HZ)),
    };

    let tmp = partial(out_path);
    let file = std::fs::File::create(&tmp).with_context(|| {
        format!(
            "cannot create {} (written as {} first)",
            out_path.display(),
            tmp.display()
        )
    })?;
    let written = write_recording(&sc, options, file);
    let (truth, bytes) = match written {
        Ok(v) => v,
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            return Err(anyhow::Error::new(e).context(format!("writing {}", out_path.display())));
        }
    };
    commit(&tmp, out_path)?;

    if let Some(p) = &args.truth {
        write_text(p, &truth.to_json())?;
    }
    if let Some(p) = &args.calibration_out {
        let mut profile = truth.estimated_calibration_profile.clone();
        profile.device_id = Some(format!("sim-{}-{}", sc.name, sc.seed));
        write_text(p, &serde_json::to_string_pretty(&profile)?)?;
    }

    if let Some(p) = &args.calibration_session_out {
        let id = args
            .session_device_id
            .clone()
            .unwrap_or_else(|| format!("sim-{}-{}", sc.name, sc.seed));
        write_session(p, &sc, id)?;
    }

    let mut err = std::io::stderr().lock();
    writeln!(
        err,
        "wrote {}: {} samples, {:.1} s at {} Hz, {} channels, {:.1} MB",
        out_path.display(),
        truth.samples,
        truth.duration_s,
        sc.rate_hz,
        if sc.magnetometer { 10 } else { 7 },
        bytes as f64 / 1e6
    )?;
    writeln!(
        err,
        "scenario {} (seed {}): {:.0} m walked, {:.0} s stepping, mounting {}",
        sc.name, sc.seed, truth.distance_m, truth.ambulatory_s, truth.mounting
    )?;
    let counts: Vec<String> = ["90", "180", "270", "360"]
        .iter()
        .map(|l| {
            let c = truth.counts.get(*l).copied().unwrap_or_default();
            format!("{l}°: L{} R{}", c.left, c.right)
        })
        .collect();
    writeln!(err, "true turns: {}", counts.join(", "))?;
    if let Some(p) = &args.truth {
        writeln!(err, "wrote {} (heading at {} Hz)", p.display(), truth.heading.rate_hz)?;
    }
    if let Some(p) = &args.calibration_out {
        writeln!(err, "wrote {} (estimated calibration profile)", p.display())?;
    }
    if let Some(p) = &args.calibration_session_out {
        writeln!(err, "wrote {} (simulated calibration session)", p.display())?;
    }
    Ok(())
}
