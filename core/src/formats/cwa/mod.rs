//! Axivity AX3/AX6 `.cwa` reader, streaming, written from the public specification
//! (OpenMovement `Docs/ax3/ax3-technical.md` and `cwa.h`).
//!
//! A file is a 1024-byte header followed by 512-byte sectors, each with its own sequence
//! number, RTC timestamp, scale codes, up to 120 samples and a checksum. The reader keeps one
//! 128 KiB buffer of sectors and decodes each straight into the caller's sample block.
//!
//! # Sample times (the choice, and why)
//!
//! Each sector says which sample index (`timestampOffset`) its whole-second `timestamp`
//! belongs to. By default ([`CwaTiming::Converter`]) the reader follows OpenMovement's
//! reference converter `cwa-convert` exactly, so that its output agrees with what researchers
//! already have:
//!
//! - a sector's natural start is `timestamp − timestampOffset / f` (f from `sampleRate`),
//!   its natural end that plus `sampleCount / f`;
//! - when a sector directly follows the previous one (next sequence number, nothing skipped in
//!   between) and its natural start is less than [`SNAP_MAX_S`] after the previous natural end,
//!   it starts exactly at the previous end (so times are continuous and the clock's one-sample
//!   jitter does not show up as steps);
//! - samples are spread evenly from that start to the sector's natural end.
//!
//! The converter ignores the 15-bit fractional second some firmware stores in
//! `deviceFractional`; [`CwaTiming::Fractional`] uses it (samples land up to one period later,
//! closer to the RTC). For turn counting the difference is immaterial; reproducing the
//! converter wins the default.
//!
//! Where this reader *departs* from the converter: after a corrupt (checksum), unreadable or
//! missing sector, `cwa-convert` still snaps the next good sector onto the previous end and so
//! stretches its samples over the missing time. Here the next good sector starts at its own
//! timestamp: the missing time stays a gap, with a warning that gives the number of sectors,
//! their byte offsets and the gap's length. A file cut off mid-sector is read to its last whole
//! sector, with a warning.

pub mod header;
pub mod sector;
pub mod writer;

use self::header::{CwaHeader, HEADER_LEN, HEADER_PACKET_LENGTH, TimestampDecoder};
use self::sector::{EVENT_RESUME, Layout, SECTOR_LEN, SectorError, SectorInfo, SectorKind};
use super::warnings::WarningLog;
use crate::error::{Issue, IssueList, Location, ReadError, Warning};
use crate::recording::{Format, RecordingMeta};
use crate::sample::Sample;
use crate::source::SampleSource;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Read;

/// Largest gap, in seconds, between a sector's natural start and the previous sector's natural
/// end that is still treated as clock jitter and closed (default 1.0 s, `cwa-convert`'s value).
pub const SNAP_MAX_S: f64 = 1.0;

/// Sectors read from the input per refill (256 × 512 B = 128 KiB): large enough that system
/// calls cost nothing per sample, small enough to stay in cache.
pub const SECTORS_PER_READ: usize = 256;

/// A sector whose own start/end span is shorter than this fraction of `sampleCount / f` after
/// closing a jitter gap has an implausible clock; its samples are placed at the nominal rate
/// instead (default 0.25).
pub const MIN_SPAN_FRACTION: f64 = 0.25;

/// How sector timestamps become sample times (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CwaTiming {
    /// OpenMovement `cwa-convert`'s rule: whole-second timestamp and `timestampOffset` only.
    #[default]
    Converter,
    /// Also use the 15-bit fractional second when the sector has one.
    Fractional,
}

/// Options of the CWA reader.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CwaOptions {
    pub timing: CwaTiming,
}

/// What the reader knows about the previous good sector.
#[derive(Debug, Clone, Copy)]
struct Prev {
    sequence_id: u32,
    sector_index: u64,
    /// End of the sector in seconds relative to `base_epoch_s` (the converter's `tLast`).
    end_rel_s: f64,
}

