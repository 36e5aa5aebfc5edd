//! `rotometer analyze`: count turns in one recording, offline.

use super::input::open_recording_mapped;
use anyhow::Context;
use rotometer_core::calibration::CalibrationProfile;
use rotometer_core::mounting::MountingSpec;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisChoices, AnalysisConfig, GyroBiasMode, NoObserver, Observer, analyze};
use rotometer_core::report::AnalysisReport;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `rotometer analyze`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The recording: canonical CSV, Axivity CWA, a foreign CSV with --mapping; gzip/zstd too.
    pub file: PathBuf,
    /// Column mapping (JSON) for a foreign CSV layout (docs/formats.md).
    #[arg(long)]
    pub mapping: Option<PathBuf>,
    /// Sensor combination: marg, imu, raw or mag. Default: MARG with a calibration profile whose
    /// magnetometer passed, else IMU.
    #[arg(long)]
    pub method: Option<Method>,
    /// Madgwick gain β, rad/s (default 0.03; 1.0 for mag).
    #[arg(long)]
    pub beta: Option<f64>,
    /// Calibration profile JSON (`rotometer calibrate` writes one).
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    /// `auto` (vertical axis from gravity) or signed sensor axes for body x,y,z, e.g. `-z,y,x`.
    /// (A value starting with `-` is taken as the value, so `--mounting -z,y,x` works as
    /// written, not only `--mounting=-z,y,x`.)
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub mounting: MountingSpec,
    /// `auto`: estimate the gyroscope zero-rate offset from motionless periods (running mean);
    /// `track`: re-estimate it at each rest period and interpolate between them (120 s
    /// look-ahead); `off`: do not. Default auto (off for --method raw).
    #[arg(long)]
    pub gyro_bias: Option<GyroBiasMode>,
    /// Print one JSON document instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the full-rate heading as CSV (`t_s,heading_deg`).
    #[arg(long)]
    pub heading_out: Option<PathBuf>,
    /// Rate of the decimated heading series in the JSON output, Hz. Above the recording's own
    /// rate each heading is repeated until the next sample (no interpolation).
    #[arg(long, default_value_t = 5.0)]
    pub heading_rate_hz: f64,
    /// Largest time step integrated, s; a longer one is a gap.
    #[arg(long, default_value_t = 0.1)]
    pub max_gap_s: f64,
    /// `on`: count turns only inside detected walking segments (docs/ambulation.md); `off`:
    /// count over all data.
    #[arg(long, default_value = "on")]
    pub ambulation: rotometer_core::ambulation::AmbulationMode,
    /// Walking-detector parameters (JSON, the `AmbulationParams` of docs/ambulation.md: any
    /// subset, missing ones take their defaults), for a study's population. The report's
    /// `ambulation.params` records the set used.
    #[arg(long, value_name = "FILE.json")]
    pub ambulation_params: Option<PathBuf>,
}

/// Reads a walking-parameter file; errors name the file and the field.
pub fn read_ambulation_params(path: &std::path::Path) -> anyhow::Result<rotometer_core::ambulation::AmbulationParams> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    rotometer_core::ambulation::AmbulationParams::from_json(&text)
        .with_context(|| format!("{}: not a usable set of ambulation parameters", path.display()))
}

impl Args {
    /// The analysis configuration these arguments describe.
    pub fn config(&self) -> anyhow::Result<AnalysisConfig> {
        let calibration = match &self.calibration {
            Some(p) => {
                let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
                Some(CalibrationProfile::from_json(&text).with_context(|| p.display().to_string())?)
            }
            None => None,
        };
        let ambulation_params = match &self.ambulation_params {
            Some(p) => read_ambulation_params(p)?,
            None => Default::default(),
        };
        Ok(AnalysisChoices {
            method: self.method,
            beta: self.beta,
            calibration,
            mounting: Some(self.mounting.clone()),
            gyro_bias: self.gyro_bias,
            heading_rate_hz: Some(self.heading_rate_hz),
            max_gap_s: Some(self.max_gap_s),
            ambulation: Some(self.ambulation),
            ambulation_params: Some(ambulation_params),
        }
        .config()?)
    }
}

/// Writes `t_s,heading_deg` lines through a buffer.
struct HeadingCsv<W: Write> {
    out: W,
    error: Option<std::io::Error>,
}

