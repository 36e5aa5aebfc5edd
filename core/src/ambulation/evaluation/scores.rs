//! Scoring detected segments against reference walking bouts: time-wise (sample-wise)
//! precision, recall and F1, and bout-level one-to-one matching by overlap.
//!
//! Sample-wise scores are computed exactly on the interval union (seconds of overlap), which is
//! the limit of counting samples on a fine grid; at 100 Hz they differ by at most one sample per
//! boundary.

/// Time-wise agreement of two interval lists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleScores {
    /// Time inside both, s.
    pub tp_s: f64,
    /// Time detected but not in the reference, s.
    pub fp_s: f64,
    /// Time in the reference but not detected, s.
    pub fn_s: f64,
}

impl SampleScores {
    pub fn precision(&self) -> f64 {
        ratio(self.tp_s, self.tp_s + self.fp_s)
    }
    pub fn recall(&self) -> f64 {
        ratio(self.tp_s, self.tp_s + self.fn_s)
    }
    pub fn f1(&self) -> f64 {
        ratio(2.0 * self.tp_s, 2.0 * self.tp_s + self.fp_s + self.fn_s)
    }
    /// Sums the scores of several recordings (pooled, as Mobilise-D reports them).
    pub fn add(&self, o: &SampleScores) -> SampleScores {
        SampleScores {
            tp_s: self.tp_s + o.tp_s,
            fp_s: self.fp_s + o.fp_s,
            fn_s: self.fn_s + o.fn_s,
        }
    }
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { 0.0 }
}

/// Sorted, disjoint union of intervals `(start_s, end_s)` (empty or reversed ones dropped).
pub fn union(intervals: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = intervals.iter().copied().filter(|(a, b)| b > a).collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(v.len());
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

fn total(v: &[(f64, f64)]) -> f64 {
    v.iter().map(|(a, b)| b - a).sum()
}

fn overlap(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.1.min(b.1) - a.0.max(b.0)).max(0.0)
}

/// Time-wise scores of `detected` against `reference`.
pub fn sample_wise(detected: &[(f64, f64)], reference: &[(f64, f64)]) -> SampleScores {
    let d = union(detected);
    let r = union(reference);
    let mut tp = 0.0;
    let (mut i, mut j) = (0, 0);
    while i < d.len() && j < r.len() {
        tp += overlap(d[i], r[j]);
        if d[i].1 < r[j].1 { i += 1 } else { j += 1 }
    }
    SampleScores {
        tp_s: tp,
        fp_s: total(&d) - tp,
        fn_s: total(&r) - tp,
    }
}

/// One-to-one matching of bouts.
#[derive(Debug, Clone, PartialEq)]
pub struct BoutMatch {
    /// `(detected index, reference index, intersection over union)`.
    pub matched: Vec<(usize, usize, f64)>,
    /// Detected bouts without a partner.
    pub false_positive: Vec<usize>,
    /// Reference bouts without a partner.
    pub missed: Vec<usize>,
}

impl BoutMatch {
    pub fn precision(&self) -> f64 {
        ratio(
            self.matched.len() as f64,
            (self.matched.len() + self.false_positive.len()) as f64,
        )
    }
    pub fn recall(&self) -> f64 {
        ratio(
            self.matched.len() as f64,
            (self.matched.len() + self.missed.len()) as f64,
        )
    }
    pub fn f1(&self) -> f64 {
        let m = self.matched.len() as f64;
        ratio(
            2.0 * m,
            2.0 * m + (self.false_positive.len() + self.missed.len()) as f64,
        )
    }
}

/// Pairs detected and reference bouts greedily by decreasing intersection-over-union; a pair
/// needs an IoU of at least `min_iou` (Mobilise-D's matched-GSD metrics use an overlap
/// threshold in the same way).
pub fn match_bouts(detected: &[(f64, f64)], reference: &[(f64, f64)], min_iou: f64) -> BoutMatch {
    let mut pairs = Vec::new();
    for (i, &d) in detected.iter().enumerate() {
        for (j, &r) in reference.iter().enumerate() {
            let inter = overlap(d, r);
            let uni = (d.1 - d.0) + (r.1 - r.0) - inter;
            let iou = ratio(inter, uni);
            if iou >= min_iou && inter > 0.0 {
                pairs.push((i, j, iou));
            }
        }
    }
    pairs.sort_by(|a, b| b.2.total_cmp(&a.2));
    let mut used_d = vec![false; detected.len()];
    let mut used_r = vec![false; reference.len()];
    let mut matched = Vec::new();
    for (i, j, iou) in pairs {
        if !used_d[i] && !used_r[j] {
            used_d[i] = true;
            used_r[j] = true;
            matched.push((i, j, iou));
        }
    }
    matched.sort_by_key(|m| m.1);
    BoutMatch {
        matched,
        false_positive: (0..detected.len()).filter(|&i| !used_d[i]).collect(),
        missed: (0..reference.len()).filter(|&j| !used_r[j]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_wise_scores_count_overlap_time() {
        let s = sample_wise(&[(0.0, 10.0), (20.0, 25.0)], &[(5.0, 15.0)]);
        assert_eq!((s.tp_s, s.fp_s, s.fn_s), (5.0, 10.0, 5.0));
        assert!((s.precision() - 1.0 / 3.0).abs() < 1e-12);
        assert!((s.recall() - 0.5).abs() < 1e-12);
        assert!((s.f1() - 0.4).abs() < 1e-12);
        // Overlapping detections are not counted twice.
        let s = sample_wise(&[(0.0, 10.0), (5.0, 12.0)], &[(0.0, 12.0)]);
        assert_eq!((s.tp_s, s.fp_s, s.fn_s), (12.0, 0.0, 0.0));
    }

    #[test]
    fn bouts_match_one_to_one_by_overlap() {
        let m = match_bouts(
            &[(0.0, 10.0), (11.0, 12.0), (30.0, 31.0)],
            &[(1.0, 10.0), (20.0, 25.0)],
            0.5,
        );
        assert_eq!(m.matched.len(), 1);
        assert_eq!((m.matched[0].0, m.matched[0].1), (0, 0));
        assert_eq!(m.false_positive, vec![1, 2]);
        assert_eq!(m.missed, vec![1]);
        assert!((m.f1() - 0.4).abs() < 1e-12);
    }
}
