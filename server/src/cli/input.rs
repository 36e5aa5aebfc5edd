//! Opening recordings for the offline subcommands.

use rotometer_core::formats::{self, BoxedSource, Mapping};
use std::path::Path;

/// Opens a recording of any supported format (canonical CSV, CWA, mapped CSV, gzip/zstd),
/// detected by content.
pub fn open_recording(path: &Path) -> anyhow::Result<BoxedSource> {
    open_recording_mapped(path, None)
}

/// [`open_recording`] with an optional column-mapping file for foreign CSVs.
pub fn open_recording_mapped(path: &Path, mapping: Option<&Path>) -> anyhow::Result<BoxedSource> {
    let mapping: Option<Mapping> = match mapping {
        // The error names the mapping file already.
        Some(m) => Some(Mapping::from_path(m)?),
        None => None,
    };
    Ok(formats::open_path(path, mapping.as_ref())?)
}

/// Refuses to write `out` over one of the command's own input files (the recording, a
/// session, a mapping, a profile): `analyze rec.csv --heading-out rec.csv` replaced the
/// recording with its heading, and `convert rec.cwa --out rec.cwa --force` the raw file with
/// CSV. `--force` allows replacing an older output, never an input.
pub fn refuse_overwriting_input(flag: &str, out: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    for input in inputs {
        if same_file(out, input) {
            anyhow::bail!(
                "{flag} {} is the input file {}: refusing to overwrite it (write the output elsewhere)",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Whether two paths name one existing file (also through links or `..`).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
        false
    }
    #[cfg(not(unix))]
    {
        matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_may_not_be_an_input() {
        let dir = tempfile::tempdir().unwrap();
        let rec = dir.path().join("rec.csv");
        std::fs::write(&rec, "x").unwrap();
        let other = dir.path().join("out.csv");
        let via_dots = dir.path().join(".").join("rec.csv");
        let err = refuse_overwriting_input("--heading-out", &via_dots, &[&other, &rec]).unwrap_err();
        assert!(err.to_string().contains("is the input file"), "{err}");
        #[cfg(unix)]
        {
            let link = dir.path().join("link.csv");
            std::os::unix::fs::symlink(&rec, &link).unwrap();
            assert!(refuse_overwriting_input("--out", &link, &[&rec]).is_err());
        }
        assert!(refuse_overwriting_input("--out", &other, &[&rec]).is_ok(), "a new file");
        std::fs::write(&other, "y").unwrap();
        assert!(
            refuse_overwriting_input("--out", &other, &[&rec]).is_ok(),
            "another existing file"
        );
    }
}
