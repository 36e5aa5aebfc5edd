//! What `rotometer info` reports about a recording: metadata plus figures that need a full pass
//! (sample count, duration, measured rate, gaps) and every reader warning.

use crate::error::{ReadError, Warning};
use crate::recording::RecordingMeta;
use crate::source::SampleSource;
use serde::Serialize;

/// An interval between consecutive samples longer than this many nominal periods counts as a
/// gap (default 2.0: one lost sample at 100 Hz is a gap of 20 ms).
pub const GAP_PERIODS: f64 = 2.0;
/// Samples per block while scanning (default 65 536).
pub const SCAN_BLOCK: usize = 65_536;

/// Gaps found in the sample times.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct GapSummary {
    pub count: u64,
    /// Time not covered by samples beyond one nominal period per gap, s.
    pub total_s: f64,
    pub longest_s: f64,
    /// Where the longest gap starts, s from the first sample.
    pub longest_at_s: Option<f64>,
}

/// The full summary of a recording.
#[derive(Debug, Clone, Serialize)]
pub struct RecordingSummary {
    pub meta: RecordingMeta,
    pub samples: u64,
    /// Last minus first sample time, s.
    pub duration_s: f64,
    /// (samples − 1) / duration, Hz.
    pub measured_rate_hz: Option<f64>,
    /// The period used for gap detection, s (nominal, else the median of the first intervals).
    pub period_s: Option<f64>,
    pub gaps: GapSummary,
    pub warnings: Vec<Warning>,
}

impl RecordingSummary {
    /// Reads `src` to the end (block by block, constant memory).
    pub fn scan(src: &mut dyn SampleSource) -> Result<Self, ReadError> {
        let meta = src.meta().clone();
        let mut buf = Vec::with_capacity(SCAN_BLOCK);
        let mut samples = 0u64;
        let mut first: Option<f64> = None;
        let mut last: Option<f64> = None;
        let mut period = meta.nominal_rate_hz.filter(|r| *r > 0.0).map(|r| 1.0 / r);
        let mut early_dts: Vec<f64> = Vec::new();
        let mut pending_dts: Vec<(f64, f64)> = Vec::new();
        let mut gaps = GapSummary::default();
        let note_gap = |gaps: &mut GapSummary, at: f64, dt: f64, p: f64| {
            if dt > GAP_PERIODS * p {
                gaps.count += 1;
                gaps.total_s += dt - p;
                if dt > gaps.longest_s {
                    gaps.longest_s = dt;
                    gaps.longest_at_s = Some(at);
                }
            }
        };
        loop {
            buf.clear();
            let n = src.read_block(&mut buf, SCAN_BLOCK)?;
            if n == 0 {
                break;
            }
            for s in &buf {
                if let Some(prev) = last {
                    let dt = s.t_s - prev;
                    match period {
                        Some(p) => note_gap(&mut gaps, prev, dt, p),
                        None => {
                            early_dts.push(dt);
                            pending_dts.push((prev, dt));
                            if early_dts.len() == 1000 {
                                early_dts.sort_by(f64::total_cmp);
                                let p = early_dts[early_dts.len() / 2];
                                period = Some(p);
                                for (at, dt) in pending_dts.drain(..) {
                                    note_gap(&mut gaps, at, dt, p);
                                }
                            }
                        }
                    }
                }
                first.get_or_insert(s.t_s);
                last = Some(s.t_s);
                samples += 1;
            }
        }
        if period.is_none() && !early_dts.is_empty() {
            early_dts.sort_by(f64::total_cmp);
            let p = early_dts[early_dts.len() / 2];
            period = Some(p);
            for (at, dt) in pending_dts.drain(..) {
                note_gap(&mut gaps, at, dt, p);
            }
        }
        let duration_s = match (first, last) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        };
        Ok(RecordingSummary {
            meta,
            samples,
            duration_s,
            measured_rate_hz: (duration_s > 0.0).then(|| (samples - 1) as f64 / duration_s),
            period_s: period,
            gaps,
            warnings: src.warnings().to_vec(),
        })
    }

    /// Human-readable text, one `key: value` per line.
    pub fn to_text(&self) -> String {
        let m = &self.meta;
        let mut s = String::new();
        let mut line = |k: &str, v: String| s.push_str(&format!("{k:<18} {v}\n"));
        let opt = |v: &Option<String>| v.clone().unwrap_or_else(|| "unknown".into());
        line("file:", m.source.clone());
        line("format:", m.format.map_or("unknown".into(), |f| format!("{f:?}")));
        line("device id:", opt(&m.device_id));
        line("session id:", opt(&m.session_id));
        line("start time:", opt(&m.start_time));
        line(
            "rate:",
            format!(
                "{} nominal, {} measured",
                m.nominal_rate_hz.map_or("unknown".into(), |r| format!("{r} Hz")),
                self.measured_rate_hz.map_or("n/a".into(), |r| format!("{r:.3} Hz"))
            ),
        );
        line(
            "ranges:",
            format!(
                "accelerometer {}, gyroscope {}",
                m.accel_range_g.map_or("unknown".into(), |r| format!("±{r} g")),
                if m.has_gyroscope {
                    m.gyro_range_dps.map_or("unknown range".into(), |r| format!("±{r} °/s"))
                } else {
                    "none".into()
                }
            ),
        );
        line("magnetometer:", if m.has_magnetometer { "yes" } else { "no" }.into());
        line("samples:", self.samples.to_string());
        line("duration:", format!("{:.3} s", self.duration_s));
        line(
            "gaps:",
            if self.gaps.count == 0 {
                "none".into()
            } else {
                format!(
                    "{} ({:.3} s missing; longest {:.3} s at t = {:.3} s)",
                    self.gaps.count,
                    self.gaps.total_s,
                    self.gaps.longest_s,
                    self.gaps.longest_at_s.unwrap_or(0.0)
                )
            },
        );
        for (k, v) in &m.annotations {
            line(&format!("{k}:"), v.clone());
        }
        line("warnings:", self.warnings.len().to_string());
        for w in &self.warnings {
            s.push_str(&format!("  - [{}] {}\n", w.kind, w.message));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Sample;
    use crate::source::VecSource;

    #[test]
    fn gaps_and_rate() {
        let mut t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        t.extend((150..200).map(|i| i as f64 * 0.01));
        let samples: Vec<Sample> = t
            .iter()
            .map(|&t_s| Sample {
                t_s,
                ..Sample::default()
            })
            .collect();
        let meta = RecordingMeta {
            nominal_rate_hz: Some(100.0),
            ..RecordingMeta::default()
        };
        let s = RecordingSummary::scan(&mut VecSource::new(meta.clone(), samples.clone())).unwrap();
        assert_eq!(s.samples, 150);
        assert_eq!(s.gaps.count, 1);
        assert!((s.gaps.longest_s - 0.51).abs() < 1e-9);
        assert!((s.gaps.total_s - 0.50).abs() < 1e-9);
        assert_eq!(s.gaps.longest_at_s, Some(0.99));
        // Without a nominal rate the median interval is used.
        let s2 = RecordingSummary::scan(&mut VecSource::new(RecordingMeta::default(), samples)).unwrap();
        assert_eq!(s2.gaps, s.gaps);
        assert!(s2.to_text().contains("gaps:"));
    }
}
