//! Per participant: how sure a laterality index is, and how it varies from day to day; per
//! cohort: whether it is a trait (test–retest reliability) and the cohort's bias with
//! participants as random effects. Built from the [`BoutTable`](super::bouts::BoutTable) rows
//! of the participants' newest results.
//!
//! A day counts for the day-to-day statistics when the participant walked at least
//! `min_walking_s_per_day` that day (default: the walking time below which a recording is
//! flagged `walking_too_short`, 15 min) and turned at least once at the level.

use super::bouts::{BoutRow, DayRow, HalfRow};
use super::clustered::{BootstrapCi, Bout, Overdispersion, cluster_bootstrap_li, quasi_binomial};
use super::laterality::{LeftRight, laterality_index};
use super::random_effects::{RandomEffectsShare, random_effects_share};
use super::reliability::{IccResult, SplitHalf, icc, split_half};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// Most days per participant in the ICC table (a week).
pub const MAX_ICC_DAYS: usize = 7;
/// Fewest participants for an ICC or a split-half coefficient.
pub const MIN_RELIABILITY_PARTICIPANTS: usize = 3;

/// One day of one participant at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct DayLi {
    /// `YYYY-MM-DD` (UTC), or `recording` for a recording without a start time.
    pub day: String,
    pub walking_s: f64,
    pub left: u64,
    pub right: u64,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub laterality_index: Option<f64>,
    /// Walked at least the day minimum and turned: used for the day-to-day statistics.
    pub included: bool,
}

/// A participant's clustered uncertainty at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct LevelUncertainty {
    pub level_deg: u32,
    /// Bootstrap 95 % CI of the LI, walking bouts resampled within days.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub li_ci_bootstrap: Option<BootstrapCi>,
    /// Between-bout overdispersion and the quasi-binomial test.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub overdispersion: Option<Overdispersion>,
    /// The p-value of "no bias" that respects clustering (the quasi-binomial test; the plain
    /// binomial one stays in the level's `binomial_p`), and which test it is.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub p_value: Option<f64>,
    pub p_value_test: String,
    pub days: Vec<DayLi>,
    /// LI of the 1st, 3rd, … and of the 2nd, 4th, … walking bouts of each recording.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub li_odd_bouts: Option<f64>,
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub li_even_bouts: Option<f64>,
}

/// A participant's clustered uncertainty and day-to-day LIs, per level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct ParticipantUncertainty {
    pub min_walking_s_per_day: f64,
    pub levels: Vec<LevelUncertainty>,
}

/// A participant's statistics from the rows of their newest results (several recordings'
/// rows together; rows of the same day and half are summed).
pub fn participant_uncertainty(
    bouts: &[BoutRow],
    days: &[DayRow],
    halves: &[HalfRow],
    min_walking_s_per_day: f64,
    n_resamples: u32,
    seed: u64,
) -> ParticipantUncertainty {
    let levels: BTreeSet<u32> = bouts
        .iter()
        .map(|b| b.level_deg)
        .chain(days.iter().map(|d| d.level_deg))
        .collect();
    let day_index: BTreeMap<&str, i64> = bouts
        .iter()
        .map(|b| b.day.as_str())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .enumerate()
        .map(|(i, d)| (d, i as i64))
        .collect();
    let levels = levels
        .into_iter()
        .map(|level_deg| {
            let at: Vec<Bout> = bouts
                .iter()
                .filter(|b| b.level_deg == level_deg)
                .map(|b| Bout {
                    day: day_index[b.day.as_str()],
                    left: b.counts.left,
                    right: b.counts.right,
                })
                .collect();
            let overdispersion = quasi_binomial(&at);
            let half = |odd: bool| {
                let c = sum(halves
                    .iter()
                    .filter(|h| h.level_deg == level_deg && h.odd == odd)
                    .map(|h| h.counts));
                laterality_index(c.left, c.right)
            };
            LevelUncertainty {
                level_deg,
                li_ci_bootstrap: cluster_bootstrap_li(&at, n_resamples, seed),
                p_value: overdispersion.as_ref().map(|o| o.p_value),
                p_value_test: overdispersion
                    .as_ref()
                    .map_or_else(|| "no turns: no test".to_string(), |o| o.test.clone()),
                overdispersion,
                days: day_lis(days, level_deg, min_walking_s_per_day),
                li_odd_bouts: half(true),
                li_even_bouts: half(false),
            }
        })
        .collect();
    ParticipantUncertainty {
        min_walking_s_per_day,
        levels,
    }
}

fn sum(counts: impl Iterator<Item = LeftRight>) -> LeftRight {
    counts.fold(LeftRight::default(), |a, c| LeftRight {
        left: a.left + c.left,
        right: a.right + c.right,
    })
}

/// The participant's days at one level, in day order, same-day rows summed.
fn day_lis(days: &[DayRow], level_deg: u32, min_walking_s_per_day: f64) -> Vec<DayLi> {
    let mut by_day: BTreeMap<&str, (f64, LeftRight)> = BTreeMap::new();
    for d in days.iter().filter(|d| d.level_deg == level_deg) {
        let e = by_day.entry(d.day.as_str()).or_default();
        e.0 += d.walking_s;
        e.1.left += d.counts.left;
        e.1.right += d.counts.right;
    }
    by_day
        .into_iter()
        .map(|(day, (walking_s, c))| {
            let li = laterality_index(c.left, c.right);
            DayLi {
                day: day.to_string(),
                walking_s,
                left: c.left,
                right: c.right,
                laterality_index: li,
                included: li.is_some() && walking_s >= min_walking_s_per_day,
            }
        })
        .collect()
}

