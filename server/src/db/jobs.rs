//! The durable job queue: queued → running → succeeded | failed | dead.
//!
//! A worker *claims* a due job by taking a lease (owner + expiry) in a write transaction; it
//! renews the lease with heartbeats; completion and every later state change are fenced by
//! `lease_owner = ?`, so a worker that lost its lease (it stalled, or the process was killed and
//! another took over) can never write a second result. A running job whose lease expired is due
//! again: that is how jobs survive a SIGKILL.

use super::{Tx, new_id, now_ms, now_text};
use serde::Serialize;
use sqlx::SqliteExecutor;

/// Job kinds.
pub const KIND_ANALYZE: &str = "analyze";
pub const KIND_CALIBRATE: &str = "calibrate";
pub const KIND_VALIDATE: &str = "validate";

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct Job {
    pub id: String,
    /// `analyze`, `calibrate` or `validate`.
    pub kind: String,
    pub study_id: String,
    pub recording_id: Option<String>,
    pub device_id: Option<String>,
    #[serde(skip)]
    pub input_key: Option<String>,
    /// `queued`, `running`, `succeeded`, `failed` (the input cannot be analysed; not retried) or
    /// `dead` (transient failures exhausted the attempts).
    pub state: String,
    pub attempts: i64,
    pub max_attempts: i64,
    /// Not before this Unix time, ms (back-off).
    pub run_after_ms: i64,
    #[serde(skip)]
    pub lease_owner: Option<String>,
    #[serde(skip)]
    pub lease_expires_ms: Option<i64>,
    pub heartbeat_ms: Option<i64>,
    /// Fraction of the input processed, 0..=1.
    pub progress: f64,
    pub error: Option<String>,
    /// The parameters that decide the result (JSON text).
    pub params_json: String,
    pub method: Option<String>,
    pub algorithm_version: String,
    /// The calibration profile used (analyze) or created (calibrate).
    pub calibration_profile_id: Option<String>,
    pub result_id: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
}

/// What a new job is.
#[derive(Debug)]
pub struct NewJob<'a> {
    pub kind: &'a str,
    pub study_id: &'a str,
    pub recording_id: Option<&'a str>,
    pub device_id: Option<&'a str>,
    pub input_key: Option<&'a str>,
    pub params_json: &'a str,
    pub method: Option<&'a str>,
    pub algorithm_version: &'a str,
    pub max_attempts: i64,
}

/// Enqueues a job (call inside the transaction that registers its input).
pub async fn insert(ex: impl SqliteExecutor<'_>, j: &NewJob<'_>) -> sqlx::Result<Job> {
    sqlx::query_as(
        "INSERT INTO jobs (id, kind, study_id, recording_id, device_id, input_key, state, attempts, \
         max_attempts, run_after_ms, params_json, method, algorithm_version, created_at) \
         VALUES (?, ?, ?, ?, ?, ?, 'queued', 0, ?, ?, ?, ?, ?, ?) RETURNING *",
    )
    .bind(new_id("jo"))
    .bind(j.kind)
    .bind(j.study_id)
    .bind(j.recording_id)
    .bind(j.device_id)
    .bind(j.input_key)
    .bind(j.max_attempts)
    .bind(now_ms())
    .bind(j.params_json)
    .bind(j.method)
    .bind(j.algorithm_version)
    .bind(now_text())
    .fetch_one(ex)
    .await
}

