//! The paper's Table 2: error rate (%) per level × method, for left, right and all turns, as the
//! mean and standard deviation over recordings — as a data structure (JSON) and as text.
//!
//! Per recording, a rate is eq. 5 over that recording's events (the "total" row pools left and
//! right events of the recording, as the paper's Total row does). The table's mean and SD are
//! over the recordings where the rate is defined (something was expected or counted); the SD
//! is the sample SD (n − 1), `null` for fewer than two recordings.

use super::RecordingValidation;
use serde::{Deserialize, Serialize};
use std::io::Write;

/// Mean and SD of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub mean_pct: Option<f64>,
    pub sd_pct: Option<f64>,
    /// Recordings the rate was defined for.
    pub n: usize,
}

impl Stat {
    pub fn of(values: &[f64]) -> Stat {
        let n = values.len();
        if n == 0 {
            return Stat {
                mean_pct: None,
                sd_pct: None,
                n,
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = (n > 1).then(|| (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
        Stat {
            mean_pct: Some(mean),
            sd_pct: sd,
            n,
        }
    }
}

/// One method at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodCell {
    pub method: String,
    pub left: Stat,
    pub right: Stat,
    pub total: Stat,
}

/// One level: a cell per method, in the table's method order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelColumn {
    pub level_deg: u32,
    pub methods: Vec<MethodCell>,
}

/// The whole table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub recordings: usize,
    pub methods: Vec<String>,
    pub levels: Vec<LevelColumn>,
}

impl Table {
    /// Aggregates recordings; `methods` fixes the column order (methods missing from a
    /// recording are skipped for that recording).
    pub fn build(recordings: &[RecordingValidation], methods: &[String], levels: &[u32]) -> Table {
        let mut cols = Vec::new();
        for &level in levels {
            let key = level.to_string();
            let mut cells = Vec::new();
            for m in methods {
                let mut l = Vec::new();
                let mut r = Vec::new();
                let mut t = Vec::new();
                for rec in recordings {
                    let Some(res) = rec.methods.iter().find(|x| &x.method == m) else {
                        continue;
                    };
                    let Some(lr) = res.classification.levels.get(&key) else {
                        continue;
                    };
                    l.extend(lr.left.error_rate_pct);
                    r.extend(lr.right.error_rate_pct);
                    t.extend(lr.total.error_rate_pct);
                }
                cells.push(MethodCell {
                    method: m.clone(),
                    left: Stat::of(&l),
                    right: Stat::of(&r),
                    total: Stat::of(&t),
                });
            }
            cols.push(LevelColumn {
                level_deg: level,
                methods: cells,
            });
        }
        Table {
            recordings: recordings.len(),
            methods: methods.to_vec(),
            levels: cols,
        }
    }

    /// The cell of one method and level.
    pub fn cell(&self, method: &str, level_deg: u32) -> Option<&MethodCell> {
        self.levels
            .iter()
            .find(|c| c.level_deg == level_deg)?
            .methods
            .iter()
            .find(|c| c.method == method)
    }

