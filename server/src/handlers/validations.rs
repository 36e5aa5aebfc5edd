//! Validation on a known path (docs/validation.md, docs/server.md): stored reference paths
//! (`/api/v1/studies/{study}/reference-paths`) and validations of a study's recordings against
//! one of them (`/api/v1/studies/{study}/validations`, `/api/v1/validations/{id}`), computed by
//! a `validate` job.

use super::{PageQuery, Paged, study_for};
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, jobs::Job, reference_paths::ReferencePathRow, validations::ValidationRow};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use crate::jobs::validate::ValidateParams;
use axum::body::Body;
use axum::extract::State;
use axum::http::StatusCode;
use rotometer_core::counter::CounterParams;
use rotometer_core::orientation::Method;
use rotometer_core::validation::align::AlignFeature;
use rotometer_core::validation::path::DEFAULT_PROFILE_RATE_HZ;
use rotometer_core::validation::{PathElement, ReferencePath, ReferenceSummary};
use serde::{Deserialize, Serialize};

/// Most recordings one validation may name (the paper had 8 subjects; a few dozen recordings
/// of a 15-minute path take minutes to analyse with four methods each).
pub const MAX_VALIDATION_RECORDINGS: usize = 100;

/// A stored reference path with what follows from it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ReferencePathView {
    #[serde(flatten)]
    pub row: ReferencePathRow,
    pub description: String,
    /// Number of legs and turns in `elements`.
    pub legs: usize,
    pub turns: usize,
    /// Length of the path's reference heading profile, s.
    pub duration_s: f64,
    /// Reference counts per level ("90" … "360"): `{left, right}` — the counters run on the
    /// reference heading profile at the default alignment rate (5 Hz).
    #[schema(value_type = Object)]
    pub reference_counts: serde_json::Value,
    /// The reference path JSON as stored (single reads only).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Object>)]
    pub path: Option<serde_json::Value>,
}

/// The label stored paths carry in error messages.
const UPLOAD_LABEL: &str = "reference path";

fn path_view(row: ReferencePathRow, with_path: bool) -> ApiResult<ReferencePathView> {
    let path = ReferencePath::from_json(&row.json, UPLOAD_LABEL).map_err(|e| ApiError::Internal(e.into()))?;
    let profile = path.profile(DEFAULT_PROFILE_RATE_HZ, &CounterParams::default());
    let summary = ReferenceSummary::of(&path, &profile);
    let legs = path
        .elements
        .iter()
        .filter(|e| matches!(e, PathElement::Leg { .. }))
        .count();
    let counts = serde_json::to_value(&summary.counts).map_err(|e| ApiError::Internal(e.into()))?;
    let json = if with_path {
        Some(serde_json::from_str(&row.json).map_err(|e| ApiError::Internal(e.into()))?)
    } else {
        None
    };
    Ok(ReferencePathView {
        description: path.description.clone(),
        legs,
        turns: path.elements.len() - legs,
        duration_s: summary.duration_s,
        reference_counts: counts,
        path: json,
        row,
    })
}

/// Stores a reference path (study uploader). The body is the reference path JSON of
/// docs/validation.md; a path the format refuses is 422 with the JSON path of the offending
/// value (e.g. `elements[3].duration_s`).
#[utoipa::path(post, path = "/api/v1/studies/{study}/reference-paths", operation_id = "validations_create_path", tag = "validations",
    request_body(content = Object, description = "a reference path JSON (docs/validation.md)", content_type = "application/json"),
    params(("study" = String, Path, description = "study id")),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 201, description = "the stored reference path", body = ReferencePathView), (status = 422, description = "input not usable; `issues` says where and why (problem+json)", body = crate::error::Problem)))]
