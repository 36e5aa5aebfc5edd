//! Which rows refer to stored objects (so that no object is deleted while used, and objects no
//! row uses — left by a crash between commit and insert — are collected at start-up).

use sqlx::SqliteExecutor;

/// Rows (of any table) that refer to object `key`.
pub async fn reference_count(ex: impl SqliteExecutor<'_>, key: &str) -> sqlx::Result<i64> {
    sqlx::query_scalar(
        "SELECT (SELECT COUNT(*) FROM recordings WHERE storage_key = ?1) \
         + (SELECT COUNT(*) FROM results WHERE heading_key = ?1) \
         + (SELECT COUNT(*) FROM jobs WHERE input_key = ?1) \
         + (SELECT COUNT(*) FROM calibration_profiles WHERE session_sha256 = ?1)",
    )
    .bind(key)
    .fetch_one(ex)
    .await
}

/// Every referenced object key.
pub async fn referenced_keys(ex: impl SqliteExecutor<'_>) -> sqlx::Result<Vec<String>> {
    sqlx::query_scalar(
        "SELECT storage_key FROM recordings UNION SELECT heading_key FROM results \
         UNION SELECT input_key FROM jobs WHERE input_key IS NOT NULL \
         UNION SELECT session_sha256 FROM calibration_profiles WHERE session_sha256 IS NOT NULL",
    )
    .fetch_all(ex)
    .await
}
