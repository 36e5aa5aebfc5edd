//! The product's own CSV layout, read fast.
//!
//! `t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps[,mag_x_ut,mag_y_ut,mag_z_ut]`,
//! optionally preceded by `#` comment lines (`# key: value` pairs become annotations; `start_time`
//! and `device_id` fill the metadata).
//!
//! Why not the `csv` crate here: measured on this machine it parses a 313 MB day at ~260 MB/s;
//! this reader, specialised to the fixed numeric layout (newline/comma splitting with `memchr`
//! over a reused block buffer, `fast-float2` per field), reaches ~3× that, which the 1-second
//! whole-day target needs. Foreign CSVs, where flexibility matters, go through `csv` (mapped CSV).

use super::line_check::plain_lines_check;
use super::plain_decimal::plain_line;
use crate::error::{Issue, IssueList, Location, ReadError, Warning};
use crate::recording::{Format, RecordingMeta};
use crate::sample::Sample;
use crate::source::{SampleSource, Skimmed};
use std::io::Read;

/// Column names of the canonical layout, in order.
pub const CANONICAL_COLUMNS: [&str; 10] = [
    "t_s",
    "acc_x_g",
    "acc_y_g",
    "acc_z_g",
    "gyr_x_dps",
    "gyr_y_dps",
    "gyr_z_dps",
    "mag_x_ut",
    "mag_y_ut",
    "mag_z_ut",
];

/// Read block size: large enough to amortise system calls, small enough to stay in cache.
const BLOCK_BYTES: usize = 1 << 20;
/// A line longer than this is not a sample line (protects memory against a file without newlines).
const MAX_LINE_BYTES: usize = 64 * 1024;

/// Streaming reader for canonical CSV.
#[derive(Debug)]
pub struct CanonicalCsvReader<R: Read> {
    inner: R,
    meta: RecordingMeta,
    /// Read buffer; `buf[..end]` holds input, the rest is room for the next read. Its length
    /// only grows (zeroed once): resizing it per read block zeroed a megabyte each time.
    buf: Vec<u8>,
    /// End of the input bytes in `buf`.
    end: usize,
    /// Start of unparsed bytes in `buf`.
    pos: usize,
    eof: bool,
    /// Line number of the next line to parse (1-based).
    line: u64,
    n_cols: usize,
    prev_t: Option<f64>,
    issues: IssueList,
    warnings: Vec<Warning>,
    bytes_read: u64,
    total_bytes: Option<u64>,
    finished: bool,
}

impl<R: Read> CanonicalCsvReader<R> {
    /// Reads the header (and any leading `#` comment lines). A header that is not the canonical
    /// layout is rejected at once, naming the missing or unknown columns.
    pub fn new(inner: R, source_name: &str) -> Result<Self, ReadError> {
        let mut r = Self {
            inner,
            meta: RecordingMeta {
                source: source_name.to_string(),
                format: Some(Format::CanonicalCsv),
                has_gyroscope: true,
                ..Default::default()
            },
            buf: Vec::with_capacity(BLOCK_BYTES + MAX_LINE_BYTES),
            end: 0,
            pos: 0,
            eof: false,
            line: 1,
            n_cols: 0,
            prev_t: None,
            issues: IssueList::default(),
            warnings: Vec::new(),
            bytes_read: 0,
            total_bytes: None,
            finished: false,
        };
        r.read_header()?;
        Ok(r)
    }

    /// Declares the input size so [`SampleSource::progress`] can report a fraction.
    pub fn with_total_bytes(mut self, total: u64) -> Self {
        self.total_bytes = Some(total);
        self
    }

    fn io_err(&self, e: std::io::Error) -> ReadError {
        ReadError::Io {
            file: self.meta.source.clone(),
            error: e,
        }
    }

