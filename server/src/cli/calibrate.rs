//! `rotometer calibrate SESSION`: a calibration session (canonical CSV) → a device profile.
//!
//! The blocks of the session are detected (or taken from `--blocks`), the accelerometer,
//! gyroscope and magnetometer are fitted, and every check's findings are printed. A session that
//! fails a check writes no profile unless `--force` (the profile then carries the failing verdict
//! in its quality report). `--check` lists the session's blocks on a time line with their
//! verdicts and the protocol steps to repeat, and writes no profile. See docs/calibration.md.

use anyhow::{Context, bail};
use rotometer_core::SampleSource;
use rotometer_core::calibration::{BlockList, CalibrationOptions, calibrate, check};
use rotometer_core::source::read_all;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `rotometer calibrate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The raw calibration session (any readable recording, e.g. canonical CSV).
    pub session: PathBuf,
    /// Where to write the profile JSON; standard output when absent.
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Explicit block list (JSON) instead of detecting the blocks.
    #[arg(long)]
    pub blocks: Option<PathBuf>,
    /// Also fit a soft-iron ellipsoid to the magnetometer and use it when it passes.
    #[arg(long)]
    pub soft_iron: bool,
    /// Write the profile even when the session fails its checks.
    #[arg(long)]
    pub force: bool,
    /// Make magnetometer findings fatal (for studies that need MARG).
    #[arg(long)]
    pub require_magnetometer: bool,
    /// Whole turns per rotation block in your protocol.
    #[arg(long, default_value_t = 10)]
    pub turns: u32,
    /// Device id to store, overriding the one in the file's header.
    #[arg(long)]
    pub device_id: Option<String>,
    /// Also write the quality report (JSON) here — written for failing sessions too.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Check the session instead of writing a profile: every detected block on a time line
    /// (start/end, kind, axis and direction or face, turns, verdict and reason) and the steps
    /// to repeat, on standard output. Exits non-zero when the session fails.
    #[arg(long, conflicts_with_all = ["out", "force"])]
    pub check: bool,
    /// With --check: print the check as JSON.
    #[arg(long, requires = "check")]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let name = args.session.display().to_string();
    let inputs: Vec<&std::path::Path> = [Some(&args.session), args.blocks.as_ref()]
        .into_iter()
        .flatten()
        .map(|p| p.as_path())
        .collect();
    for (flag, out) in [("--out", &args.out), ("--report", &args.report)] {
        if let Some(out) = out {
            super::input::refuse_overwriting_input(flag, out, &inputs)?;
        }
    }
    let mut reader = super::input::open_recording(&args.session)?;
    // A session is a few minutes: held in memory (the fits need several passes over it).
    let samples = read_all(&mut reader)?;
    let mut meta = reader.meta().clone();
    for w in reader.warnings() {
        eprintln!("warning: {name}: {}", w.message);
    }
    if let Some(id) = &args.device_id {
        meta.device_id = Some(id.clone());
    }
    let blocks = match &args.blocks {
        None => None,
        Some(path) => {
            let bname = path.display().to_string();
            let text = std::fs::read_to_string(path).with_context(|| format!("{bname}: cannot read"))?;
            Some(BlockList::from_json(&text, &bname)?.resolve(&samples, &bname)?)
        }
    };
    let opts = CalibrationOptions {
        soft_iron: args.soft_iron,
        require_magnetometer: args.require_magnetometer,
        expected_turns: args.turns,
        ..CalibrationOptions::default()
    };
    if opts.expected_turns == 0 {
        bail!("--turns must be at least 1");
    }
    let mut cal = calibrate(&samples, &meta, blocks, &opts)?;
    if args.check {
        if let Some(path) = &args.report {
            write_atomically(path, &serde_json::to_string_pretty(&cal.report)?)?;
        }
        return print_check(&cal.report, &name, args.json);
    }
    eprint!("{}", cal.report.summary());
    if meta.device_id.is_none() {
        eprintln!(
            "note: the session names no device id (header '# device_id: …' or --device-id); the profile has none"
        );
    }
    if let Some(path) = &args.report {
        write_atomically(path, &serde_json::to_string_pretty(&cal.report)?)?;
    }
    if !cal.passed() && !args.force {
        let n = cal.report.verdict.reasons.iter().filter(|r| r.fatal).count();
        bail!("{name}: calibration session failed {n} check(s); no profile written (--force writes it anyway)");
    }
    rotometer_server::analysis::stamp_profile(&mut cal.profile);
    let json = serde_json::to_string_pretty(&cal.profile)?;
    match &args.out {
        Some(path) => {
            write_atomically(path, &json)?;
            eprintln!(
                "profile written to {}{}",
                path.display(),
                if cal.passed() {
                    ""
                } else {
                    " (FORCED: the session failed its checks)"
                }
            );
        }
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(json.as_bytes())?;
            out.write_all(b"\n")?;
        }
    }
    Ok(())
}

/// `--check`: the time line and the steps to repeat on standard output; an error (non-zero exit)
/// when the session fails.
fn print_check(report: &rotometer_core::calibration::QualityReport, name: &str, json: bool) -> anyhow::Result<()> {
    let text = if json {
        format!(
            "{}\n",
            serde_json::to_string_pretty(&check::session_check(report, name))?
        )
    } else {
        check::render(report, name)
    };
    std::io::stdout().lock().write_all(text.as_bytes())?;
    if !report.verdict.passed {
        let n = report.verdict.reasons.iter().filter(|r| r.fatal).count();
        bail!("{name}: calibration session failed {n} check(s); repeat the steps listed");
    }
    Ok(())
}

/// Writes via a temporary file and a rename, so a profile is never half-written.
fn write_atomically(path: &Path, text: &str) -> anyhow::Result<()> {
    let name = path.display().to_string();
    let tmp = path.with_extension("json.partial");
    std::fs::write(&tmp, format!("{text}\n")).with_context(|| format!("{name}: cannot write"))?;
    std::fs::rename(&tmp, path).with_context(|| format!("{name}: cannot write"))?;
    Ok(())
}
