//! One 512-byte CWA data sector (`"AX"` block): field parsing, checksum, sample decoding.
//!
//! Layout (little-endian) from OpenMovement `Docs/ax3/cwa.h`:
//! `@0 "AX"`, `@2 packetLength (508)`, `@4 deviceFractional`, `@6 sessionId`, `@10 sequenceId`,
//! `@14 timestamp`, `@18 lightScale (AAAGGGLLLLLLLLLL)`, `@20 temperature`, `@22 events`,
//! `@23 battery`, `@24 sampleRate`, `@25 numAxesBPS`, `@26 timestampOffset (i16)`,
//! `@28 sampleCount`, `@30 480 bytes of samples`, `@510 checksum`.

use crate::sample::Sample;
use std::fmt;

/// Length of one data sector.
pub const SECTOR_LEN: usize = 512;
/// The data sector's first two bytes.
pub const DATA_MAGIC: [u8; 2] = *b"AX";
/// `packetLength` of a data sector: 508 bytes after the 4-byte packet header.
pub const DATA_PACKET_LENGTH: u16 = 508;
/// Offset of the sample area.
pub const SAMPLES_AT: usize = 30;
/// Size of the sample area.
pub const SAMPLES_LEN: usize = 480;
/// Bit 0 of `events`: logging resumed (set on the first sector and after every restart).
pub const EVENT_RESUME: u8 = 0x01;
/// Magnetometer scale of unpacked 9-axis data: 16 counts per µT (as the reference converter).
pub const MAG_COUNTS_PER_UT: f64 = 16.0;
/// Gyroscope full scale when a sector's `lightScale` carries no gyro code (the converter's
/// default: 32768 counts = 2000 °/s).
pub const DEFAULT_GYRO_FULL_SCALE_DPS: f64 = 2000.0;

/// How the samples of a sector are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// 3 axes in one 32-bit word: 10-bit signed x, y, z and a 2-bit exponent (AX3, 120/sector).
    Packed3,
    /// 16-bit signed values: 3 = accel; 6 = gyro, accel; 9 = gyro, accel, mag.
    Unpacked { axes: u8 },
}

impl Layout {
    /// Bytes per sample.
    pub fn bytes_per_sample(self) -> usize {
        match self {
            Layout::Packed3 => 4,
            Layout::Unpacked { axes } => 2 * usize::from(axes),
        }
    }
}

/// What kind of 512-byte block this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SectorKind {
    Data,
    /// All 0xff or all 0x00: an erased, never-written block (pre-allocated files end in these).
    Unwritten,
    /// Any other block type (another "MD" header, usage blocks, garbage).
    Other([u8; 2]),
}

/// Classifies a block by its first bytes (and, for apparently blank ones, all its bytes).
pub fn classify(s: &[u8; SECTOR_LEN]) -> SectorKind {
    if s[0..2] == DATA_MAGIC {
        SectorKind::Data
    } else if s.iter().all(|&b| b == 0xff) || s.iter().all(|&b| b == 0) {
        SectorKind::Unwritten
    } else {
        SectorKind::Other([s[0], s[1]])
    }
}

/// Why a data sector is not used. Each names the field and what was wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SectorError {
    /// The 16-bit word sum of the sector is not zero.
    Checksum {
        sum: u16,
    },
    PacketLength(u16),
    /// `numAxesBPS` names a layout that does not exist.
    Layout {
        axes: u8,
        packing: u8,
    },
    /// `sampleCount` samples of this layout do not fit in the 480-byte sample area.
    TooManySamples {
        count: u16,
        axes: u8,
        bytes_needed: usize,
    },
    /// `sampleRate` code gives no usable frequency (old-format sector with rate 0 Hz).
    Rate(u8),
    /// An old-format sector (`sampleRate` 0) whose frequency field is above any CWA rate.
    OldFormatRate(u16),
    /// An old-format sector (`sampleRate` 0) among current-format sectors: a damaged
    /// `sampleRate` byte, since no logger mixes the two (and old-format sectors carry no checksum
    /// this reader could check).
    FormatMix,
    /// `timestamp` is not a valid date-time.
    Timestamp(u32),
}

impl fmt::Display for SectorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SectorError::Checksum { sum } => {
                write!(f, "checksum mismatch (16-bit word sum 0x{sum:04x}, must be 0)")
            }
            SectorError::PacketLength(l) => write!(f, "packetLength {l}, expected 508"),
            SectorError::Layout { axes, packing } => write!(
                f,
                "numAxesBPS declares {axes} axes with packing {packing}: not a CWA layout \
                 (3 axes packed = 0, or 3/6/9 axes 16-bit = 2)"
            ),
            SectorError::TooManySamples {
                count,
                axes,
                bytes_needed,
            } => write!(
                f,
                "sampleCount {count} of {axes}-axis samples needs {bytes_needed} bytes, \
                 a sector holds {SAMPLES_LEN}"
            ),
            SectorError::Rate(c) => write!(f, "sampleRate code 0x{c:02x} gives no sampling frequency"),
            SectorError::OldFormatRate(hz) => write!(
                f,
                "sampleRate 0 (pre-2012 format) with a frequency field of {hz} Hz, above the highest CWA rate \
                 ({MAX_RATE_HZ} Hz)"
            ),
            SectorError::FormatMix => write!(
                f,
                "sampleRate 0 (pre-2012 format) among current-format sectors: a damaged header (old-format \
                 sectors have no checksum to tell)"
            ),
            SectorError::Timestamp(t) => write!(f, "timestamp 0x{t:08x} is not a valid date-time"),
        }
    }
}

