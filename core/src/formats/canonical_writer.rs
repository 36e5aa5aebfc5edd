//! Writing the product's canonical CSV (what `rotometer convert` produces), and the `#` header
//! comments that carry a recording's metadata through it.
//!
//! Layout: `# key: value` comment lines, then the header
//! `t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps[,mag_x_ut,mag_y_ut,mag_z_ut]`, then
//! one row per sample. The comment keys are [`META_KEYS`]: `start_time` (absolute time of
//! `t_s = 0`), `device_id`, `session_id`, `source`, `source_format`, `nominal_rate_hz`,
//! `accel_range_g`, `gyro_range_dps`, `has_gyroscope`; annotations follow as
//! `annotation.<name>: <value>`. Readers that do not know a key ignore it.
//!
//! Numbers: `t_s` with 6 decimals (1 µs); sensor values in Rust's shortest round-trip form, so
//! the quantised CWA values (k/4096 g, k·2000/32768 °/s) survive exactly.

use crate::recording::{Format, RecordingMeta};
use crate::sample::Sample;
use std::collections::BTreeMap;
use std::io::{self, BufWriter, Write};

/// Columns without magnetometer.
pub const CANONICAL_COLUMNS: [&str; 7] = [
    "t_s",
    "acc_x_g",
    "acc_y_g",
    "acc_z_g",
    "gyr_x_dps",
    "gyr_y_dps",
    "gyr_z_dps",
];
/// The three magnetometer columns that follow when present.
pub const CANONICAL_MAG_COLUMNS: [&str; 3] = ["mag_x_ut", "mag_y_ut", "mag_z_ut"];

/// Metadata keys written as header comments, in order.
pub const META_KEYS: [&str; 9] = [
    "source",
    "source_format",
    "start_time",
    "device_id",
    "session_id",
    "nominal_rate_hz",
    "accel_range_g",
    "gyro_range_dps",
    "has_gyroscope",
];

fn format_name(f: Format) -> &'static str {
    match f {
        Format::CanonicalCsv => "canonical_csv",
        Format::MappedCsv => "mapped_csv",
        Format::Cwa => "cwa",
    }
}

/// The header comment lines (without trailing newline) for `meta`.
pub fn header_comments(meta: &RecordingMeta) -> Vec<String> {
    let clean = |s: &str| s.replace(['\n', '\r'], " ");
    let mut v = vec!["# rotometer canonical CSV".to_string()];
    let mut kv = |k: &str, val: Option<String>| {
        if let Some(val) = val {
            v.push(format!("# {k}: {}", clean(&val)));
        }
    };
    kv("source", Some(meta.source.clone()));
    kv("source_format", meta.format.map(|f| format_name(f).to_string()));
    kv("start_time", meta.start_time.clone());
    kv("device_id", meta.device_id.clone());
    kv("session_id", meta.session_id.clone());
    kv("nominal_rate_hz", meta.nominal_rate_hz.map(|r| r.to_string()));
    kv("accel_range_g", meta.accel_range_g.map(|r| r.to_string()));
    kv("gyro_range_dps", meta.gyro_range_dps.map(|r| r.to_string()));
    kv("has_gyroscope", Some(meta.has_gyroscope.to_string()));
    for (k, val) in &meta.annotations {
        v.push(format!("# annotation.{}: {}", clean(k), clean(val)));
    }
    v
}

/// Parses leading `# key: value` comment lines (as written by [`header_comments`]) from the
/// start of a file. Stops at the first line that is not a comment.
pub fn parse_header_comments(head: &[u8]) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for line in head.split(|&b| b == b'\n') {
        let line = String::from_utf8_lossy(line);
        let line = super::detect::strip_bom(line.trim_end_matches('\r'));
        let Some(rest) = line.strip_prefix('#') else { break };
        if let Some((k, v)) = rest.split_once(':') {
            let k = k.trim();
            if !k.is_empty() {
                out.insert(k.to_string(), v.trim().to_string());
            }
        }
    }
    out
}

