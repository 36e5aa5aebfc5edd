//! Migrations on a database that already holds data: the validation migration rebuilds `jobs`
//! for the new kind without cascading into `results`, and foreign keys work (and are on)
//! afterwards; the `start_utc` migration leaves old rows NULL and start-up fills them.

use sqlx::sqlite::{SqliteConnectOptions, SqlitePoolOptions};
use std::str::FromStr;

const INIT: &str = include_str!("../../../migrations/20260101000001_init.sql");
const VALIDATION: &str = include_str!("../../../migrations/20260301000001_validation.sql");
const START_UTC: &str = include_str!("../../../migrations/20261215000001_recording_start_utc.sql");

async fn count(pool: &sqlx::SqlitePool, table: &'static str) -> i64 {
    let sql = match table {
        "jobs" => "SELECT COUNT(*) FROM jobs",
        "results" => "SELECT COUNT(*) FROM results",
        other => panic!("no count query for {other}"),
    };
    sqlx::query_scalar(sql).fetch_one(pool).await.unwrap()
}

/// A new database file in `dir`, foreign keys on, on one connection (as migrations run).
async fn empty_database(dir: &std::path::Path) -> sqlx::SqlitePool {
    let url = format!("sqlite://{}", dir.join("t.db").display());
    let opts = SqliteConnectOptions::from_str(&url)
        .unwrap()
        .create_if_missing(true)
        .foreign_keys(true);
    SqlitePoolOptions::new()
        .max_connections(1)
        .connect_with(opts)
        .await
        .unwrap()
}

#[tokio::test]
async fn rebuilding_jobs_keeps_results_and_foreign_keys() {
    let dir = tempfile::tempdir().unwrap();
    let pool = empty_database(dir.path()).await;
    sqlx::raw_sql(INIT).execute(&pool).await.unwrap();
    sqlx::raw_sql(
        "INSERT INTO studies VALUES ('st', 's', NULL, 't');
         INSERT INTO participants (id, study_id, code, created_at) VALUES ('pa', 'st', 'P1', 't');
         INSERT INTO recordings (id, study_id, participant_id, sha256, size_bytes, storage_key, uploaded_at)
             VALUES ('re', 'st', 'pa', 'h', 1, 'k', 't');
         INSERT INTO jobs (id, kind, study_id, recording_id, state, max_attempts, run_after_ms, params_json,
             algorithm_version, created_at) VALUES ('jo', 'analyze', 'st', 're', 'succeeded', 5, 0, '{}', 'v', 't');
         INSERT INTO results (id, job_id, recording_id, study_id, participant_id, algorithm_version, method,
             params_json, report_json, heading_key, samples, duration_s, walking_s, created_at)
             VALUES ('rs', 'jo', 're', 'st', 'pa', 'v', 'imu', '{}', '{}', 'k', 1, 1, 1, 't');",
    )
    .execute(&pool)
    .await
    .unwrap();
    // The old schema refuses the new kind.
    let refused = sqlx::query(
        "INSERT INTO jobs (id, kind, study_id, state, max_attempts, run_after_ms, params_json, \
         algorithm_version, created_at) VALUES ('j0', 'validate', 'st', 'queued', 5, 0, '{}', 'v', 't')",
    )
    .execute(&pool)
    .await;
    assert!(refused.is_err());

    assert!(
        VALIDATION.starts_with("-- no-transaction"),
        "sqlx must not wrap the file"
    );
    sqlx::raw_sql(VALIDATION).execute(&pool).await.unwrap();

    assert_eq!(count(&pool, "jobs").await, 1);
    assert_eq!(count(&pool, "results").await, 1, "no result was cascaded away");
    let fk: i64 = sqlx::query_scalar("PRAGMA foreign_keys")
        .fetch_one(&pool)
        .await
        .unwrap();
    assert_eq!(fk, 1, "foreign keys are on again");
    let problems = sqlx::query("PRAGMA foreign_key_check").fetch_all(&pool).await.unwrap();
    assert!(problems.is_empty());
    sqlx::query(
        "INSERT INTO jobs (id, kind, study_id, state, max_attempts, run_after_ms, params_json, \
         algorithm_version, created_at) VALUES ('j2', 'validate', 'st', 'queued', 5, 0, '{}', 'v', 't')",
    )
    .execute(&pool)
    .await
    .unwrap();
    // `results.job_id` still refers to the (rebuilt) jobs table: deleting the job cascades to
    // its result.
    sqlx::query("DELETE FROM jobs WHERE id = 'jo'")
        .execute(&pool)
        .await
        .unwrap();
    assert_eq!(count(&pool, "jobs").await, 1, "only the validate job is left");
    assert_eq!(count(&pool, "results").await, 0);
}

