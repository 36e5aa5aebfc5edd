//! Laterality summaries (ALGORITHM.md §7), computed from the stored results by
//! `rotometer_core::stats` — the server does no statistics of its own.

use super::groups::GroupFilter;
use super::study_for;
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, summaries::ParticipantLevelRow};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use rotometer_core::stats::bouts::{BoutRow, DayRow, HalfRow};
use rotometer_core::stats::uncertainty::{CohortReliability, ParticipantRows, ParticipantUncertainty};
use rotometer_core::stats::{self, CohortComparison, CohortSummary, LeftRight, ParticipantSummary};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One participant's pooled totals, grouped from the per-level rows (ordered by participant).
#[derive(Debug)]
pub struct ParticipantCounts {
    pub participant_id: String,
    pub code: String,
    pub cohort_id: Option<String>,
    /// Recordings pooled (the largest count over levels: every result stores every level).
    pub recordings: usize,
    pub walking_s: f64,
    pub levels: BTreeMap<u32, LeftRight>,
}

/// Groups per-level rows into participants.
pub fn group(rows: Vec<ParticipantLevelRow>) -> Vec<ParticipantCounts> {
    let mut out: Vec<ParticipantCounts> = Vec::new();
    for r in rows {
        if out.last().is_none_or(|p| p.participant_id != r.participant_id) {
            out.push(ParticipantCounts {
                participant_id: r.participant_id.clone(),
                code: r.code.clone(),
                cohort_id: r.cohort_id.clone(),
                recordings: 0,
                walking_s: 0.0,
                levels: BTreeMap::new(),
            });
        }
        let p = out.last_mut().expect("just pushed");
        let n = r.recordings.max(0) as usize;
        if n > p.recordings {
            p.recordings = n;
            p.walking_s = r.walking_s;
        }
        p.levels.insert(
            r.level_deg as u32,
            LeftRight {
                left: r.left_count.max(0) as u64,
                right: r.right_count.max(0) as u64,
            },
        );
    }
    out
}

fn stats_err(e: stats::StatsError) -> ApiError {
    ApiError::Internal(anyhow::anyhow!("statistics: {e}"))
}

/// A participant's pooled summary.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ParticipantSummaryView {
    pub participant_id: String,
    pub code: String,
    #[schema(required = true)]
    pub cohort_id: Option<String>,
    /// recordings, walking_s, walking_hours, levels (`rotometer_core::stats::ParticipantSummary`).
    #[serde(flatten)]
    pub summary: ParticipantSummary,
    /// Per level: the bootstrap CI of the LI (walking bouts resampled within days), the
    /// between-bout overdispersion with the quasi-binomial p-value, the LI of each day and of
    /// odd/even bouts. In the participant's own summary (not in a cohort's list).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub uncertainty: Option<ParticipantUncertainty>,
}

/// Walking a day needs for its LI to enter the day-to-day statistics: the walking time below
/// which a recording's laterality is flagged `walking_too_short` (15 min by default).
pub fn default_min_walking_s_per_day() -> f64 {
    rotometer_core::ambulation::AmbulationParams::default().min_walking_s_for_laterality
}

/// Options of the day-to-day statistics.
#[derive(Debug, Clone, Copy, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct DayOptions {
    /// Walking a day needs for its LI to enter the day-to-day statistics (per-day LIs marked
    /// `included`, the ICC), s. Default: `min_walking_s_for_laterality` (900 s).
    #[param(minimum = 0.0, maximum = 86400.0)]
    pub min_walking_s_per_day: Option<f64>,
}

impl DayOptions {
    pub(crate) fn min_walking_s(&self) -> ApiResult<f64> {
        match self.min_walking_s_per_day {
            None => Ok(default_min_walking_s_per_day()),
            Some(v) if (0.0..=86_400.0).contains(&v) => Ok(v),
            Some(v) => Err(ApiError::bad_request(format!(
                "min_walking_s_per_day {v}: between 0 and 86400 s"
            ))),
        }
    }
}

fn counts(left: i64, right: i64) -> LeftRight {
    LeftRight {
        left: left.max(0) as u64,
        right: right.max(0) as u64,
    }
}

