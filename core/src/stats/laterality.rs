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
            walking_s: report.segments.iter().map(|s| s.end_s - s.start_s).sum(),
            levels,
        })
    }
}

/// One level of a participant's pooled counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParticipantLevel {
    pub level_deg: u32,
    pub left: u64,
    pub right: u64,
    /// `(R − L) / (R + L)`; `None` when no turn was counted.
    pub laterality_index: Option<f64>,
    /// Two-sided exact binomial test of R vs L against p = ½; `None` when no turn was counted.
    pub binomial_p: Option<f64>,
    /// Left turns per hour of walking; `None` when no walking time was recorded.
    pub left_per_hour: Option<f64>,
    /// Right turns per hour of walking; `None` when no walking time was recorded.
    pub right_per_hour: Option<f64>,
}

/// All of a participant's recordings pooled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParticipantSummary {
    pub recordings: usize,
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
    let mut sums: BTreeMap<u32, LeftRight> = LEVELS_DEG.iter().map(|&l| (l, LeftRight::default())).collect();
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
        recordings: recordings.len(),
        walking_s,
        walking_hours,
        levels,
    })
}

/// One level of a cohort summary. Statistics are over the participants with turns at this
/// level; all are `None` when there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CohortLevelSummary {
    pub level_deg: u32,
    /// Participants with at least one turn at this level (their LI is defined).
    pub n: usize,
    /// Participants left out because they had no turn at this level.
    pub n_without_turns: usize,
    pub mean_li: Option<f64>,
    /// t interval of the mean LI (95 %); `None` for n < 2.
    pub mean_li_ci: Option<ConfidenceInterval>,
    pub median_li: Option<f64>,
    /// Order-statistic interval of the median LI (95 %); `None` for n < 6.
    pub median_li_ci: Option<ConfidenceInterval>,
    pub sd_li: Option<f64>,
    /// Fraction of participants with LI < 0 (more left than right turns).
    pub share_left_biased: Option<f64>,
    /// Wilcoxon signed-rank test of the LIs against 0.
    pub wilcoxon: Option<WilcoxonResult>,
}

/// Per-level summary of a cohort.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CohortSummary {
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
pub struct LevelComparison {
    pub level_deg: u32,
    /// Participants of A (B) with turns at this level.
    pub n_a: usize,
    pub n_b: usize,
    pub median_li_a: Option<f64>,
    pub median_li_b: Option<f64>,
    pub mean_li_a: Option<f64>,
    pub mean_li_b: Option<f64>,
    /// Mann–Whitney U test of A's LIs against B's (`u_x` is A's U); `None` when either cohort
    /// has no participant with turns at this level.
    pub mann_whitney: Option<MannWhitneyResult>,
}

/// Per-level comparison of two cohorts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CohortComparison {
    pub participants_a: usize,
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