/// Applies parsed header comments to metadata (fields the file did not carry otherwise).
pub fn apply_header_comments(meta: &mut RecordingMeta, c: &BTreeMap<String, String>) {
    let num = |k: &str| c.get(k).and_then(|v| v.parse::<f64>().ok());
    if meta.start_time.is_none() {
        meta.start_time = c.get("start_time").cloned();
    }
    if meta.device_id.is_none() {
        meta.device_id = c.get("device_id").cloned();
    }
    if meta.session_id.is_none() {
        meta.session_id = c.get("session_id").cloned();
    }
    meta.nominal_rate_hz = meta.nominal_rate_hz.or(num("nominal_rate_hz"));
    meta.accel_range_g = meta.accel_range_g.or(num("accel_range_g"));
    meta.gyro_range_dps = meta.gyro_range_dps.or(num("gyro_range_dps"));
    if c.get("has_gyroscope").map(String::as_str) == Some("false") {
        meta.has_gyroscope = false;
    }
    for (k, v) in c {
        if let Some(name) = k.strip_prefix("annotation.") {
            meta.annotations.insert(name.to_string(), v.clone());
        } else if k == "source" || k == "source_format" {
            meta.annotations.insert(format!("converted_from.{k}"), v.clone());
        }
    }
}

/// Streams samples out as canonical CSV.
#[derive(Debug)]
pub struct CanonicalCsvWriter<W: Write> {
    out: BufWriter<W>,
    with_mag: bool,
    rows: u64,
}

impl<W: Write> CanonicalCsvWriter<W> {
    /// Writes the comments and the header. `with_mag` adds the magnetometer columns (samples
    /// without a magnetometer reading then leave them empty).
    pub fn new(out: W, meta: &RecordingMeta, with_mag: bool) -> io::Result<Self> {
        let mut out = BufWriter::with_capacity(1 << 20, out);
        for line in header_comments(meta) {
            writeln!(out, "{line}")?;
        }
        let mut cols: Vec<&str> = CANONICAL_COLUMNS.to_vec();
        if with_mag {
            cols.extend(CANONICAL_MAG_COLUMNS);
        }
        writeln!(out, "{}", cols.join(","))?;
        Ok(CanonicalCsvWriter { out, with_mag, rows: 0 })
    }

    pub fn write(&mut self, samples: &[Sample]) -> io::Result<()> {
        for s in samples {
            let [ax, ay, az] = s.acc_g;
            let [gx, gy, gz] = s.gyr_dps;
            write!(self.out, "{:.6},{ax},{ay},{az},{gx},{gy},{gz}", s.t_s)?;
            if self.with_mag {
                match s.mag_ut {
                    Some([mx, my, mz]) => write!(self.out, ",{mx},{my},{mz}")?,
                    None => write!(self.out, ",,,")?,
                }
            }
            self.out.write_all(b"\n")?;
        }
        self.rows += samples.len() as u64;
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flushes and returns the output.
    pub fn finish(self) -> io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_round_trip() {
        let mut meta = RecordingMeta {
            source: "a.cwa".into(),
            format: Some(Format::Cwa),
            start_time: Some("2020-12-10T14:09:03.810000".into()),
            device_id: Some("42".into()),
            nominal_rate_hz: Some(100.0),
            has_gyroscope: true,
            ..RecordingMeta::default()
        };
        meta.annotations.insert("Subject Code".into(), "P01".into());
        let text = header_comments(&meta).join("\n") + "\nt_s,acc_x_g\n";
        let c = parse_header_comments(text.as_bytes());
        assert_eq!(c.get("start_time").unwrap(), "2020-12-10T14:09:03.810000");
        let mut back = RecordingMeta::default();
        apply_header_comments(&mut back, &c);
        assert_eq!(back.device_id.as_deref(), Some("42"));
        assert_eq!(back.nominal_rate_hz, Some(100.0));
        assert_eq!(back.annotations.get("Subject Code").unwrap(), "P01");
    }

    #[test]
    fn values_survive_exactly() {
        let meta = RecordingMeta::default();
        let mut w = CanonicalCsvWriter::new(Vec::new(), &meta, false).unwrap();
        let s = Sample {
            t_s: 0.01,
            acc_g: [4047.0 / 4096.0, -1.0 / 4096.0, 0.0],
            gyr_dps: [-38.0 * 2000.0 / 32768.0, 0.0, 1.0],
            mag_ut: None,
        };
        w.write(&[s]).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let row = text.lines().last().unwrap();
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[1], s.acc_g[0]);
        assert_eq!(v[4], s.gyr_dps[0]);
        assert_eq!(v[0], 0.01);
    }
}
