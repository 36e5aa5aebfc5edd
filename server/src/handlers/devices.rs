//! `/api/v1/studies/{study}/devices`.

use super::{PageQuery, Paged, conflict, study_for};
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, devices::Device};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use axum::http::StatusCode;
use rotometer_core::mounting::MountingSpec;
use serde::Deserialize;

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DeviceFields {
    /// Serial / device id as the logger reports it (required on create, fixed afterwards).
    pub serial: Option<String>,
    pub model: Option<String>,
    /// `auto` (default) or three signed sensor axes for body x,y,z, e.g. `-z,y,x`.
    pub mounting: Option<String>,
}

/// Validates a mounting description with the core's parser.
pub fn check_mounting(m: &str) -> ApiResult<()> {
    m.parse::<MountingSpec>()
        .map(|_| ())
        .map_err(|e| ApiError::bad_request(e.to_string()))
}

#[utoipa::path(post, path = "/api/v1/studies/{study}/devices", operation_id = "devices_create", tag = "devices", request_body = DeviceFields,
    params(("study" = String, Path, description = "study id")),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 201, description = "the new device", body = Device), (status = 409, description = "conflict (problem+json)", body = crate::error::Problem)))]
pub async fn create(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    body: Result<Json<DeviceFields>, ApiError>,
) -> ApiResult<(StatusCode, Json<Device>)> {
    study_for(&st, &auth, &study, Role::Uploader).await?;
    let Json(body) = body?;
    let serial = super::required(&body.serial, "serial")?.to_string();
    let mounting = body.mounting.as_deref().unwrap_or("auto");
    check_mounting(mounting)?;
    let mut tx = db::begin_write(&st.pool).await?;
    let d = db::devices::insert(&mut *tx, &study, &serial, body.model.as_deref(), mounting)
        .await
        .map_err(|e| conflict(e, || format!("device '{serial}' already exists in this study")))?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "device.create",
        Some(&study),
        Some(&d.id),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok((StatusCode::CREATED, Json(d)))
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/devices", operation_id = "devices_list", tag = "devices", params(("study" = String, Path, description = "study id"), PageQuery),
    responses((status = 200, description = "one page of the study's devices", body = Paged<Device>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Paged<Device>>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let page = q.page()?;
    Ok(Json(Paged::new(db::devices::list(&st.pool, &study, page).await?, page)))
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/devices/{device}", operation_id = "devices_get", tag = "devices",
    params(("study" = String, Path, description = "study id"), ("device" = String, Path, description = "device id")),
    responses((status = 200, description = "the device", body = Device)))]
pub async fn get(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, d)): Path<(String, String)>,
) -> ApiResult<Json<Device>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    db::devices::get(&st.pool, &study, &d)
        .await?
        .map(Json)
        .ok_or_else(|| ApiError::not_found(format_args!("device '{d}'")))
}

#[utoipa::path(patch, path = "/api/v1/studies/{study}/devices/{device}", operation_id = "devices_update", tag = "devices", request_body = DeviceFields,
    params(("study" = String, Path, description = "study id"), ("device" = String, Path, description = "device id")),
    responses((status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 200, description = "the updated device", body = Device)))]
pub async fn update(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, d)): Path<(String, String)>,
    body: Result<Json<DeviceFields>, ApiError>,
) -> ApiResult<Json<Device>> {
    study_for(&st, &auth, &study, Role::Uploader).await?;
    let Json(body) = body?;
    if body.serial.is_some() {
        return Err(ApiError::bad_request(
            "a device's serial cannot be changed; create a new device",
        ));
    }
    if let Some(m) = body.mounting.as_deref() {
        check_mounting(m)?;
    }
    let mut tx = db::begin_write(&st.pool).await?;
    let row = db::devices::update(&mut *tx, &study, &d, body.model.as_deref(), body.mounting.as_deref())
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("device '{d}'")))?;
    db::audit::append(&mut *tx, &auth.actor(), "device.update", Some(&study), Some(&d), None).await?;
    tx.commit().await?;
    Ok(Json(row))
}

/// Deletes a device nothing refers to — one registered by mistake (study admin; audited). A
/// device with recordings, calibration profiles or jobs is 409: its profiles are the history
/// that results cite, and the schema would delete them with it.
#[utoipa::path(delete, path = "/api/v1/studies/{study}/devices/{device}", operation_id = "devices_delete", tag = "devices",
    params(("study" = String, Path, description = "study id"), ("device" = String, Path, description = "device id")),
    responses((status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 204, description = "deleted"),
        (status = 409, description = "the device has recordings, calibration profiles or jobs (problem+json)", body = crate::error::Problem)))]
pub async fn delete(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, d)): Path<(String, String)>,
) -> ApiResult<StatusCode> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let mut tx = db::begin_write(&st.pool).await?;
    if db::devices::get(&mut *tx, &study, &d).await?.is_none() {
        return Err(ApiError::not_found(format_args!("device '{d}'")));
    }
    let (recordings, profiles, jobs) = db::devices::references(&mut *tx, &d).await?;
    if recordings + profiles + jobs > 0 {
        return Err(ApiError::Conflict(format!(
            "device '{d}' has {recordings} recording(s), {profiles} calibration profile(s) and {jobs} job(s); \
             it stays as their record"
        )));
    }
    db::devices::delete(&mut *tx, &study, &d).await?;
    db::audit::append(&mut *tx, &auth.actor(), "device.delete", Some(&study), Some(&d), None).await?;
    tx.commit().await?;
    Ok(StatusCode::NO_CONTENT)
}

/// Loads a device addressed without its study, checking the caller's role in its study.
pub async fn device_for(st: &AppState, auth: &Auth, device: &str, min: Role) -> ApiResult<Device> {
    let d = db::devices::get_any(&st.pool, device).await?;
    match d {
        Some(d) => {
            auth.require(&d.study_id, min).map_err(|e| match e {
                ApiError::NotFound(_) => ApiError::not_found(format_args!("device '{device}'")),
                other => other,
            })?;
            Ok(d)
        }
        None => Err(ApiError::not_found(format_args!("device '{device}'"))),
    }
}