/// The header fields of a data sector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectorInfo {
    pub device_fractional: u16,
    pub session_id: u32,
    pub sequence_id: u32,
    pub timestamp: u32,
    pub light_scale: u16,
    pub events: u8,
    pub rate_code: u8,
    pub layout: Layout,
    pub timestamp_offset: i16,
    pub sample_count: u16,
    /// Sampling frequency, Hz (from `sampleRate`, or from `timestampOffset` in the
    /// pre-2012 format whose `sampleRate` byte is 0).
    pub freq_hz: f64,
    /// True for the pre-2012 format (no checksum, no offset).
    pub old_format: bool,
}

impl SectorInfo {
    /// Accelerometer scale: g per count. Unpacked: 1/2^(8+n) with n = top 3 bits of
    /// `lightScale` (AX3 has n = 0 → 1/256); packed values are in 1/256 g after the exponent
    /// shift (AX3 sectors carry n = 0, so the same formula holds, as in the converter).
    pub fn acc_g_per_count(&self) -> f64 {
        1.0 / f64::from(1u32 << (8 + u32::from(self.light_scale >> 13)))
    }

    /// Gyroscope scale: °/s per count (full scale 8000/2^n °/s over 32768 counts, n = bits
    /// 10–12 of `lightScale`; 2000 °/s when the sector gives no code).
    pub fn gyr_dps_per_count(&self) -> f64 {
        let code = ((self.light_scale >> 10) & 0x07) as u8;
        super::header::gyro_range_dps(code).unwrap_or(DEFAULT_GYRO_FULL_SCALE_DPS) / 32768.0
    }

    /// The gyroscope range code from `lightScale` (0 = none given).
    pub fn gyro_code(&self) -> u8 {
        ((self.light_scale >> 10) & 0x07) as u8
    }

