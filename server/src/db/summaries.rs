//! Stored counts for the laterality summaries. Only the newest result of each recording counts
//! (older re-analyses are kept but superseded).

use sqlx::SqliteExecutor;

/// Counts at one level of one recording's newest result (a recording has one row per level).
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct RecordingLevelRow {
    pub participant_id: String,
    pub code: String,
    pub cohort_id: Option<String>,
    pub recording_id: String,
    pub walking_s: f64,
    pub level_deg: i64,
    pub left_count: i64,
    pub right_count: i64,
}

/// Per-level counts of every analysed recording of a study, optionally of one cohort and/or
/// one participant, ordered by participant code and recording.
pub async fn recording_levels(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    cohort_id: Option<&str>,
    participant_id: Option<&str>,
) -> sqlx::Result<Vec<RecordingLevelRow>> {
    sqlx::query_as(
        "SELECT p.id AS participant_id, p.code, p.cohort_id, r.recording_id, r.walking_s, \
         c.level_deg, c.left_count, c.right_count \
         FROM participants p \
         JOIN results r ON r.participant_id = p.id \
         JOIN result_counts c ON c.result_id = r.id \
         WHERE p.study_id = ? AND (? IS NULL OR p.cohort_id = ?) AND (? IS NULL OR p.id = ?) \
         AND r.id = (SELECT r2.id FROM results r2 WHERE r2.recording_id = r.recording_id \
                     ORDER BY r2.created_at DESC, r2.id DESC LIMIT 1) \
         ORDER BY p.code, p.id, r.recording_id, c.level_deg",
    )
    .bind(study_id)
    .bind(cohort_id)
    .bind(cohort_id)
    .bind(participant_id)
    .bind(participant_id)
    .fetch_all(ex)
    .await
}
