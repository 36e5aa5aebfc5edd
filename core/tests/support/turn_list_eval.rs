//! Scores a report's whole-turn list against the Stereophoto turns of a shared recording:
//! detection (a listed turn matches a reference turn of the same direction whose interval it
//! overlaps, each used once, best overlap first), and the angle and duration errors of the
//! matches. Reference turns of at least `min_deg` count (the product lists turns of ≥ 45°);
//! a listed turn that matches a smaller reference turn is neither a hit nor a false alarm.

use rotometer_core::report::AnalysisReport;

/// A Stereophoto turn: start, end (s) and signed angle (positive = left).
#[derive(Debug, Clone, Copy)]
pub struct RefTurn {
    pub start_s: f64,
    pub end_s: f64,
    pub angle_deg: f64,
}

/// The Stereophoto turns of a reference file.
pub fn stereophoto_turns(reference_json: &str) -> Vec<RefTurn> {
    let v: serde_json::Value = serde_json::from_str(reference_json).unwrap();
    v["standards"]["Stereophoto"]["turns"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|t| RefTurn {
                    start_s: t["start"].as_f64().unwrap(),
                    end_s: t["end"].as_f64().unwrap(),
                    angle_deg: t["angle_deg"].as_f64().unwrap(),
                })
                .collect()
        })
        .unwrap_or_default()
}

/// Hits, misses, false alarms and the matched pairs' errors.
#[derive(Debug, Clone, Default)]
pub struct TurnListScores {
    pub hits: usize,
    pub misses: usize,
    pub false_alarms: usize,
    pub angle_errors_deg: Vec<f64>,
    pub duration_errors_s: Vec<f64>,
}

impl TurnListScores {
    pub fn add(&mut self, o: &TurnListScores) {
        self.hits += o.hits;
        self.misses += o.misses;
        self.false_alarms += o.false_alarms;
        self.angle_errors_deg.extend(&o.angle_errors_deg);
        self.duration_errors_s.extend(&o.duration_errors_s);
    }
    pub fn f1(&self) -> f64 {
        let d = 2 * self.hits + self.misses + self.false_alarms;
        if d == 0 { 1.0 } else { 2.0 * self.hits as f64 / d as f64 }
    }
    pub fn angle_mae_deg(&self) -> f64 {
        mean_abs(&self.angle_errors_deg)
    }
    pub fn duration_mae_s(&self) -> f64 {
        mean_abs(&self.duration_errors_s)
    }
}

fn mean_abs(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64
    }
}

/// Scores the turn list of `report` against `refs` (only reference turns inside `covered`,
/// the camera volume's bouts, are judged; listed turns outside it are not false alarms).
pub fn score(report: &AnalysisReport, refs: &[RefTurn], covered: &[(f64, f64)], min_deg: f64) -> TurnListScores {
    let overlap = |a0: f64, a1: f64, b0: f64, b1: f64| (a1.min(b1) - a0.max(b0)).max(0.0);
    let inside = |t0: f64, t1: f64| covered.iter().any(|&(a, b)| overlap(t0, t1, a, b) > 0.0);
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, t) in report.turn_list.iter().enumerate() {
        for (j, r) in refs.iter().enumerate() {
            let o = overlap(t.start_s, t.end_s, r.start_s, r.end_s);
            if o > 0.0 && t.angle_deg.signum() == r.angle_deg.signum() {
                pairs.push((o, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut used_t, mut used_r) = (vec![false; report.turn_list.len()], vec![false; refs.len()]);
    let mut s = TurnListScores::default();
    for (_, i, j) in pairs {
        if used_t[i] || used_r[j] {
            continue;
        }
        used_t[i] = true;
        used_r[j] = true;
        let (t, r) = (&report.turn_list[i], &refs[j]);
        if r.angle_deg.abs() >= min_deg {
            s.hits += 1;
            s.angle_errors_deg.push(t.angle_deg - r.angle_deg);
            s.duration_errors_s.push(t.duration_s - (r.end_s - r.start_s));
        }
    }
    for (j, r) in refs.iter().enumerate() {
        if !used_r[j] && r.angle_deg.abs() >= min_deg {
            s.misses += 1;
        }
    }
    for (i, t) in report.turn_list.iter().enumerate() {
        if !used_t[i] && inside(t.start_s, t.end_s) {
            s.false_alarms += 1;
        }
    }
    s
}
