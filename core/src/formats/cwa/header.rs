//! The 1024-byte CWA file header (`"MD"` block) and the packed CWA timestamp.
//!
//! Layout (little-endian, tightly packed) from OpenMovement `Docs/ax3/cwa.h`; only the fields
//! the product uses are decoded.

use jiff::civil::DateTime;
use jiff::tz::Offset;
use std::collections::BTreeMap;

/// Length of the file header in bytes; the first data sector starts here.
pub const HEADER_LEN: usize = 1024;
/// The header's first two bytes.
pub const HEADER_MAGIC: [u8; 2] = *b"MD";
/// The header's `packetLength` field: 1020 bytes after the 4-byte packet header.
pub const HEADER_PACKET_LENGTH: u16 = 1020;
/// `hardwareType` of an AX6 (accelerometer + gyroscope).
pub const HARDWARE_AX6: u8 = 0x64;

/// The logger model, from `hardwareType` (0x00/0xff/0x17 = AX3, 0x64 = AX6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hardware {
    Ax3,
    Ax6,
    /// Any other code (kept so `info` can show it).
    Other(u8),
}

impl Hardware {
    fn from_code(code: u8) -> Self {
        match code {
            0x00 | 0xff | 0x17 => Hardware::Ax3,
            HARDWARE_AX6 => Hardware::Ax6,
            c => Hardware::Other(c),
        }
    }

    /// Short name for metadata ("AX3", "AX6", "0x..").
    pub fn name(self) -> String {
        match self {
            Hardware::Ax3 => "AX3".into(),
            Hardware::Ax6 => "AX6".into(),
            Hardware::Other(c) => format!("0x{c:02x}"),
        }
    }
}

/// The decoded file header.
#[derive(Debug, Clone, PartialEq)]
pub struct CwaHeader {
    pub hardware: Hardware,
    /// Device serial: lower 16 bits at @5, upper 16 bits at @11 (0xffff there means 0).
    pub device_id: u32,
    pub session_id: u32,
    /// `samplingRate` code: frequency 3200/2^(15 − (code & 15)) Hz, range 16 >> (code >> 6) g.
    pub rate_code: u8,
    /// `sensorConfig`: 0x00/0xff = accelerometer only; else low nibble n = gyro range 8000/2^n °/s,
    /// high nibble non-zero = magnetometer enabled.
    pub sensor_config: u8,
    pub firmware_revision: u8,
    /// `packetLength` as found (1020 expected; anything else is reported as a warning).
    pub packet_length: u16,
    /// Delayed-logging start/stop as configured (`None` = "always"/"never"/invalid).
    pub logging_start: Option<DateTime>,
    pub logging_end: Option<DateTime>,
    /// URL-encoded name=value pairs from the annotation area (@64, 448 bytes) and the
    /// device-specific area (@512, 512 bytes), shorthand names expanded (e.g. `_sc` →
    /// "Subject Code").
    pub annotations: BTreeMap<String, String>,
}

/// Sampling frequency in Hz of a CWA rate code (3200 / 2^(15 − (code & 0x0f))).
pub fn rate_code_hz(code: u8) -> f64 {
    3200.0 / f64::from(1u32 << (15 - u32::from(code & 0x0f)))
}

/// Accelerometer range in ±g of a CWA rate code (16 >> (code >> 6)).
pub fn rate_code_range_g(code: u8) -> f64 {
    f64::from(16u32 >> (code >> 6))
}

