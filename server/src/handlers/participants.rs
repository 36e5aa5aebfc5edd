//! `/api/v1/studies/{study}/participants`.

use super::{PageQuery, Paged, conflict, study_for};
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{
    self,
    participants::{Participant, ParticipantFields},
};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use axum::http::StatusCode;
use serde::Deserialize;

/// Codes are pseudonyms: short, no spaces, so that names are not typed in by habit.
pub const MAX_CODE_LEN: usize = 64;

/// The code as stored (NFC), or 422 naming the character that cannot be in one
/// ([`crate::names`]).
fn check_code(code: &str) -> ApiResult<String> {
    crate::names::normalize("code", code, crate::names::Spaces::None, MAX_CODE_LEN)
}

/// Handedness as the cohort comparisons (left- vs right-handers) read it.
pub const HANDEDNESS: [&str; 3] = ["right", "left", "ambidextrous"];

/// Refuses values the descriptive fields cannot mean: a handedness other than
/// [`HANDEDNESS`] (a typo would put the participant in no handedness group), and control or
/// invisible characters in `sex` and `age_band` (stored NFC).
fn check_fields(body: &mut ParticipantFields) -> ApiResult<()> {
    if let Some(h) = body.handedness.as_deref()
        && !HANDEDNESS.contains(&h)
    {
        return Err(ApiError::invalid_value(
            "handedness",
            format!("'{h}' is not one of {}", HANDEDNESS.join(", ")),
        ));
    }
    for (field, value, max) in [
        ("sex", &mut body.sex, 64),
        ("age_band", &mut body.age_band, 64),
        ("diagnosis", &mut body.diagnosis, 200),
    ] {
        if let Some(v) = value.as_deref() {
            *value = Some(crate::names::normalize(field, v, crate::names::Spaces::Inner, max)?);
        }
    }
    if let Some(side) = body.affected_side.as_deref()
        && !AFFECTED_SIDES.contains(&side)
    {
        return Err(ApiError::invalid_value(
            "affected_side",
            format!("'{side}' is not one of {}", AFFECTED_SIDES.join(", ")),
        ));
    }
    if let Some(a) = body.attributes.take() {
        body.attributes = Some(check_attributes(a)?);
    }
    Ok(())
}

/// Side of onset or lesion, as `/compare` groups by it.
pub const AFFECTED_SIDES: [&str; 3] = ["left", "right", "none"];
/// At most this many free attributes per participant.
pub const MAX_ATTRIBUTES: usize = 32;

/// Free attributes: a JSON object whose keys are identifiers (`onset_years`; letters, digits,
/// `_`, at most 64, starting with a letter: they become filter names, `attr.onset_years=3`) and
/// whose values are strings (checked like names), finite numbers or booleans — nothing nested,
/// so that every value can be compared and exported as one CSV cell.
fn check_attributes(a: serde_json::Value) -> ApiResult<serde_json::Value> {
    let serde_json::Value::Object(map) = a else {
        return Err(ApiError::invalid_value(
            "attributes",
            "must be a JSON object of strings, numbers and booleans".into(),
        ));
    };
    if map.len() > MAX_ATTRIBUTES {
        return Err(ApiError::invalid_value(
            "attributes",
            format!("{} keys; at most {MAX_ATTRIBUTES}", map.len()),
        ));
    }
    let mut out = serde_json::Map::new();
    for (key, value) in map {
        if !is_attribute_key(&key) {
            return Err(ApiError::invalid_value(
                "attributes",
                format!(
                    "key '{}' is not an identifier (letters, digits and _, starting with a letter, at most 64)",
                    key.chars().take(64).collect::<String>()
                ),
            ));
        }
        let field = format!("attributes.{key}");
        let value = match value {
            serde_json::Value::String(v) => {
                serde_json::Value::String(crate::names::normalize(&field, &v, crate::names::Spaces::Inner, 200)?)
            }
            v @ (serde_json::Value::Bool(_) | serde_json::Value::Number(_)) => v,
            other => {
                return Err(ApiError::invalid_value(
                    &field,
                    format!(
                        "{} is not a string, number or boolean",
                        match other {
                            serde_json::Value::Null => "null",
                            serde_json::Value::Array(_) => "an array",
                            _ => "an object",
                        }
                    ),
                ));
            }
        };
        out.insert(key, value);
    }
    Ok(serde_json::Value::Object(out))
}

