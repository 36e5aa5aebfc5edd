//! Tokens: `/api/v1/tokens` (server admin), `/api/v1/studies/{study}/tokens` (study admin),
//! `/api/v1/me`. A new token's secret is in the creation response only.

use super::{PageQuery, study_for};
use crate::app::AppState;
use crate::auth::{self, Auth, Role};
use crate::db::{
    self,
    tokens::{RoleRow, TokenRow},
};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};

/// A role grant in a token request.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Grant {
    pub study_id: String,
    pub role: Role,
}

/// Body of `POST /tokens` (server admin).
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewToken {
    pub label: Option<String>,
    #[serde(default)]
    pub server_admin: bool,
    #[serde(default)]
    pub roles: Vec<Grant>,
}

/// Body of `POST /studies/{study}/tokens` (study admin).
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewStudyToken {
    pub label: Option<String>,
    pub role: Role,
}

/// A created token: `token` is the secret, shown this once.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CreatedToken {
    pub id: String,
    pub token: String,
    pub label: Option<String>,
    pub server_admin: bool,
    pub roles: Vec<RoleRow>,
}

/// A token as listed (no secret).
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct TokenView {
    #[serde(flatten)]
    pub token: TokenRow,
    pub roles: Vec<RoleRow>,
}

async fn created(st: &AppState, row: TokenRow, secret: String) -> ApiResult<CreatedToken> {
    let roles = db::tokens::roles(&st.pool, &row.id).await?;
    Ok(CreatedToken {
        id: row.id,
        token: secret,
        label: row.label,
        server_admin: row.server_admin,
        roles,
    })
}

#[utoipa::path(post, path = "/api/v1/tokens", operation_id = "tokens_create", tag = "tokens", request_body = NewToken,
    responses((status = 201, description = "the new token; `token` is its secret, shown this once", body = CreatedToken), (status = 403, description = "the token's role does not allow this (problem+json)", body = crate::error::Problem)))]
pub async fn create(
    State(st): State<AppState>,
    auth: Auth,
    body: Result<Json<NewToken>, ApiError>,
) -> ApiResult<(StatusCode, Json<CreatedToken>)> {
    auth.require_server_admin()?;
    let Json(body) = body?;
    for g in &body.roles {
        if db::studies::get(&st.pool, &g.study_id).await?.is_none() {
            return Err(ApiError::bad_request(format!("study '{}' does not exist", g.study_id)));
        }
    }
    let grants: Vec<(String, Role)> = body.roles.iter().map(|g| (g.study_id.clone(), g.role)).collect();
    let mut tx = db::begin_write(&st.pool).await?;
    let (row, secret) = auth::create_token(
        &mut tx,
        body.label.as_deref(),
        body.server_admin,
        &grants,
        Some(&auth.token_id),
    )
    .await?;
    db::audit::append(&mut *tx, &auth.actor(), "token.create", None, Some(&row.id), Some(&serde_json::json!({"server_admin": body.server_admin, "studies": grants.iter().map(|g| &g.0).collect::<Vec<_>>()}))).await?;
    for (study, role) in &grants {
        db::audit::append(
            &mut *tx,
            &auth.actor(),
            "token.grant",
            Some(study),
            Some(&row.id),
            Some(&serde_json::json!({"role": role.as_str()})),
        )
        .await?;
    }
    tx.commit().await?;
    Ok((StatusCode::CREATED, Json(created(&st, row, secret).await?)))
}

#[utoipa::path(post, path = "/api/v1/studies/{study}/tokens", operation_id = "tokens_create_for_study", tag = "tokens", request_body = NewStudyToken,
    params(("study" = String, Path, description = "study id")),
    responses((status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 201, description = "the new token; `token` is its secret, shown this once", body = CreatedToken)))]
