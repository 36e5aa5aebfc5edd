//! API tokens (stored as SHA-256 of the secret) and their roles per study.

use super::{new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct TokenRow {
    pub id: String,
    #[serde(skip)]
    pub secret_sha256: String,
    pub label: Option<String>,
    pub server_admin: bool,
    pub created_at: String,
    pub created_by: Option<String>,
    pub revoked_at: Option<String>,
}

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct RoleRow {
    pub study_id: String,
    /// `admin`, `uploader` or `viewer`.
    pub role: String,
}

pub async fn insert(
    ex: impl SqliteExecutor<'_>,
    secret_sha256: &str,
    label: Option<&str>,
    server_admin: bool,
    created_by: Option<&str>,
) -> sqlx::Result<TokenRow> {
    sqlx::query_as(
        "INSERT INTO tokens (id, secret_sha256, label, server_admin, created_at, created_by) \
         VALUES (?, ?, ?, ?, ?, ?) RETURNING *",
    )
    .bind(new_id("tk"))
    .bind(secret_sha256)
    .bind(label)
    .bind(server_admin)
    .bind(now_text())
    .bind(created_by)
    .fetch_one(ex)
    .await
}

/// Grants (or replaces) a token's role in a study.
pub async fn set_role(ex: impl SqliteExecutor<'_>, token_id: &str, study_id: &str, role: &str) -> sqlx::Result<()> {
    sqlx::query(
        "INSERT INTO token_roles (token_id, study_id, role) VALUES (?, ?, ?) \
         ON CONFLICT (token_id, study_id) DO UPDATE SET role = excluded.role",
    )
    .bind(token_id)
    .bind(study_id)
    .bind(role)
    .execute(ex)
    .await?;
    Ok(())
}

/// A live (not revoked) token by the hash of its secret.
pub async fn find_active_by_hash(ex: impl SqliteExecutor<'_>, secret_sha256: &str) -> sqlx::Result<Option<TokenRow>> {
    sqlx::query_as("SELECT * FROM tokens WHERE secret_sha256 = ? AND revoked_at IS NULL")
        .bind(secret_sha256)
        .fetch_optional(ex)
        .await
}

pub async fn get(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<TokenRow>> {
    sqlx::query_as("SELECT * FROM tokens WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

pub async fn roles(ex: impl SqliteExecutor<'_>, token_id: &str) -> sqlx::Result<Vec<RoleRow>> {
    sqlx::query_as("SELECT study_id, role FROM token_roles WHERE token_id = ? ORDER BY study_id")
        .bind(token_id)
        .fetch_all(ex)
        .await
}

/// One page of the tokens with a role in a study, oldest first.
pub async fn list_for_study(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    page: super::Page,
) -> sqlx::Result<Vec<TokenRow>> {
    sqlx::query_as(
        "SELECT t.* FROM tokens t JOIN token_roles r ON r.token_id = t.id WHERE r.study_id = ? \
         ORDER BY t.created_at, t.id LIMIT ? OFFSET ?",
    )
    .bind(study_id)
    .bind(page.limit)
    .bind(page.offset)
    .fetch_all(ex)
    .await
}

pub async fn revoke(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<bool> {
    let r = sqlx::query("UPDATE tokens SET revoked_at = ? WHERE id = ? AND revoked_at IS NULL")
        .bind(now_text())
        .bind(id)
        .execute(ex)
        .await?;
    Ok(r.rows_affected() > 0)
}