/// What the cohort statistics need of one participant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParticipantRows {
    pub days: Vec<DayRow>,
    pub halves: Vec<HalfRow>,
    /// Pooled counts per level.
    pub pooled: BTreeMap<u32, LeftRight>,
}

/// A cohort's reliability and random-effects bias at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct LevelReliability {
    pub level_deg: u32,
    /// ICC(2,1) and ICC(3,1) of the day LIs: participants with at least two included days,
    /// each with their first `k` included days (`k` the fewest any of them has, at most 7).
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub icc_days: Option<IccResult>,
    /// Odd against even bouts' LI across participants, Spearman–Brown corrected.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub split_half: Option<SplitHalf>,
    /// The cohort's right-turn share with participants as random effects.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub random_effects: Option<RandomEffectsShare>,
}

/// A cohort's reliability statistics, per level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct CohortReliability {
    pub min_walking_s_per_day: f64,
    pub levels: Vec<LevelReliability>,
}

/// The cohort's statistics from its participants' rows.
pub fn cohort_reliability(participants: &[ParticipantRows], min_walking_s_per_day: f64) -> CohortReliability {
    let levels: BTreeSet<u32> = participants
        .iter()
        .flat_map(|p| p.pooled.keys().copied().chain(p.days.iter().map(|d| d.level_deg)))
        .collect();
    let levels = levels
        .into_iter()
        .map(|level_deg| {
            let per_day: Vec<Vec<f64>> = participants
                .iter()
                .map(|p| {
                    day_lis(&p.days, level_deg, min_walking_s_per_day)
                        .into_iter()
                        .filter(|d| d.included)
                        .filter_map(|d| d.laterality_index)
                        .collect::<Vec<f64>>()
                })
                .filter(|d| d.len() >= 2)
                .collect();
            let icc_days = if per_day.len() >= MIN_RELIABILITY_PARTICIPANTS {
                let k = per_day.iter().map(Vec::len).min().unwrap_or(0).min(MAX_ICC_DAYS);
                let table: Vec<Vec<f64>> = per_day.iter().map(|d| d[..k].to_vec()).collect();
                icc(&table).ok().flatten()
            } else {
                None
            };
            let pairs: Vec<(f64, f64)> = participants
                .iter()
                .filter_map(|p| {
                    let half = |odd: bool| {
                        let c = sum(p
                            .halves
                            .iter()
                            .filter(|h| h.level_deg == level_deg && h.odd == odd)
                            .map(|h| h.counts));
                        laterality_index(c.left, c.right)
                    };
                    Some((half(true)?, half(false)?))
                })
                .collect();
            let pooled: Vec<LeftRight> = participants
                .iter()
                .filter_map(|p| p.pooled.get(&level_deg).copied())
                .collect();
            LevelReliability {
                level_deg,
                icc_days,
                split_half: if pairs.len() >= MIN_RELIABILITY_PARTICIPANTS {
                    split_half(&pairs)
                } else {
                    None
                },
                random_effects: random_effects_share(&pooled),
            }
        })
        .collect();
    CohortReliability {
        min_walking_s_per_day,
        levels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn day(day: &str, walking_s: f64, left: u64, right: u64) -> DayRow {
        DayRow {
            day: day.into(),
            walking_s,
            level_deg: 90,
            counts: LeftRight { left, right },
        }
    }

    #[test]
    fn short_days_are_left_out_and_stated() {
        let days = [
            day("2024-05-01", 1200.0, 2, 8),
            day("2024-05-02", 300.0, 5, 5),
            day("2024-05-03", 2000.0, 0, 0),
        ];
        let lis = day_lis(&days, 90, 900.0);
        assert_eq!(lis.iter().map(|d| d.included).collect::<Vec<_>>(), [true, false, false]);
        assert_eq!(lis[0].laterality_index, Some(0.6));
    }

    /// Participants with a stable bias of their own over four days: the ICC is high; the same
    /// days shuffled between participants (no trait): low.
    #[test]
    fn a_stable_bias_is_reliable_and_noise_is_not() {
        let biases: [f64; 6] = [-0.6, -0.3, 0.0, 0.2, 0.5, 0.8];
        let rows = |stable: bool| -> Vec<ParticipantRows> {
            biases
                .iter()
                .enumerate()
                .map(|(i, &b)| {
                    let days = (0..4)
                        .map(|d| {
                            let bias = if stable { b } else { biases[(i + d * 5) % 6] };
                            let right = (50.0 * (1.0 + bias)).round() as u64;
                            day(&format!("2024-05-0{}", d + 1), 1800.0, 100 - right, right)
                        })
                        .collect();
                    ParticipantRows {
                        days,
                        ..Default::default()
                    }
                })
                .collect()
        };
        let stable = cohort_reliability(&rows(true), 900.0);
        let icc = stable.levels[0].icc_days.as_ref().unwrap();
        assert_eq!((icc.n, icc.k), (6, 4));
        assert!(icc.icc2_1.icc > 0.99 && icc.icc3_1.icc > 0.99, "{icc:?}");
        let noise = cohort_reliability(&rows(false), 900.0);
        let icc = noise.levels[0].icc_days.as_ref().unwrap();
        assert!(icc.icc2_1.icc < 0.2, "{icc:?}");
    }
}
