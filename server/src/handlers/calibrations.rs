//! `/api/v1/devices/{device}/calibrations`: immutable profile versions.

use super::devices::device_for;
use super::{PageQuery, Paged};
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, calibrations::ProfileRow, jobs::Job};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Path, Query};
use axum::Json;
use axum::body::Body;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode, header};
use rotometer_core::calibration::CalibrationProfile;
use serde::{Deserialize, Serialize};

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct CreateQuery {
    /// Validity start (RFC 3339 or a date). Default: the profile's `calibrated_at` (JSON) or
    /// the session's start time, else now.
    pub valid_from: Option<String>,
    /// Validity end (exclusive); default open-ended.
    pub valid_to: Option<String>,
    /// Session file name (sessions only; errors name it).
    pub file_name: Option<String>,
    /// Whole turns per rotation block in the protocol (sessions only; default 10), as
    /// `rotometer calibrate --turns`.
    pub turns: Option<u32>,
    /// Also fit a soft-iron ellipsoid (sessions only), as `rotometer calibrate --soft-iron`.
    pub soft_iron: Option<bool>,
    /// Make magnetometer findings fatal (sessions only), as `--require-magnetometer`.
    pub require_magnetometer: Option<bool>,
}

/// Answer of a calibration upload: the new profile (JSON), or the job computing it (session).
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CalibrationCreated {
    pub profile: Option<ProfileRow>,
    pub job: Option<Job>,
}

/// A profile version with its JSON and quality report.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ProfileView {
    #[serde(flatten)]
    pub row: ProfileRow,
    #[schema(value_type = Object)]
    pub profile: serde_json::Value,
    #[schema(value_type = Option<Object>)]
    pub quality: Option<serde_json::Value>,
}

fn norm_opt(v: Option<&str>, name: &str) -> ApiResult<Option<String>> {
    v.map(|s| {
        crate::timeutil::normalize(s)
            .ok_or_else(|| ApiError::bad_request(format!("{name}: '{s}' is not a date or RFC 3339 instant")))
    })
    .transpose()
}

/// Adds a calibration profile version. `Content-Type: application/json` = a profile JSON
/// (stored at once, 201 with `profile`); any other body = a raw calibration session (any
/// recording format), streamed, checked like a recording upload (422 with every problem), and
/// fitted by a `calibrate` job (201 with `job`); the job's success adds the profile version,
/// a session failing its checks fails the job with the reasons.
#[utoipa::path(post, path = "/api/v1/devices/{device}/calibrations", operation_id = "calibrations_create", tag = "calibrations", params(("device" = String, Path, description = "device id"), CreateQuery,
        ("X-Content-SHA256" = Option<String>, Header, nullable = false, pattern = "^[0-9A-Fa-f]{64}$", description = "for a session file: SHA-256 of its bytes as 64 hex digits (optional); a mismatch is refused with 422 digest-mismatch")),
    request_body(description = "`application/json`: a profile as `rotometer calibrate` writes it; any other Content-Type: a calibration session in any recording format, streamed",
        content((Object = "application/json"), (crate::openapi::FileBytes = "application/octet-stream"))),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 201, description = "the calibration profile or its calibration job", body = CalibrationCreated), (status = 422, description = "input not usable; `issues` says where and why (problem+json)", body = crate::error::Problem)))]