pub async fn get(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<Job>> {
    sqlx::query_as("SELECT * FROM jobs WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

/// Jobs of a recording, newest first.
pub async fn list_for_recording(ex: impl SqliteExecutor<'_>, recording_id: &str) -> sqlx::Result<Vec<Job>> {
    sqlx::query_as("SELECT * FROM jobs WHERE recording_id = ? ORDER BY created_at DESC, rowid DESC")
        .bind(recording_id)
        .fetch_all(ex)
        .await
}

/// One page of a recording's jobs, newest first.
pub async fn page_for_recording(
    ex: impl SqliteExecutor<'_>,
    recording_id: &str,
    page: super::Page,
) -> sqlx::Result<Vec<Job>> {
    sqlx::query_as("SELECT * FROM jobs WHERE recording_id = ? ORDER BY created_at DESC, rowid DESC LIMIT ? OFFSET ?")
        .bind(recording_id)
        .bind(page.limit)
        .bind(page.offset)
        .fetch_all(ex)
        .await
}

/// Jobs of a study, newest first, optionally in one state.
pub async fn list_for_study(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    state: Option<&str>,
    page: super::Page,
) -> sqlx::Result<Vec<Job>> {
    sqlx::query_as(
        "SELECT * FROM jobs WHERE study_id = ? AND (? IS NULL OR state = ?) \
         ORDER BY created_at DESC, rowid DESC LIMIT ? OFFSET ?",
    )
    .bind(study_id)
    .bind(state)
    .bind(state)
    .bind(page.limit)
    .bind(page.offset)
    .fetch_all(ex)
    .await
}

/// Expires the lease of every running job, so that workers claim them at once (attempts and
/// the last-attempt rule as for any expired lease). Only for a server that holds the data
/// directory's lock at start-up: then the owners of those leases are dead processes, and
/// waiting out a 30 s lease after a crash gains nothing. Returns the jobs reclaimed.
pub async fn expire_all_leases(ex: impl SqliteExecutor<'_>) -> sqlx::Result<u64> {
    let r = sqlx::query("UPDATE jobs SET lease_expires_ms = 0 WHERE state = 'running'")
        .execute(ex)
        .await?;
    Ok(r.rows_affected())
}

/// Running jobs whose lease expired after the last allowed attempt become `dead`.
pub async fn bury_expired(ex: impl SqliteExecutor<'_>) -> sqlx::Result<u64> {
    let r = sqlx::query(
        "UPDATE jobs SET state = 'dead', lease_owner = NULL, finished_at = ?, \
         error = COALESCE(error, 'worker stopped (lease expired) after the last attempt') \
         WHERE state = 'running' AND lease_expires_ms < ? AND attempts >= max_attempts",
    )
    .bind(now_text())
    .bind(now_ms())
    .execute(ex)
    .await?;
    Ok(r.rows_affected())
}

/// Takes the lease of the next due job: queued and past its back-off, or running with an
/// expired lease (its worker died). Call in a write transaction.
pub async fn claim_next(tx: &mut Tx, owner: &str, lease_ms: i64) -> sqlx::Result<Option<Job>> {
    let now = now_ms();
    bury_expired(&mut **tx).await?;
    let id: Option<String> = sqlx::query_scalar(
        "SELECT id FROM jobs WHERE (state = 'queued' AND run_after_ms <= ?) \
         OR (state = 'running' AND lease_expires_ms < ?) ORDER BY run_after_ms, created_at LIMIT 1",
    )
    .bind(now)
    .bind(now)
    .fetch_optional(&mut **tx)
    .await?;
    let Some(id) = id else { return Ok(None) };
    sqlx::query_as(
        "UPDATE jobs SET state = 'running', lease_owner = ?, lease_expires_ms = ?, heartbeat_ms = ?, \
         attempts = attempts + 1, started_at = COALESCE(started_at, ?), progress = 0 \
         WHERE id = ? RETURNING *",
    )
    .bind(owner)
    .bind(now + lease_ms)
    .bind(now)
    .bind(now_text())
    .bind(&id)
    .fetch_optional(&mut **tx)
    .await
}

/// Renews the lease and records progress. `false` = the lease is lost (stop working on it).
pub async fn heartbeat(
    ex: impl SqliteExecutor<'_>,
    id: &str,
    owner: &str,
    lease_ms: i64,
    progress: f64,
) -> sqlx::Result<bool> {
    let now = now_ms();
    let r = sqlx::query(
        "UPDATE jobs SET lease_expires_ms = ?, heartbeat_ms = ?, progress = ? \
         WHERE id = ? AND lease_owner = ? AND state = 'running'",
    )
    .bind(now + lease_ms)
    .bind(now)
    .bind(progress)
    .bind(id)
    .bind(owner)
    .execute(ex)
    .await?;
    Ok(r.rows_affected() == 1)
}

/// Whether `owner` still holds the running job `id` (false when the lease went to another worker
/// or the job is gone with its recording).
pub async fn holds_lease(ex: impl SqliteExecutor<'_>, id: &str, owner: &str) -> sqlx::Result<bool> {
    let n: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM jobs WHERE id = ? AND lease_owner = ? AND state = 'running'")
        .bind(id)
        .bind(owner)
        .fetch_one(ex)
        .await?;
    Ok(n == 1)
}

/// Marks the job succeeded, fenced by the lease owner. Run in the transaction that writes the
/// results; `false` = the lease was lost and the transaction must be rolled back.
/// `method_used` fills a job's `method` when none was asked for (the default was chosen from
/// the recording and its calibration), so the job says what ran.
pub async fn complete(
    ex: impl SqliteExecutor<'_>,
    id: &str,
    owner: &str,
    result_id: Option<&str>,
    calibration_profile_id: Option<&str>,
    method_used: Option<&str>,
) -> sqlx::Result<bool> {
    let r = sqlx::query(
        "UPDATE jobs SET state = 'succeeded', progress = 1, result_id = ?, calibration_profile_id = ?, \
         method = COALESCE(method, ?), \
         error = NULL, lease_owner = NULL, lease_expires_ms = NULL, finished_at = ? \
         WHERE id = ? AND lease_owner = ? AND state = 'running'",
    )
    .bind(result_id)
    .bind(calibration_profile_id)
    .bind(method_used)
    .bind(now_text())
    .bind(id)
    .bind(owner)
    .execute(ex)
    .await?;
    Ok(r.rows_affected() == 1)
}

/// The input cannot be processed (bad data): `failed`, never retried.
pub async fn fail(ex: impl SqliteExecutor<'_>, id: &str, owner: &str, error: &str) -> sqlx::Result<bool> {
    let r = sqlx::query(
        "UPDATE jobs SET state = 'failed', error = ?, lease_owner = NULL, lease_expires_ms = NULL, \
         finished_at = ? WHERE id = ? AND lease_owner = ? AND state = 'running'",
    )
    .bind(error)
    .bind(now_text())
    .bind(id)
    .bind(owner)
    .execute(ex)
    .await?;
    Ok(r.rows_affected() == 1)
}

/// A transient failure: back to the queue after `backoff_ms`, or `dead` after the last attempt
/// (a dead job keeps the `run_after_ms` of its last run: it announces no next attempt).
pub async fn retry_or_bury(
    ex: impl SqliteExecutor<'_>,
    id: &str,
    owner: &str,
    error: &str,
    backoff_ms: i64,
) -> sqlx::Result<bool> {
    let r = sqlx::query(
        "UPDATE jobs SET state = CASE WHEN attempts >= max_attempts THEN 'dead' ELSE 'queued' END, \
         finished_at = CASE WHEN attempts >= max_attempts THEN ? ELSE NULL END, \
         error = ?, run_after_ms = CASE WHEN attempts >= max_attempts THEN run_after_ms ELSE ? END, \
         lease_owner = NULL, lease_expires_ms = NULL \
         WHERE id = ? AND lease_owner = ? AND state = 'running'",
    )
    .bind(now_text())
    .bind(error)
    .bind(now_ms() + backoff_ms)
    .bind(id)
    .bind(owner)
    .execute(ex)
    .await?;
    Ok(r.rows_affected() == 1)
}

/// Shutdown: gives an unfinished job back to the queue at once, not counting the attempt.
pub async fn release(ex: impl SqliteExecutor<'_>, id: &str, owner: &str) -> sqlx::Result<bool> {
    let r = sqlx::query(
        "UPDATE jobs SET state = 'queued', attempts = MAX(attempts - 1, 0), run_after_ms = ?, \
         lease_owner = NULL, lease_expires_ms = NULL, progress = 0 \
         WHERE id = ? AND lease_owner = ? AND state = 'running'",
    )
    .bind(now_ms())
    .bind(id)
    .bind(owner)
    .execute(ex)
    .await?;
    Ok(r.rows_affected() == 1)
}

/// Records the profile a calibrate job created (in its completion transaction).
pub async fn set_profile(ex: impl SqliteExecutor<'_>, id: &str, profile_id: &str) -> sqlx::Result<()> {
    sqlx::query("UPDATE jobs SET calibration_profile_id = ? WHERE id = ?")
        .bind(profile_id)
        .bind(id)
        .execute(ex)
        .await?;
    Ok(())
}
