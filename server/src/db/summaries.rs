//! Stored counts for the laterality summaries. Only the newest result of each recording counts
//! (older re-analyses are kept but superseded): the one whose analysis was requested last, by
//! its job's `created_at` then rowid — the same order as `results::latest_for_recording`.

use sqlx::SqliteExecutor;

/// One participant's counts at one level, summed over the newest result of each of their
/// recordings (a result has one row per level).
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct ParticipantLevelRow {
    pub participant_id: String,
    pub code: String,
    pub cohort_id: Option<String>,
    pub level_deg: i64,
    /// Recordings pooled at this level.
    pub recordings: i64,
    /// Their walking time, s.
    pub walking_s: f64,
    pub left_count: i64,
    pub right_count: i64,
}

/// Per-participant, per-level sums over every analysed recording of a study, optionally of one
/// cohort and/or one participant, ordered by participant code.
///
/// Why summed in SQL: the cohort summary of 200 participants × 7 recordings read one row per
/// recording and level (5 600 rows) and spent most of its time decoding them; the sums are 800
/// rows and pooling is a sum anyway (`rotometer_core::stats::pooled_participant_summary`).
pub async fn participant_levels(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    cohort_id: Option<&str>,
    participant_id: Option<&str>,
) -> sqlx::Result<Vec<ParticipantLevelRow>> {
    sqlx::query_as(
        "SELECT p.id AS participant_id, p.code, p.cohort_id, c.level_deg, \
         COUNT(*) AS recordings, TOTAL(r.walking_s) AS walking_s, \
         SUM(c.left_count) AS left_count, SUM(c.right_count) AS right_count \
         FROM participants p \
         JOIN results r ON r.participant_id = p.id \
         JOIN result_counts c ON c.result_id = r.id \
         WHERE p.study_id = ? AND (? IS NULL OR p.cohort_id = ?) AND (? IS NULL OR p.id = ?) \
         AND r.id = (SELECT r2.id FROM results r2 JOIN jobs j2 ON j2.id = r2.job_id \
                     WHERE r2.recording_id = r.recording_id \
                     ORDER BY j2.created_at DESC, j2.rowid DESC, r2.id DESC LIMIT 1) \
         GROUP BY p.id, c.level_deg \
         ORDER BY p.code, p.id, c.level_deg",
    )
    .bind(study_id)
    .bind(cohort_id)
    .bind(cohort_id)
    .bind(participant_id)
    .bind(participant_id)
    .fetch_all(ex)
    .await
}

/// The newest result of each recording (the one whose analysis was requested last), as a
/// condition on `r`: the same order as `participant_levels`.
/// (A macro, so that the queries stay string literals: sqlx takes no run-time SQL text.)
macro_rules! newest_result {
    () => {
        "r.id = (SELECT r2.id FROM results r2 JOIN jobs j2 ON j2.id = r2.job_id \
         WHERE r2.recording_id = r.recording_id ORDER BY j2.created_at DESC, j2.rowid DESC, r2.id DESC LIMIT 1)"
    };
}

/// One walking bout of a participant's newest results at one level.
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct BoutDbRow {
    pub day: String,
    pub seq: i64,
    pub start_s: f64,
    pub end_s: f64,
    pub level_deg: i64,
    pub left_count: i64,
    pub right_count: i64,
}

/// Every bout of one participant's newest results, in recording and time order.
pub async fn participant_bouts(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    participant_id: &str,
) -> sqlx::Result<Vec<BoutDbRow>> {
    sqlx::query_as(concat!(
        "SELECT b.day, b.seq, b.start_s, b.end_s, b.level_deg, b.left_count, b.right_count \
         FROM results r JOIN result_bouts b ON b.result_id = r.id JOIN recordings rec ON rec.id = r.recording_id \
         WHERE r.study_id = ? AND r.participant_id = ? AND ",
        newest_result!(),
        " \
         ORDER BY COALESCE(rec.start_utc, rec.uploaded_at), rec.id, b.seq, b.level_deg"
    ))
    .bind(study_id)
    .bind(participant_id)
    .fetch_all(ex)
    .await
}

/// A participant's walking and turns on one day at one level, summed over their newest results.
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct DayDbRow {
    pub participant_id: String,
    pub day: String,
    pub level_deg: i64,
    pub walking_s: f64,
    pub left_count: i64,
    pub right_count: i64,
}

/// Day rows of a study's participants (optionally of one cohort or one participant).
pub async fn days(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    cohort_id: Option<&str>,
    participant_id: Option<&str>,
) -> sqlx::Result<Vec<DayDbRow>> {
    sqlx::query_as(concat!(
        "SELECT p.id AS participant_id, d.day, d.level_deg, TOTAL(d.walking_s) AS walking_s, \
         SUM(d.left_count) AS left_count, SUM(d.right_count) AS right_count \
         FROM participants p JOIN results r ON r.participant_id = p.id JOIN result_days d ON d.result_id = r.id \
         WHERE p.study_id = ? AND (? IS NULL OR p.cohort_id = ?) AND (? IS NULL OR p.id = ?) AND ",
        newest_result!(),
        " \
         GROUP BY p.id, d.day, d.level_deg ORDER BY p.id, d.day, d.level_deg"
    ))
    .bind(study_id)
    .bind(cohort_id)
    .bind(cohort_id)
    .bind(participant_id)
    .bind(participant_id)
    .fetch_all(ex)
    .await
}

/// A participant's turns in the odd or even bouts at one level, over their newest results.
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct HalfDbRow {
    pub participant_id: String,
    pub odd: bool,
    pub level_deg: i64,
    pub left_count: i64,
    pub right_count: i64,
}

/// Half rows of a study's participants (optionally of one cohort or one participant).
pub async fn halves(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    cohort_id: Option<&str>,
    participant_id: Option<&str>,
) -> sqlx::Result<Vec<HalfDbRow>> {
    sqlx::query_as(concat!(
        "SELECT p.id AS participant_id, h.odd, h.level_deg, SUM(h.left_count) AS left_count, \
         SUM(h.right_count) AS right_count \
         FROM participants p JOIN results r ON r.participant_id = p.id JOIN result_halves h ON h.result_id = r.id \
         WHERE p.study_id = ? AND (? IS NULL OR p.cohort_id = ?) AND (? IS NULL OR p.id = ?) AND ",
        newest_result!(),
        " \
         GROUP BY p.id, h.odd, h.level_deg ORDER BY p.id, h.odd, h.level_deg"
    ))
    .bind(study_id)
    .bind(cohort_id)
    .bind(cohort_id)
    .bind(participant_id)
    .bind(participant_id)
    .fetch_all(ex)
    .await
}
