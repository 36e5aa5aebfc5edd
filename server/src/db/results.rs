//! Analysis results, stored relationally: one `results` row (provenance, the report without the
//! heading samples, walking time), counts per level and direction, turn events and segments.

use super::{Conn, new_id, now_text};
use rotometer_core::report::AnalysisReport;
use rotometer_core::stats::bouts::BoutTable;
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
    /// The recording's start (`recordings.start_utc`): the bouts' days are counted from it.
    pub start_utc: Option<&'a str>,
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
    for (seq, t) in r.report.turn_list.iter().enumerate() {
        sqlx::query(
            "INSERT INTO whole_turns (result_id, seq, start_s, end_s, angle_deg, direction, duration_s, \
             peak_rate_dps, mean_rate_dps, steps, level_deg) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&id)
        .bind(seq as i64)
        .bind(t.start_s)
        .bind(t.end_s)
        .bind(t.angle_deg)
        .bind(t.direction.name())
        .bind(t.duration_s)
        .bind(t.peak_rate_dps)
        .bind(t.mean_rate_dps)
        .bind(t.steps.map(|x| x as i64))
        .bind(t.level_deg.map(i64::from))
        .execute(&mut *conn)
        .await?;
    }
    let session = session_key(r.recording_id);
    insert_bouts(conn, &id, &BoutTable::from_report(r.report, r.start_utc, &session)).await?;
    Ok(id)
}

/// The "day" of a recording without a start time: the recording itself, one session.
pub fn session_key(recording_id: &str) -> String {
    format!("recording {recording_id}")
}

