//! Cohorts of a study.

use super::{Page, new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct Cohort {
    pub id: String,
    pub study_id: String,
    pub name: String,
    pub description: Option<String>,
    pub created_at: String,
}

pub async fn insert(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    name: &str,
    description: Option<&str>,
) -> sqlx::Result<Cohort> {
    sqlx::query_as(
        "INSERT INTO cohorts (id, study_id, name, description, created_at) VALUES (?, ?, ?, ?, ?) \
         RETURNING *",
    )
    .bind(new_id("co"))
    .bind(study_id)
    .bind(name)
    .bind(description)
    .bind(now_text())
    .fetch_one(ex)
    .await
}

/// A cohort of the given study (`None` if it belongs to another study).
pub async fn get(ex: impl SqliteExecutor<'_>, study_id: &str, id: &str) -> sqlx::Result<Option<Cohort>> {
    sqlx::query_as("SELECT * FROM cohorts WHERE id = ? AND study_id = ?")
        .bind(id)
        .bind(study_id)
        .fetch_optional(ex)
        .await
}

pub async fn list(ex: impl SqliteExecutor<'_>, study_id: &str, page: Page) -> sqlx::Result<Vec<Cohort>> {
    sqlx::query_as("SELECT * FROM cohorts WHERE study_id = ? ORDER BY created_at, id LIMIT ? OFFSET ?")
        .bind(study_id)
        .bind(page.limit)
        .bind(page.offset)
        .fetch_all(ex)
        .await
}

pub async fn update(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    id: &str,
    name: Option<&str>,
    description: Option<&str>,
) -> sqlx::Result<Option<Cohort>> {
    sqlx::query_as(
        "UPDATE cohorts SET name = COALESCE(?, name), description = COALESCE(?, description) \
         WHERE id = ? AND study_id = ? RETURNING *",
    )
    .bind(name)
    .bind(description)
    .bind(id)
    .bind(study_id)
    .fetch_optional(ex)
    .await
}

/// Deletes a cohort; its participants stay, without a cohort. Returns whether it existed.
pub async fn delete(ex: impl SqliteExecutor<'_>, study_id: &str, id: &str) -> sqlx::Result<bool> {
    let r = sqlx::query("DELETE FROM cohorts WHERE id = ? AND study_id = ?")
        .bind(id)
        .bind(study_id)
        .execute(ex)
        .await?;
    Ok(r.rows_affected() > 0)
}

/// `(id, name)` of every cohort of a study (the confusable-name check on create/update).
pub async fn names(ex: impl SqliteExecutor<'_>, study_id: &str) -> sqlx::Result<Vec<(String, String)>> {
    sqlx::query_as("SELECT id, name FROM cohorts WHERE study_id = ?")
        .bind(study_id)
        .fetch_all(ex)
        .await
}
