//! Opens the canonical CSV layout.
//!
//! Until the specialised canonical reader (`canonical_csv`, the lead's) is wired in, the
//! canonical layout is read through the mapped-CSV reader with [`Mapping::canonical`] — same
//! checks, slower. Either way, leading `# key: value` comments (as `rotometer convert` writes
//! them) fill in the metadata.

use super::BoxedSource;
use super::canonical_writer::{apply_header_comments, parse_header_comments};
use super::mapped_csv::{MappedCsvReader, Mapping};
use crate::error::ReadError;
use crate::recording::Format;
use std::io::Read;

pub(super) fn open<R: Read + Send + 'static>(
    input: R,
    name: &str,
    prefix: &[u8],
    with_mag: bool,
) -> Result<BoxedSource, ReadError> {
    let mut r = MappedCsvReader::with_format(input, name, &Mapping::canonical(with_mag), Format::CanonicalCsv)?;
    apply_header_comments(r.meta_mut(), &parse_header_comments(prefix));
    Ok(Box::new(r))
}