fn day_rows(rows: &[db::summaries::DayDbRow]) -> Vec<DayRow> {
    rows.iter()
        .map(|d| DayRow {
            day: d.day.clone(),
            walking_s: d.walking_s,
            level_deg: d.level_deg as u32,
            counts: counts(d.left_count, d.right_count),
        })
        .collect()
}

fn half_rows(rows: &[db::summaries::HalfDbRow]) -> Vec<HalfRow> {
    rows.iter()
        .map(|h| HalfRow {
            odd: h.odd,
            level_deg: h.level_deg as u32,
            counts: counts(h.left_count, h.right_count),
        })
        .collect()
}

/// A cohort's reliability statistics over `parts` (its participants that passed the filters).
pub(crate) async fn reliability_of(
    st: &AppState,
    study: &str,
    cohort: &str,
    parts: &[ParticipantSummaryView],
    min_walking_s: f64,
) -> ApiResult<CohortReliability> {
    let days = db::summaries::days(&st.pool, study, Some(cohort), None).await?;
    let halves = db::summaries::halves(&st.pool, study, Some(cohort), None).await?;
    let rows: Vec<ParticipantRows> = parts
        .iter()
        .map(|p| {
            let of = |id: &str| id == p.participant_id;
            ParticipantRows {
                days: day_rows(
                    &days
                        .iter()
                        .filter(|d| of(&d.participant_id))
                        .cloned()
                        .collect::<Vec<_>>(),
                ),
                halves: half_rows(
                    &halves
                        .iter()
                        .filter(|h| of(&h.participant_id))
                        .cloned()
                        .collect::<Vec<_>>(),
                ),
                pooled: p
                    .summary
                    .levels
                    .iter()
                    .map(|l| {
                        (
                            l.level_deg,
                            LeftRight {
                                left: l.left,
                                right: l.right,
                            },
                        )
                    })
                    .collect(),
            }
        })
        .collect();
    let reliability = stats::uncertainty::cohort_reliability(&rows, min_walking_s);
    Ok(reliability)
}

/// A participant's clustered uncertainty, from the bout, day and half rows of their newest results.
pub(crate) async fn uncertainty_of(
    st: &AppState,
    study: &str,
    participant: &str,
    min_walking_s_per_day: f64,
) -> ApiResult<ParticipantUncertainty> {
    let bouts: Vec<BoutRow> = db::summaries::participant_bouts(&st.pool, study, participant)
        .await?
        .into_iter()
        .map(|b| BoutRow {
            seq: b.seq.max(0) as usize,
            day: b.day,
            start_s: b.start_s,
            end_s: b.end_s,
            level_deg: b.level_deg as u32,
            counts: counts(b.left_count, b.right_count),
        })
        .collect();
    let days = day_rows(&db::summaries::days(&st.pool, study, None, Some(participant)).await?);
    let halves = half_rows(&db::summaries::halves(&st.pool, study, None, Some(participant)).await?);
    Ok(stats::uncertainty::participant_uncertainty(
        &bouts,
        &days,
        &halves,
        min_walking_s_per_day,
        stats::clustered::DEFAULT_RESAMPLES,
        stats::clustered::DEFAULT_SEED,
    ))
}

async fn participant_summaries(
    st: &AppState,
    study: &str,
    cohort: Option<&str>,
    participant: Option<&str>,
    filter: &GroupFilter,
) -> ApiResult<Vec<ParticipantSummaryView>> {
    let rows = db::summaries::participant_levels(&st.pool, study, cohort, participant).await?;
    let admitted: Option<std::collections::HashSet<String>> = if filter.is_empty() {
        None
    } else {
        Some(
            db::participants::all(&st.pool, study)
                .await?
                .into_iter()
                .filter(|p| filter.admits(p))
                .map(|p| p.id)
                .collect(),
        )
    };
    group(rows)
        .into_iter()
        .filter(|p| admitted.as_ref().is_none_or(|a| a.contains(&p.participant_id)))
        .map(|p| {
            let summary = stats::pooled_participant_summary(p.recordings, p.walking_s, &p.levels).map_err(stats_err)?;
            Ok(ParticipantSummaryView {
                participant_id: p.participant_id,
                code: p.code,
                cohort_id: p.cohort_id,
                summary,
                uncertainty: None,
            })
        })
        .collect()
}