/// Whether `key` may name an attribute (and so a filter).
pub fn is_attribute_key(key: &str) -> bool {
    let mut chars = key.chars();
    key.len() <= 64
        && chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// 409 when `code` looks like another participant's code in the study (`P1` / `Р1`), naming it;
/// inside the write transaction, so two look-alikes sent at once cannot both pass.
async fn check_confusable(tx: &mut db::Tx, study: &str, code: &str, this: Option<&str>) -> ApiResult<()> {
    let existing = db::participants::codes(&mut **tx, study).await?;
    let others = existing.iter().filter(|(id, _)| Some(id.as_str()) != this);
    if let Some(other) = crate::names::confusable_with(code, others.clone().map(|(_, c)| c.as_str())) {
        let id = others
            .clone()
            .find(|(_, c)| c == other)
            .map(|(id, _)| id.as_str())
            .unwrap_or("");
        return Err(ApiError::Conflict(format!(
            "participant code '{code}' looks like the existing code '{other}' ({id}) on screen; choose a code that cannot be mistaken for it"
        )));
    }
    Ok(())
}

async fn check_cohort(st: &AppState, study: &str, cohort: Option<&str>) -> ApiResult<()> {
    if let Some(c) = cohort
        && db::cohorts::get(&st.pool, study, c).await?.is_none()
    {
        return Err(ApiError::bad_request(format!(
            "cohort_id '{c}' is not a cohort of this study"
        )));
    }
    Ok(())
}

#[utoipa::path(post, path = "/api/v1/studies/{study}/participants", operation_id = "participants_create", tag = "participants", request_body = ParticipantFields,
    params(("study" = String, Path, description = "study id")),
    responses((status = 422, description = "a field holds a value it cannot mean (an invisible or look-alike character in a code or name, an unknown handedness …): `detail` and `issues` name the field and position (problem+json)", body = crate::error::Problem), (status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 201, description = "the new participant", body = Participant), (status = 409, description = "conflict (problem+json)", body = crate::error::Problem)))]
pub async fn create(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    body: Result<Json<ParticipantFields>, ApiError>,
) -> ApiResult<(StatusCode, Json<Participant>)> {
    study_for(&st, &auth, &study, Role::Uploader).await?;
    let Json(mut body) = body?;
    super::required(&body.code, "code")?;
    let code = check_code(body.code.as_deref().unwrap_or_default())?;
    check_fields(&mut body)?;
    check_cohort(&st, &study, body.cohort_id.as_deref()).await?;
    let mut tx = db::begin_write(&st.pool).await?;
    check_confusable(&mut tx, &study, &code, None).await?;
    let p = db::participants::insert(&mut *tx, &study, &code, &body)
        .await
        .map_err(|e| conflict(e, || format!("participant code '{code}' already exists in this study")))?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "participant.create",
        Some(&study),
        Some(&p.id),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok((StatusCode::CREATED, Json(p)))
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// Only participants of this cohort.
    pub cohort: Option<String>,
    /// Items per page (default 100, at most 1000).
    #[param(minimum = 1, maximum = 1000)]
    pub limit: Option<i64>,
    /// Items to skip (default 0).
    #[param(minimum = 0)]
    pub offset: Option<i64>,
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/participants", operation_id = "participants_list", tag = "participants", params(("study" = String, Path, description = "study id"), ListQuery),
    responses((status = 200, description = "one page of the study's participants", body = Paged<Participant>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<ListQuery>,
) -> ApiResult<Json<Paged<Participant>>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let page = PageQuery {
        limit: q.limit,
        offset: q.offset,
    }
    .page()?;
    Ok(Json(Paged::new(
        db::participants::list(&st.pool, &study, q.cohort.as_deref(), page).await?,
        page,
    )))
}

#[utoipa::path(get, path = "/api/v1/studies/{study}/participants/{participant}", operation_id = "participants_get", tag = "participants",
    params(("study" = String, Path, description = "study id"), ("participant" = String, Path, description = "participant id")),
    responses((status = 200, description = "the participant", body = Participant)))]
