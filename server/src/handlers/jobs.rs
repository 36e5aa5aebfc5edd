//! `/api/v1/jobs/{job}` and `/api/v1/studies/{study}/jobs`.

use super::{Paged, study_for};
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, jobs::Job};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use serde::{Deserialize, Serialize};

/// A job with, once it succeeded, a short view of its result.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct JobView {
    #[serde(flatten)]
    pub job: Job,
    pub result: Option<JobResult>,
    /// For a `validate` job: the validation it computes (absent for other kinds).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub validation: Option<ValidationLink>,
}

/// Where a `validate` job's validation (and, once it succeeded, its report) is.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ValidationLink {
    pub id: String,
    pub url: String,
}

/// What a finished job produced.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct JobResult {
    pub id: String,
    /// Where the full result is.
    pub url: String,
    /// Counts per level ("90" … "360"): left, right, laterality_index.
    #[schema(value_type = Object)]
    pub counts: serde_json::Value,
    pub walking_s: f64,
    pub calibration_warning: Option<String>,
}

/// Loads a job, checking the caller's role in its study.
pub async fn job_for(st: &AppState, auth: &Auth, id: &str, min: Role) -> ApiResult<Job> {
    let job = db::jobs::get(&st.pool, id)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("job '{id}'")))?;
    auth.require(&job.study_id, min).map_err(|e| match e {
        ApiError::NotFound(_) => ApiError::not_found(format_args!("job '{id}'")),
        other => other,
    })?;
    Ok(job)
}

#[utoipa::path(get, path = "/api/v1/jobs/{job}", operation_id = "jobs_get", tag = "jobs",
    params(("job" = String, Path, description = "job id")),
    responses((status = 200, description = "the job and, once it succeeded, a short view of its result", body = JobView), (status = 404, description = "not found, or not visible to this token (problem+json)", body = crate::error::Problem)))]
pub async fn get(State(st): State<AppState>, auth: Auth, Path(id): Path<String>) -> ApiResult<Json<JobView>> {
    let job = job_for(&st, &auth, &id, Role::Viewer).await?;
    let result = match (&job.result_id, &job.recording_id) {
        (Some(rid), Some(rec)) => match db::results::get(&st.pool, rid).await? {
            Some(r) => {
                let report: serde_json::Value =
                    serde_json::from_str(&r.report_json).map_err(|e| ApiError::Internal(e.into()))?;
                Some(JobResult {
                    url: format!("/api/v1/recordings/{rec}/result?result={rid}"),
                    id: r.id,
                    counts: report.get("counts").cloned().unwrap_or_default(),
                    walking_s: r.walking_s,
                    calibration_warning: r.calibration_warning,
                })
            }
            None => None,
        },
        _ => None,
    };
    let validation = if job.kind == db::jobs::KIND_VALIDATE {
        db::validations::get_by_job(&st.pool, &job.id)
            .await?
            .map(|v| ValidationLink {
                url: format!("/api/v1/validations/{}", v.id),
                id: v.id,
            })
    } else {
        None
    };
    Ok(Json(JobView {
        job,
        result,
        validation,
    }))
}

/// The states of a job (its schema only; `list` checks `?state=` against [`STATES`]).
#[derive(Debug, utoipa::ToSchema)]
#[schema(rename_all = "lowercase")]
#[allow(dead_code)]
pub enum JobState {
    Queued,
    Running,
    Succeeded,
    Failed,
    Dead,
}

/// Every job state, as stored.
pub const STATES: [&str; 5] = ["queued", "running", "succeeded", "failed", "dead"];

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// Only jobs in this state.
    #[param(value_type = Option<JobState>)]
    pub state: Option<String>,
    /// Items per page (default 100, at most 1000).
    #[param(minimum = 1, maximum = 1000)]
    pub limit: Option<i64>,
    /// Items to skip (default 0).
    #[param(minimum = 0)]
    pub offset: Option<i64>,
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/jobs", operation_id = "jobs_list", tag = "jobs", params(("study" = String, Path, description = "study id"), ListQuery),
    responses((status = 200, description = "one page of the study's jobs", body = Paged<Job>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<ListQuery>,
) -> ApiResult<Json<Paged<Job>>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    if let Some(s) = q.state.as_deref()
        && !STATES.contains(&s)
    {
        return Err(ApiError::bad_request(format!(
            "state must be one of {}, got {s:?}",
            STATES.join(", ")
        )));
    }
    let page = super::PageQuery {
        limit: q.limit,
        offset: q.offset,
    }
    .page()?;
    Ok(Json(Paged::new(
        db::jobs::list_for_study(&st.pool, &study, q.state.as_deref(), page).await?,
        page,
    )))
}
