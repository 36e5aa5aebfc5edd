//! The column mapping of a foreign CSV: which column is time and in what form, which columns
//! are the sensor axes and in what units, and how the file is laid out. Written as JSON (see
//! `docs/formats.md` for the reference and examples).

use super::units::{AccUnit, GyrUnit, MagUnit};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A column, by header name or by 0-based position.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ColumnRef {
    Index(usize),
    Name(String),
}

impl std::fmt::Display for ColumnRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ColumnRef::Index(i) => write!(f, "#{i}"),
            ColumnRef::Name(n) => write!(f, "'{n}'"),
        }
    }
}

/// How the time column is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeForm {
    /// Seconds from any origin (the first row becomes t = 0).
    Seconds,
    /// Milliseconds from any origin.
    Milliseconds,
    /// An integer sample counter; needs `rate_hz`. Without a `column`, the row number is used.
    SampleIndex,
    /// ISO-8601 date-time, with or without UTC offset (`2024-05-01T10:00:00.125+02:00`,
    /// `2024-05-01 10:00:00.125`). Sets the recording's absolute start time.
    Iso8601,
    /// Unix time in seconds (UTC). Sets the absolute start time.
    UnixS,
    /// Unix time in milliseconds (UTC). Sets the absolute start time.
    UnixMs,
}

/// The time column.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// The column; may be omitted only for `sample_index` (row number × 1/rate).
    #[serde(default)]
    pub column: Option<ColumnRef>,
    pub form: TimeForm,
    /// Sampling rate in Hz, required for `sample_index`.
    #[serde(default)]
    pub rate_hz: Option<f64>,
}

/// Three axis columns and their unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channels<U> {
    /// x, y, z columns.
    pub columns: [ColumnRef; 3],
    pub unit: U,
}

fn default_delimiter() -> String {
    ",".into()
}

fn default_true() -> bool {
    true
}

/// A complete mapping. Only `time` and `acc` are required.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mapping {
    /// One character, or `"tab"` / `"\t"` (default `","`).
    #[serde(default = "default_delimiter")]
    pub delimiter: String,
    /// Lines to skip before the header row (or before the data, without a header) (default 0).
    #[serde(default)]
    pub skip_lines: usize,
    /// Whether a header row names the columns (default true). Without one, columns are given
    /// by index.
    #[serde(default = "default_true")]
    pub header: bool,
    /// The line after the header holds each column's unit (Shimmer Consensys exports). The
    /// reader then checks every mapped column's declared unit against it (default false).
    #[serde(default)]
    pub units_row: bool,
    /// Lines starting with this character are ignored (default none).
    #[serde(default)]
    pub comment: Option<String>,
    pub time: TimeSpec,
    pub acc: Channels<AccUnit>,
    /// Without gyroscope columns, samples carry zeros there and the recording says it has no
    /// gyroscope.
    #[serde(default)]
    pub gyr: Option<Channels<GyrUnit>>,
    #[serde(default)]
    pub mag: Option<Channels<MagUnit>>,
}

/// Why a mapping could not be used.
#[derive(Debug, thiserror::Error)]
pub enum MappingError {
    /// The I/O error's text is in the message, not also in `source()` (see `ReadError::Io`).
    #[error("{file}: cannot read the mapping: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("{file}: invalid mapping: {reason}")]
    Invalid { file: String, reason: String },
}

impl Mapping {
    /// Parses a mapping from JSON text; `name` labels errors.
    pub fn from_json(text: &str, name: &str) -> Result<Self, MappingError> {
        let m: Mapping = serde_json::from_str(text).map_err(|e| MappingError::Invalid {
            file: name.to_string(),
            reason: e.to_string(),
        })?;
        m.validate().map_err(|reason| MappingError::Invalid {
            file: name.to_string(),
            reason,
        })?;
        Ok(m)
    }