pub async fn create(
    State(st): State<AppState>,
    auth: Auth,
    Path(device): Path<String>,
    Query(q): Query<CreateQuery>,
    headers: HeaderMap,
    body: Body,
) -> ApiResult<(StatusCode, Json<CalibrationCreated>)> {
    let dev = device_for(&st, &auth, &device, Role::Uploader).await?;
    let valid_from = norm_opt(q.valid_from.as_deref(), "valid_from")?;
    let valid_to = norm_opt(q.valid_to.as_deref(), "valid_to")?;
    let is_json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if is_json {
        let bytes = axum::body::to_bytes(body, st.config.max_json_bytes)
            .await
            .map_err(|_| {
                ApiError::PayloadTooLarge(format!(
                    "a profile JSON may have at most {} bytes",
                    st.config.max_json_bytes
                ))
            })?;
        let text = std::str::from_utf8(&bytes).map_err(|_| ApiError::bad_request("the profile is not UTF-8"))?;
        let profile = CalibrationProfile::from_json(text)?;
        profile.applier()?;
        if let Some(id) = profile.device_id.as_deref()
            && id != dev.serial
        {
            return Err(ApiError::Unprocessable {
                detail: format!("the profile is for device '{id}', not '{}'", dev.serial),
                issues: Vec::new(),
            });
        }
        let valid_from = valid_from
            .or_else(|| profile.calibrated_at.as_deref().and_then(crate::timeutil::normalize))
            .unwrap_or_else(db::now_text);
        if let Some(to) = &valid_to
            && *to <= valid_from
        {
            return Err(ApiError::bad_request("valid_to must be after valid_from"));
        }
        let quality = profile.quality.as_ref().map(|q| q.to_string());
        let mut tx = db::begin_write(&st.pool).await?;
        let row = db::calibrations::insert(
            &mut tx,
            &db::calibrations::NewProfile {
                device_id: &dev.id,
                valid_from: &valid_from,
                valid_to: valid_to.as_deref(),
                source: "json",
                session_sha256: None,
                profile_json: text,
                quality_json: quality.as_deref(),
                magnetometer_passed: profile.magnetometer_passed(),
            },
        )
        .await?;
        db::audit::append(
            &mut *tx,
            &auth.actor(),
            "calibration.create",
            Some(&dev.study_id),
            Some(&row.id),
            Some(&serde_json::json!({"device_id": dev.id, "version": row.version})),
        )
        .await?;
        tx.commit().await?;
        return Ok((
            StatusCode::CREATED,
            Json(CalibrationCreated {
                profile: Some(row),
                job: None,
            }),
        ));
    }

    if !crate::analysis::SESSION_CALIBRATION_AVAILABLE {
        return Err(ApiError::NotImplemented(
            "computing profiles from calibration sessions is not in this build yet; upload a profile JSON (Content-Type: application/json)".into(),
        ));
    }
    if q.turns == Some(0) {
        return Err(ApiError::bad_request("turns must be at least 1"));
    }
    if let (Some(from), Some(to)) = (&valid_from, &valid_to)
        && to <= from
    {
        return Err(ApiError::bad_request("valid_to must be after valid_from"));
    }
    let staged = crate::upload::stage_body(&st, &headers, body).await?;
    // Check the whole file before anything is stored or queued, as for recordings.
    // After staging, under a CPU permit: a session is minutes of data, the check is short.
    let path = staged.path().to_path_buf();
    let name = q.file_name.clone().unwrap_or_else(|| "session".to_string());
    let inspection = crate::jobs::on_cpu(&st, move || {
        crate::analysis::inspect(&path, &name, Some(crate::analysis::MAX_SESSION_SAMPLES))
    })
    .await
    .map_err(ApiError::Internal)?
    .map_err(ApiError::from)?;
    if let Some(id) = inspection.device_serial.as_deref()
        && id != dev.serial
    {
        return Err(ApiError::Unprocessable {
            detail: format!("the session is of device '{id}', not '{}'", dev.serial),
            issues: Vec::new(),
        });
    }
    let params = crate::jobs::calibrate::CalibrateParams {
        valid_from,
        valid_to,
        file_name: q.file_name.clone(),
        options: crate::analysis::SessionOptions {
            turns: q.turns,
            soft_iron: q.soft_iron.unwrap_or(false),
            require_magnetometer: q.require_magnetometer.unwrap_or(false),
        },
    };
    let params_json = serde_json::to_string(&params).map_err(|e| ApiError::Internal(e.into()))?;
    // From the commit until the job row is written, no delete may count this object's references.
    let refs = st.objects.adding().await;
    let committed = st.store.commit(staged).await?;
    let outcome = async {
        let mut tx = db::begin_write(&st.pool).await?;
        let job = db::jobs::insert(
            &mut *tx,
            &db::jobs::NewJob {
                kind: db::jobs::KIND_CALIBRATE,
                study_id: &dev.study_id,
                recording_id: None,
                device_id: Some(&dev.id),
                input_key: Some(&committed.key),
                params_json: &params_json,
                method: None,
                algorithm_version: rotometer_core::report::ALGORITHM_VERSION,
                max_attempts: st.config.job_max_attempts as i64,
            },
        )
        .await?;
        db::audit::append(
            &mut *tx,
            &auth.actor(),
            "calibration.session_upload",
            Some(&dev.study_id),
            Some(&job.id),
            Some(&serde_json::json!({"device_id": dev.id, "sha256": committed.key})),
        )
        .await?;
        tx.commit().await?;
        Ok::<_, ApiError>(job)
    }
    .await;
    if outcome.is_err() && committed.created {
        refs.drop_if_orphan(&st.pool, &*st.store, &committed.key).await;
    }
    drop(refs);
    let job = outcome?;
    st.jobs.wake();
    Ok((
        StatusCode::CREATED,
        Json(CalibrationCreated {
            profile: None,
            job: Some(job),
        }),
    ))
}

#[utoipa::path(get, path = "/api/v1/devices/{device}/calibrations", operation_id = "calibrations_list", tag = "calibrations", params(("device" = String, Path, description = "device id"), PageQuery),
    responses((status = 200, description = "one page of the device's calibration profiles", body = Paged<ProfileRow>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(device): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Paged<ProfileRow>>> {
    let dev = device_for(&st, &auth, &device, Role::Viewer).await?;
    let page = q.page()?;
    Ok(Json(Paged::new(
        db::calibrations::list(&st.pool, &dev.id, page).await?,
        page,
    )))
}

#[utoipa::path(get, path = "/api/v1/devices/{device}/calibrations/{calibration}", operation_id = "calibrations_get", tag = "calibrations",
    params(("device" = String, Path, description = "device id"), ("calibration" = String, Path, description = "calibration profile id")),
    responses((status = 200, description = "the calibration profile with its quality report", body = ProfileView)))]
pub async fn get(
    State(st): State<AppState>,
    auth: Auth,
    Path((device, cal)): Path<(String, String)>,
) -> ApiResult<Json<ProfileView>> {
    let dev = device_for(&st, &auth, &device, Role::Viewer).await?;
    let row = db::calibrations::get(&st.pool, &dev.id, &cal)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("calibration profile '{cal}'")))?;
    let profile = serde_json::from_str(&row.profile_json).map_err(|e| ApiError::Internal(e.into()))?;
    let quality = row.quality_json.as_deref().and_then(|q| serde_json::from_str(q).ok());
    Ok(Json(ProfileView { row, profile, quality }))
}