/// A run of consecutive sectors that were not used.
#[derive(Debug, Clone, Default)]
struct BadRun {
    first_sector: u64,
    count: u64,
    /// Sectors that were blank (erased) rather than damaged.
    blank: u64,
    reasons: BTreeMap<String, u64>,
}

/// The reader's decoding state, apart from the input buffer (so both can be borrowed at once).
#[derive(Debug)]
struct Decoder {
    name: String,
    timing: CwaTiming,
    header_session_id: u32,
    ts: TimestampDecoder,
    /// Whole seconds of the first good sector's timestamp: all times are kept relative to it so
    /// f64 keeps sub-microsecond resolution over months.
    base_epoch_s: Option<i64>,
    /// Start of the first sample relative to `base_epoch_s`.
    first_rel_s: f64,
    prev: Option<Prev>,
    bad: Option<BadRun>,
    /// The first good sector's configuration; later changes are reported.
    config: Option<(Layout, u8, u16)>,
    session_mismatches: u64,
    good_sectors: u64,
    samples: u64,
    log: WarningLog,
    /// Details of rejected sectors, for the error when nothing at all is readable.
    rejected: IssueList,
    last_t_s: f64,
}

fn byte_offset(sector_index: u64) -> u64 {
    HEADER_LEN as u64 + sector_index * SECTOR_LEN as u64
}

impl Decoder {
    fn rel_to_t_s(&self, rel: f64) -> f64 {
        rel - self.first_rel_s
    }

    fn reject(&mut self, sector_index: u64, reason: String, blank: bool) {
        if !blank {
            self.rejected.push(Issue {
                at: Location {
                    file: self.name.clone(),
                    byte_offset: Some(byte_offset(sector_index)),
                    field: Some(format!("sector {sector_index}")),
                    ..Location::default()
                },
                reason: reason.clone(),
            });
        }
        let run = self.bad.get_or_insert_with(|| BadRun {
            first_sector: sector_index,
            ..BadRun::default()
        });
        run.count += 1;
        if blank {
            run.blank += 1;
        }
        *run.reasons.entry(reason).or_insert(0) += 1;
    }

    fn describe_run(run: &BadRun) -> String {
        let last = run.first_sector + run.count - 1;
        let span = if run.count == 1 {
            format!("sector {} (byte {})", run.first_sector, byte_offset(run.first_sector))
        } else {
            format!(
                "sectors {}–{} (bytes {}–{})",
                run.first_sector,
                last,
                byte_offset(run.first_sector),
                byte_offset(last) + SECTOR_LEN as u64 - 1
            )
        };
        let reasons = run
            .reasons
            .iter()
            .map(|(r, n)| if *n == 1 { r.clone() } else { format!("{n}× {r}") })
            .collect::<Vec<_>>()
            .join("; ");
        format!("{} skipped: {span}: {reasons}", plural(run.count, "sector"))
    }

    /// Called before a good sector (or at the end) to report the run of bad sectors before it.
    fn close_bad_run(&mut self, next_start_rel: Option<f64>) {
        let Some(run) = self.bad.take() else { return };
        let desc = Self::describe_run(&run);
        match (self.prev, next_start_rel) {
            (Some(prev), Some(next)) => {
                let from = self.rel_to_t_s(prev.end_rel_s);
                let to = self.rel_to_t_s(next);
                self.log.push(
                    "corrupt_sector",
                    format!(
                        "{desc}; no data from t = {from:.3} s to {to:.3} s ({:.3} s), kept as a gap",
                        to - from
                    ),
                    Some(from),
                );
            }
            (None, Some(_)) => self.log.push(
                "corrupt_sector",
                format!("{desc}; before the first readable sector"),
                Some(0.0),
            ),
            (prev, None) if run.blank == run.count => {
                // Erased sectors after the last data: a pre-allocated file, nothing lost.
                self.log.push(
                    "trailing_blank_sectors",
                    format!(
                        "{} after the last data sector ignored (from byte {})",
                        plural(run.count, "blank sector"),
                        byte_offset(run.first_sector)
                    ),
                    prev.map(|p| self.rel_to_t_s(p.end_rel_s)),
                );
            }
            (prev, None) => self.log.push(
                "corrupt_sector",
                format!("{desc}; at the end of the file"),
                prev.map(|p| self.rel_to_t_s(p.end_rel_s)),
            ),
        }
    }

