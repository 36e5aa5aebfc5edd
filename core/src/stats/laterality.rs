//! Laterality summaries (ALGORITHM.md §7): a participant's recordings pooled, a cohort's
//! laterality indices summarised per level, and two cohorts compared per level.
//!
//! Levels reported: the paper's four ([`LEVELS_DEG`]) plus any other level found in the input,
//! in ascending order. A participant without any turn at a level has no LI there and is left
//! out of that level's cohort statistics (counted in `n_without_turns`).

use super::descriptive::{ConfidenceInterval, describe};
use super::mann_whitney::{MannWhitneyResult, mann_whitney_u};
use super::wilcoxon::{WilcoxonResult, wilcoxon_signed_rank};
use super::{StatsError, binomial_test_two_sided};
use crate::counter::LEVELS_DEG;
use crate::report::AnalysisReport;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

pub use crate::report::laterality_index;

/// Seconds per hour, for counts per hour of walking.
const S_PER_H: f64 = 3600.0;

/// Left and right turn counts at one level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct LeftRight {
    pub left: u64,
    pub right: u64,
}

/// One analysed recording, as the server stores its result.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RecordingCounts {
    /// Label used in error messages (e.g. the server's recording id).
    pub recording: String,
    /// Walking (ambulation) time the counts come from, s.
    pub walking_s: f64,
    /// Counts per level, keyed by the level in degrees (90, 180, 270, 360).
    pub levels: BTreeMap<u32, LeftRight>,
}

impl RecordingCounts {
    /// Counts and walking time of an `analyze` report: walking time is the summed duration of
    /// its segments (ambulation segments, or with ambulation off the stretches between gaps).
    /// Level keys that are not whole degrees are refused, naming the recording and key.
    pub fn from_report(recording: &str, report: &AnalysisReport) -> Result<Self, StatsError> {
        let mut levels = BTreeMap::new();
        for (key, c) in &report.counts {
            let level: u32 = key.parse().map_err(|_| StatsError::InvalidLevelKey {
                recording: recording.to_string(),
                key: key.clone(),
            })?;
            levels.insert(
                level,
                LeftRight {
                    left: c.left,
                    right: c.right,
                },
            );
        }
        Ok(Self {
            recording: recording.to_string(),
            // fold from +0.0: no segments is 0 s, not the −0.0 of an empty `sum()`.
            walking_s: report.segments.iter().fold(0.0, |acc, s| acc + (s.end_s - s.start_s)),
            levels,
        })
    }
}

/// One level of a participant's pooled counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct ParticipantLevel {
    pub level_deg: u32,
    pub left: u64,
    pub right: u64,
    /// `(R − L) / (R + L)`; `None` (`null`) when no turn was counted.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub laterality_index: Option<f64>,
    /// Two-sided exact binomial test of R vs L against p = ½; `None` (`null`) when no turn was counted.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub binomial_p: Option<f64>,
    /// Left turns per hour of walking; `None` (`null`) when no walking time was recorded.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub left_per_hour: Option<f64>,
    /// Right turns per hour of walking; `None` (`null`) when no walking time was recorded.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub right_per_hour: Option<f64>,
}

/// All of a participant's recordings pooled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "utoipa", schema(as = ParticipantSummaryFields))]
pub struct ParticipantSummary {
    /// Analysed recordings pooled.
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub recordings: usize,
    /// Walking time the counts come from, s.
    pub walking_s: f64,
    pub walking_hours: f64,
    /// Ascending by level.
    pub levels: Vec<ParticipantLevel>,
}

impl ParticipantSummary {
    /// The LI at `level_deg`, if that level is reported and had turns.
    pub fn laterality_index_at(&self, level_deg: u32) -> Option<f64> {
        self.levels
            .iter()
            .find(|l| l.level_deg == level_deg)
            .and_then(|l| l.laterality_index)
    }
}

