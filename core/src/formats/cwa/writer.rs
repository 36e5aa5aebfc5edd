//! A minimal CWA writer: AX3 (packed or 16-bit) and AX6 (gyro + accel) files with ideal clocks.
//!
//! The product reads CWA, it does not log it; this writer exists so that tests, fuzz seeds and
//! benchmarks can build files of any length and damage them on purpose (and so the simulator can
//! emit device-format recordings). Timestamps follow the firmware's rule: each sector's RTC
//! value is read when the FIFO is emptied (at the sample after the sector's last), the whole
//! second goes into `timestamp`, the fraction into `deviceFractional` (top bit set), and
//! `timestampOffset` is adjusted by the whole samples the fraction accounts for — so, like real
//! files, `timestampOffset` is often negative.

use super::header::{HEADER_LEN, HEADER_PACKET_LENGTH, rate_code_hz};
use super::sector::{DATA_MAGIC, DATA_PACKET_LENGTH, EVENT_RESUME, Layout, SAMPLES_AT, SAMPLES_LEN, SECTOR_LEN};
use jiff::civil::DateTime;
use std::io::{self, Write};

/// What to write.
#[derive(Debug, Clone, PartialEq)]
pub struct CwaWriterConfig {
    /// `hardwareType` (0x17 AX3, 0x64 AX6).
    pub hardware: u8,
    pub device_id: u32,
    pub session_id: u32,
    /// `samplingRate` code (e.g. 0x4a = 100 Hz, ±8 g).
    pub rate_code: u8,
    /// `sensorConfig` (0xff accel only; 0x02 = gyro ±2000 °/s).
    pub sensor_config: u8,
    pub layout: Layout,
    /// n in the accelerometer scale 1/2^(8+n) g per count (0 for AX3, 4 for ±8 g AX6).
    pub acc_scale_code: u8,
    /// n in the gyro range 8000/2^n °/s written into each sector's `lightScale` (0 = none).
    pub gyro_code: u8,
    /// Time of the first sample; whole seconds plus `start_frac_s` (0..1).
    pub start: DateTime,
    pub start_frac_s: f64,
    /// Write the 15-bit fractional timestamp (modern firmware) or the device id (older AX3).
    pub fractional: bool,
    /// Raw `name=value` annotation text for the header (already URL-encoded).
    pub annotation: String,
}

impl CwaWriterConfig {
    /// An AX6 at 100 Hz, ±8 g (1/4096 g per count), ±2000 °/s.
    pub fn ax6_100hz(start: DateTime) -> Self {
        CwaWriterConfig {
            hardware: 0x64,
            device_id: 12345,
            session_id: 1,
            rate_code: 0x4a,
            sensor_config: 0x02,
            layout: Layout::Unpacked { axes: 6 },
            acc_scale_code: 4,
            gyro_code: 2,
            start,
            start_frac_s: 0.25,
            fractional: true,
            annotation: String::new(),
        }
    }

    /// An AX3 at 100 Hz, ±8 g, packed (120 samples per sector, 1/256 g per count).
    pub fn ax3_packed_100hz(start: DateTime) -> Self {
        CwaWriterConfig {
            hardware: 0x17,
            device_id: 1841,
            session_id: 0,
            rate_code: 0x4a,
            sensor_config: 0xff,
            layout: Layout::Packed3,
            acc_scale_code: 0,
            gyro_code: 0,
            start,
            start_frac_s: 0.5,
            fractional: false,
            annotation: String::new(),
        }
    }

    /// Samples per full sector for this layout (120 packed, 80 / 40 / 26 unpacked).
    pub fn samples_per_sector(&self) -> usize {
        SAMPLES_LEN / self.layout.bytes_per_sample()
    }
}

/// Packs a CWA timestamp (`YYYYYYMM MMDDDDDh hhhhmmmm mmssssss`, year since 2000).
pub fn pack_timestamp(dt: DateTime) -> u32 {
    let y = (i32::from(dt.year()) - 2000).clamp(0, 63) as u32;
    (y << 26)
        | ((dt.month() as u32) << 22)
        | ((dt.day() as u32) << 17)
        | ((dt.hour() as u32) << 12)
        | ((dt.minute() as u32) << 6)
        | (dt.second() as u32)
}

/// Makes a sector's 16-bit word sum zero by setting its checksum word.
pub fn fix_checksum(s: &mut [u8; SECTOR_LEN]) {
    s[SECTOR_LEN - 2] = 0;
    s[SECTOR_LEN - 1] = 0;
    let sum = super::sector::word_sum(s);
    s[SECTOR_LEN - 2..].copy_from_slice(&sum.wrapping_neg().to_le_bytes());
}

/// Builds the 1024-byte header.
pub fn header_bytes(cfg: &CwaWriterConfig) -> [u8; HEADER_LEN] {
    let mut h = [0xffu8; HEADER_LEN];
    h[0..2].copy_from_slice(b"MD");
    h[2..4].copy_from_slice(&HEADER_PACKET_LENGTH.to_le_bytes());
    h[4] = cfg.hardware;
    h[5..7].copy_from_slice(&((cfg.device_id & 0xffff) as u16).to_le_bytes());
    h[7..11].copy_from_slice(&cfg.session_id.to_le_bytes());
    h[11..13].copy_from_slice(&((cfg.device_id >> 16) as u16).to_le_bytes());
    h[13..17].copy_from_slice(&0u32.to_le_bytes());
    h[17..21].copy_from_slice(&u32::MAX.to_le_bytes());
    h[21..25].copy_from_slice(&0u32.to_le_bytes());
    h[35] = cfg.sensor_config;
    h[36] = cfg.rate_code;
    h[41] = 0;
    let ann = cfg.annotation.as_bytes();
    let n = ann.len().min(448);
    h[64..64 + n].copy_from_slice(&ann[..n]);
    h
}