pub async fn create_path(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    body: Body,
) -> ApiResult<(StatusCode, Json<ReferencePathView>)> {
    study_for(&st, &auth, &study, Role::Uploader).await?;
    let bytes = axum::body::to_bytes(body, st.config.max_json_bytes)
        .await
        .map_err(|_| {
            ApiError::PayloadTooLarge(format!(
                "a reference path may have at most {} bytes",
                st.config.max_json_bytes
            ))
        })?;
    let text = std::str::from_utf8(&bytes).map_err(|_| ApiError::bad_request("the reference path is not UTF-8"))?;
    let path = ReferencePath::from_json(text, UPLOAD_LABEL)?;
    let mut tx = db::begin_write(&st.pool).await?;
    let row = db::reference_paths::insert(&mut *tx, &study, &path.name, text, Some(&auth.token_id)).await?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "reference_path.create",
        Some(&study),
        Some(&row.id),
        Some(&serde_json::json!({"name": path.name})),
    )
    .await?;
    tx.commit().await?;
    Ok((StatusCode::CREATED, Json(path_view(row, false)?)))
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/reference-paths", operation_id = "validations_list_paths", tag = "validations", params(("study" = String, Path, description = "study id"), PageQuery),
    responses((status = 200, description = "one page of the study's reference paths", body = Paged<ReferencePathView>)))]
pub async fn list_paths(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Paged<ReferencePathView>>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let page = q.page()?;
    let items = db::reference_paths::list(&st.pool, &study, page)
        .await?
        .into_iter()
        .map(|r| path_view(r, false))
        .collect::<ApiResult<Vec<_>>>()?;
    Ok(Json(Paged::new(items, page)))
}

/// One reference path, with the stored JSON as `path`.
#[utoipa::path(get, path = "/api/v1/studies/{study}/reference-paths/{reference_path}", operation_id = "validations_get_path", tag = "validations",
    params(("study" = String, Path, description = "study id"), ("reference_path" = String, Path, description = "reference path id")),
    responses((status = 200, description = "the reference path", body = ReferencePathView), (status = 404, description = "not found, or not visible to this token (problem+json)", body = crate::error::Problem)))]
pub async fn get_path(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, id)): Path<(String, String)>,
) -> ApiResult<Json<ReferencePathView>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let row = db::reference_paths::get(&st.pool, &study, &id)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("reference path '{id}'")))?;
    Ok(Json(path_view(row, true)?))
}

/// What a validation compares. Every field but the two ids has the default of
/// `rotometer validate`.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ValidationRequest {
    pub reference_path_id: Option<String>,
    /// Recording ids of this study, in the report's order (at most 100, no repeats).
    #[serde(default)]
    #[schema(required = true, min_items = 1, max_items = 100)]
    pub recordings: Vec<String>,
    /// `marg`, `imu`, `mag`, `raw`; default marg,imu,mag,raw when every recording has a
    /// magnetometer, else imu,raw.
    #[schema(value_type = Option<Vec<String>>)]
    pub methods: Option<Vec<Method>>,
    #[schema(value_type = Option<String>)]
    pub align_method: Option<Method>,
    pub tolerance_s: Option<f64>,
    pub band_fraction: Option<f64>,
    pub align_rate_hz: Option<f64>,
    /// `turn_rate` (default) or `heading`.
    #[schema(value_type = Option<String>)]
    pub align_on: Option<AlignFeature>,
}

/// A validation: what it compares, its job's state and, once done, the report.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ValidationView {
    pub id: String,
    pub study_id: String,
    pub reference_path_id: String,
    /// Recording ids, in the report's order.
    pub recordings: Vec<String>,
    pub params: ValidateParams,
    pub job_id: String,
    /// The job's state (`queued`, `running`, `succeeded`, `failed`, `dead`).
    pub state: String,
    /// Why the job failed, when it did.
    pub error: Option<String>,
    /// The `rotometer validate --json` document for the same files and options; `null` until
    /// the job succeeded.
    #[schema(value_type = Option<Object>)]
    pub report: Option<serde_json::Value>,
    pub created_at: String,
    pub created_by: Option<String>,
}

/// `201` answer of a new validation.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ValidationCreated {
    pub validation: ValidationView,
    pub job: Job,
}

fn view(v: ValidationRow, job: &Job) -> ApiResult<ValidationView> {
    let internal = |e: serde_json::Error| ApiError::Internal(e.into());
    Ok(ValidationView {
        recordings: serde_json::from_str(&v.recording_ids_json).map_err(internal)?,
        params: serde_json::from_str(&v.params_json).map_err(internal)?,
        report: v
            .report_json
            .as_deref()
            .map(serde_json::from_str)
            .transpose()
            .map_err(internal)?,
        state: job.state.clone(),
        error: job.error.clone(),
        id: v.id,
        study_id: v.study_id,
        reference_path_id: v.reference_path_id,
        job_id: v.job_id,
        created_at: v.created_at,
        created_by: v.created_by,
    })
}

