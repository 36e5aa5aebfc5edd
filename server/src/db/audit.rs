//! The append-only audit log (database triggers refuse updates and deletes).

use super::now_text;
use serde::Serialize;
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct AuditEntry {
    pub seq: i64,
    pub at: String,
    pub token_id: Option<String>,
    /// e.g. `study.create`, `recording.upload`, `recording.delete`, `token.create`.
    pub action: String,
    pub study_id: Option<String>,
    /// Id of the object acted on.
    pub target: Option<String>,
    pub request_id: Option<String>,
    /// JSON text with details.
    pub detail: Option<String>,
}

/// Who did it and under which request.
#[derive(Debug, Clone, Default)]
pub struct Actor {
    pub token_id: Option<String>,
    pub request_id: Option<String>,
}

/// Appends one entry (call in the same transaction as the change it records).
pub async fn append(
    ex: impl SqliteExecutor<'_>,
    actor: &Actor,
    action: &str,
    study_id: Option<&str>,
    target: Option<&str>,
    detail: Option<&serde_json::Value>,
) -> sqlx::Result<()> {
    sqlx::query(
        "INSERT INTO audit_log (at, token_id, action, study_id, target, request_id, detail) \
         VALUES (?, ?, ?, ?, ?, ?, ?)",
    )
    .bind(now_text())
    .bind(&actor.token_id)
    .bind(action)
    .bind(study_id)
    .bind(target)
    .bind(&actor.request_id)
    .bind(detail.map(|d| d.to_string()))
    .execute(ex)
    .await?;
    Ok(())
}

/// Entries of a study, oldest first, after sequence number `after`.
pub async fn list_for_study(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    after: i64,
    limit: i64,
) -> sqlx::Result<Vec<AuditEntry>> {
    sqlx::query_as("SELECT * FROM audit_log WHERE study_id = ? AND seq > ? ORDER BY seq LIMIT ?")
        .bind(study_id)
        .bind(after)
        .bind(limit)
        .fetch_all(ex)
        .await
}

/// All entries (server admin).
pub async fn list_all(ex: impl SqliteExecutor<'_>, after: i64, limit: i64) -> sqlx::Result<Vec<AuditEntry>> {
    sqlx::query_as("SELECT * FROM audit_log WHERE seq > ? ORDER BY seq LIMIT ?")
        .bind(after)
        .bind(limit)
        .fetch_all(ex)
        .await
}
