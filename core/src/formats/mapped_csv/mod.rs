//! Foreign CSV exports (Shimmer, MbientLab, phone apps, Mobilise-D) read through a [`Mapping`].
//!
//! Built on the `csv` crate (quoting, delimiters, comments, ragged rows) with one reused
//! `ByteRecord` and `fast-float2` for numbers; flexibility matters more here than the last
//! factor of speed (the canonical CSV has its own specialised reader).
//!
//! Checks, each reported with file, line, column and reason:
//! - every mapped column exists in the header (the error lists the header's columns);
//! - with `units_row`, each mapped column's unit in the file equals the mapping's unit;
//! - the accelerometer's median magnitude over the first rows is plausible for the declared
//!   unit (a file in m/s² mapped as g reads ≈ 9.8 g at rest — refused, with the fix named);
//! - every value is a finite number and time strictly increases.
//!
//! Row problems are collected (up to [`crate::error::MAX_LISTED_ISSUES`], all counted) and the
//! recording is rejected at the end of input, as the [`SampleSource`] contract requires.

pub mod mapping;
pub mod time;
pub mod units;

pub use mapping::{Channels, ColumnRef, Mapping, MappingError, TimeForm, TimeSpec};
pub use units::{AccUnit, GyrUnit, MagUnit};

use crate::error::{Issue, IssueList, Location, ReadError, Warning};
use crate::formats::warnings::WarningLog;
use crate::recording::{Format, RecordingMeta};
use crate::sample::{Sample, Vec3};
use crate::source::SampleSource;
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read};
use time::TimeParser;

/// Rows read ahead at open to check the accelerometer unit (default 500, 5 s at 100 Hz).
pub const PLAUSIBILITY_ROWS: usize = 500;
/// Fewest rows for the unit check to be meaningful (default 10).
pub const PLAUSIBILITY_MIN_ROWS: usize = 10;
/// Plausible median accelerometer magnitude in g for a worn sensor (default 0.3–3.0 g):
/// gravity dominates the median whatever the activity; m/s² read as g gives ≈ 9.8, g read as
/// m/s² gives ≈ 0.1.
pub const PLAUSIBLE_MEDIAN_ACC_G: (f64, f64) = (0.3, 3.0);

/// Resolved column positions.
#[derive(Debug, Clone)]
struct Columns {
    time: Option<usize>,
    acc: [usize; 3],
    gyr: Option<[usize; 3]>,
    mag: Option<[usize; 3]>,
    /// Names for messages (header names, or `#i`).
    names: Vec<String>,
}

/// Streaming reader of a CSV through a [`Mapping`]. Implements [`SampleSource`].
#[derive(Debug)]
pub struct MappedCsvReader<R: Read> {
    csv: csv::Reader<BufReader<R>>,
    record: csv::ByteRecord,
    cols: Columns,
    acc_k: f64,
    gyr_k: f64,
    mag_k: f64,
    time: TimeParser,
    name: String,
    meta: RecordingMeta,
    /// Lines skipped before the csv reader started (its line numbers are offset by this).
    line_offset: u64,
    issues: IssueList,
    ahead: VecDeque<Sample>,
    last_t: Option<f64>,
    rows: u64,
    done: bool,
    log: WarningLog,
}

fn invalid_one(file: &str, line: Option<u64>, field: Option<String>, reason: String) -> ReadError {
    ReadError::Invalid {
        file: file.to_string(),
        issues: vec![Issue {
            at: Location {
                file: file.to_string(),
                line,
                field,
                byte_offset: None,
            },
            reason,
        }],
        total: 1,
    }
}

fn csv_error(file: &str, e: csv::Error, line_offset: u64) -> ReadError {
    let line = e.position().map(|p| p.line() + line_offset);
    match e.into_kind() {
        csv::ErrorKind::Io(io) => crate::formats::io_error(file, io),
        csv::ErrorKind::Utf8 { err, .. } => invalid_one(file, line, None, format!("not UTF-8 text: {err}")),
        other => invalid_one(file, line, None, format!("{other:?}")),
    }
}

