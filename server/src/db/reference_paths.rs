//! Reference paths of a study (legs and turns from a map, docs/validation.md). Immutable once
//! stored: a validation names the path it used, so changing one would change old reports'
//! meaning. A corrected path is a new row.

use super::{Page, new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct ReferencePathRow {
    pub id: String,
    pub study_id: String,
    pub name: String,
    /// The uploaded JSON text.
    #[serde(skip)]
    pub json: String,
    pub created_at: String,
    /// Id of the token that stored it.
    pub created_by: Option<String>,
}

pub async fn insert(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    name: &str,
    json: &str,
    created_by: Option<&str>,
) -> sqlx::Result<ReferencePathRow> {
    sqlx::query_as(
        "INSERT INTO reference_paths (id, study_id, name, json, created_at, created_by) \
         VALUES (?, ?, ?, ?, ?, ?) RETURNING *",
    )
    .bind(new_id("rp"))
    .bind(study_id)
    .bind(name)
    .bind(json)
    .bind(now_text())
    .bind(created_by)
    .fetch_one(ex)
    .await
}

/// A reference path of the given study (`None` if it belongs to another study).
pub async fn get(ex: impl SqliteExecutor<'_>, study_id: &str, id: &str) -> sqlx::Result<Option<ReferencePathRow>> {
    sqlx::query_as("SELECT * FROM reference_paths WHERE id = ? AND study_id = ?")
        .bind(id)
        .bind(study_id)
        .fetch_optional(ex)
        .await
}

/// Any reference path by id (jobs and validation views; access is checked on the study).
pub async fn get_any(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<ReferencePathRow>> {
    sqlx::query_as("SELECT * FROM reference_paths WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

/// Reference paths of a study, oldest first.
pub async fn list(ex: impl SqliteExecutor<'_>, study_id: &str, page: Page) -> sqlx::Result<Vec<ReferencePathRow>> {
    sqlx::query_as("SELECT * FROM reference_paths WHERE study_id = ? ORDER BY created_at, id LIMIT ? OFFSET ?")
        .bind(study_id)
        .bind(page.limit)
        .bind(page.offset)
        .fetch_all(ex)
        .await
}
