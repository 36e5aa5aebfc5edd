//! `/api/v1/studies`.

use super::{PageQuery, Paged, study_for};
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, studies::Study};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use axum::http::StatusCode;
use serde::Deserialize;

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StudyFields {
    pub name: Option<String>,
    pub description: Option<String>,
}

/// Creates a study (server admin). The creating token becomes its admin.
#[utoipa::path(post, path = "/api/v1/studies", operation_id = "studies_create", tag = "studies", request_body = StudyFields,
    responses((status = 201, description = "the new study", body = Study), (status = 403, description = "the token's role does not allow this (problem+json)", body = crate::error::Problem)))]
pub async fn create(
    State(st): State<AppState>,
    auth: Auth,
    body: Result<Json<StudyFields>, ApiError>,
) -> ApiResult<(StatusCode, Json<Study>)> {
    auth.require_server_admin()?;
    let Json(body) = body?;
    let name = super::required(&body.name, "name")?;
    let mut tx = db::begin_write(&st.pool).await?;
    let study = db::studies::insert(&mut *tx, name, body.description.as_deref()).await?;
    db::tokens::set_role(&mut *tx, &auth.token_id, &study.id, Role::Admin.as_str()).await?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "study.create",
        Some(&study.id),
        Some(&study.id),
        Some(&serde_json::json!({"name": name})),
    )
    .await?;
    tx.commit().await?;
    Ok((StatusCode::CREATED, Json(study)))
}

/// Studies the token can see.
#[utoipa::path(get, path = "/api/v1/studies", operation_id = "studies_list", tag = "studies", params(PageQuery),
    responses((status = 200, description = "one page of the studies visible to the token", body = Paged<Study>)))]
pub async fn list(State(st): State<AppState>, auth: Auth, Query(q): Query<PageQuery>) -> ApiResult<Json<Paged<Study>>> {
    let page = q.page()?;
    let items = if auth.server_admin {
        db::studies::list_all(&st.pool, page).await?
    } else {
        db::studies::list_for_token(&st.pool, &auth.token_id, page).await?
    };
    Ok(Json(Paged::new(items, page)))
}

#[utoipa::path(get, path = "/api/v1/studies/{study}", operation_id = "studies_get", tag = "studies",
    params(("study" = String, Path, description = "study id")),
    responses((status = 200, description = "the study", body = Study), (status = 404, description = "not found, or not visible to this token (problem+json)", body = crate::error::Problem)))]
pub async fn get(State(st): State<AppState>, auth: Auth, Path(study): Path<String>) -> ApiResult<Json<Study>> {
    Ok(Json(study_for(&st, &auth, &study, Role::Viewer).await?))
}

/// Renames / re-describes a study (study admin).
#[utoipa::path(patch, path = "/api/v1/studies/{study}", operation_id = "studies_update", tag = "studies", request_body = StudyFields,
    params(("study" = String, Path, description = "study id")),
    responses((status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 200, description = "the updated study", body = Study)))]
pub async fn update(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    body: Result<Json<StudyFields>, ApiError>,
) -> ApiResult<Json<Study>> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let Json(body) = body?;
    if body.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        return Err(ApiError::bad_request("field 'name' must not be blank"));
    }
    let mut tx = db::begin_write(&st.pool).await?;
    let s = db::studies::update(&mut *tx, &study, body.name.as_deref(), body.description.as_deref())
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("study '{study}'")))?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "study.update",
        Some(&study),
        Some(&study),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok(Json(s))
}

/// `?after=&limit=` of the audit log.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct AuditQuery {
    /// Entries after this sequence number (default 0).
    #[param(minimum = 0)]
    pub after: Option<i64>,
    /// At most this many (default 100, at most 1000).
    #[param(minimum = 1, maximum = 1000)]
    pub limit: Option<i64>,
}

/// The study's audit log (study admin).
#[utoipa::path(get, path = "/api/v1/studies/{study}/audit", operation_id = "studies_audit", tag = "studies", params(("study" = String, Path, description = "study id"), AuditQuery),
    responses((status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 200, description = "audit entries, oldest first", body = Vec<db::audit::AuditEntry>)))]
pub async fn audit(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<AuditQuery>,
) -> ApiResult<Json<Vec<db::audit::AuditEntry>>> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    // The same bounds as every list (400 outside them, as the document declares).
    let page = PageQuery {
        limit: q.limit,
        offset: None,
    }
    .page()?;
    let after = q.after.unwrap_or(0);
    if after < 0 {
        return Err(ApiError::bad_request(format!("after must be ≥ 0, got {after}")));
    }
    Ok(Json(
        db::audit::list_for_study(&st.pool, &study, after, page.limit).await?,
    ))
}
