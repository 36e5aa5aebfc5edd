//! Recording formats: the product's canonical CSV, Axivity CWA, foreign CSV through a mapping,
//! any of them gzip- or zstd-compressed — recognised by content, not by file name.
//!
//! Every subcommand and the server open recordings through [`open_path`] or [`open_reader`].

pub mod canonical_csv;
pub mod canonical_writer;
pub mod compressed;
pub mod cwa;
pub mod detect;
pub mod mapped_csv;
pub mod summary;
pub mod timefmt;
pub mod warnings;

mod canonical_bridge;

/// A field's text as an error message quotes it: at most [`SHOWN_CHARS`] characters, then `…`.
/// A 300 MB field without a line end made a 300 MB message.
pub(crate) fn shown(raw: &[u8]) -> String {
    let text = String::from_utf8_lossy(raw);
    let mut out: String = text.chars().take(SHOWN_CHARS).collect();
    if text.chars().nth(SHOWN_CHARS).is_some() {
        out.push('…');
    }
    out
}

/// Characters of a field quoted in an error message.
pub(crate) const SHOWN_CHARS: usize = 40;
mod line_check;
mod plain_decimal;

pub use canonical_csv::CanonicalCsvReader;
pub use compressed::{DecompressionBomb, DecompressionLimits};
pub use cwa::{CwaOptions, CwaReader, CwaTiming};
pub use detect::Detected;
pub use mapped_csv::{MappedCsvReader, Mapping, MappingError};

use crate::error::{Issue, Location, ReadError, Warning};
use crate::recording::RecordingMeta;
use crate::sample::Sample;
use crate::source::{SampleSource, Skimmed};
use serde::{Deserialize, Serialize};
use std::io::{Cursor, Read};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Bytes looked at to recognise a format (default 64 KiB: any sane CSV header fits).
pub const SNIFF_BYTES: usize = 64 * 1024;

/// Options of [`open_path_with`] / [`open_reader_with`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct OpenOptions {
    pub decompression: DecompressionLimits,
    pub cwa: CwaOptions,
}

/// A boxed source, as every opener returns it.
pub type BoxedSource = Box<dyn SampleSource + Send>;

/// Turns an I/O error into a [`ReadError`], keeping a compression-bomb refusal specific.
pub fn io_error(file: &str, e: std::io::Error) -> ReadError {
    if let Some(b) = e.get_ref().and_then(|inner| inner.downcast_ref::<DecompressionBomb>()) {
        return ReadError::Invalid {
            file: file.to_string(),
            issues: vec![Issue {
                at: Location {
                    file: file.to_string(),
                    byte_offset: Some(b.compressed),
                    ..Location::default()
                },
                reason: b.to_string(),
            }],
            total: 1,
        };
    }
    ReadError::Io {
        file: file.to_string(),
        error: e,
    }
}

/// Reads up to [`SNIFF_BYTES`] from the start of `input`.
fn read_prefix<R: Read>(input: &mut R, file: &str) -> Result<Vec<u8>, ReadError> {
    let mut prefix = Vec::with_capacity(SNIFF_BYTES);
    input
        .by_ref()
        .take(SNIFF_BYTES as u64)
        .read_to_end(&mut prefix)
        .map_err(|e| io_error(file, e))?;
    Ok(prefix)
}

/// Adds the raw-input progress and the input's compression to any source.
pub(crate) struct Wrapped {
    pub(crate) inner: BoxedSource,
    pub(crate) meta: RecordingMeta,
    pub(crate) consumed: Option<(Arc<AtomicU64>, u64)>,
}

impl std::fmt::Debug for Wrapped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Wrapped").field("meta", &self.meta).finish()
    }
}

impl SampleSource for Wrapped {
    fn meta(&self) -> &RecordingMeta {
        &self.meta
    }
    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        self.inner.read_block(out, max)
    }
    fn skim_block(&mut self, scratch: &mut Vec<Sample>, max: usize) -> Result<Skimmed, ReadError> {
        self.inner.skim_block(scratch, max)
    }
    fn warnings(&self) -> &[Warning] {
        self.inner.warnings()
    }
    fn progress(&self) -> Option<f64> {
        match &self.consumed {
            Some((c, total)) if *total > 0 => Some((c.load(Ordering::Relaxed) as f64 / *total as f64).min(1.0)),
            _ => self.inner.progress(),
        }
    }
}

/// Opens a recording file of any supported format (see [`open_reader_with`]).
pub fn open_path(path: &Path, mapping: Option<&Mapping>) -> Result<BoxedSource, ReadError> {
    open_path_with(path, mapping, &OpenOptions::default())
}

/// [`open_path`] with options. Progress is reported over the file's bytes.
pub fn open_path_with(path: &Path, mapping: Option<&Mapping>, options: &OpenOptions) -> Result<BoxedSource, ReadError> {
    open_path_named(path, &path.display().to_string(), mapping, options)
}