    /// Reads and parses a mapping file.
    pub fn from_path(path: &Path) -> Result<Self, MappingError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| MappingError::Io {
            file: name.clone(),
            error,
        })?;
        Self::from_json(&text, &name)
    }

    /// The delimiter as one byte.
    pub fn delimiter_byte(&self) -> Result<u8, String> {
        match self.delimiter.as_str() {
            "tab" | "\t" | "\\t" => Ok(b'\t'),
            d if d.len() == 1 => Ok(d.as_bytes()[0]),
            d => Err(format!("delimiter must be one ASCII character or \"tab\", got {d:?}")),
        }
    }

    /// Checks what serde cannot: rates, delimiter, columns by name without a header.
    pub fn validate(&self) -> Result<(), String> {
        self.delimiter_byte()?;
        if let Some(c) = self.comment.as_ref().filter(|c| c.len() != 1) {
            return Err(format!("comment must be one ASCII character, got {c:?}"));
        }
        match (self.time.form, self.time.rate_hz) {
            (TimeForm::SampleIndex, None) => {
                return Err("time.form \"sample_index\" needs time.rate_hz (samples per second)".into());
            }
            (_, Some(r)) if !(r.is_finite() && (1.0..=crate::checks::MAX_SAMPLE_RATE_HZ).contains(&r)) => {
                return Err(format!(
                    "time.rate_hz must be between 1 and {} Hz (a logger's sample rate), got {r}",
                    crate::checks::MAX_SAMPLE_RATE_HZ
                ));
            }
            _ => {}
        }
        if self.time.column.is_none() && self.time.form != TimeForm::SampleIndex {
            return Err("time.column is required unless time.form is \"sample_index\"".into());
        }
        // One column read as two channels (x copied into y and z, or time read as acc)
        // would be analysed without a word: the counts changed, nothing said why.
        let columns = self.columns();
        for (i, (role, c)) in columns.iter().enumerate() {
            if let Some((first, _)) = columns[..i].iter().find(|(_, d)| d == c) {
                return Err(format!("column {c} is mapped twice: as {first} and as {role}"));
            }
        }
        if !self.header {
            if self.units_row {
                return Err("units_row needs a header row (header: true)".into());
            }
            let by_name = self
                .columns()
                .into_iter()
                .find(|(_, c)| matches!(c, ColumnRef::Name(_)));
            if let Some((role, c)) = by_name {
                return Err(format!(
                    "{role} column {c} is given by name but header is false: give columns by 0-based index"
                ));
            }
        }
        Ok(())
    }

    /// Every mapped column with its role (for errors and header resolution).
    pub fn columns(&self) -> Vec<(String, &ColumnRef)> {
        let mut v = Vec::new();
        if let Some(c) = &self.time.column {
            v.push(("time".to_string(), c));
        }
        let axes = ["x", "y", "z"];
        for (i, c) in self.acc.columns.iter().enumerate() {
            v.push((format!("acc_{}", axes[i]), c));
        }
        if let Some(g) = &self.gyr {
            for (i, c) in g.columns.iter().enumerate() {
                v.push((format!("gyr_{}", axes[i]), c));
            }
        }
        if let Some(m) = &self.mag {
            for (i, c) in m.columns.iter().enumerate() {
                v.push((format!("mag_{}", axes[i]), c));
            }
        }
        v
    }

    /// The mapping of the product's canonical CSV (`t_s,acc_x_g,…,gyr_z_dps[,mag_x_ut,…]`,
    /// `#` comment lines allowed).
    pub fn canonical(with_mag: bool) -> Self {
        let n = |s: &str| ColumnRef::Name(s.to_string());
        Mapping {
            delimiter: ",".into(),
            skip_lines: 0,
            header: true,
            units_row: false,
            comment: Some("#".into()),
            time: TimeSpec {
                column: Some(n("t_s")),
                form: TimeForm::Seconds,
                rate_hz: None,
            },
            acc: Channels {
                columns: [n("acc_x_g"), n("acc_y_g"), n("acc_z_g")],
                unit: AccUnit::G,
            },
            gyr: Some(Channels {
                columns: [n("gyr_x_dps"), n("gyr_y_dps"), n("gyr_z_dps")],
                unit: GyrUnit::DegPerSecond,
            }),
            mag: with_mag.then(|| Channels {
                columns: [n("mag_x_ut"), n("mag_y_ut"), n("mag_z_ut")],
                unit: MagUnit::MicroTesla,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimal_mapping_parses_with_defaults() {
        let m = Mapping::from_json(
            r#"{"time": {"column": "samples", "form": "sample_index", "rate_hz": 100},
                "acc": {"columns": ["acc_x", "acc_y", "acc_z"], "unit": "g"}}"#,
            "m.json",
        )
        .unwrap();
        assert_eq!(m.delimiter_byte().unwrap(), b',');
        assert!(m.header);
        assert!(m.gyr.is_none());
    }

    #[test]
    fn mistakes_are_named() {
        let e = Mapping::from_json(
            r#"{"time": {"column": "n", "form": "sample_index"},
                "acc": {"columns": [1, 2, 3], "unit": "g"}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("rate_hz"), "{e}");
        let e = Mapping::from_json(
            r#"{"time": {"column": 0, "form": "seconds"},
                "acc": {"columns": [1, 2, 3], "unit": "furlongs"}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("furlongs") && e.contains("m.json"), "{e}");
        let e = Mapping::from_json(
            r#"{"header": false, "time": {"column": 0, "form": "seconds"},
                "acc": {"columns": ["ax", 2, 3], "unit": "g"}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("by name"), "{e}");
        let e = Mapping::from_json(
            r#"{"tme": {}, "time": {"column": 0, "form": "seconds"},
                "acc": {"columns": [1, 2, 3], "unit": "g"}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("tme"), "{e}");
        let e = Mapping::from_json(
            r#"{"time": {"column": "t", "form": "seconds"},
                "acc": {"columns": ["ax", "ax", "az"], "unit": "g"}}"#,
            "m.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("column 'ax' is mapped twice: as acc_x and as acc_y"), "{e}");
        for rate in ["1e-300", "0.5", "1e300"] {
            let e = Mapping::from_json(
                &format!(
                    r#"{{"time": {{"column": "n", "form": "sample_index", "rate_hz": {rate}}},
                        "acc": {{"columns": [1, 2, 3], "unit": "g"}}}}"#
                ),
                "m.json",
            )
            .unwrap_err()
            .to_string();
            assert!(e.contains("between 1 and 10000 Hz"), "{rate}: {e}");
        }
    }
}