    /// Natural start of a sector relative to `base_epoch_s` under the chosen timing rule.
    fn natural_start_rel(&self, info: &SectorInfo, epoch_s: i64, base: i64) -> f64 {
        let mut offset = f64::from(info.timestamp_offset);
        let mut t = (epoch_s - base) as f64;
        if self.timing == CwaTiming::Fractional && !info.old_format && info.device_fractional & 0x8000 != 0 {
            // Undo the firmware's backwards-compatible shim (whole samples the fraction
            // accounts for), then add the fraction itself.
            let frac16 = u32::from(info.device_fractional & 0x7fff) << 1;
            offset += f64::from((frac16 * info.freq_hz as u32) >> 16);
            t += f64::from(frac16) / 65536.0;
        }
        t - offset / info.freq_hz
    }

    /// Processes one sector; appends its samples to `out` (returns how many).
    fn sector(&mut self, index: u64, s: &[u8; SECTOR_LEN], out: &mut Vec<Sample>) -> usize {
        match sector::classify(s) {
            SectorKind::Data => {}
            SectorKind::Unwritten => {
                self.reject(index, "blank (erased) sector".into(), true);
                return 0;
            }
            SectorKind::Other(tag) => {
                let tag = String::from_utf8_lossy(&tag).escape_debug().to_string();
                self.reject(index, format!("not a data sector (type \"{tag}\")"), false);
                return 0;
            }
        }
        let info = match sector::parse(s) {
            // An old-format sector after current-format ones is a damaged `sampleRate` byte.
            Ok(info) if info.old_format && self.config.is_some_and(|(_, rate_code, _)| rate_code != 0) => {
                self.reject(index, SectorError::FormatMix.to_string(), false);
                return 0;
            }
            Ok(info) => info,
            Err(e) => {
                let reason = e.to_string();
                self.reject(index, reason, false);
                return 0;
            }
        };
        let Some(epoch_s) = self.ts.epoch_s(info.timestamp) else {
            self.reject(index, SectorError::Timestamp(info.timestamp).to_string(), false);
            return 0;
        };
        let base = *self.base_epoch_s.get_or_insert(epoch_s);
        let n = usize::from(info.sample_count);
        let nominal_span = n as f64 / info.freq_hz;
        let natural_t0 = self.natural_start_rel(&info, epoch_s, base);
        let natural_t1 = natural_t0 + nominal_span;
        if self.good_sectors == 0 {
            self.first_rel_s = natural_t0;
        }
        let bad_before = self.bad.is_some();
        let here = byte_offset(index);

        let mut t0 = natural_t0;
        if let Some(prev) = self.prev {
            let adjacent =
                !bad_before && index == prev.sector_index + 1 && info.sequence_id == prev.sequence_id.wrapping_add(1);
            let jump = natural_t0 - prev.end_rel_s;
            let prev_end_t = self.rel_to_t_s(prev.end_rel_s);
            if adjacent && jump < SNAP_MAX_S {
                t0 = prev.end_rel_s;
                if jump < -SNAP_MAX_S {
                    self.log.push(
                        "clock_backwards",
                        format!(
                            "sector {index} (byte {here}): timestamp is {:.3} s before the previous sector's end; \
                             samples continue from the previous sector",
                            -jump
                        ),
                        Some(prev_end_t),
                    );
                }
            } else {
                if jump < 0.0 {
                    t0 = prev.end_rel_s;
                    self.log.push(
                        "clock_backwards",
                        format!(
                            "sector {index} (byte {here}): timestamp is {:.3} s before the previous data; \
                             samples continue from the previous data",
                            -jump
                        ),
                        Some(prev_end_t),
                    );
                }
                if bad_before {
                    self.close_bad_run(Some(t0));
                } else if info.sequence_id > prev.sequence_id.wrapping_add(1) {
                    let missing = info.sequence_id - prev.sequence_id - 1;
                    self.log.push(
                        "gap",
                        format!(
                            "sequence number jumps from {} to {} at byte {here} ({} missing); \
                             no data from t = {prev_end_t:.3} s for {:.3} s",
                            prev.sequence_id,
                            info.sequence_id,
                            plural(u64::from(missing), "sector"),
                            jump.max(0.0)
                        ),
                        Some(prev_end_t),
                    );
                } else if info.sequence_id <= prev.sequence_id {
                    self.log.push(
                        "sequence_restart",
                        format!(
                            "sequence number restarts at {} (after {}) at byte {here}: logging was restarted; \
                             {:.3} s between the two parts",
                            info.sequence_id,
                            prev.sequence_id,
                            jump.max(0.0)
                        ),
                        Some(prev_end_t),
                    );
                } else if jump >= SNAP_MAX_S {
                    self.log.push(
                        "gap",
                        format!(
                            "time gap of {jump:.3} s between consecutive sectors at byte {here} \
                             (t = {prev_end_t:.3} s); kept as a gap"
                        ),
                        Some(prev_end_t),
                    );
                }
            }
        } else if bad_before {
            self.close_bad_run(Some(t0));
        }
        let mut t1 = natural_t1;
        if n > 0 && t1 - t0 < MIN_SPAN_FRACTION * nominal_span {
            t1 = t0 + nominal_span;
            self.log.push(
                "clock_irregular",
                format!(
                    "sector {index} (byte {here}): its timestamp leaves too little time for its {n} samples; \
                     placed at the nominal {:.3} Hz",
                    info.freq_hz
                ),
                Some(self.rel_to_t_s(t0)),
            );
        }

        if self.good_sectors > 0 && info.events & EVENT_RESUME != 0 {
            self.log.push(
                "resume_logging",
                format!("logging resumed at byte {here} (sector event flag)"),
                Some(self.rel_to_t_s(t0)),
            );
        }
        let config = (info.layout, info.rate_code, info.light_scale & 0xfc00);
        match self.config {
            None => self.config = Some(config),
            Some(c) if c != config => {
                self.log.push(
                    "format_change",
                    format!(
                        "sector {index} (byte {here}): layout/rate/scale changes from {:?}, rate code 0x{:02x}, \
                         scale bits 0x{:04x} to {:?}, 0x{:02x}, 0x{:04x}; each sector is decoded with its own settings",
                        c.0, c.1, c.2, config.0, config.1, config.2
                    ),
                    Some(self.rel_to_t_s(t0)),
                );
                self.config = Some(config);
            }
            _ => {}
        }
        if info.session_id != self.header_session_id && info.session_id != 0 {
            self.session_mismatches += 1;
        }

        self.good_sectors += 1;
        self.prev = Some(Prev {
            sequence_id: info.sequence_id,
            sector_index: index,
            end_rel_s: t1,
        });
        if n == 0 {
            return 0;
        }
        let dt = (t1 - t0) / n as f64;
        let t0_s = self.rel_to_t_s(t0);
        sector::decode_into(s, &info, t0_s, dt, out);
        self.samples += n as u64;
        self.last_t_s = t0_s + (n - 1) as f64 * dt;
        n
    }