fn resolve(c: &ColumnRef, role: &str, header: Option<&[String]>, file: &str, line: u64) -> Result<usize, ReadError> {
    match (c, header) {
        (ColumnRef::Index(i), Some(h)) if *i >= h.len() => Err(invalid_one(
            file,
            Some(line),
            Some(role.to_string()),
            format!("{role} column #{i} does not exist: the header has {} columns", h.len()),
        )),
        (ColumnRef::Index(i), _) => Ok(*i),
        (ColumnRef::Name(n), Some(h)) => h
            .iter()
            .position(|x| x == n)
            .or_else(|| h.iter().position(|x| x.trim().eq_ignore_ascii_case(n.trim())))
            .ok_or_else(|| {
                let shown: Vec<&str> = h.iter().take(30).map(String::as_str).collect();
                invalid_one(
                    file,
                    Some(line),
                    Some(role.to_string()),
                    format!(
                        "{role} column '{n}' is not in the header; the header has: {}{}",
                        shown.join(", "),
                        if h.len() > 30 { ", …" } else { "" }
                    ),
                )
            }),
        (ColumnRef::Name(n), None) => Err(invalid_one(
            file,
            Some(line),
            Some(role.to_string()),
            format!("{role} column '{n}' is given by name but the mapping says there is no header"),
        )),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

impl<R: Read> MappedCsvReader<R> {
    /// Opens a CSV through `mapping`; reads the header, the units row and the first
    /// [`PLAUSIBILITY_ROWS`] rows (unit check). `name` labels every error and warning.
    pub fn new(input: R, name: &str, mapping: &Mapping) -> Result<Self, ReadError> {
        Self::with_format(input, name, mapping, Format::MappedCsv)
    }

    /// As [`new`](Self::new), recording `format` in the metadata (the canonical layout is read
    /// through [`Mapping::canonical`]).
    pub fn with_format(input: R, name: &str, mapping: &Mapping, format: Format) -> Result<Self, ReadError> {
        mapping
            .validate()
            .map_err(|r| invalid_one(name, None, Some("mapping".into()), r))?;
        let mut input = BufReader::with_capacity(256 * 1024, input);
        let mut line_offset = 0u64;
        let mut scratch = Vec::new();
        for _ in 0..mapping.skip_lines {
            scratch.clear();
            let n = input
                .read_until(b'\n', &mut scratch)
                .map_err(|e| crate::formats::io_error(name, e))?;
            if n == 0 {
                return Err(invalid_one(
                    name,
                    Some(line_offset),
                    None,
                    format!(
                        "file ends after {line_offset} lines, before the {} lines to skip",
                        mapping.skip_lines
                    ),
                ));
            }
            line_offset += 1;
        }
        let delimiter = mapping
            .delimiter_byte()
            .map_err(|r| invalid_one(name, None, Some("delimiter".into()), r))?;
        let mut builder = csv::ReaderBuilder::new();
        builder
            .delimiter(delimiter)
            .has_headers(false)
            .flexible(true)
            .comment(mapping.comment.as_ref().map(|c| c.as_bytes()[0]));
        let mut csv = builder.from_reader(input);
        let mut record = csv::ByteRecord::new();

        let mut header: Option<Vec<String>> = None;
        let mut header_line = line_offset + 1;
        let mut log = WarningLog::default();
        let mut units: Option<(u64, Vec<String>)> = None;
        if mapping.header {
            let got = csv
                .read_byte_record(&mut record)
                .map_err(|e| csv_error(name, e, line_offset))?;
            if !got {
                return Err(invalid_one(
                    name,
                    Some(line_offset + 1),
                    None,
                    "no header row: the file has no data".into(),
                ));
            }
            header_line = record.position().map_or(line_offset + 1, |p| p.line() + line_offset);
            let mut names: Vec<String> = record
                .iter()
                .map(|f| String::from_utf8_lossy(f).trim().to_string())
                .collect();
            if let Some(first) = names.first_mut() {
                *first = first.trim_start_matches('\u{feff}').trim_matches('"').to_string();
            }
            header = Some(names);
            if mapping.units_row {
                let got = csv
                    .read_byte_record(&mut record)
                    .map_err(|e| csv_error(name, e, line_offset))?;
                if !got {
                    return Err(invalid_one(
                        name,
                        Some(header_line + 1),
                        None,
                        "units row missing".into(),
                    ));
                }
                let line = record.position().map_or(header_line + 1, |p| p.line() + line_offset);
                units = Some((
                    line,
                    record
                        .iter()
                        .map(|f| String::from_utf8_lossy(f).trim().to_string())
                        .collect(),
                ));
            }
        }
        let h = header.as_deref();
        let r = |c: &ColumnRef, role: &str| resolve(c, role, h, name, header_line);
        let time_col = match &mapping.time.column {
            Some(c) => Some(r(c, "time")?),
            None => None,
        };
        let axes3 = |cs: &[ColumnRef; 3], role: &str| -> Result<[usize; 3], ReadError> {
            Ok([
                r(&cs[0], &format!("{role}_x"))?,
                r(&cs[1], &format!("{role}_y"))?,
                r(&cs[2], &format!("{role}_z"))?,
            ])
        };
        let acc = axes3(&mapping.acc.columns, "acc")?;
        let gyr = mapping.gyr.as_ref().map(|g| axes3(&g.columns, "gyr")).transpose()?;
        let mag = mapping.mag.as_ref().map(|m| axes3(&m.columns, "mag")).transpose()?;
        let width = header.as_ref().map_or(0, Vec::len);
        let names = (0..width.max(
            1 + [Some(acc), gyr, mag]
                .iter()
                .flatten()
                .flatten()
                .copied()
                .max()
                .unwrap_or(0),
        ))
            .map(|i| {
                header
                    .as_ref()
                    .and_then(|h| h.get(i).cloned())
                    .unwrap_or(format!("#{i}"))
            })
            .collect();
        let cols = Columns {
            time: time_col,
            acc,
            gyr,
            mag,
            names,
        };

        if let Some((line, units)) = &units {
            // (columns, declared unit, how the units row's text is read for that sensor)
            type Normalise = fn(&str) -> Option<&'static str>;
            let plain: Normalise = units::normalise_unit_text;
            let magnetic: Normalise = units::normalise_mag_unit_text;
            let declared: Vec<([usize; 3], &'static str, Normalise)> = [
                Some((cols.acc, mapping.acc.unit.label(), plain)),
                mapping
                    .gyr
                    .as_ref()
                    .zip(cols.gyr)
                    .map(|(g, c)| (c, g.unit.label(), plain)),
                mapping
                    .mag
                    .as_ref()
                    .zip(cols.mag)
                    .map(|(m, c)| (c, m.unit.label(), magnetic)),
            ]
            .into_iter()
            .flatten()
            .collect();
            let mut issues = IssueList::default();
            for (idx, label, normalise) in declared {
                for i in idx {
                    let text = units.get(i).map(String::as_str).unwrap_or("");
                    match normalise(text) {
                        Some(u) if u == label => {}
                        Some(u) => issues.push(Issue {
                            at: Location {
                                file: name.to_string(),
                                line: Some(*line),
                                field: Some(cols.names[i].clone()),
                                byte_offset: None,
                            },
                            reason: format!(
                                "unit mismatch: the file's units row says '{text}' ({u}) but the mapping declares '{label}'"
                            ),
                        }),
                        None => log.push(
                            "units_row",
                            format!(
                                "column '{}': unit '{text}' on line {line} is not one this reader knows; \
                                 the mapping's '{label}' is trusted",
                                cols.names[i]
                            ),
                            None,
                        ),
                    }
                }
            }
            issues.into_result(name)?;
        }

        let mut reader = MappedCsvReader {
            csv,
            record,
            cols,
            acc_k: mapping.acc.unit.to_g(),
            gyr_k: mapping.gyr.as_ref().map_or(1.0, |g| g.unit.to_dps()),
            mag_k: mapping.mag.as_ref().map_or(1.0, |m| m.unit.to_ut()),
            time: TimeParser::new(mapping.time.form, mapping.time.rate_hz),
            name: name.to_string(),
            meta: RecordingMeta::default(),
            line_offset,
            issues: IssueList::default(),
            ahead: VecDeque::with_capacity(PLAUSIBILITY_ROWS),
            last_t: None,
            rows: 0,
            done: false,
            log,
        };
        let first_line = reader.line_offset;
        while reader.ahead.len() < PLAUSIBILITY_ROWS {
            match reader.next_sample()? {
                Some(s) => reader.ahead.push_back(s),
                None => break,
            }
        }
        if reader.ahead.len() >= PLAUSIBILITY_MIN_ROWS {
            let m = median(reader.ahead.iter().map(|s| crate::sample::norm(s.acc_g)).collect());
            let (lo, hi) = PLAUSIBLE_MEDIAN_ACC_G;
            if !(lo..=hi).contains(&m) {
                let unit = mapping.acc.unit;
                let hint = match unit {
                    AccUnit::G if m > hi => format!(
                        " — it looks like m/s² (gravity = 9.81): set \"unit\": \"m/s^2\" (median {:.2} m/s² as declared)",
                        m
                    ),
                    AccUnit::MetrePerSecond2 if m < lo => " — it looks like g already: set \"unit\": \"g\"".to_string(),
                    _ => " — check the unit and the columns".to_string(),
                };
                return Err(invalid_one(
                    name,
                    Some(first_line + 1),
                    Some(format!(
                        "acc columns {}, {}, {}",
                        reader.cols.names[reader.cols.acc[0]],
                        reader.cols.names[reader.cols.acc[1]],
                        reader.cols.names[reader.cols.acc[2]]
                    )),
                    format!(
                        "unit mismatch: accelerometer declared in {}, but the median magnitude over the first {} rows is \
                         {m:.3} g, outside the plausible {lo}–{hi} g{hint}",
                        unit.label(),
                        reader.ahead.len()
                    ),
                ));
            }
        }
        if reader.ahead.is_empty() && reader.issues.is_empty() {
            return Err(invalid_one(
                name,
                Some(header_line + 1),
                None,
                "no data rows after the header".into(),
            ));
        }
        reader.meta = RecordingMeta {
            source: name.to_string(),
            format: Some(format),
            nominal_rate_hz: (mapping.time.form == TimeForm::SampleIndex)
                .then_some(mapping.time.rate_hz)
                .flatten(),
            start_time: reader.time.start_time.clone(),
            device_id: None,
            session_id: None,
            has_magnetometer: mapping.mag.is_some(),
            has_gyroscope: mapping.gyr.is_some(),
            accel_range_g: None,
            gyro_range_dps: None,
            annotations: Default::default(),
        };
        Ok(reader)
    }

    /// Metadata, mutable (the opener adds annotations from header comments).
    pub fn meta_mut(&mut self) -> &mut RecordingMeta {
        &mut self.meta
    }

    fn issue(&mut self, line: u64, field: Option<usize>, reason: String) {
        self.issues.push(Issue {
            at: Location {
                file: self.name.clone(),
                line: Some(line),
                field: field.map(|i| self.cols.names.get(i).cloned().unwrap_or(format!("#{i}"))),
                byte_offset: None,
            },
            reason,
        });
    }

    fn value(&self, i: usize) -> Result<f64, String> {
        let Some(f) = self.record.get(i) else {
            return Err(format!("row has {} fields, this column is missing", self.record.len()));
        };
        let t = f.trim_ascii();
        if t.is_empty() {
            return Err("empty value".into());
        }
        match fast_float2::parse::<f64, _>(t) {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("{:?} is not a finite number", crate::formats::shown(t))),
        }
    }

    fn vec3(&mut self, idx: [usize; 3], k: f64, line: u64) -> Option<Vec3> {
        let mut out = [0.0; 3];
        let mut ok = true;
        for (o, i) in out.iter_mut().zip(idx) {
            match self.value(i) {
                Ok(v) => *o = v * k,
                Err(r) => {
                    self.issue(line, Some(i), r);
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }

    /// The next valid sample; bad rows become issues and are skipped.
    fn next_sample(&mut self) -> Result<Option<Sample>, ReadError> {
        loop {
            let got = self
                .csv
                .read_byte_record(&mut self.record)
                .map_err(|e| csv_error(&self.name, e, self.line_offset))?;
            if !got {
                return Ok(None);
            }
            let line = self.record.position().map_or(0, |p| p.line()) + self.line_offset;
            // A blank line (single empty field) is not data.
            if self.record.len() == 1 && self.record[0].trim_ascii().is_empty() {
                continue;
            }
            let row = self.rows;
            self.rows += 1;
            let time_field = match self.cols.time {
                Some(i) => match self.record.get(i) {
                    Some(f) => Some(f),
                    None => {
                        let n = self.record.len();
                        self.issue(line, Some(i), format!("row has {n} fields, the time column is missing"));
                        continue;
                    }
                },
                None => None,
            };
            let t = match self.time.parse(time_field, row) {
                Ok(t) => t,
                Err(r) => {
                    self.issue(line, self.cols.time, r);
                    continue;
                }
            };
            let acc = self.vec3(self.cols.acc, self.acc_k, line);
            let gyr = match self.cols.gyr {
                Some(g) => self.vec3(g, self.gyr_k, line),
                None => Some([0.0; 3]),
            };
            let mag = match self.cols.mag {
                Some(m) => self.vec3(m, self.mag_k, line).map(Some),
                None => Some(None),
            };
            let (Some(acc), Some(gyr), Some(mag)) = (acc, gyr, mag) else {
                continue;
            };
            if let Some(last) = self.last_t.filter(|&last| t <= last) {
                self.issue(
                    line,
                    self.cols.time,
                    format!("time does not increase: t = {t:.6} s after {last:.6} s"),
                );
                continue;
            }
            self.last_t = Some(t);
            return Ok(Some(Sample {
                t_s: t,
                acc_g: acc,
                gyr_dps: gyr,
                mag_ut: mag,
            }));
        }
    }
}

impl<R: Read> SampleSource for MappedCsvReader<R> {
    fn meta(&self) -> &RecordingMeta {
        &self.meta
    }

    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        let start = out.len();
        while out.len() - start < max {
            if let Some(s) = self.ahead.pop_front() {
                out.push(s);
                continue;
            }
            if self.done {
                break;
            }
            match self.next_sample()? {
                Some(s) => out.push(s),
                None => {
                    self.done = true;
                    self.log.finish();
                }
            }
        }
        if self.done && self.ahead.is_empty() {
            // Every call after the end repeats the rejection: it is never lost.
            self.issues.clone().into_result(&self.name)?;
        }
        Ok(out.len() - start)
    }

    fn warnings(&self) -> &[Warning] {
        self.log.as_slice()
    }
}
