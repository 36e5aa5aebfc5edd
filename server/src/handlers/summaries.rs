//! Laterality summaries (ALGORITHM.md §7), computed from the stored results by
//! `rotometer_core::stats` — the server does no statistics of its own.

use super::study_for;
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, summaries::ParticipantLevelRow};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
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
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ParticipantSummaryView {
    pub participant_id: String,
    pub code: String,
    #[schema(required = true)]
    pub cohort_id: Option<String>,
    /// recordings, walking_s, walking_hours, levels (`rotometer_core::stats::ParticipantSummary`).
    #[serde(flatten)]
    pub summary: ParticipantSummary,
}

async fn participant_summaries(
    st: &AppState,
    study: &str,
    cohort: Option<&str>,
    participant: Option<&str>,
) -> ApiResult<Vec<ParticipantSummaryView>> {
    let rows = db::summaries::participant_levels(&st.pool, study, cohort, participant).await?;
    group(rows)
        .into_iter()
        .map(|p| {
            let summary = stats::pooled_participant_summary(p.recordings, p.walking_s, &p.levels).map_err(stats_err)?;
            Ok(ParticipantSummaryView {
                participant_id: p.participant_id,
                code: p.code,
                cohort_id: p.cohort_id,
                summary,
            })
        })
        .collect()
}

/// All of a participant's analysed recordings pooled: counts per level and direction, LI with
/// a two-sided binomial p-value, counts per hour of walking, number of recordings and walking
/// hours.
#[utoipa::path(get, path = "/api/v1/studies/{study}/participants/{participant}/summary", operation_id = "summaries_participant", tag = "summaries",
    params(("study" = String, Path, description = "study id"), ("participant" = String, Path, description = "participant id")),
    responses((status = 200, description = "the participant's laterality summary", body = ParticipantSummaryView)))]
pub async fn participant(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, p)): Path<(String, String)>,
) -> ApiResult<Json<ParticipantSummaryView>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let row = db::participants::get(&st.pool, &study, &p)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("participant '{p}'")))?;
    let mut v = participant_summaries(&st, &study, None, Some(&p)).await?;
    match v.pop() {
        Some(s) => Ok(Json(s)),
        None => Ok(Json(ParticipantSummaryView {
            participant_id: row.id,
            code: row.code,
            cohort_id: row.cohort_id,
            summary: stats::participant_summary(&[]).map_err(stats_err)?,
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
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/cohorts/{cohort}/summary", operation_id = "summaries_cohort", tag = "summaries",
    params(("study" = String, Path, description = "study id"), ("cohort" = String, Path, description = "cohort id")),
    responses((status = 200, description = "the cohort's laterality summary", body = CohortSummaryView)))]
pub async fn cohort(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, c)): Path<(String, String)>,
) -> ApiResult<Json<CohortSummaryView>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let cohort = db::cohorts::get(&st.pool, &study, &c)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("cohort '{c}'")))?;
    let parts = participant_summaries(&st, &study, Some(&c), None).await?;
    let sums: Vec<ParticipantSummary> = parts.iter().map(|p| p.summary.clone()).collect();
    let summary = stats::cohort_summary(&sums).map_err(stats_err)?;
    Ok(Json(CohortSummaryView {
        cohort_id: cohort.id,
        name: cohort.name,
        summary,
        participant_summaries: parts,
    }))
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct CompareQuery {
    /// Cohort A id.
    pub a: String,
    /// Cohort B id.
    pub b: String,
}

/// Comparison of two cohorts per level.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ComparisonView {
    pub cohort_a: String,
    pub cohort_b: String,
    /// participants_a, participants_b, levels (`rotometer_core::stats::CohortComparison`).
    #[serde(flatten)]
    pub comparison: CohortComparison,
}

/// Wilcoxon rank-sum (Mann–Whitney U) test of the LIs of cohort `a` against cohort `b`, per level.
#[utoipa::path(get, path = "/api/v1/studies/{study}/compare", operation_id = "summaries_compare", tag = "summaries", params(("study" = String, Path, description = "study id"), CompareQuery),
    responses((status = 200, description = "the comparison of the two cohorts", body = ComparisonView)))]
pub async fn compare(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<CompareQuery>,
) -> ApiResult<Json<ComparisonView>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    for c in [&q.a, &q.b] {
        if db::cohorts::get(&st.pool, &study, c).await?.is_none() {
            return Err(ApiError::not_found(format_args!("cohort '{c}'")));
        }
    }
    let a: Vec<ParticipantSummary> = participant_summaries(&st, &study, Some(&q.a), None)
        .await?
        .into_iter()
        .map(|p| p.summary)
        .collect();
    let b: Vec<ParticipantSummary> = participant_summaries(&st, &study, Some(&q.b), None)
        .await?
        .into_iter()
        .map(|p| p.summary)
        .collect();
    let comparison = stats::compare_cohorts(&a, &b).map_err(stats_err)?;
    Ok(Json(ComparisonView {
        cohort_a: q.a,
        cohort_b: q.b,
        comparison,
    }))
}

/// Every participant's summary in the study (for the summary export).
pub async fn all_participants(st: &AppState, study: &str) -> ApiResult<Vec<ParticipantSummaryView>> {
    participant_summaries(st, study, None, None).await
}