    fn finish(&mut self, trailing_bytes: usize, sectors_seen: u64) {
        self.close_bad_run(None);
        if trailing_bytes > 0 {
            let at = byte_offset(sectors_seen);
            self.log.push(
                "truncated",
                format!(
                    "file ends {trailing_bytes} bytes into sector {sectors_seen} (byte {at}): \
                     read up to the last whole sector, the partial sector is ignored"
                ),
                Some(self.last_t_s),
            );
        }
        if self.session_mismatches > 0 {
            self.log.push(
                "session_mismatch",
                format!(
                    "{} carry a session id different from the header's {}",
                    plural(self.session_mismatches, "sector"),
                    self.header_session_id
                ),
                None,
            );
        }
        self.log.finish();
    }
}

fn plural(n: u64, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// Reads sectors from the input into a reused buffer.
#[derive(Debug)]
struct SectorInput<R> {
    input: R,
    buf: Vec<u8>,
    len: usize,
    pos: usize,
    eof: bool,
    /// Sectors handed out so far.
    sectors: u64,
    /// Bytes of a last, incomplete sector (set at the end).
    trailing: usize,
}

impl<R: Read> SectorInput<R> {
    fn new(input: R) -> Self {
        SectorInput {
            input,
            buf: vec![0; SECTORS_PER_READ * SECTOR_LEN],
            len: 0,
            pos: 0,
            eof: false,
            sectors: 0,
            trailing: 0,
        }
    }

    fn next(&mut self) -> std::io::Result<Option<&[u8; SECTOR_LEN]>> {
        if self.len - self.pos < SECTOR_LEN {
            if !self.eof {
                self.buf.copy_within(self.pos..self.len, 0);
                self.len -= self.pos;
                self.pos = 0;
                while self.len < self.buf.len() {
                    match self.input.read(&mut self.buf[self.len..]) {
                        Ok(0) => {
                            self.eof = true;
                            break;
                        }
                        Ok(k) => self.len += k,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) => return Err(e),
                    }
                }
            }
            if self.len - self.pos < SECTOR_LEN {
                self.trailing = self.len - self.pos;
                return Ok(None);
            }
        }
        let s: &[u8; SECTOR_LEN] = self.buf[self.pos..self.pos + SECTOR_LEN]
            .try_into()
            .expect("slice of SECTOR_LEN");
        self.pos += SECTOR_LEN;
        self.sectors += 1;
        Ok(Some(s))
    }
}