    /// The paper's layout: levels across, methods under each level; rows L / R / Total, the
    /// mean on one line and the SD in brackets below.
    pub fn write_text(&self, out: &mut impl Write) -> std::io::Result<()> {
        const LABEL: usize = 12;
        const CELL: usize = 8;
        writeln!(
            out,
            "Error rate (%) of counted turns, mean (SD) over {} recording(s)",
            self.recordings
        )?;
        let group = CELL * self.methods.len();
        write!(out, "{:LABEL$}", "")?;
        for c in &self.levels {
            write!(out, "|{:^group$}", format!("{}°", c.level_deg))?;
        }
        writeln!(out)?;
        write!(out, "{:LABEL$}", "")?;
        for _ in &self.levels {
            write!(out, "|")?;
            for m in &self.methods {
                write!(out, "{:>CELL$}", m.to_uppercase())?;
            }
        }
        writeln!(out)?;
        type Pick = fn(&MethodCell) -> Stat;
        let rows: [(&str, Pick); 3] = [
            ("L turns", |c| c.left),
            ("R turns", |c| c.right),
            ("Total turns", |c| c.total),
        ];
        for (label, pick) in rows {
            write!(out, "{label:LABEL$}")?;
            for c in &self.levels {
                write!(out, "|")?;
                for m in &c.methods {
                    let s = pick(m);
                    write!(out, "{:>CELL$}", fmt_opt(s.mean_pct, false))?;
                }
            }
            writeln!(out)?;
            write!(out, "{:LABEL$}", "")?;
            for c in &self.levels {
                write!(out, "|")?;
                for m in &c.methods {
                    let s = pick(m);
                    write!(out, "{:>CELL$}", fmt_opt(s.sd_pct, true))?;
                }
            }
            writeln!(out)?;
        }
        Ok(())
    }
}

/// `12.34`, `(5.67)` or `—`.
pub fn fmt_opt(v: Option<f64>, brackets: bool) -> String {
    match (v, brackets) {
        (Some(v), false) => format!("{v:.2}"),
        (Some(v), true) => format!("({v:.2})"),
        (None, _) => "—".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counter::{Direction, TurnEvent};
    use crate::validation::classify::{ClassifyParams, classify};
    use crate::validation::{MethodResult, RecordingValidation};

    fn ev(level: u32, d: Direction, end_s: f64) -> TurnEvent {
        TurnEvent {
            level_deg: level,
            direction: d,
            start_s: end_s - 1.0,
            end_s,
            angle_deg: 0.0,
        }
    }

    fn rec(meas: &[TurnEvent], refs: &[TurnEvent]) -> RecordingValidation {
        let t: Vec<f64> = meas.iter().map(|e| e.end_s).collect();
        RecordingValidation {
            source: "r".into(),
            duration_s: 60.0,
            alignment_method: "marg".into(),
            alignment: None,
            methods: vec![MethodResult {
                method: "marg".into(),
                counts: crate::report::count_levels(meas),
                classification: classify(meas, &t, refs, &[90, 180], &ClassifyParams::default()),
            }],
        }
    }

    #[test]
    fn mean_and_sample_sd_over_recordings() {
        use Direction::*;
        let refs = [
            ev(90, Left, 10.0),
            ev(90, Right, 20.0),
            ev(90, Left, 30.0),
            ev(90, Right, 40.0),
        ];
        // Recording 1: perfect (0 %). Recording 2: one right missed → total 1/4 = 25 %,
        // right 1/2 = 50 %, left 0 %.
        let r1 = rec(&refs, &refs);
        let r2 = rec(&refs[..3], &refs);
        let t = Table::build(&[r1, r2], &["marg".to_string()], &[90, 180]);
        let c = t.cell("marg", 90).unwrap();
        assert_eq!(c.total.mean_pct, Some(12.5));
        assert!((c.total.sd_pct.unwrap() - (2.0f64 * 12.5 * 12.5).sqrt()).abs() < 1e-12);
        assert_eq!(c.right.mean_pct, Some(25.0));
        assert_eq!(c.left.mean_pct, Some(0.0));
        assert_eq!(c.total.n, 2);
        // Nothing at 180° in either: undefined.
        let c = t.cell("marg", 180).unwrap();
        assert_eq!((c.total.mean_pct, c.total.n), (None, 0));

        let mut text = Vec::new();
        t.write_text(&mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.contains("90°") && text.contains("MARG"), "{text}");
        assert!(text.contains("12.50") && text.contains("(17.68)"), "{text}");
        assert!(text.lines().any(|l| l.starts_with("Total turns")));
    }

    #[test]
    fn a_single_recording_has_no_sd() {
        let s = Stat::of(&[10.0]);
        assert_eq!((s.mean_pct, s.sd_pct, s.n), (Some(10.0), None, 1));
        assert_eq!(fmt_opt(s.sd_pct, true), "—");
    }
}