    /// Makes sure `buf[pos..]` holds a complete line or the end of input. Returns false at EOF
    /// with nothing left.
    fn fill(&mut self) -> Result<(), ReadError> {
        if self.eof {
            return Ok(());
        }
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.end, 0);
            self.end -= self.pos;
            self.pos = 0;
        }
        let start = self.end;
        let want = start + BLOCK_BYTES;
        if self.buf.len() < want {
            self.buf.resize(want, 0);
        }
        let mut filled = start;
        // Read until the block is full or EOF, so lines are rarely split.
        while filled < want {
            match self.inner.read(&mut self.buf[filled..want]) {
                Ok(0) => {
                    self.eof = true;
                    break;
                }
                Ok(n) => filled += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    self.end = filled;
                    return Err(self.io_err(e));
                }
            }
        }
        self.bytes_read += (filled - start) as u64;
        self.end = filled;
        Ok(())
    }

    /// Next complete line (without `\n` / `\r\n`), or `None` at the end of input.
    fn next_line(&mut self) -> Result<Option<(usize, usize)>, ReadError> {
        loop {
            if let Some(i) = memchr::memchr(b'\n', &self.buf[self.pos..self.end]) {
                let start = self.pos;
                let mut end = start + i;
                self.pos = end + 1;
                if end > start && self.buf[end - 1] == b'\r' {
                    end -= 1;
                }
                return Ok(Some((start, end)));
            }
            if self.eof {
                if self.pos < self.end {
                    let start = self.pos;
                    let mut end = self.end;
                    self.pos = end;
                    if self.buf[end - 1] == b'\r' {
                        end -= 1;
                    }
                    // Every writer ends its lines, the last one too: a file that stops inside
                    // a line may have been cut, and the cut can leave a valid number (-16.385
                    // read as -16.3). Read as it is, and said.
                    if !self.buf[start..end].iter().all(u8::is_ascii_whitespace) {
                        self.warnings.push(Warning {
                            kind: "no_final_line_end".into(),
                            message: format!(
                                "{}: the last line ({}) has no line end: the file may have been cut short, and that line's last value with it",
                                self.meta.source,
                                self.line
                            ),
                            t_s: None,
                        });
                    }
                    return Ok(Some((start, end)));
                }
                return Ok(None);
            }
            if self.end - self.pos > MAX_LINE_BYTES {
                return Err(ReadError::Invalid {
                    file: self.meta.source.clone(),
                    issues: vec![Issue {
                        at: Location {
                            file: self.meta.source.clone(),
                            line: Some(self.line),
                            ..Default::default()
                        },
                        reason: format!("line longer than {MAX_LINE_BYTES} bytes: not a CSV sample line"),
                    }],
                    total: 1,
                });
            }
            self.fill()?;
        }
    }

    fn read_header(&mut self) -> Result<(), ReadError> {
        self.fill()?;
        loop {
            let Some((s, e)) = self.next_line()? else {
                return Err(self.header_error("empty file: no header line".into()));
            };
            let raw = String::from_utf8_lossy(&self.buf[s..e]);
            // A byte-order mark (Excel's "CSV UTF-8" puts one before the first line) is not part
            // of the text; format detection skips it too.
            let text = super::detect::strip_bom(raw.trim()).trim().to_string();
            self.line += 1;
            if text.is_empty() {
                continue;
            }
            if let Some(comment) = text.strip_prefix('#') {
                if let Some((k, v)) = comment.split_once(':') {
                    let (k, v) = (k.trim().to_string(), v.trim().to_string());
                    match k.as_str() {
                        "start_time" => {
                            // Kept as written (the server shows it), but said when no date and
                            // time can be read from it: the server then cannot pick the
                            // calibration valid at the recording's start.
                            if !super::timefmt::is_readable_instant(&v) {
                                self.warnings.push(Warning {
                                    kind: "unreadable_start_time".into(),
                                    message: format!(
                                        "{}: line {}: start_time \"{}\" is not an ISO 8601 date and time (e.g. 2024-03-01T10:00:00+01:00); the recording is read without a known start",
                                        self.meta.source,
                                        self.line - 1,
                                        super::shown(v.as_bytes())
                                    ),
                                    t_s: None,
                                });
                            }
                            self.meta.start_time = Some(v.clone());
                        }
                        "device_id" => self.meta.device_id = Some(v.clone()),
                        "rate_hz" | "nominal_rate_hz" => self.meta.nominal_rate_hz = v.parse().ok(),
                        _ => {}
                    }
                    self.meta.annotations.insert(k, v);
                }
                continue;
            }
            // Names may be quoted (`"t_s","acc_x_g",…`, as spreadsheets write them).
            let cols: Vec<&str> = text.split(',').map(|c| super::detect::unquote(c.trim())).collect();
            return self.check_header(&cols);
        }
    }

    fn header_error(&self, reason: String) -> ReadError {
        ReadError::Invalid {
            file: self.meta.source.clone(),
            issues: vec![Issue {
                at: Location {
                    file: self.meta.source.clone(),
                    line: Some(self.line.saturating_sub(1).max(1)),
                    ..Default::default()
                },
                reason,
            }],
            total: 1,
        }
    }

    fn check_header(&mut self, cols: &[&str]) -> Result<(), ReadError> {
        let mut issues = IssueList::default();
        let at = |field: Option<String>| Location {
            file: self.meta.source.clone(),
            line: Some(self.line - 1),
            field,
            ..Default::default()
        };
        for (i, c) in cols.iter().enumerate() {
            if !CANONICAL_COLUMNS.contains(c) {
                issues.push(Issue {
                    at: at(Some(c.to_string())),
                    reason: format!(
                        "unknown column '{c}' (column {}); canonical columns are {} — use a mapping for other layouts",
                        i + 1,
                        CANONICAL_COLUMNS.join(",")
                    ),
                });
            }
        }
        let n = if cols.len() >= 10 { 10 } else { 7 };
        for (i, want) in CANONICAL_COLUMNS[..n].iter().enumerate() {
            match cols.get(i) {
                Some(c) if c == want => {}
                Some(c) if CANONICAL_COLUMNS.contains(c) => issues.push(Issue {
                    at: at(Some(want.to_string())),
                    reason: format!("column {} must be '{want}', found '{c}' (columns out of order)", i + 1),
                }),
                Some(_) => {}
                None => issues.push(Issue {
                    at: at(Some(want.to_string())),
                    reason: format!("missing column '{want}'"),
                }),
            }
        }
        if cols.len() != 7 && cols.len() != 10 && issues.is_empty() {
            issues.push(Issue {
                at: at(None),
                reason: format!("{} columns: expected 7 (no magnetometer) or 10", cols.len()),
            });
        }
        issues.into_result(&self.meta.source)?;
        self.n_cols = cols.len();
        self.meta.has_magnetometer = self.n_cols == 10;
        Ok(())
    }

    /// Parses one data line into `out`; problems go to the issue list.
    #[inline]
    fn parse_line(&mut self, s: usize, e: usize, line_no: u64) -> Option<Sample> {
        let bytes = &self.buf[s..e];
        let mut vals = [0.0f64; 10];
        let mut field = 0usize;
        let mut start = 0usize;
        // Problems of this line; `Vec::new` does not allocate, so clean lines cost nothing.
        let mut errs: Vec<(Option<usize>, String)> = Vec::new();
        let n = self.n_cols;
        loop {
            let end = match memchr::memchr(b',', &bytes[start..]) {
                Some(i) => start + i,
                None => bytes.len(),
            };
            if field >= n {
                // Too many fields: say how many the line has (the fields from here on).
                field += 1 + memchr::memchr_iter(b',', &bytes[start..]).count();
                break;
            }
            let raw = &bytes[start..end];
            match fast_float2::parse::<f64, _>(trim_ascii(raw)) {
                Ok(v) if v.is_finite() => vals[field] = v,
                Ok(v) => errs.push((Some(field), format!("value {v} is not finite"))),
                Err(_) => {
                    let shown = super::shown(raw);
                    let reason = if raw.iter().all(u8::is_ascii_whitespace) {
                        "empty value".to_string()
                    } else {
                        format!("not a number: '{shown}'")
                    };
                    errs.push((Some(field), reason));
                }
            }
            field += 1;
            if end >= bytes.len() {
                break;
            }
            start = end + 1;
        }
        if field != n {
            self.push_issue(line_no, None, format!("{field} fields, expected {n}"));
            return None;
        }
        if !errs.is_empty() {
            for (f, reason) in errs {
                self.push_issue(line_no, f, reason);
            }
            return None;
        }
        self.accept(&vals, line_no)
    }

    /// Checks a parsed line's timestamp against the previous line's and builds the sample.
    #[inline]
    fn accept(&mut self, vals: &[f64; 10], line_no: u64) -> Option<Sample> {
        let n = self.n_cols;
        if !self.accept_time(vals[0], line_no) {
            return None;
        }
        Some(Sample {
            t_s: vals[0],
            acc_g: [vals[1], vals[2], vals[3]],
            gyr_dps: [vals[4], vals[5], vals[6]],
            mag_ut: (n == 10).then_some([vals[7], vals[8], vals[9]]),
        })
    }

    /// Checks a line's timestamp against the previous line's (an issue when it does not
    /// increase) and remembers it.
    #[inline]
    fn accept_time(&mut self, t: f64, line_no: u64) -> bool {
        if let Some(prev) = self.prev_t
            && t <= prev
        {
            let reason = if t == prev {
                format!("timestamp {t} repeats the previous line's")
            } else {
                format!("timestamp goes backwards: {t} after {prev}")
            };
            self.push_issue(line_no, Some(0), reason);
            return false;
        }
        self.prev_t = Some(t);
        true
    }

    /// The next line through [`SampleSource::read_block`]'s paths (the plain-decimal fast
    /// path, then the full parser that reports problems): its sample, nothing (a blank or bad
    /// line), or the end. For [`SampleSource::skim_block`], which takes few lines this way.
    fn next_sample(&mut self, vals: &mut [f64; 10]) -> Result<Next, ReadError> {
        // Fast path: a complete line of plain decimals (nearly every line of a day).
        if let Some(len) = plain_line(&self.buf[self.pos..self.end], self.n_cols, vals) {
            let line_no = self.line;
            self.line += 1;
            self.pos += len;
            return Ok(self.accept(vals, line_no).map_or(Next::Nothing, Next::Sample));
        }
        let Some((s, e)) = self.next_line()? else {
            self.finished = true;
            std::mem::take(&mut self.issues).into_result(&self.meta.source)?;
            return Ok(Next::End);
        };
        let line_no = self.line;
        self.line += 1;
        if s == e || self.buf[s..e].iter().all(u8::is_ascii_whitespace) {
            return Ok(Next::Nothing);
        }
        Ok(self.parse_line(s, e, line_no).map_or(Next::Nothing, Next::Sample))
    }

    fn push_issue(&mut self, line: u64, field: Option<usize>, reason: String) {
        self.issues.push(Issue {
            at: Location {
                file: self.meta.source.clone(),
                line: Some(line),
                field: field.map(|f| CANONICAL_COLUMNS[f].to_string()),
                byte_offset: None,
            },
            reason,
        });
    }
}