/// Pools a participant's recordings: counts are summed per level and direction, then LI,
/// binomial p and counts per hour are computed from the sums (so long recordings weigh more,
/// as every turn counts once). No recordings gives zero counts and `None` statistics.
/// Errors: a walking time that is negative, NaN or infinite (naming the recording).
pub fn participant_summary(recordings: &[RecordingCounts]) -> Result<ParticipantSummary, StatsError> {
    let mut walking_s = 0.0;
    let mut sums: BTreeMap<u32, LeftRight> = BTreeMap::new();
    for r in recordings {
        if !(r.walking_s.is_finite() && r.walking_s >= 0.0) {
            return Err(StatsError::InvalidWalkingTime {
                recording: r.recording.clone(),
                value: r.walking_s,
            });
        }
        walking_s += r.walking_s;
        for (&level, c) in &r.levels {
            let sum = sums.entry(level).or_default();
            sum.left += c.left;
            sum.right += c.right;
        }
    }
    pooled_participant_summary(recordings.len(), walking_s, &sums)
}

/// The same summary from totals already pooled (e.g. summed by the database): `recordings`
/// pooled, their total walking time, and the summed counts per level. Levels of
/// [`LEVELS_DEG`] missing from `sums` count as zero.
/// Errors: a walking time that is negative, NaN or infinite.
pub fn pooled_participant_summary(
    recordings: usize,
    walking_s: f64,
    level_sums: &BTreeMap<u32, LeftRight>,
) -> Result<ParticipantSummary, StatsError> {
    if !(walking_s.is_finite() && walking_s >= 0.0) {
        return Err(StatsError::InvalidWalkingTime {
            recording: format!("{recordings} pooled recording(s)"),
            value: walking_s,
        });
    }
    // −0.0 (an empty f64 sum upstream) passes the check above; report it as 0.
    let walking_s = walking_s + 0.0;
    let mut sums: BTreeMap<u32, LeftRight> = LEVELS_DEG.iter().map(|&l| (l, LeftRight::default())).collect();
    for (&level, c) in level_sums {
        let sum = sums.entry(level).or_default();
        sum.left += c.left;
        sum.right += c.right;
    }
    let walking_hours = walking_s / S_PER_H;
    let per_hour = |count: u64| (walking_hours > 0.0).then(|| count as f64 / walking_hours);
    let levels = sums
        .into_iter()
        .map(|(level_deg, c)| {
            let n = c.left + c.right;
            Ok(ParticipantLevel {
                level_deg,
                left: c.left,
                right: c.right,
                laterality_index: laterality_index(c.left, c.right),
                binomial_p: if n > 0 {
                    Some(binomial_test_two_sided(c.right, n)?)
                } else {
                    None
                },
                left_per_hour: per_hour(c.left),
                right_per_hour: per_hour(c.right),
            })
        })
        .collect::<Result<_, StatsError>>()?;
    Ok(ParticipantSummary {
        recordings,
        walking_s,
        walking_hours,
        levels,
    })
}

/// One level of a cohort summary. Statistics are over the participants with turns at this
/// level; all are `None` (`null`) when there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct CohortLevelSummary {
    pub level_deg: u32,
    /// Participants with at least one turn at this level (their LI is defined).
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n: usize,
    /// Participants left out because they had no turn at this level.
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n_without_turns: usize,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub mean_li: Option<f64>,
    /// t interval of the mean LI (95 %); `None` (`null`) for n < 2.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub mean_li_ci: Option<ConfidenceInterval>,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub median_li: Option<f64>,
    /// Order-statistic interval of the median LI (95 %); `None` (`null`) for n < 6.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub median_li_ci: Option<ConfidenceInterval>,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub sd_li: Option<f64>,
    /// Fraction of participants with LI < 0 (more left than right turns).
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub share_left_biased: Option<f64>,
    /// Wilcoxon signed-rank test of the LIs against 0.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub wilcoxon: Option<WilcoxonResult>,
}

/// Per-level summary of a cohort.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "utoipa", schema(as = CohortSummaryFields))]
pub struct CohortSummary {
    /// Participants with analysed recordings.
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub participants: usize,
    /// Ascending by level.
    pub levels: Vec<CohortLevelSummary>,
}

