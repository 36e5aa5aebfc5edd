//! Studies.

use super::{Page, new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

/// A study as stored and returned by the API.
#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct Study {
    pub id: String,
    pub name: String,
    pub description: Option<String>,
    pub created_at: String,
}

pub async fn insert(ex: impl SqliteExecutor<'_>, name: &str, description: Option<&str>) -> sqlx::Result<Study> {
    sqlx::query_as("INSERT INTO studies (id, name, description, created_at) VALUES (?, ?, ?, ?) RETURNING *")
        .bind(new_id("st"))
        .bind(name)
        .bind(description)
        .bind(now_text())
        .fetch_one(ex)
        .await
}

pub async fn get(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<Study>> {
    sqlx::query_as("SELECT * FROM studies WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

/// All studies (server admin).
pub async fn list_all(ex: impl SqliteExecutor<'_>, page: Page) -> sqlx::Result<Vec<Study>> {
    sqlx::query_as("SELECT * FROM studies ORDER BY created_at, id LIMIT ? OFFSET ?")
        .bind(page.limit)
        .bind(page.offset)
        .fetch_all(ex)
        .await
}

/// Studies where the token has a role.
pub async fn list_for_token(ex: impl SqliteExecutor<'_>, token_id: &str, page: Page) -> sqlx::Result<Vec<Study>> {
    sqlx::query_as(
        "SELECT s.* FROM studies s JOIN token_roles r ON r.study_id = s.id \
         WHERE r.token_id = ? ORDER BY s.created_at, s.id LIMIT ? OFFSET ?",
    )
    .bind(token_id)
    .bind(page.limit)
    .bind(page.offset)
    .fetch_all(ex)
    .await
}

pub async fn update(
    ex: impl SqliteExecutor<'_>,
    id: &str,
    name: Option<&str>,
    description: Option<&str>,
) -> sqlx::Result<Option<Study>> {
    sqlx::query_as(
        "UPDATE studies SET name = COALESCE(?, name), description = COALESCE(?, description) \
         WHERE id = ? RETURNING *",
    )
    .bind(name)
    .bind(description)
    .bind(id)
    .fetch_optional(ex)
    .await
}
