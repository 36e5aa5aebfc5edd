//! `/api/v1/studies/{study}/cohorts`.

use super::{PageQuery, Paged, conflict, study_for};
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, cohorts::Cohort};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use axum::http::StatusCode;
use serde::Deserialize;

/// Longest cohort name, characters.
pub const MAX_NAME_LEN: usize = 200;

/// The name as stored (NFC), or 422 naming the character that cannot be in one.
fn check_name(name: &str) -> ApiResult<String> {
    crate::names::normalize("name", name, crate::names::Spaces::Inner, MAX_NAME_LEN)
}

/// 409 when `name` looks like another cohort's name in the study, naming it.
async fn check_confusable(tx: &mut db::Tx, study: &str, name: &str, this: Option<&str>) -> ApiResult<()> {
    let existing = db::cohorts::names(&mut **tx, study).await?;
    let others = existing.iter().filter(|(id, _)| Some(id.as_str()) != this);
    if let Some(other) = crate::names::confusable_with(name, others.clone().map(|(_, n)| n.as_str())) {
        let id = others
            .clone()
            .find(|(_, n)| n == other)
            .map(|(id, _)| id.as_str())
            .unwrap_or("");
        return Err(ApiError::Conflict(format!(
            "cohort name '{name}' looks like the existing cohort '{other}' ({id}) on screen; choose a name that cannot be mistaken for it"
        )));
    }
    Ok(())
}

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CohortFields {
    pub name: Option<String>,
    pub description: Option<String>,
}

#[utoipa::path(post, path = "/api/v1/studies/{study}/cohorts", operation_id = "cohorts_create", tag = "cohorts", request_body = CohortFields,
    params(("study" = String, Path, description = "study id")),
    responses((status = 422, description = "a field holds a value it cannot mean (an invisible or look-alike character in a code or name, an unknown handedness …): `detail` and `issues` name the field and position (problem+json)", body = crate::error::Problem), (status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 201, description = "the new cohort", body = Cohort), (status = 409, description = "conflict (problem+json)", body = crate::error::Problem)))]
pub async fn create(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    body: Result<Json<CohortFields>, ApiError>,
) -> ApiResult<(StatusCode, Json<Cohort>)> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let Json(body) = body?;
    super::required(&body.name, "name")?;
    let name = check_name(body.name.as_deref().unwrap_or_default())?;
    let name = name.as_str();
    let mut tx = db::begin_write(&st.pool).await?;
    check_confusable(&mut tx, &study, name, None).await?;
    let c = db::cohorts::insert(&mut *tx, &study, name, body.description.as_deref())
        .await
        .map_err(|e| conflict(e, || format!("a cohort named '{name}' already exists in this study")))?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "cohort.create",
        Some(&study),
        Some(&c.id),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok((StatusCode::CREATED, Json(c)))
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/cohorts", operation_id = "cohorts_list", tag = "cohorts", params(("study" = String, Path, description = "study id"), PageQuery),
    responses((status = 200, description = "one page of the study's cohorts", body = Paged<Cohort>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Paged<Cohort>>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let page = q.page()?;
    Ok(Json(Paged::new(db::cohorts::list(&st.pool, &study, page).await?, page)))
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/cohorts/{cohort}", operation_id = "cohorts_get", tag = "cohorts",
    params(("study" = String, Path, description = "study id"), ("cohort" = String, Path, description = "cohort id")),
    responses((status = 200, description = "the cohort", body = Cohort)))]
pub async fn get(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, cohort)): Path<(String, String)>,
) -> ApiResult<Json<Cohort>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    db::cohorts::get(&st.pool, &study, &cohort)
        .await?
        .map(Json)
        .ok_or_else(|| ApiError::not_found(format_args!("cohort '{cohort}'")))
}

#[utoipa::path(patch, path = "/api/v1/studies/{study}/cohorts/{cohort}", operation_id = "cohorts_update", tag = "cohorts", request_body = CohortFields,
    params(("study" = String, Path, description = "study id"), ("cohort" = String, Path, description = "cohort id")),
    responses((status = 422, description = "a field holds a value it cannot mean (an invisible or look-alike character in a code or name, an unknown handedness …): `detail` and `issues` name the field and position (problem+json)", body = crate::error::Problem), (status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 409, description = "a cohort with that name already exists in the study (problem+json)", body = crate::error::Problem), (status = 200, description = "the updated cohort", body = Cohort)))]
pub async fn update(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, cohort)): Path<(String, String)>,
    body: Result<Json<CohortFields>, ApiError>,
) -> ApiResult<Json<Cohort>> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let Json(body) = body?;
    if body.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        return Err(ApiError::bad_request("field 'name' must not be blank"));
    }
    let name = body.name.as_deref().map(check_name).transpose()?;
    let mut tx = db::begin_write(&st.pool).await?;
    if let Some(n) = name.as_deref() {
        check_confusable(&mut tx, &study, n, Some(&cohort)).await?;
    }
    let c = db::cohorts::update(&mut *tx, &study, &cohort, name.as_deref(), body.description.as_deref())
        .await
        .map_err(|e| conflict(e, || "a cohort with that name already exists in this study".into()))?
        .ok_or_else(|| ApiError::not_found(format_args!("cohort '{cohort}'")))?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "cohort.update",
        Some(&study),
        Some(&cohort),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok(Json(c))
}

/// Deletes a cohort (study admin); its participants stay, without a cohort.
#[utoipa::path(delete, path = "/api/v1/studies/{study}/cohorts/{cohort}", operation_id = "cohorts_delete", tag = "cohorts",
    params(("study" = String, Path, description = "study id"), ("cohort" = String, Path, description = "cohort id")),
    responses((status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 204, description = "deleted")))]
pub async fn delete(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, cohort)): Path<(String, String)>,
) -> ApiResult<StatusCode> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let mut tx = db::begin_write(&st.pool).await?;
    if !db::cohorts::delete(&mut *tx, &study, &cohort).await? {
        return Err(ApiError::not_found(format_args!("cohort '{cohort}'")));
    }
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "cohort.delete",
        Some(&study),
        Some(&cohort),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok(StatusCode::NO_CONTENT)
}
