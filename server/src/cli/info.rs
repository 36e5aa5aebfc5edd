//! `rotometer info IN`: a recording's metadata (device id, start, rate, ranges), its sample
//! count, duration and gaps, and every reader warning — as text or `--json`.

use anyhow::Context;
use rotometer_core::formats::summary::RecordingSummary;
use rotometer_core::formats::{CwaOptions, CwaTiming, Mapping, OpenOptions, open_path_with};
use std::path::PathBuf;

/// Arguments of `rotometer info`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording: CWA, canonical CSV, or CSV with --mapping; may be .gz/.zst compressed.
    pub input: PathBuf,
    /// JSON column mapping for a foreign CSV (see docs/formats.md).
    #[arg(long)]
    pub mapping: Option<PathBuf>,
    /// CWA sample timing: `converter` (as OpenMovement's cwa-convert) or `fractional`.
    #[arg(long, value_enum, default_value = "converter")]
    pub cwa_timing: Timing,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// CWA timing choice on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Timing {
    Converter,
    Fractional,
}

impl Timing {
    pub fn options(self) -> OpenOptions {
        OpenOptions {
            cwa: CwaOptions {
                timing: match self {
                    Timing::Converter => CwaTiming::Converter,
                    Timing::Fractional => CwaTiming::Fractional,
                },
            },
            ..OpenOptions::default()
        }
    }
}

/// Loads `--mapping` if given.
pub fn load_mapping(path: Option<&PathBuf>) -> anyhow::Result<Option<Mapping>> {
    path.map(|p| Mapping::from_path(p).map_err(anyhow::Error::from))
        .transpose()
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mapping = load_mapping(args.mapping.as_ref())?;
    let mut src = open_path_with(&args.input, mapping.as_ref(), &args.cwa_timing.options())?;
    let summary = RecordingSummary::scan(&mut *src)?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).context("serialising the summary")?
        );
    } else {
        print!("{}", summary.to_text());
    }
    Ok(())
}
