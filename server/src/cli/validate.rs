//! `rotometer validate`: the paper's Table 2 method on recordings of a known path, and the
//! simulated validation campaign (docs/validation.md).

use super::input::open_recording_mapped;
use anyhow::Context;
use rotometer_core::calibration::CalibrationProfile;
use rotometer_core::counter::CounterParams;
use rotometer_core::mounting::MountingSpec;
use rotometer_core::orientation::Method;
use rotometer_core::validation::{
    self, AlignParams, ClassifyParams, RecordingValidation, ReferencePath, ValidationParams, ValidationReport, campaign,
};
use rotometer_server::validation::{ValidationInput, ValidationOptions, validate_recordings};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `rotometer validate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Reference path JSON (legs and turns from a map; docs/validation.md).
    #[arg(long, required_unless_present = "campaign")]
    pub path: Option<PathBuf>,
    /// Recordings of subjects walking that path (any format `analyze` reads).
    #[arg(required_unless_present = "campaign")]
    pub recordings: Vec<PathBuf>,
    /// Methods to compare, comma-separated (table columns). Default: marg,imu,mag,raw when every
    /// recording has a magnetometer, else imu,raw.
    #[arg(long, value_delimiter = ',')]
    pub method: Vec<Method>,
    /// Method whose heading is aligned to the reference (once per recording; its warp is used
    /// for every method, as the paper aligned with MARG). Default: MARG with a calibration
    /// profile whose magnetometer passed, else IMU (`analyze`'s default method).
    #[arg(long)]
    pub align_method: Option<Method>,
    /// Calibration profile JSON for the device (applied to every method except raw).
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    /// Column mapping (JSON) for foreign CSV recordings.
    #[arg(long)]
    pub mapping: Option<PathBuf>,
    /// `auto` or signed sensor axes for body x,y,z, e.g. `-z,y,x`.
    /// (A value starting with `-` is taken as the value, so `--mounting -z,y,x` works as
    /// written, not only `--mounting=-z,y,x`.)
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub mounting: MountingSpec,
    /// Largest difference between a measured event's aligned time and its reference event, s.
    #[arg(long, default_value_t = validation::classify::DEFAULT_TOLERANCE_S)]
    pub tolerance_s: f64,
    /// Sakoe–Chiba band half-width, fraction of the longer series.
    #[arg(long, default_value_t = validation::dtw::DEFAULT_BAND_FRACTION)]
    pub band_fraction: f64,
    /// Rate the headings are decimated to for alignment, Hz.
    #[arg(long, default_value_t = validation::dtw::DEFAULT_ALIGN_RATE_HZ)]
    pub align_rate_hz: f64,
    /// What the alignment compares: `turn-rate` (derivative DTW, robust to heading offsets and
    /// drift) or `heading` (the heading values).
    #[arg(long, default_value = "turn-rate", value_parser = ["turn-rate", "heading"])]
    pub align_on: String,
    /// Print one JSON document instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Run the simulated validation campaign instead (paper-path preset, several subjects,
    /// MARG/IMU/MAG/RAW, six-sensor agreement); prints the product's figures beside the paper's.
    #[arg(long, conflicts_with_all = ["path", "recordings", "method", "align_method", "calibration", "mapping"])]
    pub campaign: bool,
    /// Campaign: number of simulated subjects (the paper: 8).
    #[arg(long, default_value_t = 8, requires = "campaign")]
    pub subjects: usize,
    /// Campaign: base seed (subject k uses seed + k).
    #[arg(long, default_value_t = 1, requires = "campaign")]
    pub seed: u64,
    /// Campaign: number of sensors carried together for the agreement experiment (the paper: 6;
    /// 0 skips it).
    #[arg(long, default_value_t = 6, requires = "campaign")]
    pub sensors: usize,
}

impl Args {
    fn params(&self) -> ValidationParams {
        ValidationParams {
            counter: CounterParams::default(),
            align: AlignParams {
                rate_hz: self.align_rate_hz,
                band_fraction: self.band_fraction,
                feature: if self.align_on == "heading" {
                    validation::align::AlignFeature::Heading
                } else {
                    validation::align::AlignFeature::TurnRate
                },
                ..AlignParams::default()
            },
            classify: ClassifyParams {
                tolerance_s: self.tolerance_s,
            },
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.tolerance_s.is_finite() && args.tolerance_s > 0.0) {
        anyhow::bail!("--tolerance-s must be a positive number of seconds");
    }
    if !(args.band_fraction.is_finite() && args.band_fraction > 0.0 && args.band_fraction <= 1.0) {
        anyhow::bail!("--band-fraction must be in (0, 1]");
    }
    if !(args.align_rate_hz.is_finite() && args.align_rate_hz > 0.0) {
        anyhow::bail!("--align-rate-hz must be a positive number");
    }
    if args.campaign {
        return run_campaign(&args);
    }
    let report = validate_files(&args)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &report)?;
        writeln!(out)?;
    } else {
        write_report(&mut out, &report)?;
    }
    Ok(())
}

/// Validates the recordings named in `args` against its reference path (the code the server's
/// `validate` job runs too: [`rotometer_server::validation::validate_recordings`]).
pub fn validate_files(args: &Args) -> anyhow::Result<ValidationReport> {
    let path_file = args.path.as_ref().context("--path is required")?;
    let name = path_file.display().to_string();
    let text = std::fs::read_to_string(path_file).with_context(|| format!("cannot read {name}"))?;
    let reference = ReferencePath::from_json(&text, &name)?;
    let calibration = match &args.calibration {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
            Some(CalibrationProfile::from_json(&text).with_context(|| p.display().to_string())?)
        }
        None => None,
    };
    let inputs: Vec<ValidationInput<'_>> = args
        .recordings
        .iter()
        .map(|r| ValidationInput {
            source: r.display().to_string(),
            open: Box::new(move || open_recording_mapped(r, args.mapping.as_deref())),
            calibration: calibration.clone(),
            mounting: args.mounting.clone(),
        })
        .collect();
    let options = ValidationOptions {
        methods: args.method.clone(),
        align_method: args.align_method,
        params: args.params(),
    };
    validate_recordings(&reference, &name, &inputs, &options, &mut |_| {})
}

/// The human-readable report: reference counts, one line per recording and method, the table.
pub fn write_report(out: &mut impl Write, r: &ValidationReport) -> std::io::Result<()> {
    writeln!(
        out,
        "reference path '{}': {:.0} s, {} turns; reference counts (L/R):{}",
        r.reference.name,
        r.reference.duration_s,
        r.reference.turns,
        r.reference
            .counts
            .iter()
            .map(|(k, c)| (k.parse::<u32>().unwrap_or(0), format!(" {k}° {}/{}", c.left, c.right)))
            .collect::<std::collections::BTreeMap<_, _>>()
            .into_values()
            .collect::<String>()
    )?;
    write_recordings(out, &r.recordings)?;
    writeln!(out)?;
    r.table.write_text(out)
}

/// One line per recording and method: true / false positive / missed and the total error rate
/// per level.
pub fn write_recordings(out: &mut impl Write, recs: &[RecordingValidation]) -> std::io::Result<()> {
    writeln!(
        out,
        "{:<28} {:<6} {}",
        "recording (aligned with)",
        "method",
        rotometer_core::counter::LEVELS_DEG
            .iter()
            .map(|l| format!("{:>22}", format!("{l}°: T/FP/miss  err%")))
            .collect::<String>()
    )?;
    for rec in recs {
        let label = match &rec.alignment {
            Some(a) => format!(
                "{} ({}, ±{:.1}°)",
                short(&rec.source, 14),
                rec.alignment_method,
                a.mean_abs_diff_deg
            ),
            None => short(&rec.source, 28),
        };
        for m in &rec.methods {
            write!(out, "{label:<28} {:<6} ", m.method)?;
            for l in rotometer_core::counter::LEVELS_DEG {
                let c = &m.classification.levels[&l.to_string()].total;
                write!(
                    out,
                    "{:>22}",
                    format!(
                        "{}/{}/{} {:>6}",
                        c.tally.true_,
                        c.tally.false_positive,
                        c.tally.missed,
                        validation::table::fmt_opt(c.error_rate_pct, false)
                    )
                )?;
            }
            writeln!(out)?;
        }
    }
    Ok(())
}

/// The last `n` characters of a file name.
fn short(s: &str, n: usize) -> String {
    let c: Vec<char> = s.chars().collect();
    if c.len() <= n {
        s.to_string()
    } else {
        format!("…{}", c[c.len() - (n - 1)..].iter().collect::<String>())
    }
}

/// `--campaign`: the simulated validation campaign.
fn run_campaign(args: &Args) -> anyhow::Result<()> {
    let config = campaign::CampaignConfig {
        subjects: args.subjects,
        seed: args.seed,
        sensors: args.sensors,
        params: args.params(),
        ..campaign::CampaignConfig::default()
    };
    if config.subjects == 0 {
        anyhow::bail!("--subjects must be at least 1");
    }
    let report = campaign::run(&config, &mut |step| eprintln!("{step}"))?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &report)?;
        writeln!(out)?;
    } else {
        report.write_text(&mut out)?;
    }
    Ok(())
}