/// Summarises a cohort's participants per level (mean/median LI with 95 % CIs, share
/// left-biased, Wilcoxon signed-rank test vs 0). Errors only for hand-built summaries holding
/// a non-finite LI.
pub fn cohort_summary(participants: &[ParticipantSummary]) -> Result<CohortSummary, StatsError> {
    let levels = levels_of(participants.iter())
        .into_iter()
        .map(|level_deg| {
            let li = indices_at(participants, level_deg);
            let mut out = CohortLevelSummary {
                level_deg,
                n: li.len(),
                n_without_turns: participants.len() - li.len(),
                mean_li: None,
                mean_li_ci: None,
                median_li: None,
                median_li_ci: None,
                sd_li: None,
                share_left_biased: None,
                wilcoxon: None,
            };
            if !li.is_empty() {
                let d = describe(&li)?;
                out.mean_li = Some(d.mean);
                out.mean_li_ci = d.mean_ci;
                out.median_li = Some(d.median);
                out.median_li_ci = d.median_ci;
                out.sd_li = d.sd;
                out.share_left_biased = Some(d.share_negative);
                out.wilcoxon = Some(wilcoxon_signed_rank(&li)?);
            }
            Ok(out)
        })
        .collect::<Result<_, StatsError>>()?;
    Ok(CohortSummary {
        participants: participants.len(),
        levels,
    })
}

/// One level of a comparison of cohort A with cohort B.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct LevelComparison {
    pub level_deg: u32,
    /// Participants of A (B) with turns at this level.
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n_a: usize,
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n_b: usize,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub median_li_a: Option<f64>,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub median_li_b: Option<f64>,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub mean_li_a: Option<f64>,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub mean_li_b: Option<f64>,
    /// Mann–Whitney U test of A's LIs against B's (`u_x` is A's U); `None` (`null`) when either cohort
    /// has no participant with turns at this level.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub mann_whitney: Option<MannWhitneyResult>,
}

/// Per-level comparison of two cohorts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "utoipa", schema(as = CohortComparisonFields))]
pub struct CohortComparison {
    /// Participants of cohort A (B) with analysed recordings.
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub participants_a: usize,
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub participants_b: usize,
    /// Ascending by level.
    pub levels: Vec<LevelComparison>,
}

/// Compares two cohorts' LIs per level with the Wilcoxon rank-sum (Mann–Whitney U) test.
pub fn compare_cohorts(a: &[ParticipantSummary], b: &[ParticipantSummary]) -> Result<CohortComparison, StatsError> {
    let levels = levels_of(a.iter().chain(b))
        .into_iter()
        .map(|level_deg| {
            let (la, lb) = (indices_at(a, level_deg), indices_at(b, level_deg));
            let (da, db) = (
                (!la.is_empty()).then(|| describe(&la)).transpose()?,
                (!lb.is_empty()).then(|| describe(&lb)).transpose()?,
            );
            Ok(LevelComparison {
                level_deg,
                n_a: la.len(),
                n_b: lb.len(),
                median_li_a: da.as_ref().map(|d| d.median),
                median_li_b: db.as_ref().map(|d| d.median),
                mean_li_a: da.as_ref().map(|d| d.mean),
                mean_li_b: db.as_ref().map(|d| d.mean),
                mann_whitney: if la.is_empty() || lb.is_empty() {
                    None
                } else {
                    Some(mann_whitney_u(&la, &lb)?)
                },
            })
        })
        .collect::<Result<_, StatsError>>()?;
    Ok(CohortComparison {
        participants_a: a.len(),
        participants_b: b.len(),
        levels,
    })
}

/// The paper's levels plus every level any participant reports, ascending.
fn levels_of<'a>(participants: impl Iterator<Item = &'a ParticipantSummary>) -> BTreeSet<u32> {
    let mut levels: BTreeSet<u32> = LEVELS_DEG.into_iter().collect();
    for p in participants {
        levels.extend(p.levels.iter().map(|l| l.level_deg));
    }
    levels
}