/// What the next line of the file gave.
enum Next {
    Sample(Sample),
    /// A blank line, or one with problems (recorded in the issue list).
    Nothing,
    End,
}

#[inline]
fn trim_ascii(b: &[u8]) -> &[u8] {
    let mut s = 0;
    let mut e = b.len();
    while s < e && b[s].is_ascii_whitespace() {
        s += 1;
    }
    while e > s && b[e - 1].is_ascii_whitespace() {
        e -= 1;
    }
    &b[s..e]
}

impl<R: Read> SampleSource for CanonicalCsvReader<R> {
    fn meta(&self) -> &RecordingMeta {
        &self.meta
    }

    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        if self.finished {
            return Ok(0);
        }
        let mut n = 0;
        let mut vals = [0.0f64; 10];
        // The same steps as `next_sample`, written out: returning the sample through `Next`
        // cost 2.8 % more instructions for the whole analysis (cachegrind, bench slice).
        while n < max {
            // Fast path: a complete line of plain decimals (nearly every line of a day).
            if let Some(len) = plain_line(&self.buf[self.pos..self.end], self.n_cols, &mut vals) {
                let line_no = self.line;
                self.line += 1;
                self.pos += len;
                if let Some(sample) = self.accept(&vals, line_no) {
                    out.push(sample);
                    n += 1;
                }
                continue;
            }
            let Some((s, e)) = self.next_line()? else {
                self.finished = true;
                std::mem::take(&mut self.issues).into_result(&self.meta.source)?;
                break;
            };
            let line_no = self.line;
            self.line += 1;
            if s == e || self.buf[s..e].iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            if let Some(sample) = self.parse_line(s, e, line_no) {
                out.push(sample);
                n += 1;
            }
        }
        Ok(n)
    }

    /// The upload check's read: runs of lines that [`plain_lines_check`] vouches for only have
    /// their timestamps converted (the rest is checked on bit masks); every other line takes
    /// [`read_block`](SampleSource::read_block)'s paths, so the same lines are refused with the
    /// same messages.
    fn skim_block(&mut self, _scratch: &mut Vec<Sample>, max: usize) -> Result<Skimmed, ReadError> {
        let mut skimmed = Skimmed::default();
        if self.finished {
            return Ok(skimmed);
        }
        let mut vals = [0.0f64; 10];
        while skimmed.samples < max {
            let run = plain_lines_check(
                &self.buf[self.pos..self.end],
                self.n_cols,
                self.prev_t,
                max - skimmed.samples,
            );
            if run.lines > 0 {
                self.pos += run.bytes;
                self.line += run.lines as u64;
                self.prev_t = Some(run.last_t);
                skimmed.add_run(run.lines, run.first_t, run.last_t);
                continue;
            }
            match self.next_sample(&mut vals)? {
                Next::Sample(sample) => skimmed.add(sample.t_s),
                Next::Nothing => {}
                Next::End => break,
            }
        }
        Ok(skimmed)
    }

    fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    fn progress(&self) -> Option<f64> {
        self.total_bytes.map(|t| {
            if t == 0 {
                1.0
            } else {
                (self.bytes_read as f64 / t as f64).min(1.0)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::read_all;

    fn read(text: &str) -> Result<Vec<Sample>, ReadError> {
        let mut r = CanonicalCsvReader::new(text.as_bytes(), "test.csv")?;
        read_all(&mut r)
    }

    const HEADER10: &str = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut\n";

    #[test]
    fn a_start_time_that_is_no_date_is_kept_and_said() {
        for good in [
            "2020-12-10T14:09:03.815+01:00",
            "2024-03-01T10:00:00Z",
            "2024-03-01T10:00:00",
            "2024-03-01",
        ] {
            let text = format!("# start_time: {good}\n{HEADER10}0,0,0,1,1,2,3,10,20,30\n");
            let r = CanonicalCsvReader::new(text.as_bytes(), "a.csv").unwrap();
            assert!(r.warnings().is_empty(), "{good}: {:?}", r.warnings());
        }
        let text = format!("# device_id: X\n# start_time: last tuesday\n{HEADER10}0,0,0,1,1,2,3,10,20,30\n");
        let mut r = CanonicalCsvReader::new(text.as_bytes(), "a.csv").unwrap();
        assert_eq!(r.meta().start_time.as_deref(), Some("last tuesday"));
        let w = &r.warnings()[0];
        assert_eq!(w.kind, "unreadable_start_time");
        assert!(
            w.message.contains("a.csv: line 2: start_time \"last tuesday\""),
            "{}",
            w.message
        );
        assert_eq!(read_all(&mut r).unwrap().len(), 1);
    }

    #[test]
    fn reads_ten_and_seven_columns_with_comments_and_crlf() {
        let text = format!(
            "# start_time: 2020-12-10T14:09:03.815+01:00\n# device_id: MM123\n{HEADER10}0,0,0,1,1,2,3,10,20,30\r\n0.01,0.1,0,1,1,2,3,10,20,30\n"
        );
        let mut r = CanonicalCsvReader::new(text.as_bytes(), "a.csv").unwrap();
        assert_eq!(r.meta().device_id.as_deref(), Some("MM123"));
        assert_eq!(r.meta().start_time.as_deref(), Some("2020-12-10T14:09:03.815+01:00"));
        assert!(r.meta().has_magnetometer);
        let s = read_all(&mut r).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[1].acc_g, [0.1, 0.0, 1.0]);
        assert_eq!(s[1].mag_ut, Some([10.0, 20.0, 30.0]));
        let s7 =
            read("t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n0,0,0,1,0,0,0\n1,0,0,1,0,0,0").unwrap();
        assert_eq!(s7.len(), 2);
        assert_eq!(s7[0].mag_ut, None);
    }

    /// A file that stops inside its last line is read, with a warning naming the line (a cut
    /// can leave a valid number: -16.385 read as -16.3); a file whose lines all end has none.
    #[test]
    fn a_last_line_without_line_end_is_warned_about() {
        let h = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n";
        for (text, warned) in [
            (format!("{h}0,0,0,1,0,0,0\n1,0,0,1,0,0,-16.3"), true),
            (format!("{h}0,0,0,1,0,0,0\n1,0,0,1,0,0,-16.385\n"), false),
            (format!("{h}0,0,0,1,0,0,0\r\n1,0,0,1,0,0,-16.385\r\n"), false),
        ] {
            let mut r = CanonicalCsvReader::new(text.as_bytes(), "cut.csv").unwrap();
            assert_eq!(read_all(&mut r).unwrap().len(), 2);
            let w: Vec<_> = r.warnings().iter().filter(|w| w.kind == "no_final_line_end").collect();
            assert_eq!(w.len(), warned as usize, "{text:?}");
            if warned {
                assert!(w[0].message.contains("last line (3)"), "{}", w[0].message);
            }
        }
    }

    /// detection skipped a byte-order mark and quotes around the column names
    /// and chose this reader, which then refused the header ("unknown column '\u{feff}t_s'").
    #[test]
    fn a_byte_order_mark_and_quoted_names_are_a_header_like_any_other() {
        let plain = read(&format!("{HEADER10}0,0,0,1,0,0,0,1,1,1\n")).unwrap();
        let bom = read(&format!("\u{feff}{HEADER10}0,0,0,1,0,0,0,1,1,1\n")).unwrap();
        let quoted_header: String = HEADER10
            .trim_end()
            .split(',')
            .map(|c| format!("\"{c}\""))
            .collect::<Vec<_>>()
            .join(",");
        let quoted = read(&format!("{quoted_header}\r\n0,0,0,1,0,0,0,1,1,1\n")).unwrap();
        assert_eq!(bom, plain);
        assert_eq!(quoted, plain);
        // A half-quoted name is still wrong.
        let e = read("\"t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n").unwrap_err();
        assert!(e.to_string().contains("unknown column '\"t_s'"), "{e}");
    }

    /// a line with too many fields was reported as having one more than
    /// expected, whatever it had.
    #[test]
    fn a_long_line_is_reported_with_its_real_field_count() {
        let h7 = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n";
        for (extra, want) in [(1, 8), (2, 9), (5, 12)] {
            let line = format!("0{}", ",0".repeat(6 + extra));
            let e = read(&format!("{h7}0,0,0,1,0,0,0\n{line}\n")).unwrap_err().to_string();
            assert!(e.contains(&format!("{want} fields, expected 7")), "{e}");
        }
    }

    #[test]
    fn header_problems_name_the_column() {
        let e = read("t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyro_z\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown column 'gyro_z'"), "{e}");
        assert!(
            e.contains("missing column 'gyr_z_dps'") || e.contains("gyr_z_dps"),
            "{e}"
        );
        let e = read("").unwrap_err().to_string();
        assert!(e.contains("empty file"), "{e}");
    }

    #[test]
    fn bad_lines_are_all_listed_with_line_and_field() {
        let text = format!(
            "{HEADER10}0,0,0,1,0,0,0,1,1,1\n0.01,abc,0,1,0,0,0,1,1,1\n0.02,0,0,inf,0,0,0,1,1,1\n0.02,0,0,1,0,0,0,1,1,1\n0.01,0,0,1,0,0,0,1,1,1\n0.05,0,0,1,0,0\n"
        );
        let err = read(&text).unwrap_err();
        let ReadError::Invalid { issues, total, .. } = &err else {
            panic!("{err}")
        };
        assert_eq!(*total, 4, "{err}");
        assert_eq!(issues[0].at.line, Some(3));
        assert_eq!(issues[0].at.field.as_deref(), Some("acc_x_g"));
        assert!(issues[0].reason.contains("not a number: 'abc'"));
        assert_eq!(issues[1].at.field.as_deref(), Some("acc_z_g"));
        assert!(issues[1].reason.contains("not finite"));
        // Line 5 (t=0.02) follows t=0.0 since line 4 was rejected: fine. Line 6 goes backwards.
        assert!(issues[2].reason.contains("goes backwards"), "{err}");
        assert!(issues[3].reason.contains("6 fields, expected 10"), "{err}");
        assert_eq!(issues[3].at.line, Some(7));
    }

    #[test]
    fn repeated_timestamp_is_an_error() {
        let text = format!("{HEADER10}0,0,0,1,0,0,0,1,1,1\n0,0,0,1,0,0,0,1,1,1\n");
        let e = read(&text).unwrap_err().to_string();
        assert!(e.contains("repeats"), "{e}");
    }

    #[test]
    fn small_blocks_give_the_same_samples() {
        let mut text = HEADER10.to_string();
        for i in 0..5000 {
            text.push_str(&format!("{},{},0,1,0.5,0,0,1,2,3\n", i as f64 * 0.01, i % 7));
        }
        let mut r = CanonicalCsvReader::new(text.as_bytes(), "b.csv").unwrap();
        let mut out = Vec::new();
        while r.read_block(&mut out, 3).unwrap() > 0 {}
        assert_eq!(out.len(), 5000);
        assert_eq!(out[4999].acc_g[0], (4999 % 7) as f64);
    }

    /// Counts, span and error of a whole read by `skim_block` in blocks of `max`.
    fn skim(text: &str, max: usize) -> Result<(usize, Option<(f64, f64)>), ReadError> {
        let mut r = CanonicalCsvReader::new(text.as_bytes(), "test.csv")?;
        let (mut n, mut span) = (0, None::<(f64, f64)>);
        loop {
            let k = r.skim_block(&mut Vec::new(), max)?;
            if k.samples == 0 {
                return Ok((n, span));
            }
            n += k.samples;
            let (first, last) = k.span_s.unwrap();
            span = Some((span.map_or(first, |s| s.0), last));
        }
    }

    #[test]
    fn skimming_finds_what_reading_finds() {
        // Over 1 MiB, so lines cross the reader's block boundaries; odd lines of every kind
        // the fast check leaves to the full path, each with a time (`T`) between those of the
        // lines around it, so that the odd lines with good values are fine.
        let odd = [
            "",
            "T,abc,0,1,0,0,0,1,1,1",
            "T,0,0,inf,0,0,0,1,1,1",
            "T,0,0,1,0,0",
            "T,0,0,1,0,0,0,1,1,1\r",
            "T,-123456789.12345,0,1,0,0,0,1,1,1",
            "T,1e-3,0,1,0,0,0,1,1,1",
            "T,0,0,1,0,0,0,123456789.1234,123456789.1234,123456789.1234456789.1",
            "T,0,0,1,0,0,0,123456789.1234,123456789.1234,-123456789.12345",
            "   ",
        ];
        let line = |i: usize| {
            format!(
                "{:.3},{},-0.0195,0.0468,2.317,-0.488,-0.061,-36.20,-24.70,-18.90",
                i as f64 * 0.01,
                i % 7
            )
        };
        let mut clean = HEADER10.to_string();
        for i in 0..20_000 {
            clean.push_str(&line(i));
            clean.push_str(if i % 3 == 0 { "\r\n" } else { "\n" });
        }
        let mut texts = vec![clean.clone()];
        for (k, bad) in odd.iter().enumerate() {
            let mut t = HEADER10.to_string();
            for i in 0..20_000 {
                if i == 1000 + 1700 * k || i == 14_950 + k {
                    t.push_str(&bad.replace('T', &format!("{:.3}", i as f64 * 0.01 - 0.005)));
                    t.push('\n');
                }
                t.push_str(&line(i));
                t.push('\n');
            }
            texts.push(t);
        }
        // A time that goes backwards, and one that repeats, far from the start.
        texts.push(clean.replacen("150.000,", "149.000,", 1));
        texts.push(clean.replacen("150.000,", "149.990,", 1));
        for text in &texts {
            let want = read(text).map(|s| (s.len(), s.first().map(|f| (f.t_s, s[s.len() - 1].t_s))));
            for max in [7, 4096] {
                let got = skim(text, max);
                match (&want, &got) {
                    (Ok(w), Ok(g)) => assert_eq!(w, g),
                    (Err(w), Err(g)) => assert_eq!(w.to_string(), g.to_string()),
                    _ => panic!("read {want:?}, skim {got:?}"),
                }
            }
        }
        assert_eq!(skim(&texts[0], 4096).unwrap(), (20_000, Some((0.0, 199.99))));
        let accepted: Vec<bool> = texts.iter().map(|t| read(t).is_ok()).collect();
        assert_eq!(
            accepted,
            [
                true, true, false, false, false, true, true, true, false, true, true, false, false
            ]
        );
    }
}
