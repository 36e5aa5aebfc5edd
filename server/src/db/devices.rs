//! Devices (loggers) of a study.

use super::{Page, new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct Device {
    pub id: String,
    pub study_id: String,
    /// Serial / device id exactly as the logger reports it in its files.
    pub serial: String,
    pub model: Option<String>,
    /// Default mounting: `auto` or three signed sensor axes for body x,y,z (`-z,y,x`).
    pub mounting: String,
    pub created_at: String,
}

pub async fn insert(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    serial: &str,
    model: Option<&str>,
    mounting: &str,
) -> sqlx::Result<Device> {
    sqlx::query_as(
        "INSERT INTO devices (id, study_id, serial, model, mounting, created_at) VALUES (?, ?, ?, ?, ?, ?) \
         RETURNING *",
    )
    .bind(new_id("de"))
    .bind(study_id)
    .bind(serial)
    .bind(model)
    .bind(mounting)
    .bind(now_text())
    .fetch_one(ex)
    .await
}

/// A device by id alone (routes under `/devices/{device}`; the caller checks the study).
pub async fn get_any(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<Device>> {
    sqlx::query_as("SELECT * FROM devices WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

pub async fn get(ex: impl SqliteExecutor<'_>, study_id: &str, id: &str) -> sqlx::Result<Option<Device>> {
    sqlx::query_as("SELECT * FROM devices WHERE id = ? AND study_id = ?")
        .bind(id)
        .bind(study_id)
        .fetch_optional(ex)
        .await
}

pub async fn find_by_serial(ex: impl SqliteExecutor<'_>, study_id: &str, serial: &str) -> sqlx::Result<Option<Device>> {
    sqlx::query_as("SELECT * FROM devices WHERE study_id = ? AND serial = ?")
        .bind(study_id)
        .bind(serial)
        .fetch_optional(ex)
        .await
}

pub async fn list(ex: impl SqliteExecutor<'_>, study_id: &str, page: Page) -> sqlx::Result<Vec<Device>> {
    sqlx::query_as("SELECT * FROM devices WHERE study_id = ? ORDER BY serial, id LIMIT ? OFFSET ?")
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
    model: Option<&str>,
    mounting: Option<&str>,
) -> sqlx::Result<Option<Device>> {
    sqlx::query_as(
        "UPDATE devices SET model = COALESCE(?, model), mounting = COALESCE(?, mounting) \
         WHERE id = ? AND study_id = ? RETURNING *",
    )
    .bind(model)
    .bind(mounting)
    .bind(id)
    .bind(study_id)
    .fetch_optional(ex)
    .await
}

/// What still refers to a device: (recordings, calibration profiles, jobs of any state).
pub async fn references(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<(i64, i64, i64)> {
    sqlx::query_as(
        "SELECT (SELECT COUNT(*) FROM recordings WHERE device_id = ?1), \
         (SELECT COUNT(*) FROM calibration_profiles WHERE device_id = ?1), \
         (SELECT COUNT(*) FROM jobs WHERE device_id = ?1)",
    )
    .bind(id)
    .fetch_one(ex)
    .await
}

/// Deletes a device of the study. The caller checks [`references`] first, in the same
/// transaction: the schema would cascade into calibration profiles, which are history.
pub async fn delete(ex: impl SqliteExecutor<'_>, study_id: &str, id: &str) -> sqlx::Result<bool> {
    let r = sqlx::query("DELETE FROM devices WHERE id = ? AND study_id = ?")
        .bind(id)
        .bind(study_id)
        .execute(ex)
        .await?;
    Ok(r.rows_affected() > 0)
}
