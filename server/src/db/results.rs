//! Analysis results, stored relationally: one `results` row (provenance, the report without the
//! heading samples, walking time), counts per level and direction, turn events and segments.

use super::{Conn, new_id, now_text};
use rotometer_core::report::AnalysisReport;
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct ResultRow {
    pub id: String,
    pub job_id: String,
    pub recording_id: String,
    pub study_id: String,
    pub participant_id: String,
    pub algorithm_version: String,
    pub method: String,
    /// The analysis parameters (JSON text).
    pub params_json: String,
    pub calibration_profile_id: Option<String>,
    /// Why the calibration is doubtful (missing, too old), if it is.
    pub calibration_warning: Option<String>,
    #[serde(skip)]
    pub report_json: String,
    /// Store key of the heading series file (JSON).
    pub heading_key: String,
    pub samples: i64,
    pub duration_s: f64,
    pub walking_s: f64,
    pub created_at: String,
}

/// What a finished analysis writes.
#[derive(Debug)]
pub struct NewResult<'a> {
    pub job_id: &'a str,
    pub recording_id: &'a str,
    pub study_id: &'a str,
    pub participant_id: &'a str,
    pub params_json: &'a str,
    pub calibration_profile_id: Option<&'a str>,
    pub calibration_warning: Option<&'a str>,
    pub heading_key: &'a str,
    pub report: &'a AnalysisReport,
}

/// Walking time of a report: the summed duration of its segments, s.
pub fn walking_s(report: &AnalysisReport) -> f64 {
    // fold from +0.0: no segments is 0 s, not the −0.0 of an empty f64 `sum()`.
    report
        .segments
        .iter()
        .fold(0.0, |acc, s| acc + (s.end_s - s.start_s).max(0.0))
}