/// Starts a validation of recordings of this study against one of its reference paths (study
/// uploader): 201 with the validation and its `validate` job. A recording or reference path
/// the study does not have is 404, like every other id of another study.
#[utoipa::path(post, path = "/api/v1/studies/{study}/validations", operation_id = "validations_create", tag = "validations", request_body = ValidationRequest,
    params(("study" = String, Path, description = "study id")),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 201, description = "the new validation and its job", body = ValidationCreated), (status = 400, description = "bad request (problem+json)", body = crate::error::Problem),
        (status = 404, description = "not found, or not visible to this token (problem+json)", body = crate::error::Problem)))]
pub async fn create(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    body: Result<Json<ValidationRequest>, ApiError>,
) -> ApiResult<(StatusCode, Json<ValidationCreated>)> {
    study_for(&st, &auth, &study, Role::Uploader).await?;
    let Json(body) = body?;
    let path_id = super::required(&body.reference_path_id, "reference_path_id")?;
    if body.recordings.is_empty() {
        return Err(ApiError::bad_request(
            "field 'recordings' must name at least one recording",
        ));
    }
    if body.recordings.len() > MAX_VALIDATION_RECORDINGS {
        return Err(ApiError::bad_request(format!(
            "field 'recordings' may name at most {MAX_VALIDATION_RECORDINGS} recordings"
        )));
    }
    for (i, r) in body.recordings.iter().enumerate() {
        if body.recordings[..i].contains(r) {
            return Err(ApiError::bad_request(format!(
                "field 'recordings' names recording '{r}' twice"
            )));
        }
    }
    let d = ValidateParams::default();
    let params = ValidateParams {
        methods: body.methods.clone().unwrap_or_default(),
        align_method: body.align_method,
        tolerance_s: body.tolerance_s.unwrap_or(d.tolerance_s),
        band_fraction: body.band_fraction.unwrap_or(d.band_fraction),
        align_rate_hz: body.align_rate_hz.unwrap_or(d.align_rate_hz),
        align_on: body.align_on.unwrap_or(d.align_on),
    };
    params.check().map_err(ApiError::BadRequest)?;
    if body.methods.as_ref().is_some_and(|m| m.is_empty()) {
        return Err(ApiError::bad_request(
            "field 'methods' must name at least one method (or be left out for the default)",
        ));
    }
    for (i, m) in params.methods.iter().enumerate() {
        if params.methods[..i].contains(m) {
            return Err(ApiError::bad_request(format!("field 'methods' names '{m}' twice")));
        }
    }
    let path = db::reference_paths::get(&st.pool, &study, path_id)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("reference path '{path_id}'")))?;
    for r in &body.recordings {
        db::recordings::get_any(&st.pool, r)
            .await?
            .filter(|rec| rec.study_id == study)
            .ok_or_else(|| ApiError::not_found(format_args!("recording '{r}'")))?;
    }
    let internal = |e: serde_json::Error| ApiError::Internal(e.into());
    let params_json = serde_json::to_string(&params).map_err(internal)?;
    let recordings_json = serde_json::to_string(&body.recordings).map_err(internal)?;
    let mut tx = db::begin_write(&st.pool).await?;
    let job = db::jobs::insert(
        &mut *tx,
        &db::jobs::NewJob {
            kind: db::jobs::KIND_VALIDATE,
            study_id: &study,
            recording_id: None,
            device_id: None,
            input_key: None,
            params_json: &params_json,
            method: params.align_method.map(|m| m.name()),
            algorithm_version: rotometer_core::report::ALGORITHM_VERSION,
            max_attempts: st.config.job_max_attempts as i64,
        },
    )
    .await?;
    let v = db::validations::insert(
        &mut *tx,
        &db::validations::NewValidation {
            study_id: &study,
            reference_path_id: &path.id,
            job_id: &job.id,
            recording_ids_json: &recordings_json,
            params_json: &params_json,
            created_by: Some(&auth.token_id),
        },
    )
    .await?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "validation.create",
        Some(&study),
        Some(&v.id),
        Some(&serde_json::json!({"job_id": job.id, "reference_path_id": path.id, "recordings": body.recordings})),
    )
    .await?;
    tx.commit().await?;
    st.jobs.wake();
    let validation = view(v, &job)?;
    Ok((StatusCode::CREATED, Json(ValidationCreated { validation, job })))
}

