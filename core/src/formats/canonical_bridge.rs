//! Opens the canonical CSV layout with the specialised [`CanonicalCsvReader`], and completes its
//! metadata from the `# key: value` comments that `rotometer convert` writes (session id, rate,
//! ranges, `has_gyroscope`, `annotation.<name>`), so a converted CWA keeps what its header said.

use super::canonical_csv::CanonicalCsvReader;
use super::canonical_writer::{META_KEYS, apply_header_comments, parse_header_comments};
use super::{BoxedSource, Wrapped};
use crate::error::ReadError;
use std::io::Read;

pub(super) fn open<R: Read + Send + 'static>(
    input: R,
    name: &str,
    prefix: &[u8],
    total_len: Option<u64>,
) -> Result<BoxedSource, ReadError> {
    let mut reader = CanonicalCsvReader::new(input, name)?;
    if let Some(total) = total_len {
        reader = reader.with_total_bytes(total);
    }
    let comments = parse_header_comments(prefix);
    let mut meta = crate::source::SampleSource::meta(&reader).clone();
    // The canonical reader keeps every comment as an annotation; the ones that are metadata
    // fields (or `annotation.` prefixed) move to their proper place.
    meta.annotations
        .retain(|k, _| !META_KEYS.contains(&k.as_str()) && !k.starts_with("annotation."));
    apply_header_comments(&mut meta, &comments);
    Ok(Box::new(Wrapped {
        inner: Box::new(reader),
        meta,
        consumed: None,
    }))
}