/// Streaming reader of one `.cwa` file. Implements [`SampleSource`].
#[derive(Debug)]
pub struct CwaReader<R> {
    io: SectorInput<R>,
    dec: Decoder,
    header: CwaHeader,
    meta: RecordingMeta,
    /// Samples decoded but not yet handed out (a sector that did not fit the caller's block).
    pending: Vec<Sample>,
    pending_pos: usize,
    done: bool,
    total_len: Option<u64>,
}

fn invalid(file: &str, offset: Option<u64>, reason: String) -> ReadError {
    ReadError::Invalid {
        file: file.to_string(),
        issues: vec![Issue {
            at: Location {
                file: file.to_string(),
                byte_offset: offset,
                ..Location::default()
            },
            reason,
        }],
        total: 1,
    }
}

impl<R: Read> CwaReader<R> {
    /// Reads the header and the first readable data sector (so that [`SampleSource::meta`] is
    /// complete: start time, layout, rate, ranges). `name` labels every error and warning.
    pub fn new(input: R, name: &str, options: CwaOptions) -> Result<Self, ReadError> {
        let mut input = input;
        let mut hb = [0u8; HEADER_LEN];
        let mut got = 0;
        while got < HEADER_LEN {
            match input.read(&mut hb[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(super::io_error(name, e)),
            }
        }
        if got == 0 {
            return Err(invalid(name, Some(0), "empty file (0 bytes): not a recording".into()));
        }
        if got >= 2 && hb[0..2] != header::HEADER_MAGIC {
            return Err(invalid(
                name,
                Some(0),
                format!(
                    "not a CWA file: starts with bytes {:02x} {:02x}, expected \"MD\"",
                    hb[0], hb[1]
                ),
            ));
        }
        if got < HEADER_LEN {
            return Err(invalid(
                name,
                Some(got as u64),
                format!("file ends after {got} bytes, inside the {HEADER_LEN}-byte CWA header: no data"),
            ));
        }
        let header = CwaHeader::parse(&hb).map_err(|r| invalid(name, Some(0), r))?;
        let mut dec = Decoder {
            name: name.to_string(),
            timing: options.timing,
            header_session_id: header.session_id,
            ts: TimestampDecoder::default(),
            base_epoch_s: None,
            first_rel_s: 0.0,
            prev: None,
            bad: None,
            config: None,
            session_mismatches: 0,
            good_sectors: 0,
            samples: 0,
            log: WarningLog::default(),
            rejected: IssueList::default(),
            last_t_s: 0.0,
        };
        if header.packet_length != HEADER_PACKET_LENGTH {
            dec.log.push(
                "header",
                format!(
                    "header packetLength is {} (expected {HEADER_PACKET_LENGTH}); header fields read as specified",
                    header.packet_length
                ),
                None,
            );
        }
        let mut reader = CwaReader {
            io: SectorInput::new(input),
            dec,
            meta: RecordingMeta::default(),
            header,
            pending: Vec::with_capacity(128),
            pending_pos: 0,
            done: false,
            total_len: None,
        };
        // Prime: decode up to the first sector with samples.
        loop {
            let index = reader.io.sectors;
            let sector = reader.io.next().map_err(|e| super::io_error(name, e))?;
            let Some(s) = sector else { break };
            if reader.dec.sector(index, s, &mut reader.pending) > 0 {
                break;
            }
        }
        if reader.pending.is_empty() {
            reader.dec.finish(reader.io.trailing, reader.io.sectors);
            let rejected = std::mem::take(&mut reader.dec.rejected);
            let sectors = reader.io.sectors;
            // The summary comes first: the per-sector list may be cut at MAX_LISTED_ISSUES.
            let mut issues = vec![Issue {
                at: Location {
                    file: name.to_string(),
                    byte_offset: Some(HEADER_LEN as u64),
                    ..Location::default()
                },
                reason: if sectors == 0 {
                    format!(
                        "no data sectors after the header ({} trailing bytes): the recording is empty",
                        reader.io.trailing
                    )
                } else {
                    format!("none of the {sectors} sectors holds readable samples")
                },
            }];
            issues.extend(rejected.issues.into_iter().take(crate::error::MAX_LISTED_ISSUES - 1));
            return Err(ReadError::Invalid {
                file: name.to_string(),
                issues,
                total: rejected.total + 1,
            });
        }
        reader.meta = reader.build_meta(name);
        reader.warn_header_mismatch();
        Ok(reader)
    }

    /// Tells the reader the input's total length in bytes, for [`SampleSource::progress`].
    pub fn with_total_len(mut self, len: u64) -> Self {
        self.total_len = Some(len);
        self
    }

    /// The decoded file header.
    pub fn header(&self) -> &CwaHeader {
        &self.header
    }

    /// Number of sectors that were decoded.
    pub fn good_sectors(&self) -> u64 {
        self.dec.good_sectors
    }

    fn build_meta(&self, name: &str) -> RecordingMeta {
        let h = &self.header;
        let (layout, rate_code, scale_bits) = self
            .dec
            .config
            .unwrap_or((Layout::Unpacked { axes: 3 }, h.rate_code, 0));
        let axes = match layout {
            Layout::Packed3 => 3,
            Layout::Unpacked { axes } => axes,
        };
        let sector_gyro_code = ((scale_bits >> 10) & 0x07) as u8;
        let gyro_range = if axes >= 6 {
            header::gyro_range_dps(sector_gyro_code)
                .or(h.gyro_range_dps())
                .or(Some(sector::DEFAULT_GYRO_FULL_SCALE_DPS))
        } else {
            None
        };
        let base = self.dec.base_epoch_s.unwrap_or(0);
        let mut annotations = h.annotations.clone();
        annotations.insert("cwa.hardware".into(), h.hardware.name());
        annotations.insert("cwa.firmware_revision".into(), h.firmware_revision.to_string());
        annotations.insert(
            "cwa.layout".into(),
            match layout {
                Layout::Packed3 => "3-axis packed (10-bit + exponent)".to_string(),
                Layout::Unpacked { axes } => format!("{axes}-axis 16-bit"),
            },
        );
        annotations.insert(
            "cwa.timing".into(),
            match self.dec.timing {
                CwaTiming::Converter => "converter".into(),
                CwaTiming::Fractional => "fractional".into(),
            },
        );
        annotations.insert("cwa.clock".into(), "device local time, UTC offset unknown".into());
        RecordingMeta {
            source: name.to_string(),
            format: Some(Format::Cwa),
            nominal_rate_hz: Some(header::rate_code_hz(rate_code)),
            start_time: Some(super::timefmt::iso_civil(base, self.dec.first_rel_s)),
            device_id: (h.device_id != 0).then(|| h.device_id.to_string()),
            session_id: Some(h.session_id.to_string()),
            has_magnetometer: axes == 9,
            has_gyroscope: axes >= 6,
            accel_range_g: Some(header::rate_code_range_g(rate_code)),
            gyro_range_dps: gyro_range,
            annotations,
        }
    }

    /// Reports header fields that disagree with the first data sector (once, after priming).
    fn warn_header_mismatch(&mut self) {
        let h = &self.header;
        if let Some((layout, rate_code, _)) = self.dec.config {
            let axes = match layout {
                Layout::Packed3 => 3,
                Layout::Unpacked { axes } => axes,
            };
            let header_axes = if h.declares_magnetometer() {
                9
            } else if h.gyro_range_dps().is_some() {
                6
            } else {
                3
            };
            if header_axes != axes {
                self.dec.log.push(
                    "header",
                    format!(
                        "header sensorConfig 0x{:02x} declares {header_axes} axes but the data sectors carry {axes}; \
                         the sectors are decoded as they are",
                        h.sensor_config
                    ),
                    None,
                );
            }
            if rate_code != h.rate_code {
                self.dec.log.push(
                    "header",
                    format!(
                        "header rate code 0x{:02x} ({} Hz) differs from the data's 0x{rate_code:02x} ({} Hz); the data's is used",
                        h.rate_code,
                        header::rate_code_hz(h.rate_code),
                        header::rate_code_hz(rate_code)
                    ),
                    None,
                );
            }
        }
    }
}

impl<R: Read> SampleSource for CwaReader<R> {
    fn meta(&self) -> &RecordingMeta {
        &self.meta
    }

    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        let start = out.len();
        // Samples left over from a sector that did not fit the previous block.
        if self.pending_pos < self.pending.len() {
            let k = (self.pending.len() - self.pending_pos).min(max);
            out.extend_from_slice(&self.pending[self.pending_pos..self.pending_pos + k]);
            self.pending_pos += k;
            if self.pending_pos == self.pending.len() {
                self.pending.clear();
                self.pending_pos = 0;
            }
        }
        while out.len() - start < max && !self.done {
            let index = self.io.sectors;
            let sector = self.io.next().map_err(|e| super::io_error(&self.dec.name, e))?;
            let Some(s) = sector else {
                self.dec.finish(self.io.trailing, self.io.sectors);
                self.done = true;
                break;
            };
            let room = max - (out.len() - start);
            if room >= SAMPLES_PER_SECTOR_MAX {
                self.dec.sector(index, s, out);
            } else {
                let n = self.dec.sector(index, s, &mut self.pending);
                let k = n.min(room);
                out.extend_from_slice(&self.pending[..k]);
                self.pending_pos = k;
                if k == n {
                    self.pending.clear();
                    self.pending_pos = 0;
                }
            }
        }
        Ok(out.len() - start)
    }

    fn warnings(&self) -> &[Warning] {
        self.dec.log.as_slice()
    }

    fn progress(&self) -> Option<f64> {
        let total = self.total_len?;
        if self.done || total == 0 {
            return Some(1.0);
        }
        let consumed = HEADER_LEN as u64 + self.io.sectors * SECTOR_LEN as u64;
        Some((consumed as f64 / total as f64).min(1.0))
    }
}

/// Most samples one sector can hold (120, packed AX3).
const SAMPLES_PER_SECTOR_MAX: usize = sector::SAMPLES_LEN / 4;
