//! Calibration profiles: immutable versions per device.

use super::{Page, new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct ProfileRow {
    pub id: String,
    pub device_id: String,
    /// 1, 2, … per device, in order of creation.
    pub version: i64,
    /// RFC 3339; the profile applies to recordings starting at or after this instant…
    pub valid_from: String,
    /// …and before this one (`null` = open-ended).
    pub valid_to: Option<String>,
    /// `json` (uploaded profile) or `session` (computed from a calibration session).
    pub source: String,
    pub session_sha256: Option<String>,
    #[serde(skip)]
    pub profile_json: String,
    #[serde(skip)]
    pub quality_json: Option<String>,
    pub magnetometer_passed: bool,
    pub created_at: String,
}

/// What a new profile version is made of.
#[derive(Debug)]
pub struct NewProfile<'a> {
    pub device_id: &'a str,
    pub valid_from: &'a str,
    pub valid_to: Option<&'a str>,
    pub source: &'a str,
    pub session_sha256: Option<&'a str>,
    pub profile_json: &'a str,
    pub quality_json: Option<&'a str>,
    pub magnetometer_passed: bool,
}

/// Inserts the next version (run inside a write transaction so versions stay unique).
pub async fn insert(conn: &mut super::Conn, p: &NewProfile<'_>) -> sqlx::Result<ProfileRow> {
    let next: i64 =
        sqlx::query_scalar("SELECT COALESCE(MAX(version), 0) + 1 FROM calibration_profiles WHERE device_id = ?")
            .bind(p.device_id)
            .fetch_one(&mut *conn)
            .await?;
    sqlx::query_as(
        "INSERT INTO calibration_profiles (id, device_id, version, valid_from, valid_to, source, \
         session_sha256, profile_json, quality_json, magnetometer_passed, created_at) \
         VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING *",
    )
    .bind(new_id("cp"))
    .bind(p.device_id)
    .bind(next)
    .bind(p.valid_from)
    .bind(p.valid_to)
    .bind(p.source)
    .bind(p.session_sha256)
    .bind(p.profile_json)
    .bind(p.quality_json)
    .bind(p.magnetometer_passed)
    .bind(now_text())
    .fetch_one(&mut *conn)
    .await
}

pub async fn get(ex: impl SqliteExecutor<'_>, device_id: &str, id: &str) -> sqlx::Result<Option<ProfileRow>> {
    sqlx::query_as("SELECT * FROM calibration_profiles WHERE id = ? AND device_id = ?")
        .bind(id)
        .bind(device_id)
        .fetch_optional(ex)
        .await
}

pub async fn get_by_id(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<ProfileRow>> {
    sqlx::query_as("SELECT * FROM calibration_profiles WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

pub async fn list(ex: impl SqliteExecutor<'_>, device_id: &str, page: Page) -> sqlx::Result<Vec<ProfileRow>> {
    sqlx::query_as("SELECT * FROM calibration_profiles WHERE device_id = ? ORDER BY version LIMIT ? OFFSET ?")
        .bind(device_id)
        .bind(page.limit)
        .bind(page.offset)
        .fetch_all(ex)
        .await
}

/// Every version of a device's profiles (for choosing the one valid at a recording's start).
pub async fn all_for_device(ex: impl SqliteExecutor<'_>, device_id: &str) -> sqlx::Result<Vec<ProfileRow>> {
    sqlx::query_as("SELECT * FROM calibration_profiles WHERE device_id = ? ORDER BY version")
        .bind(device_id)
        .fetch_all(ex)
        .await
}