impl<W: Write> Observer for HeadingCsv<W> {
    fn heading(&mut self, t_s: f64, heading_deg: f64) {
        if self.error.is_none()
            && let Err(e) = writeln!(self.out, "{t_s},{heading_deg:.4}")
        {
            self.error = Some(e);
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let report = report(&args)?;
    // Buffered: stdout is line-buffered, and the pretty JSON has a line per heading value — a
    // whole day's report (432 000 values at 5 Hz) went out in as many `write` calls.
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    if args.json {
        serde_json::to_writer_pretty(&mut out, &report)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &report)?;
    }
    out.flush()?;
    Ok(())
}

/// Analyses the recording the arguments name (writing `--heading-out` on the way).
pub fn report(args: &Args) -> anyhow::Result<AnalysisReport> {
    if let Some(out) = &args.heading_out {
        let inputs: Vec<&std::path::Path> = [
            Some(&args.file),
            args.mapping.as_ref(),
            args.calibration.as_ref(),
            args.ambulation_params.as_ref(),
        ]
        .into_iter()
        .flatten()
        .map(|p| p.as_path())
        .collect();
        super::input::refuse_overwriting_input("--heading-out", out, &inputs)?;
    }
    let config = args.config()?;
    // Parsing runs on a second thread, overlapping the sequential filter chain.
    let mut source = rotometer_core::source_thread::ThreadedSource::spawn(open_recording_mapped(
        &args.file,
        args.mapping.as_deref(),
    )?);
    let report = match &args.heading_out {
        Some(path) => {
            // Written to a temporary name and renamed at the end: never a half-written file.
            let tmp = path.with_extension("csv.partial");
            let file = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
            let mut obs = HeadingCsv {
                out: std::io::BufWriter::new(file),
                error: None,
            };
            writeln!(obs.out, "t_s,heading_deg")?;
            let result = analyze(&mut source, &config, &mut obs);
            let report = match result {
                Ok(r) => r,
                Err(e) => {
                    let _ = std::fs::remove_file(&tmp);
                    return Err(e.into());
                }
            };
            if let Some(e) = obs.error {
                let _ = std::fs::remove_file(&tmp);
                return Err(anyhow::Error::new(e).context(format!("writing {}", tmp.display())));
            }
            obs.out.flush()?;
            std::fs::rename(&tmp, path).with_context(|| {
                let _ = std::fs::remove_file(&tmp);
                format!("cannot write {}", path.display())
            })?;
            report
        }
        None => analyze(&mut source, &config, &mut NoObserver)?,
    };
    Ok(report)
}

/// The human-readable summary.
pub fn write_table(out: &mut impl Write, r: &AnalysisReport) -> std::io::Result<()> {
    let i = &r.input;
    writeln!(
        out,
        "{}: {} samples, {:.1} s at {:.2} Hz, {} gap(s)",
        i.source,
        i.samples,
        i.duration_s,
        i.rate_hz,
        i.gaps.len()
    )?;
    let m = &r.method;
    writeln!(
        out,
        "method {} (β = {}; {}), mounting {} [{}], gyro offset {} {:?} °/s from {} rest window(s), max drift {:.3} °/s",
        m.name,
        m.beta,
        m.method_reason.as_deref().unwrap_or(""),
        m.mounting,
        m.mounting_source,
        m.gyro_bias.mode,
        m.gyro_bias.initial_dps.map(|v| (v * 1000.0).round() / 1000.0),
        m.gyro_bias.rest_windows,
        m.gyro_bias.max_drift_dps
    )?;
    for w in &i.warnings {
        writeln!(out, "warning [{}]: {}", w.kind, w.message)?;
    }
    writeln!(out, "{} segment(s), {} turn event(s)", r.segments.len(), r.turns.len())?;
    if let Some(a) = &r.ambulation {
        writeln!(
            out,
            "walking {:.1} s ({} steps) of {:.1} s worn{}",
            a.walking_s,
            a.steps,
            a.wear_s,
            if a.walking_too_short {
                " — too little walking for a laterality estimate"
            } else {
                ""
            }
        )?;
    }
    writeln!(out, "{:>6} {:>6} {:>6} {:>7}", "level", "left", "right", "LI")?;
    // The counts are keyed by the level's text (JSON object keys), which sorts "90" last.
    let mut levels: Vec<_> = r.counts.iter().collect();
    levels.sort_by_key(|(level, _)| level.parse::<u32>().unwrap_or(u32::MAX));
    for (level, c) in levels {
        let li = c
            .laterality_index
            .map(|v| format!("{v:+.2}"))
            .unwrap_or_else(|| "—".into());
        writeln!(out, "{:>5}° {:>6} {:>6} {:>7}", level, c.left, c.right, li)?;
    }
    Ok(())
}