/// All of a participant's analysed recordings pooled: counts per level and direction, LI with
/// a two-sided binomial p-value, counts per hour of walking, number of recordings and walking
/// hours.
#[utoipa::path(get, path = "/api/v1/studies/{study}/participants/{participant}/summary", operation_id = "summaries_participant", tag = "summaries",
    params(("study" = String, Path, description = "study id"), ("participant" = String, Path, description = "participant id"), DayOptions),
    responses((status = 200, description = "the participant's laterality summary", body = ParticipantSummaryView)))]
pub async fn participant(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, p)): Path<(String, String)>,
    Query(day): Query<DayOptions>,
) -> ApiResult<Json<ParticipantSummaryView>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let min_walking_s = day.min_walking_s()?;
    let row = db::participants::get(&st.pool, &study, &p)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("participant '{p}'")))?;
    let mut v = participant_summaries(&st, &study, None, Some(&p), &GroupFilter::default()).await?;
    let uncertainty = Some(uncertainty_of(&st, &study, &p, min_walking_s).await?);
    match v.pop() {
        Some(s) => Ok(Json(ParticipantSummaryView { uncertainty, ..s })),
        None => Ok(Json(ParticipantSummaryView {
            participant_id: row.id,
            code: row.code,
            cohort_id: row.cohort_id,
            summary: stats::participant_summary(&[]).map_err(stats_err)?,
            uncertainty,
        })),
    }
}

/// A cohort's summary per level, with the participant summaries it is built from.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CohortSummaryView {
    pub cohort_id: String,
    pub name: String,
    /// participants (with analysed recordings), levels (`rotometer_core::stats::CohortSummary`).
    #[serde(flatten)]
    pub summary: CohortSummary,
    pub participant_summaries: Vec<ParticipantSummaryView>,
    /// The participant filters applied (none: every participant of the cohort).
    pub filter: GroupFilter,
    /// Per level: test–retest ICC of the day LIs, split-half reliability, and the cohort's
    /// right-turn share with participants as random effects.
    pub reliability: CohortReliability,
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/cohorts/{cohort}/summary", operation_id = "summaries_cohort", tag = "summaries",
    params(("study" = String, Path, description = "study id"), ("cohort" = String, Path, description = "cohort id"), GroupFilter, DayOptions),
    responses((status = 200, description = "the cohort's laterality summary (of the participants that pass the filters)", body = CohortSummaryView)))]
pub async fn cohort(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, c)): Path<(String, String)>,
    Query(filter): Query<GroupFilter>,
    Query(day): Query<DayOptions>,
) -> ApiResult<Json<CohortSummaryView>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    filter.check()?;
    let min_walking_s = day.min_walking_s()?;
    let cohort = db::cohorts::get(&st.pool, &study, &c)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("cohort '{c}'")))?;
    let parts = participant_summaries(&st, &study, Some(&c), None, &filter).await?;
    let sums: Vec<ParticipantSummary> = parts.iter().map(|p| p.summary.clone()).collect();
    let summary = stats::cohort_summary(&sums).map_err(stats_err)?;
    let reliability = reliability_of(&st, &study, &c, &parts, min_walking_s).await?;
    Ok(Json(CohortSummaryView {
        cohort_id: cohort.id,
        name: cohort.name,
        summary,
        participant_summaries: parts,
        filter,
        reliability,
    }))
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct CompareQuery {
    /// Cohort of group A (absent: every participant of the study).
    pub a: Option<String>,
    /// Cohort of group B (absent: every participant of the study).
    pub b: Option<String>,
    /// Split by a participant field (`handedness`, `sex`, `age_band`, `diagnosis`,
    /// `affected_side` or `attr.KEY`): group A takes `a_value`, group B `b_value`.
    pub by: Option<String>,
    pub a_value: Option<String>,
    pub b_value: Option<String>,
    /// Filters that both groups must pass, as for the cohort summary.
    pub handedness: Option<String>,
    pub sex: Option<String>,
    pub age_band: Option<String>,
    pub diagnosis: Option<String>,
    pub affected_side: Option<String>,
    /// `KEY:VALUE` of a free attribute.
    pub attribute: Option<String>,
}

/// What one side of a comparison takes.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct GroupDefinition {
    /// Its cohort, or `null` for every participant of the study.
    #[schema(required = true)]
    pub cohort_id: Option<String>,
    /// The field split by, and this group's value of it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub by: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<String>,
    /// Filters both groups pass.
    pub filter: GroupFilter,
}