#[tokio::test]
async fn recordings_from_before_start_utc_get_it_at_start_up() {
    let dir = tempfile::tempdir().unwrap();
    let pool = empty_database(dir.path()).await;
    sqlx::raw_sql(INIT).execute(&pool).await.unwrap();
    sqlx::raw_sql(VALIDATION).execute(&pool).await.unwrap();
    sqlx::raw_sql(
        "INSERT INTO studies VALUES ('st', 's', NULL, 't');
         INSERT INTO participants (id, study_id, code, created_at) VALUES ('pa', 'st', 'P1', 't');
         INSERT INTO recordings (id, study_id, participant_id, sha256, size_bytes, storage_key, start_time, uploaded_at)
             VALUES ('r1', 'st', 'pa', 'h1', 1, 'k1', '2024-03-01T00:30:00+01:00', 't'),
                    ('r2', 'st', 'pa', 'h2', 1, 'k2', '2024-03-01 10:00:00', 't'),
                    ('r3', 'st', 'pa', 'h3', 1, 'k3', 'not a time', 't'),
                    ('r4', 'st', 'pa', 'h4', 1, 'k4', NULL, 't');",
    )
    .execute(&pool)
    .await
    .unwrap();
    sqlx::raw_sql(START_UTC).execute(&pool).await.unwrap();
    assert_eq!(super::recordings::fill_start_utc(&pool).await.unwrap(), 2);
    let rows: Vec<(String, Option<String>)> = sqlx::query_as("SELECT id, start_utc FROM recordings ORDER BY id")
        .fetch_all(&pool)
        .await
        .unwrap();
    let want = [
        ("r1", Some("2024-02-29T23:30:00.000000Z")),
        ("r2", Some("2024-03-01T10:00:00.000000Z")),
        ("r3", None),
        ("r4", None),
    ];
    let got: Vec<(&str, Option<&str>)> = rows.iter().map(|(i, u)| (i.as_str(), u.as_deref())).collect();
    assert_eq!(got, want);
    // Nothing left to fill: the unparsable one is looked at again and stays NULL.
    assert_eq!(super::recordings::fill_start_utc(&pool).await.unwrap(), 0);
}

/// An upgrade interrupted after the validation migration committed its work but before sqlx
/// recorded it: the next start records it instead of failing on its existing tables.
#[tokio::test]
async fn an_interrupted_validation_migration_is_recorded_not_rerun() {
    let dir = tempfile::tempdir().unwrap();
    let url = format!("sqlite://{}", dir.path().join("t.db").display());
    let pool = super::connect(&url).await.unwrap();
    sqlx::query("DELETE FROM _sqlx_migrations WHERE version = 20260301000001")
        .execute(&pool)
        .await
        .unwrap();
    pool.close().await;
    let pool = super::connect(&url).await.expect("start after the interrupted upgrade");
    let recorded: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM _sqlx_migrations WHERE version = 20260301000001")
        .fetch_one(&pool)
        .await
        .unwrap();
    assert_eq!(recorded, 1);
    pool.close().await;
    // And the recorded row is what sqlx itself would have written: a third start validates
    // every applied migration's checksum.
    super::connect(&url).await.expect("checksums agree");
}
