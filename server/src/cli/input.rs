//! Opening recordings for the offline subcommands.

use anyhow::Context;
use rotometer_core::SampleSource;
use rotometer_core::formats::CanonicalCsvReader;
use std::path::Path;

/// Opens a recording file for streaming. (Canonical CSV for now; the formats work adds CWA,
/// mapped CSV and compressed input through `rotometer_core::formats`.)
pub fn open_recording(path: &Path) -> anyhow::Result<Box<dyn SampleSource + Send>> {
    let file = std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let name = path.display().to_string();
    let reader = CanonicalCsvReader::new(std::io::BufReader::with_capacity(0, file), &name)?.with_total_bytes(len);
    Ok(Box::new(reader))
}
