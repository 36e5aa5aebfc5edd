//! Helpers shared by the formats tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// `../shared/data/<rel>` relative to the workspace root.
pub fn shared_data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data")
        .join(rel)
}

/// Epoch seconds (as if UTC) of a civil ISO-8601 / `YYYY-MM-DD HH:MM:SS.fff` text.
pub fn civil_epoch_s(text: &str) -> f64 {
    let dt: jiff::civil::DateTime = text.trim().parse().unwrap_or_else(|e| panic!("{text:?}: {e}"));
    let ts = jiff::tz::Offset::UTC.to_timestamp(dt).unwrap();
    ts.as_nanosecond() as f64 / 1e9
}

/// One row of `cwa-convert -f:csv -v:float -t:timestamp` output.
#[derive(Debug, Clone)]
pub struct ConvRow {
    pub t_epoch_s: f64,
    pub values: Vec<f64>,
}

/// Reads a converter CSV (no header; time, ax, ay, az[, gx, gy, gz]).
pub fn read_converter_csv(path: &std::path::Path) -> Vec<ConvRow> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split(',');
            let t = civil_epoch_s(it.next().unwrap());
            ConvRow {
                t_epoch_s: t,
                values: it.map(|v| v.trim().parse().unwrap()).collect(),
            }
        })
        .collect()
}