/// Inserts a result with its counts, events and segments (inside the completion transaction).
pub async fn insert(conn: &mut Conn, r: &NewResult<'_>) -> anyhow::Result<String> {
    let id = new_id("rs");
    let mut stripped = r.report.clone();
    stripped.heading.deg = Vec::new();
    let report_json = serde_json::to_string(&stripped)?;
    sqlx::query(
        "INSERT INTO results (id, job_id, recording_id, study_id, participant_id, algorithm_version, method, \
         params_json, calibration_profile_id, calibration_warning, report_json, heading_key, samples, \
         duration_s, walking_s, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
    )
    .bind(&id)
    .bind(r.job_id)
    .bind(r.recording_id)
    .bind(r.study_id)
    .bind(r.participant_id)
    .bind(&r.report.method.algorithm_version)
    .bind(&r.report.method.name)
    .bind(r.params_json)
    .bind(r.calibration_profile_id)
    .bind(r.calibration_warning)
    .bind(&report_json)
    .bind(r.heading_key)
    .bind(r.report.input.samples as i64)
    .bind(r.report.input.duration_s)
    .bind(walking_s(r.report))
    .bind(now_text())
    .execute(&mut *conn)
    .await?;
    for (level, c) in &r.report.counts {
        let level_deg: i64 = level.parse()?;
        sqlx::query("INSERT INTO result_counts (result_id, level_deg, left_count, right_count) VALUES (?, ?, ?, ?)")
            .bind(&id)
            .bind(level_deg)
            .bind(c.left as i64)
            .bind(c.right as i64)
            .execute(&mut *conn)
            .await?;
    }
    for (seq, t) in r.report.turns.iter().enumerate() {
        sqlx::query(
            "INSERT INTO turn_events (result_id, seq, level_deg, direction, start_s, end_s, angle_deg) \
             VALUES (?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&id)
        .bind(seq as i64)
        .bind(t.level_deg as i64)
        .bind(t.direction.name())
        .bind(t.start_s)
        .bind(t.end_s)
        .bind(t.angle_deg)
        .execute(&mut *conn)
        .await?;
    }
    for (seq, s) in r.report.segments.iter().enumerate() {
        sqlx::query("INSERT INTO segments (result_id, seq, start_s, end_s, steps) VALUES (?, ?, ?, ?, ?)")
            .bind(&id)
            .bind(seq as i64)
            .bind(s.start_s)
            .bind(s.end_s)
            .bind(s.steps.map(|x| x as i64))
            .execute(&mut *conn)
            .await?;
    }
    Ok(id)
}

pub async fn get(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<ResultRow>> {
    sqlx::query_as("SELECT * FROM results WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

/// The newest result of a recording (the one summaries use).
pub async fn latest_for_recording(ex: impl SqliteExecutor<'_>, recording_id: &str) -> sqlx::Result<Option<ResultRow>> {
    sqlx::query_as("SELECT * FROM results WHERE recording_id = ? ORDER BY created_at DESC, id DESC LIMIT 1")
        .bind(recording_id)
        .fetch_optional(ex)
        .await
}

/// Every result of a recording, newest first (re-analyses with other parameters are kept).
pub async fn list_for_recording(ex: impl SqliteExecutor<'_>, recording_id: &str) -> sqlx::Result<Vec<ResultRow>> {
    sqlx::query_as("SELECT * FROM results WHERE recording_id = ? ORDER BY created_at DESC, id DESC")
        .bind(recording_id)
        .fetch_all(ex)
        .await
}

/// One page of a recording's results, newest first.
pub async fn page_for_recording(
    ex: impl SqliteExecutor<'_>,
    recording_id: &str,
    page: super::Page,
) -> sqlx::Result<Vec<ResultRow>> {
    sqlx::query_as("SELECT * FROM results WHERE recording_id = ? ORDER BY created_at DESC, id DESC LIMIT ? OFFSET ?")
        .bind(recording_id)
        .bind(page.limit)
        .bind(page.offset)
        .fetch_all(ex)
        .await
}

/// How many results exist for a recording (crash-safety tests check "exactly one").
pub async fn count_for_recording(ex: impl SqliteExecutor<'_>, recording_id: &str) -> sqlx::Result<i64> {
    sqlx::query_scalar("SELECT COUNT(*) FROM results WHERE recording_id = ?")
        .bind(recording_id)
        .fetch_one(ex)
        .await
}

/// One turn event row for exports.
#[derive(Debug, Clone, Serialize, sqlx::FromRow)]
pub struct TurnExportRow {
    pub participant_code: String,
    pub cohort_name: Option<String>,
    pub recording_id: String,
    pub result_id: String,
    pub level_deg: i64,
    pub direction: String,
    pub start_s: f64,
    pub end_s: f64,
    pub angle_deg: f64,
}

/// Turn events of the latest result of every recording of a study, ordered for export.
pub async fn turns_for_study(ex: impl SqliteExecutor<'_>, study_id: &str) -> sqlx::Result<Vec<TurnExportRow>> {
    sqlx::query_as(
        "SELECT p.code AS participant_code, c.name AS cohort_name, r.recording_id, r.id AS result_id, \
         t.level_deg, t.direction, t.start_s, t.end_s, t.angle_deg \
         FROM results r \
         JOIN participants p ON p.id = r.participant_id \
         LEFT JOIN cohorts c ON c.id = p.cohort_id \
         JOIN turn_events t ON t.result_id = r.id \
         WHERE r.study_id = ? AND r.id = (SELECT r2.id FROM results r2 WHERE r2.recording_id = r.recording_id \
               ORDER BY r2.created_at DESC, r2.id DESC LIMIT 1) \
         ORDER BY p.code, r.recording_id, t.seq",
    )
    .bind(study_id)
    .fetch_all(ex)
    .await
}

/// How many results use this heading file.
pub async fn count_by_heading_key(ex: impl SqliteExecutor<'_>, key: &str) -> sqlx::Result<i64> {
    sqlx::query_scalar("SELECT COUNT(*) FROM results WHERE heading_key = ?")
        .bind(key)
        .fetch_one(ex)
        .await
}