pub async fn create_for_study(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    body: Result<Json<NewStudyToken>, ApiError>,
) -> ApiResult<(StatusCode, Json<CreatedToken>)> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let Json(body) = body?;
    let mut tx = db::begin_write(&st.pool).await?;
    let (row, secret) = auth::create_token(
        &mut tx,
        body.label.as_deref(),
        false,
        &[(study.clone(), body.role)],
        Some(&auth.token_id),
    )
    .await?;
    db::audit::append(
        &mut *tx,
        &auth.actor(),
        "token.create",
        Some(&study),
        Some(&row.id),
        Some(&serde_json::json!({"role": body.role.as_str()})),
    )
    .await?;
    tx.commit().await?;
    Ok((StatusCode::CREATED, Json(created(&st, row, secret).await?)))
}

/// The study's tokens (no secrets), oldest first: a bare JSON array (not `{items, …}`), one page
/// of `limit`/`offset` as for every list.
#[utoipa::path(get, path = "/api/v1/studies/{study}/tokens", operation_id = "tokens_list_for_study", tag = "tokens",
    params(("study" = String, Path, description = "study id"), PageQuery),
    responses((status = 403, description = "the token's role in the study is below admin (problem+json)", body = crate::error::Problem), (status = 200, description = "the study's tokens (no secrets), a bare array paged by limit/offset", body = Vec<TokenView>)))]
pub async fn list_for_study(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Vec<TokenView>>> {
    study_for(&st, &auth, &study, Role::Admin).await?;
    let page = q.page()?;
    let mut out = Vec::new();
    for t in db::tokens::list_for_study(&st.pool, &study, page).await? {
        // Only this study's roles: the token's roles elsewhere would show this study's admin
        // the ids of studies they have no access to.
        let mut roles = db::tokens::roles(&st.pool, &t.id).await?;
        roles.retain(|r| r.study_id == study);
        out.push(TokenView { token: t, roles });
    }
    Ok(Json(out))
}

/// Revokes a token. Server admins may revoke any; a study admin may revoke tokens whose roles
/// are all in studies they administer.
#[utoipa::path(delete, path = "/api/v1/tokens/{token_id}", operation_id = "tokens_revoke", tag = "tokens",
    params(("token_id" = String, Path, description = "the token's id (`id`, not the secret `token`)")),
    responses((status = 204, description = "revoked"), (status = 404, description = "not found, or not visible to this token (problem+json)", body = crate::error::Problem)))]
pub async fn revoke(State(st): State<AppState>, auth: Auth, Path(id): Path<String>) -> ApiResult<StatusCode> {
    let t = db::tokens::get(&st.pool, &id)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("token '{id}'")))?;
    let roles = db::tokens::roles(&st.pool, &id).await?;
    if !auth.server_admin {
        let all_mine = !t.server_admin
            && !roles.is_empty()
            && roles.iter().all(|r| auth.role_in(&r.study_id) == Some(Role::Admin));
        if !all_mine {
            return Err(ApiError::not_found(format_args!("token '{id}'")));
        }
    }
    let mut tx = db::begin_write(&st.pool).await?;
    // Revoking again answers the same, but only the revocation that happened is audited, in
    // every study the token had a role in (a server-level entry for a token without roles).
    if db::tokens::revoke(&mut *tx, &id).await? {
        let studies: Vec<Option<&str>> = if roles.is_empty() {
            vec![None]
        } else {
            roles.iter().map(|r| Some(r.study_id.as_str())).collect()
        };
        for study in studies {
            db::audit::append(&mut *tx, &auth.actor(), "token.revoke", study, Some(&id), None).await?;
        }
    }
    tx.commit().await?;
    Ok(StatusCode::NO_CONTENT)
}

/// Who am I: the calling token and its roles.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Me {
    pub token_id: String,
    pub server_admin: bool,
    pub roles: Vec<RoleRow>,
}

#[utoipa::path(get, path = "/api/v1/me", operation_id = "tokens_me", tag = "tokens", responses((status = 200, description = "the calling token and its roles", body = Me)))]
pub async fn me(State(st): State<AppState>, auth: Auth) -> ApiResult<Json<Me>> {
    let roles = db::tokens::roles(&st.pool, &auth.token_id).await?;
    Ok(Json(Me {
        token_id: auth.token_id,
        server_admin: auth.server_admin,
        roles,
    }))
}
