//! Validations: recordings of a study compared with a stored reference path by a `validate`
//! job; the job's completion stores the report (`rotometer validate --json`).

use super::{new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow)]
pub struct ValidationRow {
    pub id: String,
    pub study_id: String,
    pub reference_path_id: String,
    pub job_id: String,
    /// JSON array of recording ids, in the report's order.
    pub recording_ids_json: String,
    /// JSON of the validation's parameters ([`crate::jobs::validate::ValidateParams`]).
    pub params_json: String,
    /// The `ValidationReport` JSON once the job succeeded.
    pub report_json: Option<String>,
    pub created_at: String,
    pub created_by: Option<String>,
}

/// What a new validation is.
#[derive(Debug)]
pub struct NewValidation<'a> {
    pub study_id: &'a str,
    pub reference_path_id: &'a str,
    pub job_id: &'a str,
    pub recording_ids_json: &'a str,
    pub params_json: &'a str,
    pub created_by: Option<&'a str>,
}

/// Registers a validation (in the transaction that enqueues its job).
pub async fn insert(ex: impl SqliteExecutor<'_>, v: &NewValidation<'_>) -> sqlx::Result<ValidationRow> {
    sqlx::query_as(
        "INSERT INTO validations (id, study_id, reference_path_id, job_id, recording_ids_json, params_json, \
         created_at, created_by) VALUES (?, ?, ?, ?, ?, ?, ?, ?) RETURNING *",
    )
    .bind(new_id("va"))
    .bind(v.study_id)
    .bind(v.reference_path_id)
    .bind(v.job_id)
    .bind(v.recording_ids_json)
    .bind(v.params_json)
    .bind(now_text())
    .bind(v.created_by)
    .fetch_one(ex)
    .await
}

/// Any validation by id (access is checked on its study by the caller).
pub async fn get_any(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<ValidationRow>> {
    sqlx::query_as("SELECT * FROM validations WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

/// The validation a `validate` job computes.
pub async fn get_by_job(ex: impl SqliteExecutor<'_>, job_id: &str) -> sqlx::Result<Option<ValidationRow>> {
    sqlx::query_as("SELECT * FROM validations WHERE job_id = ?")
        .bind(job_id)
        .fetch_optional(ex)
        .await
}

/// Stores the report (in the job's completion transaction, fenced there by the lease).
pub async fn set_report(ex: impl SqliteExecutor<'_>, id: &str, report_json: &str) -> sqlx::Result<()> {
    sqlx::query("UPDATE validations SET report_json = ? WHERE id = ?")
        .bind(report_json)
        .bind(id)
        .execute(ex)
        .await?;
    Ok(())
}

/// Validations of a study, oldest first.
pub async fn list(ex: impl SqliteExecutor<'_>, study_id: &str, page: super::Page) -> sqlx::Result<Vec<ValidationRow>> {
    sqlx::query_as("SELECT * FROM validations WHERE study_id = ? ORDER BY created_at, id LIMIT ? OFFSET ?")
        .bind(study_id)
        .bind(page.limit)
        .bind(page.offset)
        .fetch_all(ex)
        .await
}