/// Validations of a study, oldest first, with their reports.
#[utoipa::path(get, path = "/api/v1/studies/{study}/validations", operation_id = "validations_list", tag = "validations", params(("study" = String, Path, description = "study id"), PageQuery),
    responses((status = 200, description = "one page of the study's validations", body = Paged<ValidationView>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Paged<ValidationView>>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let page = q.page()?;
    let mut items = Vec::new();
    for v in db::validations::list(&st.pool, &study, page).await? {
        let job = db::jobs::get(&st.pool, &v.job_id)
            .await?
            .ok_or_else(|| ApiError::Internal(anyhow::anyhow!("validation {} without its job", v.id)))?;
        items.push(view(v, &job)?);
    }
    Ok(Json(Paged::new(items, page)))
}

/// One validation (study viewer): `report` is the `rotometer validate --json` document once
/// its job succeeded.
#[utoipa::path(get, path = "/api/v1/validations/{validation}", operation_id = "validations_get", tag = "validations",
    params(("validation" = String, Path, description = "validation id")),
    responses((status = 200, description = "the validation and, once computed, its report", body = ValidationView), (status = 404, description = "not found, or not visible to this token (problem+json)", body = crate::error::Problem)))]
pub async fn get(State(st): State<AppState>, auth: Auth, Path(id): Path<String>) -> ApiResult<Json<ValidationView>> {
    let not_found = || ApiError::not_found(format_args!("validation '{id}'"));
    let v = db::validations::get_any(&st.pool, &id).await?.ok_or_else(not_found)?;
    auth.require(&v.study_id, Role::Viewer).map_err(|e| match e {
        ApiError::NotFound(_) => not_found(),
        other => other,
    })?;
    let job = db::jobs::get(&st.pool, &v.job_id)
        .await?
        .ok_or_else(|| ApiError::Internal(anyhow::anyhow!("validation {id} without its job")))?;
    Ok(Json(view(v, &job)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refusal(text: &str) -> (String, rotometer_core::Issue) {
        let e = ReferencePath::from_json(text, UPLOAD_LABEL).unwrap_err();
        match ApiError::from(e) {
            ApiError::Unprocessable { detail, mut issues } => {
                assert_eq!(issues.len(), 1, "{detail}");
                (detail, issues.remove(0))
            }
            other => panic!("not a 422: {other}"),
        }
    }

    /// docs/server.md: the 422 issue's `field` is the JSON path of the value — for a misspelt
    /// field too (serde's refusal of `duraton_s` gave an issue without `field`).
    #[test]
    fn a_refused_reference_path_names_the_json_path_of_the_field() {
        let text = r#"{"name": "x", "elements": [
            {"kind": "leg", "duration_s": 10},
            {"kind": "turn", "angle_deg": -90},
            {"kind": "leg", "duraton_s": 5}
        ]}"#;
        let (detail, issue) = refusal(text);
        assert_eq!(issue.at.file, UPLOAD_LABEL);
        assert_eq!(issue.at.field.as_deref(), Some("elements[2].duraton_s"), "{detail}");
        assert!(issue.at.line.is_some(), "{detail}");
        assert!(
            issue.reason.contains("unknown field `duraton_s`") && issue.reason.contains("`distance_m`"),
            "{}",
            issue.reason
        );
        assert!(detail.contains("elements[2].duraton_s"), "{detail}");
        // The problem as sent: `issues[0].field` in the JSON.
        let json = serde_json::to_value(&issue).unwrap();
        assert_eq!(json["field"], "elements[2].duraton_s", "{json}");

        // A value the checks refuse keeps its path; text that is no JSON has none.
        let (_, issue) = refusal(r#"{"name":"x","elements":[{"kind":"leg","distance_m":-3}]}"#);
        assert_eq!(issue.at.field.as_deref(), Some("elements[0].distance_m"));
        let (_, issue) = refusal("{");
        assert_eq!(issue.at.field, None);
    }
}
