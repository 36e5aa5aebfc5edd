//! Recognising a recording's format from its first bytes.

use super::canonical_writer::{CANONICAL_COLUMNS, CANONICAL_MAG_COLUMNS};
use super::compressed::Compression;

/// What the first bytes of an input look like.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detected {
    Empty,
    Compressed(Compression),
    /// Axivity CWA (header magic `"MD"`).
    Cwa,
    /// Text. `canonical` is `Some(has_mag)` when the header row (after `#` comments) is the
    /// canonical one.
    Text {
        canonical: Option<bool>,
    },
    Unknown,
}

/// A line without a leading byte-order mark (Excel's "CSV UTF-8" puts one before the first
/// line). Detection and both CSV readers strip it with this one function, so what detection
/// accepts is what the reader reads.
pub(crate) fn strip_bom(line: &str) -> &str {
    line.trim_start_matches('\u{feff}')
}

/// A column name without one pair of surrounding double quotes (as spreadsheet programs
/// write them). Shared by detection and the canonical reader for the same reason as
/// [`strip_bom`]: a half-quoted name such as `"t_s` is not canonical for either.
pub(crate) fn unquote(c: &str) -> &str {
    c.strip_prefix('"').and_then(|c| c.strip_suffix('"')).unwrap_or(c)
}

/// The first line that is not a `#` comment (BOM and `\r` removed), if the prefix holds one.
pub fn first_data_line(prefix: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(prefix);
    text.split('\n')
        .map(|l| strip_bom(l.trim_end_matches('\r')))
        .find(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(str::to_string)
}

/// Whether a header line is the canonical one; `Some(true)` with magnetometer columns.
pub fn canonical_header(line: &str) -> Option<bool> {
    let cols: Vec<&str> = line.split(',').map(|c| unquote(c.trim())).collect();
    let base = cols.len() >= CANONICAL_COLUMNS.len() && cols[..CANONICAL_COLUMNS.len()] == CANONICAL_COLUMNS;
    if !base {
        return None;
    }
    match &cols[CANONICAL_COLUMNS.len()..] {
        [] => Some(false),
        rest if rest == CANONICAL_MAG_COLUMNS => Some(true),
        _ => None,
    }
}

/// True when the bytes look like text: no NUL and almost all printable or whitespace (a
/// truncated UTF-8 sequence at the end of the prefix is allowed).
fn looks_like_text(p: &[u8]) -> bool {
    if p.contains(&0) {
        return false;
    }
    let bad = p
        .iter()
        .filter(|&&b| b < 0x20 && !matches!(b, b'\n' | b'\r' | b'\t' | 0x0c))
        .count();
    bad * 100 <= p.len()
        && (std::str::from_utf8(p).is_ok() || std::str::from_utf8(&p[..p.len().saturating_sub(4)]).is_ok())
}

/// Classifies an input by its first bytes.
pub fn sniff(prefix: &[u8]) -> Detected {
    if prefix.is_empty() {
        return Detected::Empty;
    }
    if let Some(c) = Compression::sniff(prefix) {
        return Detected::Compressed(c);
    }
    if prefix.starts_with(b"MD") && (prefix.len() < 4 || !looks_like_text(&prefix[..prefix.len().min(1024)])) {
        return Detected::Cwa;
    }
    if looks_like_text(prefix) {
        let canonical = first_data_line(prefix).and_then(|l| canonical_header(&l));
        return Detected::Text { canonical };
    }
    Detected::Unknown
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sniffing() {
        assert_eq!(sniff(b""), Detected::Empty);
        assert_eq!(sniff(&[0x1f, 0x8b, 8, 0]), Detected::Compressed(Compression::Gzip));
        assert_eq!(
            sniff(&[0x28, 0xb5, 0x2f, 0xfd, 0]),
            Detected::Compressed(Compression::Zstd)
        );
        let mut cwa = b"MD\xfc\x03\x64".to_vec();
        cwa.resize(1024, 0xff);
        assert_eq!(sniff(&cwa), Detected::Cwa);
        assert_eq!(
            sniff(b"# c\nt_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n0,1,0,0,0,0,0\n"),
            Detected::Text { canonical: Some(false) }
        );
        assert_eq!(
            sniff(b"t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut\r\n"),
            Detected::Text { canonical: Some(true) }
        );
        assert_eq!(sniff(b"samples,acc_x,acc_y\n"), Detected::Text { canonical: None });
        // A CSV whose first column happens to be called MD... is text, not CWA.
        assert_eq!(sniff(b"MDx,b\n1,2\n"), Detected::Text { canonical: None });
        assert_eq!(sniff(&[0xff, 0xfe, 0, 1, 2]), Detected::Unknown);
    }

    /// Detection cleans column names exactly as the canonical reader does: a byte-order mark
    /// and one pair of quotes go, a half-quoted name stays (and is not canonical).
    #[test]
    fn header_cleaning_matches_the_reader() {
        let quoted = "\u{feff}\"t_s\",\"acc_x_g\",acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n";
        assert_eq!(sniff(quoted.as_bytes()), Detected::Text { canonical: Some(false) });
        let half = "\"t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n";
        assert_eq!(sniff(half.as_bytes()), Detected::Text { canonical: None });
        let doubled = "\"\"t_s\"\",acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n";
        assert_eq!(sniff(doubled.as_bytes()), Detected::Text { canonical: None });
    }
}