/// Writes a result's bout, day and half rows.
pub async fn insert_bouts(conn: &mut Conn, result_id: &str, t: &BoutTable) -> sqlx::Result<()> {
    for b in &t.bouts {
        sqlx::query(
            "INSERT INTO result_bouts (result_id, seq, day, start_s, end_s, level_deg, left_count, right_count) \
             VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(result_id)
        .bind(b.seq as i64)
        .bind(&b.day)
        .bind(b.start_s)
        .bind(b.end_s)
        .bind(b.level_deg as i64)
        .bind(b.counts.left as i64)
        .bind(b.counts.right as i64)
        .execute(&mut *conn)
        .await?;
    }
    for d in &t.days {
        sqlx::query(
            "INSERT INTO result_days (result_id, day, walking_s, level_deg, left_count, right_count) \
             VALUES (?, ?, ?, ?, ?, ?)",
        )
        .bind(result_id)
        .bind(&d.day)
        .bind(d.walking_s)
        .bind(d.level_deg as i64)
        .bind(d.counts.left as i64)
        .bind(d.counts.right as i64)
        .execute(&mut *conn)
        .await?;
    }
    for h in &t.halves {
        sqlx::query(
            "INSERT INTO result_halves (result_id, odd, level_deg, left_count, right_count) VALUES (?, ?, ?, ?, ?)",
        )
        .bind(result_id)
        .bind(h.odd)
        .bind(h.level_deg as i64)
        .bind(h.counts.left as i64)
        .bind(h.counts.right as i64)
        .execute(&mut *conn)
        .await?;
    }
    Ok(())
}

/// Fills the bout, day and half rows of results stored before those tables existed, from
/// their stored report (called at start-up). Returns the results filled.
pub async fn fill_bouts(pool: &super::Pool) -> anyhow::Result<u64> {
    let todo: Vec<(String, String, Option<String>, String)> = sqlx::query_as(
        "SELECT r.id, r.report_json, rec.start_utc, rec.id FROM results r JOIN recordings rec ON rec.id = r.recording_id \
         WHERE NOT EXISTS (SELECT 1 FROM result_days d WHERE d.result_id = r.id) \
         AND EXISTS (SELECT 1 FROM segments s WHERE s.result_id = r.id)",
    )
    .fetch_all(pool)
    .await?;
    let mut filled = 0;
    for (id, report_json, start_utc, recording_id) in todo {
        let report: AnalysisReport = match serde_json::from_str(&report_json) {
            Ok(r) => r,
            Err(e) => {
                tracing::warn!(result = id, error = %e, "stored report unreadable: its bouts are not filled");
                continue;
            }
        };
        let mut tx = super::begin_write(pool).await?;
        let table = BoutTable::from_report(&report, start_utc.as_deref(), &session_key(&recording_id));
        insert_bouts(&mut tx, &id, &table).await?;
        tx.commit().await?;
        filled += 1;
    }
    Ok(filled)
}

pub async fn get(ex: impl SqliteExecutor<'_>, id: &str) -> sqlx::Result<Option<ResultRow>> {
    sqlx::query_as("SELECT * FROM results WHERE id = ?")
        .bind(id)
        .fetch_optional(ex)
        .await
}

// "Newest" result of a recording = the one whose analysis was *requested* last: ordered by its
// job's `created_at` (set when the job is enqueued), ties broken by the job's rowid (insertion
// order), then the result id. Not `results.created_at`: that is when the job finished, and a
// re-analysis requested earlier can finish later (another worker, a retry). Every query below
// and `summaries::participant_levels` use this same order (docs/statistics.md, "Which result").

/// The newest result of a recording (the one summaries use): the latest-requested analysis.
pub async fn latest_for_recording(ex: impl SqliteExecutor<'_>, recording_id: &str) -> sqlx::Result<Option<ResultRow>> {
    sqlx::query_as(
        "SELECT r.* FROM results r JOIN jobs j ON j.id = r.job_id WHERE r.recording_id = ? \
         ORDER BY j.created_at DESC, j.rowid DESC, r.id DESC LIMIT 1",
    )
    .bind(recording_id)
    .fetch_optional(ex)
    .await
}

/// Every result of a recording, newest (latest-requested) first; re-analyses with other
/// parameters are kept.
pub async fn list_for_recording(ex: impl SqliteExecutor<'_>, recording_id: &str) -> sqlx::Result<Vec<ResultRow>> {
    sqlx::query_as(
        "SELECT r.* FROM results r JOIN jobs j ON j.id = r.job_id WHERE r.recording_id = ? \
         ORDER BY j.created_at DESC, j.rowid DESC, r.id DESC",
    )
    .bind(recording_id)
    .fetch_all(ex)
    .await
}

/// One page of a recording's results, newest (latest-requested) first.
pub async fn page_for_recording(
    ex: impl SqliteExecutor<'_>,
    recording_id: &str,
    page: super::Page,
) -> sqlx::Result<Vec<ResultRow>> {
    sqlx::query_as(
        "SELECT r.* FROM results r JOIN jobs j ON j.id = r.job_id WHERE r.recording_id = ? \
         ORDER BY j.created_at DESC, j.rowid DESC, r.id DESC LIMIT ? OFFSET ?",
    )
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

/// Turn events of the newest (latest-requested) result of every recording of a study, ordered
/// for export.
pub async fn turns_for_study(ex: impl SqliteExecutor<'_>, study_id: &str) -> sqlx::Result<Vec<TurnExportRow>> {
    sqlx::query_as(
        "SELECT p.code AS participant_code, c.name AS cohort_name, r.recording_id, r.id AS result_id, \
         t.level_deg, t.direction, t.start_s, t.end_s, t.angle_deg \
         FROM results r \
         JOIN participants p ON p.id = r.participant_id \
         LEFT JOIN cohorts c ON c.id = p.cohort_id \
         JOIN turn_events t ON t.result_id = r.id \
         WHERE r.study_id = ? AND r.id = (SELECT r2.id FROM results r2 JOIN jobs j2 ON j2.id = r2.job_id \
               WHERE r2.recording_id = r.recording_id \
               ORDER BY j2.created_at DESC, j2.rowid DESC, r2.id DESC LIMIT 1) \
         ORDER BY p.code, r.recording_id, t.seq",
    )
    .bind(study_id)
    .fetch_all(ex)
    .await
}

/// A whole turn of an export, with whose it is.
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct WholeTurnExportRow {
    pub participant_code: String,
    pub cohort_name: Option<String>,
    pub recording_id: String,
    pub result_id: String,
    pub start_s: f64,
    pub end_s: f64,
    pub angle_deg: f64,
    pub direction: String,
    pub duration_s: f64,
    pub peak_rate_dps: f64,
    pub mean_rate_dps: f64,
    pub steps: Option<i64>,
    pub level_deg: Option<i64>,
}

/// Whole turns of the newest result of every recording of a study, ordered for export.
pub async fn whole_turns_for_study(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
) -> sqlx::Result<Vec<WholeTurnExportRow>> {
    sqlx::query_as(
        "SELECT p.code AS participant_code, c.name AS cohort_name, r.recording_id, r.id AS result_id, \
         w.start_s, w.end_s, w.angle_deg, w.direction, w.duration_s, w.peak_rate_dps, w.mean_rate_dps, \
         w.steps, w.level_deg \
         FROM results r \
         JOIN participants p ON p.id = r.participant_id \
         LEFT JOIN cohorts c ON c.id = p.cohort_id \
         JOIN whole_turns w ON w.result_id = r.id \
         WHERE r.study_id = ? AND r.id = (SELECT r2.id FROM results r2 JOIN jobs j2 ON j2.id = r2.job_id \
               WHERE r2.recording_id = r.recording_id \
               ORDER BY j2.created_at DESC, j2.rowid DESC, r2.id DESC LIMIT 1) \
         ORDER BY p.code, r.recording_id, w.seq",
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

#[cfg(test)]
mod tests {
    use super::*;

    /// One study, participant and recording; analyses are added with [`analysis`].
    async fn database(dir: &std::path::Path) -> crate::db::Pool {
        let pool = crate::db::connect(&format!("sqlite://{}", dir.join("t.db").display()))
            .await
            .unwrap();
        sqlx::raw_sql(
            "INSERT INTO studies VALUES ('st', 's', NULL, 't');
             INSERT INTO participants (id, study_id, code, created_at) VALUES ('pa', 'st', 'P1', 't');
             INSERT INTO recordings (id, study_id, participant_id, sha256, size_bytes, storage_key, uploaded_at)
                 VALUES ('re', 'st', 'pa', 'h', 1, 'k', 't');",
        )
        .execute(&pool)
        .await
        .unwrap();
        pool
    }

    /// An analyze job requested at `requested` whose result (left/right turns at 90°, one turn
    /// event, `walking_s`) was stored at `finished`.
    async fn analysis(
        pool: &crate::db::Pool,
        job: &str,
        result: &str,
        requested: &str,
        finished: &str,
        (left, right, walking_s): (i64, i64, f64),
    ) {
        sqlx::query(
            "INSERT INTO jobs (id, kind, study_id, recording_id, state, max_attempts, run_after_ms, params_json, \
             algorithm_version, result_id, created_at, finished_at) \
             VALUES (?, 'analyze', 'st', 're', 'succeeded', 5, 0, '{}', 'v', ?, ?, ?)",
        )
        .bind(job)
        .bind(result)
        .bind(requested)
        .bind(finished)
        .execute(pool)
        .await
        .unwrap();
        sqlx::query(
            "INSERT INTO results (id, job_id, recording_id, study_id, participant_id, algorithm_version, method, \
             params_json, report_json, heading_key, samples, duration_s, walking_s, created_at) \
             VALUES (?, ?, 're', 'st', 'pa', 'v', 'imu', '{}', '{}', 'k', 1, 1, ?, ?)",
        )
        .bind(result)
        .bind(job)
        .bind(walking_s)
        .bind(finished)
        .execute(pool)
        .await
        .unwrap();
        sqlx::query("INSERT INTO result_counts VALUES (?, 90, ?, ?)")
            .bind(result)
            .bind(left)
            .bind(right)
            .execute(pool)
            .await
            .unwrap();
        sqlx::query("INSERT INTO turn_events VALUES (?, 0, 90, 'left', 1.0, 2.0, 90.0)")
            .bind(result)
            .execute(pool)
            .await
            .unwrap();
    }

    /// The result id every "newest result" query picks: the result endpoint's default, the
    /// first of the list and of a page, the summary's counts and the turn export.
    async fn newest_everywhere(pool: &crate::db::Pool) -> (String, (i64, i64, f64)) {
        let latest = latest_for_recording(pool, "re").await.unwrap().unwrap().id;
        let listed = list_for_recording(pool, "re").await.unwrap()[0].id.clone();
        let paged = page_for_recording(pool, "re", crate::db::Page { limit: 1, offset: 0 })
            .await
            .unwrap()[0]
            .id
            .clone();
        let turns = turns_for_study(pool, "st").await.unwrap();
        assert_eq!(turns.len(), 1, "one result's turns exported");
        assert_eq!([&listed, &paged, &turns[0].result_id], [&latest; 3]);
        let rows = crate::db::summaries::participant_levels(pool, "st", None, None)
            .await
            .unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].recordings, 1, "one result per recording pooled");
        (latest, (rows[0].left_count, rows[0].right_count, rows[0].walking_s))
    }

    #[tokio::test]
    async fn newest_result_is_the_analysis_requested_last_not_the_one_finished_last() {
        let dir = tempfile::tempdir().unwrap();
        let pool = database(dir.path()).await;
        // A is requested first but finishes after B (another worker was faster, or A was
        // retried). Its id also sorts after B's, so only the request order can pick B.
        let (a, b) = ("rs-2", "rs-1");
        analysis(
            &pool,
            "jo-a",
            a,
            "2026-01-01T10:00:00.000000Z",
            "2026-01-01T11:00:00.000000Z",
            (9, 1, 100.0),
        )
        .await;
        analysis(
            &pool,
            "jo-b",
            b,
            "2026-01-01T10:05:00.000000Z",
            "2026-01-01T10:30:00.000000Z",
            (2, 8, 200.0),
        )
        .await;
        assert_eq!(newest_everywhere(&pool).await, (b.to_string(), (2, 8, 200.0)));
        let all: Vec<String> = list_for_recording(&pool, "re")
            .await
            .unwrap()
            .into_iter()
            .map(|r| r.id)
            .collect();
        assert_eq!(all, [b, a], "newest first");
    }

    #[tokio::test]
    async fn analyses_requested_in_the_same_microsecond_go_by_insertion_order() {
        let dir = tempfile::tempdir().unwrap();
        let pool = database(dir.path()).await;
        let at = "2026-01-01T10:00:00.000000Z";
        analysis(&pool, "jo-z", "rs-z", at, "2026-01-01T10:02:00.000000Z", (1, 1, 10.0)).await;
        analysis(&pool, "jo-a", "rs-a", at, "2026-01-01T10:01:00.000000Z", (0, 3, 30.0)).await;
        assert_eq!(newest_everywhere(&pool).await, ("rs-a".to_string(), (0, 3, 30.0)));
    }
}