pub async fn get(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, p)): Path<(String, String)>,
) -> ApiResult<Json<Participant>> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    db::participants::get(&st.pool, &study, &p)
        .await?
        .map(Json)
        .ok_or_else(|| ApiError::not_found(format_args!("participant '{p}'")))
}

/// Updates fields; `"cohort_id": ""` removes the participant from their cohort.
#[utoipa::path(patch, path = "/api/v1/studies/{study}/participants/{participant}", operation_id = "participants_update", tag = "participants", request_body = ParticipantFields,
    params(("study" = String, Path, description = "study id"), ("participant" = String, Path, description = "participant id")),
    responses((status = 422, description = "a field holds a value it cannot mean (an invisible or look-alike character in a code or name, an unknown handedness …): `detail` and `issues` name the field and position (problem+json)", body = crate::error::Problem), (status = 403, description = "the token's role in the study is below uploader (problem+json)", body = crate::error::Problem), (status = 409, description = "a participant with that code already exists in the study (problem+json)", body = crate::error::Problem), (status = 200, description = "the updated participant", body = Participant)))]
pub async fn update(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, p)): Path<(String, String)>,
    body: Result<Json<ParticipantFields>, ApiError>,
) -> ApiResult<Json<Participant>> {
    study_for(&st, &auth, &study, Role::Uploader).await?;
    let Json(mut body) = body?;
    if let Some(code) = body.code.as_deref() {
        if code.trim().is_empty() {
            return Err(ApiError::bad_request("field 'code' must not be blank"));
        }
        body.code = Some(check_code(code)?);
    }
    check_fields(&mut body)?;
    let clear_cohort = body.cohort_id.as_deref() == Some("");
    if clear_cohort {
        body.cohort_id = None;
    }
    check_cohort(&st, &study, body.cohort_id.as_deref()).await?;
    let mut tx = db::begin_write(&st.pool).await?;
    if let Some(code) = body.code.as_deref() {
        check_confusable(&mut tx, &study, code, Some(&p)).await?;
    }
    let row = db::participants::update(&mut *tx, &study, &p, &body, clear_cohort)
        .await
        .map_err(|e| conflict(e, || "that participant code already exists in this study".into()))?
        .ok_or_else(|| ApiError::not_found(format_args!("participant '{p}'")))?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "participant.update",
        Some(&study),
        Some(&p),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok(Json(row))
}

/// Deletes a participant without recordings (study admin).
#[utoipa::path(delete, path = "/api/v1/studies/{study}/participants/{participant}", operation_id = "participants_delete", tag = "participants",
    params(("study" = String, Path, description = "study id"), ("participant" = String, Path, description = "participant id")),
    responses((status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 204, description = "deleted"), (status = 409, description = "conflict (problem+json)", body = crate::error::Problem)))]
pub async fn delete(
    State(st): State<AppState>,
    auth: Auth,
    Path((study, p)): Path<(String, String)>,
) -> ApiResult<StatusCode> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let mut tx = db::begin_write(&st.pool).await?;
    let deleted = db::participants::delete(&mut *tx, &study, &p).await.map_err(|e| {
        if db::is_foreign_key_violation(&e) {
            ApiError::Conflict(format!("participant '{p}' has recordings; delete them first"))
        } else {
            e.into()
        }
    })?;
    if !deleted {
        return Err(ApiError::not_found(format_args!("participant '{p}'")));
    }
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "participant.delete",
        Some(&study),
        Some(&p),
        None,
    )
    .await?;
    tx.commit().await?;
    Ok(StatusCode::NO_CONTENT)
}
