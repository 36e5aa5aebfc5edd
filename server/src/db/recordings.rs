//! Recordings: one row per distinct file (SHA-256) per study.

use super::{Page, new_id, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct Recording {
    pub id: String,
    pub study_id: String,
    pub participant_id: String,
    pub device_id: Option<String>,
    /// SHA-256 of the uploaded bytes, hex.
    pub sha256: String,
    pub size_bytes: i64,
    /// Key of the file in the store (content address).
    pub storage_key: String,
    /// `canonical_csv`, `mapped_csv`, `cwa`.
    pub format: Option<String>,
    pub file_name: Option<String>,
    /// Absolute start time from the file, where it has one (as the file writes it).
    pub start_time: Option<String>,
    /// `start_time` as a UTC instant in the database's form (a time without zone is taken as
    /// UTC), where it parses: what date filters and ordering use.
    pub start_utc: Option<String>,
    pub samples: Option<i64>,
    pub duration_s: Option<f64>,
    /// Device id as reported in the file.
    pub device_serial: Option<String>,
    pub uploaded_at: String,
    /// Id of the token that uploaded it.
    pub uploaded_by: Option<String>,
}

/// What an upload registers.
#[derive(Debug)]
pub struct NewRecording<'a> {
    pub study_id: &'a str,
    pub participant_id: &'a str,
    pub device_id: Option<&'a str>,
    pub sha256: &'a str,
    pub size_bytes: i64,
    pub storage_key: &'a str,
    pub format: Option<&'a str>,
    pub file_name: Option<&'a str>,
    pub start_time: Option<&'a str>,
    pub samples: Option<i64>,
    pub duration_s: Option<f64>,
    pub device_serial: Option<&'a str>,
    pub uploaded_by: Option<&'a str>,
}

pub async fn insert(ex: impl SqliteExecutor<'_>, r: &NewRecording<'_>) -> sqlx::Result<Recording> {
    sqlx::query_as(
        "INSERT INTO recordings (id, study_id, participant_id, device_id, sha256, size_bytes, storage_key, \
         format, file_name, start_time, start_utc, samples, duration_s, device_serial, uploaded_at, uploaded_by) \
         VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING *",
    )
    .bind(new_id("re"))
    .bind(r.study_id)
    .bind(r.participant_id)
    .bind(r.device_id)
    .bind(r.sha256)
    .bind(r.size_bytes)
    .bind(r.storage_key)
    .bind(r.format)
    .bind(r.file_name)
    .bind(r.start_time)
    .bind(r.start_time.and_then(crate::timeutil::normalize))
    .bind(r.samples)
    .bind(r.duration_s)
    .bind(r.device_serial)
    .bind(now_text())
    .bind(r.uploaded_by)
    .fetch_one(ex)
    .await
}

/// The recording of these bytes in this study, if already uploaded.
pub async fn find_by_sha256(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    sha256: &str,
) -> sqlx::Result<Option<Recording>> {
    sqlx::query_as("SELECT * FROM recordings WHERE study_id = ? AND sha256 = ?")
        .bind(study_id)
        .bind(sha256)
        .fetch_optional(ex)
        .await
}

/// How many recordings (in any study) use this stored file.
pub async fn count_by_storage_key(ex: impl SqliteExecutor<'_>, key: &str) -> sqlx::Result<i64> {
    sqlx::query_scalar("SELECT COUNT(*) FROM recordings WHERE storage_key = ?")
        .bind(key)
        .fetch_one(ex)
        .await
}

/// A recording by id alone (routes under `/recordings/{rec}`; the caller checks the study).
pub async fn get_any(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<Recording>> {
    sqlx::query_as("SELECT * FROM recordings WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

/// Filters of the recording list.
#[derive(Debug, Default)]
pub struct RecordingFilter<'a> {
    pub participant_id: Option<&'a str>,
    pub cohort_id: Option<&'a str>,
    /// Recordings starting (or, without a start time, uploaded) at or after this RFC 3339 text.
    pub from: Option<&'a str>,
    /// …and before this one.
    pub to: Option<&'a str>,
}

pub async fn list(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    f: &RecordingFilter<'_>,
    page: Page,
) -> sqlx::Result<Vec<Recording>> {
    sqlx::query_as(
        "SELECT r.* FROM recordings r JOIN participants p ON p.id = r.participant_id \
         WHERE r.study_id = ? AND (? IS NULL OR r.participant_id = ?) AND (? IS NULL OR p.cohort_id = ?) \
         AND (? IS NULL OR COALESCE(r.start_utc, r.uploaded_at) >= ?) \
         AND (? IS NULL OR COALESCE(r.start_utc, r.uploaded_at) < ?) \
         ORDER BY COALESCE(r.start_utc, r.uploaded_at), r.id LIMIT ? OFFSET ?",
    )
    .bind(study_id)
    .bind(f.participant_id)
    .bind(f.participant_id)
    .bind(f.cohort_id)
    .bind(f.cohort_id)
    .bind(f.from)
    .bind(f.from)
    .bind(f.to)
    .bind(f.to)
    .bind(page.limit)
    .bind(page.offset)
    .fetch_all(ex)
    .await
}

/// Fills `start_utc` of rows written before it existed (called at start-up). Rows whose start
/// time does not parse keep NULL and are looked at again at the next start (a handful at most).
pub async fn fill_start_utc(pool: &super::Pool) -> sqlx::Result<u64> {
    let rows: Vec<(String, String)> =
        sqlx::query_as("SELECT id, start_time FROM recordings WHERE start_time IS NOT NULL AND start_utc IS NULL")
            .fetch_all(pool)
            .await?;
    let mut filled = 0;
    for (id, start_time) in rows {
        if let Some(utc) = crate::timeutil::normalize(&start_time) {
            let mut tx = super::begin_write(pool).await?;
            sqlx::query("UPDATE recordings SET start_utc = ? WHERE id = ?")
                .bind(utc)
                .bind(&id)
                .execute(&mut *tx)
                .await?;
            tx.commit().await?;
            filled += 1;
        }
    }
    Ok(filled)
}

/// Deletes a recording with its jobs and results (cascade). Returns whether it existed.
pub async fn delete(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<bool> {
    let r = sqlx::query("DELETE FROM recordings WHERE id = ?")
        .bind(id)
        .execute(ex)
        .await?;
    Ok(r.rows_affected() > 0)
}