/// [`open_path_with`] for a file whose name is not its path: errors, warnings and the report's
/// `input.source` say `name` (the server opens a stored upload by its store path and names it
/// by the file name the user gave).
pub fn open_path_named(
    path: &Path,
    name: &str,
    mapping: Option<&Mapping>,
    options: &OpenOptions,
) -> Result<BoxedSource, ReadError> {
    let file = std::fs::File::open(path).map_err(|e| io_error(name, e))?;
    let total = file.metadata().map(|m| m.len()).unwrap_or(0);
    let (counted, consumed) = compressed::CountingReader::new(file);
    let inner = open_reader_with(counted, name, mapping, options)?;
    let meta = inner.meta().clone();
    Ok(Box::new(Wrapped {
        inner,
        meta,
        consumed: Some((consumed, total)),
    }))
}

/// Opens a recording from any reader (an upload, a pipe); `name` labels errors and warnings.
pub fn open_reader<R: Read + Send + 'static>(
    reader: R,
    name: &str,
    mapping: Option<&Mapping>,
) -> Result<BoxedSource, ReadError> {
    open_reader_with(reader, name, mapping, &OpenOptions::default())
}

/// Detects the format by content and opens the matching reader:
///
/// - gzip (`1f 8b`) or zstd (`28 b5 2f fd`): decompressed on the fly (with the bomb guard),
///   then detected again (one level: a compressed compressed file is refused);
/// - CWA (`"MD"`): [`CwaReader`];
/// - text: with a `mapping`, [`MappedCsvReader`]; without, the canonical CSV reader if the
///   header (after any `#` comment lines) is the canonical one, else an error that says what
///   the header holds and asks for a mapping.
pub fn open_reader_with<R: Read + Send + 'static>(
    mut reader: R,
    name: &str,
    mapping: Option<&Mapping>,
    options: &OpenOptions,
) -> Result<BoxedSource, ReadError> {
    let prefix = read_prefix(&mut reader, name)?;
    let input = Cursor::new(prefix.clone()).chain(reader);
    let detected = detect::sniff(&prefix);
    if let Detected::Compressed(kind) = detected {
        let mut dec =
            compressed::Decompressor::new(input, kind, options.decompression).map_err(|e| io_error(name, e))?;
        let inner_prefix = read_prefix(&mut dec, name)?;
        let inner_kind = detect::sniff(&inner_prefix);
        if let Detected::Compressed(k2) = inner_kind {
            return Err(ReadError::Unsupported {
                file: name.to_string(),
                reason: format!(
                    "{} data inside {}: compressed twice, decompress it once first",
                    k2.name(),
                    kind.name()
                ),
            });
        }
        let inner_input = Cursor::new(inner_prefix.clone()).chain(dec);
        let mut src = open_detected(inner_input, &inner_prefix, inner_kind, name, mapping, options)?;
        let mut meta = src.meta().clone();
        meta.annotations.insert("input.compression".into(), kind.name().into());
        src = Box::new(Wrapped {
            inner: src,
            meta,
            consumed: None,
        });
        return Ok(src);
    }
    open_detected(input, &prefix, detected, name, mapping, options)
}

fn open_detected<R: Read + Send + 'static>(
    input: R,
    prefix: &[u8],
    detected: Detected,
    name: &str,
    mapping: Option<&Mapping>,
    options: &OpenOptions,
) -> Result<BoxedSource, ReadError> {
    match detected {
        Detected::Empty => Err(ReadError::Invalid {
            file: name.to_string(),
            issues: vec![Issue {
                at: Location {
                    file: name.to_string(),
                    byte_offset: Some(0),
                    ..Location::default()
                },
                reason: "empty file (0 bytes): not a recording".into(),
            }],
            total: 1,
        }),
        Detected::Cwa => Ok(Box::new(CwaReader::new(input, name, options.cwa)?)),
        Detected::Compressed(_) => unreachable!("handled by the caller"),
        Detected::Text { canonical } => match mapping {
            Some(m) => Ok(Box::new(MappedCsvReader::new(input, name, m)?)),
            None if canonical.is_some() => canonical_bridge::open(input, name, prefix, None),
            None => Err(ReadError::Unsupported {
                file: name.to_string(),
                reason: format!(
                    "CSV header {:?} is not the canonical one ({}…); give a column mapping (--mapping FILE, \
                     see docs/formats.md)",
                    detect::first_data_line(prefix).unwrap_or_default(),
                    canonical_writer::CANONICAL_COLUMNS.join(",")
                ),
            }),
        },
        Detected::Unknown => Err(ReadError::Unsupported {
            file: name.to_string(),
            reason: format!(
                "unrecognised content (starts with bytes {}): expected a CWA file (\"MD\"), CSV text, gzip or zstd",
                prefix
                    .iter()
                    .take(8)
                    .map(|b| format!("{b:02x}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
        }),
    }
}