/// The defined LIs at one level, in participant order.
fn indices_at(participants: &[ParticipantSummary], level_deg: u32) -> Vec<f64> {
    participants
        .iter()
        .filter_map(|p| p.laterality_index_at(level_deg))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::PValueMethod;
    use crate::stats::testdata::assert_rel;

    fn recording(id: &str, walking_s: f64, levels: &[(u32, u64, u64)]) -> RecordingCounts {
        RecordingCounts {
            recording: id.to_string(),
            walking_s,
            levels: levels
                .iter()
                .map(|&(l, left, right)| (l, LeftRight { left, right }))
                .collect(),
        }
    }

    /// A participant whose pooled 90° counts are (left, right) and who has no other turns.
    fn participant(left: u64, right: u64) -> ParticipantSummary {
        participant_summary(&[recording("r", 3600.0, &[(90, left, right)])]).unwrap()
    }

    #[test]
    fn pools_recordings_per_level_and_direction() {
        let recs = [
            recording("a", 1800.0, &[(90, 10, 5), (180, 2, 2), (360, 0, 1)]),
            recording("b", 5400.0, &[(90, 20, 15), (180, 1, 0)]),
        ];
        let s = participant_summary(&recs).unwrap();
        assert_eq!((s.recordings, s.walking_s, s.walking_hours), (2, 7200.0, 2.0));
        let levels: Vec<u32> = s.levels.iter().map(|l| l.level_deg).collect();
        assert_eq!(levels, LEVELS_DEG);
        let l90 = &s.levels[0];
        assert_eq!((l90.left, l90.right), (30, 20));
        assert_eq!(l90.laterality_index, Some(-0.2));
        // stats.binomtest(20, 50).pvalue -> 0.20263875106454066
        assert_rel(l90.binomial_p.unwrap(), 0.20263875106454066, 1e-10, "binomial 20/50");
        assert_eq!((l90.left_per_hour, l90.right_per_hour), (Some(15.0), Some(10.0)));
        let l180 = &s.levels[1];
        assert_eq!((l180.left, l180.right, l180.laterality_index), (3, 2, Some(-0.2)));
        // No 270° turn anywhere: counts 0, no LI, no p, but rates of 0 per hour.
        let l270 = &s.levels[2];
        assert_eq!((l270.left, l270.right), (0, 0));
        assert_eq!((l270.laterality_index, l270.binomial_p), (None, None));
        assert_eq!(l270.left_per_hour, Some(0.0));
        assert_eq!(s.levels[3].laterality_index, Some(1.0));
    }

    /// Totals pooled elsewhere (the server sums in SQL) give the same summary as the recordings.
    #[test]
    fn pooled_totals_give_the_same_summary_as_the_recordings() {
        let recs = [
            recording("a", 1800.0, &[(90, 10, 5), (180, 2, 2), (360, 0, 1)]),
            recording("b", 5400.0, &[(90, 20, 15), (180, 1, 0)]),
        ];
        let sums: BTreeMap<u32, LeftRight> = [
            (90, LeftRight { left: 30, right: 20 }),
            (180, LeftRight { left: 3, right: 2 }),
            (360, LeftRight { left: 0, right: 1 }),
        ]
        .into_iter()
        .collect();
        assert_eq!(
            pooled_participant_summary(2, 7200.0, &sums).unwrap(),
            participant_summary(&recs).unwrap()
        );
        assert!(pooled_participant_summary(1, f64::NAN, &sums).is_err());
    }

    #[test]
    fn no_recordings_or_no_walking_gives_no_statistics() {
        let s = participant_summary(&[]).unwrap();
        assert_eq!((s.recordings, s.walking_s, s.levels.len()), (0, 0.0, 4));
        assert!(
            s.levels
                .iter()
                .all(|l| l.laterality_index.is_none() && l.left_per_hour.is_none())
        );
        // −0.0 walking time (an empty sum upstream) is reported as 0, not "-0.0" in JSON or CSV.
        let s = pooled_participant_summary(1, -0.0, &BTreeMap::new()).unwrap();
        assert_eq!(s.walking_s.to_bits(), 0.0_f64.to_bits());
        assert_eq!(s.walking_hours.to_bits(), 0.0_f64.to_bits());
        assert_eq!(s.walking_hours.to_string(), "0");
        // Turns but zero walking time: LI defined, rates not.
        let s = participant_summary(&[recording("x", 0.0, &[(90, 1, 3)])]).unwrap();
        assert_eq!(s.levels[0].laterality_index, Some(0.5));
        assert_eq!(s.levels[0].right_per_hour, None);
    }

    #[test]
    fn extra_levels_are_reported_in_order() {
        let s = participant_summary(&[recording("x", 60.0, &[(45, 1, 0), (720, 0, 2)])]).unwrap();
        let levels: Vec<u32> = s.levels.iter().map(|l| l.level_deg).collect();
        assert_eq!(levels, [45, 90, 180, 270, 360, 720]);
        let c = cohort_summary(&[s]).unwrap();
        assert_eq!(c.levels.len(), 6);
        assert_eq!(c.levels[5].mean_li, Some(1.0));
    }

    #[test]
    fn refuses_bad_walking_time_naming_the_recording() {
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let err = participant_summary(&[recording("ok", 1.0, &[]), recording("rec-7", bad, &[])]).unwrap_err();
            assert!(
                matches!(&err, StatsError::InvalidWalkingTime { recording, .. } if recording == "rec-7"),
                "{err}"
            );
            assert!(err.to_string().contains("rec-7"), "{err}");
        }
    }

    /// Pooled (left, right) 90° counts of two cohorts; the expected values are SciPy's on the
    /// LIs `(r − l)/(r + l)` (`cohort_case()` in scripts/stats_reference.py).
    const COHORT_A: [(u64, u64); 8] = [
        (30, 20),
        (25, 25),
        (40, 22),
        (12, 10),
        (18, 30),
        (50, 35),
        (9, 4),
        (22, 21),
    ];
    const COHORT_B: [(u64, u64); 7] = [(20, 30), (15, 25), (33, 31), (10, 18), (27, 26), (11, 19), (8, 16)];

    fn cohort(counts: &[(u64, u64)]) -> Vec<ParticipantSummary> {
        counts.iter().map(|&(l, r)| participant(l, r)).collect()
    }

    #[test]
    fn cohort_summary_matches_scipy() {
        let mut a = cohort(&COHORT_A);
        a.push(participant(0, 0)); // no 90° turn: left out, counted
        let s = cohort_summary(&a).unwrap();
        assert_eq!(s.participants, 9);
        let l = &s.levels[0];
        assert_eq!((l.level_deg, l.n, l.n_without_turns), (90, 8, 1));
        // np.mean(li) -> -0.11444668229480243;
        // stats.ttest_1samp(li, 0).confidence_interval() -> (-0.2786011410933522, 0.049707776503747386)
        assert_rel(l.mean_li.unwrap(), -0.11444668229480243, 1e-14, "mean");
        let ci = l.mean_li_ci.unwrap();
        assert!((ci.lower - -0.2786011410933522).abs() < 1e-13, "{ci:?}");
        assert!((ci.upper - 0.049707776503747386).abs() < 1e-13, "{ci:?}");
        // np.median(li) -> -0.13368983957219252;
        // stats.quantile_test(li, p=0.5).confidence_interval() -> (-0.38461538461538464, 0.25)
        assert_eq!(l.median_li, Some(-0.13368983957219252));
        let m = l.median_li_ci.unwrap();
        assert_eq!((m.lower, m.upper), (-0.38461538461538464, 0.25));
        // np.mean(li < 0) -> 0.75
        assert_eq!(l.share_left_biased, Some(0.75));
        // stats.wilcoxon(li) -> statistic 5.0, pvalue 0.15625 (one LI is 0: permutation test)
        let w = l.wilcoxon.as_ref().unwrap();
        assert_eq!(
            (w.statistic, w.p_value, w.method),
            (5.0, 0.15625, PValueMethod::ExactConditional)
        );
        // Other levels: nobody turned, so nothing is computed.
        assert!(
            s.levels[1..]
                .iter()
                .all(|l| l.n == 0 && l.mean_li.is_none() && l.wilcoxon.is_none())
        );

        // Cohort B: stats.wilcoxon(li_b) -> 3.0, 0.078125; np.median(li_b) -> 0.25
        let b = cohort_summary(&cohort(&COHORT_B)).unwrap();
        let l = &b.levels[0];
        assert_eq!(l.median_li, Some(0.25));
        let w = l.wilcoxon.as_ref().unwrap();
        assert_eq!((w.statistic, w.p_value, w.method), (3.0, 0.078125, PValueMethod::Exact));
    }

    #[test]
    fn cohort_comparison_matches_scipy() {
        let (a, b) = (cohort(&COHORT_A), cohort(&COHORT_B));
        let c = compare_cohorts(&a, &b).unwrap();
        assert_eq!((c.participants_a, c.participants_b), (8, 7));
        let l = &c.levels[0];
        assert_eq!((l.n_a, l.n_b), (8, 7));
        assert_eq!((l.median_li_a, l.median_li_b), (Some(-0.13368983957219252), Some(0.25)));
        // stats.mannwhitneyu(li_a, li_b) -> statistic 6.5, pvalue 0.014997038636807363 (ties)
        let m = l.mann_whitney.as_ref().unwrap();
        assert_eq!(m.u_x, 6.5);
        assert_rel(m.p_value, 0.014997038636807363, 1e-12, "rank-sum");
        assert_eq!(m.method, PValueMethod::Asymptotic);
        // A level where one cohort has nobody: no test.
        assert!(c.levels[1].mann_whitney.is_none());
        // Against an empty cohort: every level untested.
        let e = compare_cohorts(&a, &[]).unwrap();
        assert!(e.levels.iter().all(|l| l.mann_whitney.is_none() && l.n_b == 0));
    }

    #[test]
    fn empty_cohort_summary() {
        let s = cohort_summary(&[]).unwrap();
        assert_eq!((s.participants, s.levels.len()), (0, 4));
        assert!(s.levels.iter().all(|l| l.n == 0 && l.share_left_biased.is_none()));
    }

    #[test]
    fn hand_built_non_finite_li_is_refused() {
        let mut p = participant(1, 2);
        p.levels[0].laterality_index = Some(f64::NAN);
        assert!(matches!(cohort_summary(&[p]), Err(StatsError::NotFinite { .. })));
    }

    #[test]
    fn from_report_takes_counts_and_segment_time() {
        use crate::report::{GyroBiasSummary, HeadingSeries, InputSummary, LevelCounts, MethodSummary, Segment};
        let seg = |start_s, end_s| Segment {
            start_s,
            end_s,
            steps: None,
        };
        let mut report = AnalysisReport {
            ambulation: None,
            input: InputSummary::default(),
            method: MethodSummary {
                name: "imu".into(),
                beta: 0.1,
                calibration: None,
                mounting: "x,y,z".into(),
                mounting_source: "test".into(),
                algorithm_version: "test".into(),
                gyro_bias: GyroBiasSummary {
                    mode: "off".into(),
                    initial_dps: [0.0; 3],
                    rest_windows: 0,
                    max_drift_dps: 0.0,
                },
                counter: Default::default(),
                max_gap_s: 1.0,
                method_reason: None,
            },
            segments: vec![seg(10.0, 70.0), seg(100.0, 130.0)],
            turns: vec![],
            counts: [(
                "90".to_string(),
                LevelCounts {
                    left: 4,
                    right: 6,
                    laterality_index: Some(0.2),
                },
            )]
            .into_iter()
            .collect(),
            heading: HeadingSeries::default(),
            turn_list: Vec::new(),
        };
        let r = RecordingCounts::from_report("rec-1", &report).unwrap();
        assert_eq!(r.walking_s, 90.0);
        assert_eq!(r.levels[&90], LeftRight { left: 4, right: 6 });
        // No segments: 0 s, not the −0.0 an empty f64 `sum()` gives.
        let segments = std::mem::take(&mut report.segments);
        let r = RecordingCounts::from_report("rec-1", &report).unwrap();
        assert_eq!(r.walking_s.to_bits(), 0.0_f64.to_bits());
        report.segments = segments;
        report.counts.insert("ninety".into(), LevelCounts::default());
        let err = RecordingCounts::from_report("rec-1", &report).unwrap_err();
        assert!(err.to_string().contains("\"ninety\""), "{err}");
    }
}