/// Streaming writer: push raw counts, one sample at a time.
///
/// `counts` order per layout: 3-axis `[ax, ay, az, ..]`; 6-axis `[gx, gy, gz, ax, ay, az, ..]`;
/// 9-axis `[gx, gy, gz, ax, ay, az, mx, my, mz]`. Packed AX3 counts are in 1/256 g and are
/// stored with the smallest exponent that fits (low bits lost beyond ±511, as on the device).
#[derive(Debug)]
pub struct CwaWriter<W: Write> {
    out: W,
    cfg: CwaWriterConfig,
    start_epoch_s: i64,
    sequence: u32,
    first_index: u64,
    pending: Vec<[i16; 9]>,
}

impl<W: Write> CwaWriter<W> {
    pub fn new(mut out: W, cfg: CwaWriterConfig) -> io::Result<Self> {
        out.write_all(&header_bytes(&cfg))?;
        let start_epoch_s = super::header::civil_epoch_s(cfg.start);
        Ok(CwaWriter {
            out,
            cfg,
            start_epoch_s,
            sequence: 0,
            first_index: 0,
            pending: Vec::with_capacity(120),
        })
    }

    pub fn push(&mut self, counts: [i16; 9]) -> io::Result<()> {
        self.pending.push(counts);
        if self.pending.len() == self.cfg.samples_per_sector() {
            self.flush_sector()?;
        }
        Ok(())
    }

    /// Writes any partial sector and returns the output.
    pub fn finish(mut self) -> io::Result<W> {
        if !self.pending.is_empty() {
            self.flush_sector()?;
        }
        self.out.flush()?;
        Ok(self.out)
    }

    fn flush_sector(&mut self) -> io::Result<()> {
        let cfg = &self.cfg;
        let freq = rate_code_hz(cfg.rate_code);
        let n = self.pending.len();
        // The firmware reads the RTC when it empties the FIFO: at the sample after this sector.
        let read_index = n as f64;
        let t_read = cfg.start_frac_s + (self.first_index as f64 + read_index) / freq;
        let whole = t_read.floor();
        let frac = t_read - whole;
        let frac16 = ((frac * 65536.0).round() as u32).min(65535);
        let (device_fractional, offset) = if cfg.fractional {
            let shim = ((frac16 * freq as u32) >> 16) as i64;
            (0x8000 | (frac16 >> 1) as u16, n as i64 - shim)
        } else {
            // Without a fraction the offset says which sample the whole second belongs to.
            ((cfg.device_id & 0x7fff) as u16, n as i64 - (frac * freq).round() as i64)
        };
        let ts = jiff::Timestamp::from_second(self.start_epoch_s + whole as i64).map_err(io::Error::other)?;
        let dt = jiff::tz::Offset::UTC.to_datetime(ts);

        let mut s = [0u8; SECTOR_LEN];
        s[0..2].copy_from_slice(&DATA_MAGIC);
        s[2..4].copy_from_slice(&DATA_PACKET_LENGTH.to_le_bytes());
        s[4..6].copy_from_slice(&device_fractional.to_le_bytes());
        s[6..10].copy_from_slice(&cfg.session_id.to_le_bytes());
        s[10..14].copy_from_slice(&self.sequence.to_le_bytes());
        s[14..18].copy_from_slice(&pack_timestamp(dt).to_le_bytes());
        let light = (u16::from(cfg.acc_scale_code & 7) << 13) | (u16::from(cfg.gyro_code & 7) << 10) | 0x1ff;
        s[18..20].copy_from_slice(&light.to_le_bytes());
        s[20..22].copy_from_slice(&300u16.to_le_bytes());
        s[22] = if self.sequence == 0 { EVENT_RESUME } else { 0 };
        s[23] = 200;
        s[24] = cfg.rate_code;
        let (axes, packing) = match cfg.layout {
            Layout::Packed3 => (3u8, 0u8),
            Layout::Unpacked { axes } => (axes, 2),
        };
        s[25] = (axes << 4) | packing;
        s[26..28].copy_from_slice(&(offset.clamp(i16::MIN as i64, i16::MAX as i64) as i16).to_le_bytes());
        s[28..30].copy_from_slice(&(n as u16).to_le_bytes());
        let mut at = SAMPLES_AT;
        for c in &self.pending {
            match cfg.layout {
                Layout::Packed3 => {
                    let e = (0..=3u32)
                        .find(|&e| c[..3].iter().all(|&v| (-512..=511).contains(&(i32::from(v) >> e))))
                        .unwrap_or(3);
                    let f = |v: i16| ((i32::from(v) >> e).clamp(-512, 511) as u32) & 0x3ff;
                    let w = f(c[0]) | (f(c[1]) << 10) | (f(c[2]) << 20) | (e << 30);
                    s[at..at + 4].copy_from_slice(&w.to_le_bytes());
                    at += 4;
                }
                Layout::Unpacked { axes } => {
                    for v in &c[..usize::from(axes)] {
                        s[at..at + 2].copy_from_slice(&v.to_le_bytes());
                        at += 2;
                    }
                }
            }
        }
        fix_checksum(&mut s);
        self.out.write_all(&s)?;
        self.sequence += 1;
        self.first_index += n as u64;
        self.pending.clear();
        Ok(())
    }
}
