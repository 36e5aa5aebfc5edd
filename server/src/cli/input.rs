//! Opening recordings for the offline subcommands.

use anyhow::Context;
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
        Some(m) => Some(Mapping::from_path(m).with_context(|| format!("mapping {}", m.display()))?),
        None => None,
    };
    Ok(formats::open_path(path, mapping.as_ref())?)
}
