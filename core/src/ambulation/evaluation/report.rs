//! Everything `rotometer evaluate-walking` says about one analysis against one reference.

use super::reference::WalkingReference;
use super::scores::{SampleScores, match_bouts, sample_wise, union};
use super::turns::{TurnScores, score_turns};
use crate::report::AnalysisReport;
use serde::Serialize;

/// How the comparison is made (defaults: the figures of docs/ambulation.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EvaluationOptions {
    /// Smallest intersection over union of a matched bout pair (default 0.5).
    pub min_iou: f64,
    /// Reference turns at least this large are expected to give a 90° event, degrees (80).
    pub turn_min_angle_deg: f64,
    /// Slack around a reference turn or bout for a counted event to match it, s (1.0).
    pub turn_tolerance_s: f64,
    /// Time farther than this from every reference bout is taken as not walking, s (3.0):
    /// the reference's boundaries are not exact, and gait initiation and termination lie
    /// around them.
    pub non_walking_margin_s: f64,
}

impl Default for EvaluationOptions {
    fn default() -> Self {
        Self {
            min_iou: 0.5,
            turn_min_angle_deg: 80.0,
            turn_tolerance_s: 1.0,
            non_walking_margin_s: 3.0,
        }
    }
}

/// Sample-wise (time-wise) agreement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleWise {
    pub precision: f64,
    pub recall: f64,
    pub f1: f64,
    pub tp_s: f64,
    pub fp_s: f64,
    pub fn_s: f64,
}

impl From<SampleScores> for SampleWise {
    fn from(s: SampleScores) -> Self {
        Self {
            precision: s.precision(),
            recall: s.recall(),
            f1: s.f1(),
            tp_s: s.tp_s,
            fp_s: s.fp_s,
            fn_s: s.fn_s,
        }
    }
}

/// One matched pair of bouts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MatchedBout {
    pub detected: (f64, f64),
    pub reference: (f64, f64),
    pub iou: f64,
}

/// Bout-level agreement (one-to-one matches by intersection over union).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoutScores {
    pub min_iou: f64,
    pub matched: Vec<MatchedBout>,
    /// Detected segments without a reference partner.
    pub false_positive: Vec<(f64, f64)>,
    /// Reference bouts without a detected partner.
    pub missed: Vec<(f64, f64)>,
    pub precision: f64,
    pub recall: f64,
    pub f1: f64,
}

/// Walking detected where the reference has none (farther than the margin from any bout).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NonWalking {
    /// Time farther than the margin from every reference bout, s.
    pub reference_s: f64,
    /// Detected walking in that time, s.
    pub detected_s: f64,
    /// `detected_s` per minute of `reference_s` (0 when there is no such time).
    pub detected_s_per_min: f64,
}

/// The evaluation of one recording.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WalkingEvaluation {
    pub standard: Option<String>,
    pub options: EvaluationOptions,
    pub duration_s: f64,
    pub reference_walking_s: f64,
    pub detected_walking_s: f64,
    pub detected_segments: Vec<(f64, f64)>,
    pub sample_wise: SampleWise,
    pub bouts: BoutScores,
    pub non_walking: NonWalking,
    /// Present when the reference has turns.
    pub turns: Option<TurnScores>,
}

/// Scores an analysis report's walking segments (and 90° events) against a reference.
pub fn evaluate_report(
    report: &AnalysisReport,
    reference: &WalkingReference,
    options: EvaluationOptions,
) -> WalkingEvaluation {
    let det: Vec<(f64, f64)> = report.segments.iter().map(|s| (s.start_s, s.end_s)).collect();
    evaluate_segments(&det, report.input.duration_s, &report.turns, reference, options)
}

/// [`evaluate_report`] from the segments, the recording's duration and the turn events.
pub fn evaluate_segments(
    detected: &[(f64, f64)],
    duration_s: f64,
    turns: &[crate::counter::TurnEvent],
    reference: &WalkingReference,
    options: EvaluationOptions,
) -> WalkingEvaluation {
    let r = &reference.walking_bouts;
    let m = match_bouts(detected, r, options.min_iou);
    let bouts = BoutScores {
        min_iou: options.min_iou,
        matched: m
            .matched
            .iter()
            .map(|&(i, j, iou)| MatchedBout {
                detected: detected[i],
                reference: r[j],
                iou,
            })
            .collect(),
        false_positive: m.false_positive.iter().map(|&i| detected[i]).collect(),
        missed: m.missed.iter().map(|&j| r[j]).collect(),
        precision: m.precision(),
        recall: m.recall(),
        f1: m.f1(),
    };
    let margin = options.non_walking_margin_s;
    let near: Vec<(f64, f64)> = r.iter().map(|&(a, b)| (a - margin, b + margin)).collect();
    let everything = [(0.0, duration_s.max(0.0))];
    let in_near = sample_wise(&everything, &near).tp_s;
    let outside_s = (duration_s.max(0.0) - in_near).max(0.0);
    let det_total: f64 = union(detected).iter().map(|(a, b)| b - a).sum();
    let det_near = sample_wise(detected, &near).tp_s;
    let det_outside = (det_total - det_near).max(0.0);
    let non_walking = NonWalking {
        reference_s: outside_s,
        detected_s: det_outside,
        detected_s_per_min: if outside_s > 0.0 {
            det_outside / outside_s * 60.0
        } else {
            0.0
        },
    };
    let turns = (!reference.turns.is_empty()).then(|| {
        score_turns(
            turns,
            &reference.turns,
            r,
            options.turn_min_angle_deg,
            options.turn_tolerance_s,
        )
    });
    WalkingEvaluation {
        standard: reference.standard.clone(),
        options,
        duration_s,
        reference_walking_s: reference.walking_s(),
        detected_walking_s: det_total,
        detected_segments: detected.to_vec(),
        sample_wise: sample_wise(detected, r).into(),
        bouts,
        non_walking,
        turns,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walking_outside_the_reference_is_counted_per_minute() {
        let reference = WalkingReference {
            standard: None,
            walking_bouts: vec![(10.0, 20.0)],
            turns: vec![],
        };
        // 100 s; the reference ±3 s covers 7–23 s, so 84 s are "not walking"; 6 s of them are
        // detected (40–46 s), and 21–25 s adds 2 s beyond the margin.
        let e = evaluate_segments(
            &[(9.0, 25.0), (40.0, 46.0)],
            100.0,
            &[],
            &reference,
            EvaluationOptions::default(),
        );
        assert!((e.non_walking.reference_s - 84.0).abs() < 1e-9);
        assert!((e.non_walking.detected_s - 8.0).abs() < 1e-9, "{:?}", e.non_walking);
        assert!((e.non_walking.detected_s_per_min - 8.0 / 84.0 * 60.0).abs() < 1e-9);
        assert_eq!(e.bouts.matched.len(), 1);
        assert_eq!(e.bouts.false_positive, vec![(40.0, 46.0)]);
        assert!((e.sample_wise.recall - 1.0).abs() < 1e-12);
        assert!(e.turns.is_none());
    }
}