/// Comparison of two groups per level.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ComparisonView {
    /// Group A's cohort id (`all` when the group is not one cohort).
    pub cohort_a: String,
    /// Group B's cohort id (`all` when the group is not one cohort).
    pub cohort_b: String,
    pub group_a: GroupDefinition,
    pub group_b: GroupDefinition,
    /// participants_a, participants_b, levels (`rotometer_core::stats::CohortComparison`).
    #[serde(flatten)]
    pub comparison: CohortComparison,
}

/// Wilcoxon rank-sum (Mann–Whitney U) test of the LIs of group A against group B, per level.
/// A group is a cohort (`a`, `b`), optionally narrowed by filters both pass and split by one
/// participant field (`by` with `a_value`, `b_value`): left- against right-handed controls are
/// `a=CONTROLS&b=CONTROLS&by=handedness&a_value=left&b_value=right`.
#[utoipa::path(get, path = "/api/v1/studies/{study}/compare", operation_id = "summaries_compare", tag = "summaries", params(("study" = String, Path, description = "study id"), CompareQuery),
    responses((status = 200, description = "the comparison of the two groups", body = ComparisonView)))]
pub async fn compare(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<CompareQuery>,
) -> ApiResult<Json<ComparisonView>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let filter = GroupFilter {
        handedness: q.handedness.clone(),
        sex: q.sex.clone(),
        age_band: q.age_band.clone(),
        diagnosis: q.diagnosis.clone(),
        affected_side: q.affected_side.clone(),
        attribute: q.attribute.clone(),
    };
    filter.check()?;
    match (&q.by, &q.a_value, &q.b_value) {
        (Some(by), Some(_), Some(_)) => super::groups::check_by(by)?,
        (None, None, None) => {
            if q.a.is_none() && q.b.is_none() {
                return Err(ApiError::bad_request(
                    "say what to compare: cohorts a and b, and/or by with a_value and b_value",
                ));
            }
        }
        _ => return Err(ApiError::bad_request("by, a_value and b_value go together")),
    }
    for c in [&q.a, &q.b].into_iter().flatten() {
        if db::cohorts::get(&st.pool, &study, c).await?.is_none() {
            return Err(ApiError::not_found(format_args!("cohort '{c}'")));
        }
    }
    let people: std::collections::HashMap<String, db::participants::Participant> = if q.by.is_some() {
        db::participants::all(&st.pool, &study)
            .await?
            .into_iter()
            .map(|p| (p.id.clone(), p))
            .collect()
    } else {
        Default::default()
    };
    let side = |cohort: &Option<String>, value: &Option<String>| GroupDefinition {
        cohort_id: cohort.clone(),
        by: q.by.clone(),
        value: value.clone(),
        filter: filter.clone(),
    };
    let (group_a, group_b) = (side(&q.a, &q.a_value), side(&q.b, &q.b_value));
    let mut sides = Vec::new();
    for g in [&group_a, &group_b] {
        let parts = participant_summaries(&st, &study, g.cohort_id.as_deref(), None, &filter).await?;
        sides.push(
            parts
                .into_iter()
                .filter(|p| match (&g.by, &g.value) {
                    (Some(by), Some(v)) => {
                        people
                            .get(&p.participant_id)
                            .and_then(|person| super::groups::value_of(person, by))
                            .as_deref()
                            == Some(v.as_str())
                    }
                    _ => true,
                })
                .map(|p| p.summary)
                .collect::<Vec<ParticipantSummary>>(),
        );
    }
    let comparison = stats::compare_cohorts(&sides[0], &sides[1]).map_err(stats_err)?;
    Ok(Json(ComparisonView {
        cohort_a: q.a.clone().unwrap_or_else(|| "all".into()),
        cohort_b: q.b.clone().unwrap_or_else(|| "all".into()),
        group_a,
        group_b,
        comparison,
    }))
}

/// Every participant's summary in the study (for the summary export).
pub async fn all_participants(st: &AppState, study: &str) -> ApiResult<Vec<ParticipantSummaryView>> {
    participant_summaries(st, study, None, None, &GroupFilter::default()).await
}