    /// Number of axes (3, 6 or 9).
    pub fn axes(&self) -> u8 {
        match self.layout {
            Layout::Packed3 => 3,
            Layout::Unpacked { axes } => axes,
        }
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The highest sampling rate of any CWA logger (rate code 0x0f), Hz.
pub const MAX_RATE_HZ: f64 = 3200.0;

/// 16-bit word-wise sum of the whole sector (zero for an intact sector).
#[inline]
pub fn word_sum(s: &[u8; SECTOR_LEN]) -> u16 {
    s.chunks_exact(2)
        .fold(0u16, |acc, w| acc.wrapping_add(u16::from_le_bytes([w[0], w[1]])))
}

/// The rare old checksum: the stored word equals the byte-wise sum of the first 510 bytes.
fn old_byte_sum_ok(s: &[u8; SECTOR_LEN]) -> bool {
    let sum = s[..SECTOR_LEN - 2]
        .iter()
        .fold(0u16, |acc, &b| acc.wrapping_add(u16::from(b)));
    sum == u16_at(s, SECTOR_LEN - 2)
}

/// Parses and verifies a sector already classified as [`SectorKind::Data`].
pub fn parse(s: &[u8; SECTOR_LEN]) -> Result<SectorInfo, SectorError> {
    let packet_length = u16_at(s, 2);
    let rate_code = s[24];
    let old_format = rate_code == 0;
    if !old_format {
        let sum = word_sum(s);
        if sum != 0 && !old_byte_sum_ok(s) {
            return Err(SectorError::Checksum { sum });
        }
    }
    if packet_length != DATA_PACKET_LENGTH {
        return Err(SectorError::PacketLength(packet_length));
    }
    let num_axes_bps = s[25];
    let (axes, packing) = (num_axes_bps >> 4, num_axes_bps & 0x0f);
    let layout = match (axes, packing) {
        (3, 0) => Layout::Packed3,
        (3 | 6 | 9, 2) => Layout::Unpacked { axes },
        _ => return Err(SectorError::Layout { axes, packing }),
    };
    let sample_count = u16_at(s, 28);
    let bytes_needed = usize::from(sample_count) * layout.bytes_per_sample();
    if bytes_needed > SAMPLES_LEN {
        return Err(SectorError::TooManySamples {
            count: sample_count,
            axes,
            bytes_needed,
        });
    }
    let timestamp_offset = u16_at(s, 26) as i16;
    let freq_hz = if old_format {
        // Pre-2012 sectors stored the frequency in timestampOffset.
        let hz = timestamp_offset as u16;
        if f64::from(hz) > MAX_RATE_HZ {
            return Err(SectorError::OldFormatRate(hz));
        }
        f64::from(hz)
    } else {
        super::header::rate_code_hz(rate_code)
    };
    if freq_hz <= 0.0 {
        return Err(SectorError::Rate(rate_code));
    }
    Ok(SectorInfo {
        device_fractional: u16_at(s, 4),
        session_id: u32_at(s, 6),
        sequence_id: u32_at(s, 10),
        timestamp: u32_at(s, 14),
        light_scale: u16_at(s, 18),
        events: s[22],
        rate_code,
        layout,
        timestamp_offset: if old_format { 0 } else { timestamp_offset },
        sample_count,
        freq_hz,
        old_format,
    })
}

/// Sign-extends a 10-bit two's-complement field.
#[inline(always)]
fn sext10(v: u32) -> i32 {
    ((v << 22) as i32) >> 22
}

#[inline(always)]
fn i16_at(b: &[u8], at: usize) -> f64 {
    f64::from(i16::from_le_bytes([b[at], b[at + 1]]))
}

/// Appends the sector's samples to `out`, sample `i` at time `t0_s + i * dt_s`.
///
/// AX3 has no gyroscope: its samples carry zeros there (and `RecordingMeta::has_gyroscope`
/// says so). Magnetometer channels exist only in 9-axis sectors.
pub fn decode_into(s: &[u8; SECTOR_LEN], info: &SectorInfo, t0_s: f64, dt_s: f64, out: &mut Vec<Sample>) {
    let n = usize::from(info.sample_count);
    let data = &s[SAMPLES_AT..SAMPLES_AT + SAMPLES_LEN];
    let acc = info.acc_g_per_count();
    match info.layout {
        Layout::Packed3 => {
            out.extend(data.chunks_exact(4).take(n).enumerate().map(|(i, w)| {
                let v = u32::from_le_bytes([w[0], w[1], w[2], w[3]]);
                let e = v >> 30;
                let x = sext10(v & 0x3ff) << e;
                let y = sext10((v >> 10) & 0x3ff) << e;
                let z = sext10((v >> 20) & 0x3ff) << e;
                Sample {
                    t_s: t0_s + i as f64 * dt_s,
                    acc_g: [f64::from(x) * acc, f64::from(y) * acc, f64::from(z) * acc],
                    gyr_dps: [0.0; 3],
                    mag_ut: None,
                }
            }));
        }
        Layout::Unpacked { axes: 3 } => {
            out.extend(data.chunks_exact(6).take(n).enumerate().map(|(i, w)| Sample {
                t_s: t0_s + i as f64 * dt_s,
                acc_g: [i16_at(w, 0) * acc, i16_at(w, 2) * acc, i16_at(w, 4) * acc],
                gyr_dps: [0.0; 3],
                mag_ut: None,
            }));
        }
        Layout::Unpacked { axes: 6 } => {
            let gyr = info.gyr_dps_per_count();
            out.extend(data.chunks_exact(12).take(n).enumerate().map(|(i, w)| Sample {
                t_s: t0_s + i as f64 * dt_s,
                gyr_dps: [i16_at(w, 0) * gyr, i16_at(w, 2) * gyr, i16_at(w, 4) * gyr],
                acc_g: [i16_at(w, 6) * acc, i16_at(w, 8) * acc, i16_at(w, 10) * acc],
                mag_ut: None,
            }));
        }
        Layout::Unpacked { .. } => {
            let gyr = info.gyr_dps_per_count();
            let mag = 1.0 / MAG_COUNTS_PER_UT;
            out.extend(data.chunks_exact(18).take(n).enumerate().map(|(i, w)| Sample {
                t_s: t0_s + i as f64 * dt_s,
                gyr_dps: [i16_at(w, 0) * gyr, i16_at(w, 2) * gyr, i16_at(w, 4) * gyr],
                acc_g: [i16_at(w, 6) * acc, i16_at(w, 8) * acc, i16_at(w, 10) * acc],
                mag_ut: Some([i16_at(w, 12) * mag, i16_at(w, 14) * mag, i16_at(w, 16) * mag]),
            }));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_extension_and_exponent() {
        assert_eq!(sext10(0x1ff), 511);
        assert_eq!(sext10(0x200), -512);
        assert_eq!(sext10(0x3ff), -1);
        // The converter's expression for x: ((value << 6) & 0xffc0) as i16 >> (6 - e).
        for v in [0u32, 0x3ff, 0x200, 0x155, 0xc000_03ff, 0x8000_0201, 0x4000_01ff] {
            let e = v >> 30;
            let conv = ((((v << 6) as u16) & 0xffc0) as i16) >> (6 - e);
            assert_eq!(i32::from(conv), sext10(v & 0x3ff) << e, "value {v:#x}");
        }
    }

    #[test]
    fn layouts() {
        assert_eq!(Layout::Packed3.bytes_per_sample(), 4);
        assert_eq!(Layout::Unpacked { axes: 9 }.bytes_per_sample(), 18);
    }
}
