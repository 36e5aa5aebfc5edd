//! `rotometer convert IN [--mapping M] --out OUT.csv`: any readable recording as canonical CSV.
//!
//! The metadata (absolute start time of `t_s = 0`, device id, rate, ranges, annotations) goes
//! into `# key: value` header comments (see `rotometer_core::formats::canonical_writer`);
//! `--sidecar` also writes `OUT.csv.meta.json` with the metadata and the reader's warnings.
//! The output is written to `OUT.csv.partial` and renamed only when the whole input was read:
//! a rejected recording never leaves a half-written CSV behind.

use super::info::{Timing, load_mapping};
use anyhow::Context;
use rotometer_core::formats::canonical_writer::CanonicalCsvWriter;
use rotometer_core::formats::open_path_with;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Arguments of `rotometer convert`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording: CWA, canonical CSV, or CSV with --mapping; may be .gz/.zst compressed.
    pub input: PathBuf,
    /// JSON column mapping for a foreign CSV (see docs/formats.md).
    #[arg(long)]
    pub mapping: Option<PathBuf>,
    /// Output canonical CSV.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write OUT.meta.json (metadata, sample count, warnings).
    #[arg(long)]
    pub sidecar: bool,
    /// CWA sample timing: `converter` (as OpenMovement's cwa-convert) or `fractional`.
    #[arg(long, value_enum, default_value = "converter")]
    pub cwa_timing: Timing,
    /// Overwrite OUT if it exists.
    #[arg(long)]
    pub force: bool,
}

/// Samples per block while converting.
const BLOCK: usize = 65_536;

#[derive(Serialize)]
struct Sidecar<'a> {
    meta: &'a rotometer_core::RecordingMeta,
    samples: u64,
    warnings: &'a [rotometer_core::Warning],
}

fn partial_path(out: &Path) -> PathBuf {
    let mut p = out.as_os_str().to_owned();
    p.push(".partial");
    PathBuf::from(p)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let inputs: Vec<&Path> = [Some(&args.input), args.mapping.as_ref()]
        .into_iter()
        .flatten()
        .map(|p| p.as_path())
        .collect();
    super::input::refuse_overwriting_input("--out", &args.out, &inputs)?;
    if args.out.exists() && !args.force {
        anyhow::bail!("{} exists; use --force to overwrite", args.out.display());
    }
    let mapping = load_mapping(args.mapping.as_ref())?;
    let mut src = open_path_with(&args.input, mapping.as_ref(), &args.cwa_timing.options())?;
    let meta = src.meta().clone();
    let tmp = partial_path(&args.out);
    let result = (|| -> anyhow::Result<u64> {
        let file = std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        let mut w = CanonicalCsvWriter::new(file, &meta, meta.has_magnetometer)
            .with_context(|| format!("writing {}", tmp.display()))?;
        let mut buf = Vec::with_capacity(BLOCK);
        loop {
            buf.clear();
            if src.read_block(&mut buf, BLOCK)? == 0 {
                break;
            }
            w.write(&buf).with_context(|| format!("writing {}", tmp.display()))?;
        }
        let rows = w.rows();
        w.finish()
            .and_then(|f| f.sync_all())
            .with_context(|| format!("writing {}", tmp.display()))?;
        Ok(rows)
    })();
    let rows = match result {
        Ok(rows) => rows,
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
    };
    std::fs::rename(&tmp, &args.out)
        .with_context(|| format!("renaming {} to {}", tmp.display(), args.out.display()))?;
    let warnings = src.warnings().to_vec();
    if args.sidecar {
        let mut p = args.out.as_os_str().to_owned();
        p.push(".meta.json");
        let side = Sidecar {
            meta: &meta,
            samples: rows,
            warnings: &warnings,
        };
        std::fs::write(&p, serde_json::to_string_pretty(&side)? + "\n")
            .with_context(|| format!("writing {}", PathBuf::from(&p).display()))?;
    }
    eprintln!(
        "{}: {rows} samples written to {} ({} warning(s))",
        args.input.display(),
        args.out.display(),
        warnings.len()
    );
    for w in &warnings {
        eprintln!("  warning [{}]: {}", w.kind, w.message);
    }
    Ok(())
}