/// Gyroscope full-scale range in °/s of a range code n: 8000 / 2^n (2 = 2000 °/s).
///
/// `cwa.h` has one table that says 4000/2^n; the reference converter, real AX6 files and the
/// `sensorConfig` comment use 8000/2^n, and so does this reader (ENGINEERING-NOTES).
pub fn gyro_range_dps(code: u8) -> Option<f64> {
    match code & 0x07 {
        0 => None,
        n => Some(8000.0 / f64::from(1u32 << n)),
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// A packed CWA timestamp `YYYYYYMM MMDDDDDh hhhhmmmm mmssssss` (year since 2000) as a civil
/// date-time, or `None` for the special values 0 / 0xffffffff and impossible dates.
pub fn decode_timestamp(v: u32) -> Option<DateTime> {
    if v == 0 || v == u32::MAX {
        return None;
    }
    let year = 2000 + ((v >> 26) & 0x3f) as i16;
    let month = ((v >> 22) & 0x0f) as i8;
    let day = ((v >> 17) & 0x1f) as i8;
    let hour = ((v >> 12) & 0x1f) as i8;
    let minute = ((v >> 6) & 0x3f) as i8;
    let second = (v & 0x3f) as i8;
    DateTime::new(year, month, day, hour, minute, second, 0).ok()
}

/// Seconds since 1970-01-01T00:00:00 of a civil date-time taken as UTC. CWA clocks carry no
/// time zone; the reader only needs differences and a label, so "as if UTC" is exact for both.
pub fn civil_epoch_s(dt: DateTime) -> i64 {
    // Offset::UTC cannot fail for the CWA year range (2000..=2063).
    Offset::UTC.to_timestamp(dt).map(|t| t.as_second()).unwrap_or(0)
}

/// Converts packed CWA timestamps to epoch seconds, caching the date part: consecutive
/// sectors share a day, so the civil-calendar arithmetic runs about once per day of data.
#[derive(Debug, Default, Clone)]
pub struct TimestampDecoder {
    cached_day: Option<(u32, i64)>,
}

impl TimestampDecoder {
    /// Epoch seconds of a packed timestamp, `None` if it is not a valid date-time.
    pub fn epoch_s(&mut self, v: u32) -> Option<i64> {
        let day_key = v >> 17;
        let (hour, minute, second) = ((v >> 12) & 0x1f, (v >> 6) & 0x3f, v & 0x3f);
        if hour > 23 || minute > 59 || second > 59 || v == u32::MAX {
            return None;
        }
        let day_s = match self.cached_day {
            Some((k, s)) if k == day_key => s,
            _ => {
                let midnight = decode_timestamp(day_key << 17)?;
                let s = civil_epoch_s(midnight);
                self.cached_day = Some((day_key, s));
                s
            }
        };
        Some(day_s + i64::from(hour * 3600 + minute * 60 + second))
    }
}

/// Shorthand annotation names used by OpenMovement's tools.
const SHORTHAND: &[(&str, &str)] = &[
    ("_c", "Study Centre"),
    ("_s", "Study Code"),
    ("_i", "Investigator"),
    ("_x", "Exercise Code"),
    ("_v", "Volunteer Num"),
    ("_p", "Body Location"),
    ("_so", "Setup Operator"),
    ("_n", "Notes"),
    ("_b", "Start time"),
    ("_e", "End time"),
    ("_ro", "Recovery Operator"),
    ("_r", "Retrieval Time"),
    ("_co", "Comments"),
    ("_sc", "Subject Code"),
    ("_se", "Sex"),
    ("_h", "Height"),
    ("_w", "Weight"),
    ("_ha", "Handedness"),
    ("_sn", "Subject Notes"),
];

/// Decodes `application/x-www-form-urlencoded` text (`%XX` escapes, `+` = space); invalid
/// escapes are kept literally and invalid UTF-8 is replaced, so a damaged header never fails.
fn url_decode(s: &[u8]) -> String {
    let mut out = Vec::with_capacity(s.len());
    let mut i = 0;
    while i < s.len() {
        let c = s[i];
        if c == b'%' && i + 3 <= s.len() {
            let escaped = std::str::from_utf8(&s[i + 1..i + 3])
                .ok()
                .filter(|h| h.bytes().all(|b| b.is_ascii_hexdigit()))
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(b) = escaped {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(if c == b'+' { b' ' } else { c });
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Parses an annotation area: trailing 0x20/0x00/0xff ignored, `&`-separated `name=value`.
fn parse_annotations(area: &[u8], into: &mut BTreeMap<String, String>) {
    let end = area
        .iter()
        .rposition(|&b| b != 0x20 && b != 0x00 && b != 0xff)
        .map_or(0, |p| p + 1);
    for pair in area[..end].split(|&b| b == b'&') {
        let mut parts = pair.splitn(2, |&b| b == b'=');
        let name = url_decode(parts.next().unwrap_or_default());
        let name = name.trim_matches(|c: char| c.is_control() || c == ' ' || c == '?');
        if name.is_empty() {
            continue;
        }
        let value = url_decode(parts.next().unwrap_or_default());
        let name = SHORTHAND
            .iter()
            .find(|(k, _)| *k == name)
            .map_or(name.to_string(), |(_, v)| (*v).to_string());
        into.insert(name, value);
    }
}

impl CwaHeader {
    /// Parses a header block. Only the magic is required: the other fields are taken as found
    /// and judged by the reader (which warns on odd values rather than refusing the data).
    pub fn parse(b: &[u8; HEADER_LEN]) -> Result<Self, String> {
        if b[0..2] != HEADER_MAGIC {
            return Err(format!(
                "not a CWA file: header starts with bytes {:02x} {:02x}, expected \"MD\"",
                b[0], b[1]
            ));
        }
        let upper = u16_at(b, 11);
        let upper = if upper == 0xffff { 0 } else { u32::from(upper) };
        let mut annotations = BTreeMap::new();
        parse_annotations(&b[64..512], &mut annotations);
        parse_annotations(&b[512..1024], &mut annotations);
        Ok(CwaHeader {
            hardware: Hardware::from_code(b[4]),
            device_id: (upper << 16) | u32::from(u16_at(b, 5)),
            session_id: u32_at(b, 7),
            rate_code: b[36],
            sensor_config: b[35],
            firmware_revision: b[41],
            packet_length: u16_at(b, 2),
            logging_start: decode_timestamp(u32_at(b, 13)),
            logging_end: decode_timestamp(u32_at(b, 17)),
            annotations,
        })
    }

    /// Nominal sampling rate declared by the header, Hz.
    pub fn rate_hz(&self) -> f64 {
        rate_code_hz(self.rate_code)
    }

    /// Accelerometer range declared by the header, ±g.
    pub fn accel_range_g(&self) -> f64 {
        rate_code_range_g(self.rate_code)
    }

    /// Gyroscope range declared by `sensorConfig`, °/s (`None` = accelerometer only).
    pub fn gyro_range_dps(&self) -> Option<f64> {
        match self.sensor_config {
            0x00 | 0xff => None,
            c => gyro_range_dps(c & 0x0f),
        }
    }

    /// True when `sensorConfig` declares a magnetometer.
    pub fn declares_magnetometer(&self) -> bool {
        !matches!(self.sensor_config, 0x00 | 0xff) && (self.sensor_config >> 4) != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_codes() {
        assert_eq!(rate_code_hz(0x4a), 100.0);
        assert_eq!(rate_code_range_g(0x4a), 8.0);
        assert_eq!(rate_code_hz(0x0a), 100.0);
        assert_eq!(rate_code_range_g(0x0a), 16.0);
        assert_eq!(rate_code_hz(0x06), 6.25);
        assert_eq!(gyro_range_dps(2), Some(2000.0));
        assert_eq!(gyro_range_dps(6), Some(125.0));
        assert_eq!(gyro_range_dps(0), None);
    }

    #[test]
    fn packed_timestamp() {
        // 2012-03-27 11:14:58 from example-610-steps.cwa's first sector.
        let dt = decode_timestamp(0x30f6_b3ba).unwrap();
        assert_eq!(dt.to_string(), "2012-03-27T11:14:58");
        let mut dec = TimestampDecoder::default();
        assert_eq!(dec.epoch_s(0x30f6_b3ba), Some(1_332_846_898));
        assert_eq!(dec.epoch_s(0x30f6_b3bb), Some(1_332_846_899));
        assert_eq!(decode_timestamp(0), None);
        // Month 13 is not a date.
        assert_eq!(decode_timestamp((12 << 26) | (13 << 22) | (1 << 17)), None);
        assert_eq!(dec.epoch_s((12 << 26) | (13 << 22) | (1 << 17)), None);
    }

    #[test]
    fn annotations_decode() {
        let mut m = BTreeMap::new();
        parse_annotations(b"_sc=P%2001&_se=f&x+y=a+b\xff\xff  ", &mut m);
        assert_eq!(m.get("Subject Code").map(String::as_str), Some("P 01"));
        assert_eq!(m.get("Sex").map(String::as_str), Some("f"));
        assert_eq!(m.get("x y").map(String::as_str), Some("a b"));
        let mut m = BTreeMap::new();
        parse_annotations(b"bad=%zz%", &mut m);
        assert_eq!(m.get("bad").map(String::as_str), Some("%zz%"));
    }
}
