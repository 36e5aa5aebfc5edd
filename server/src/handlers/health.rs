//! `GET /healthz`: the process is up, the database takes a durable write, and the data
//! directory has room for more.

use crate::app::AppState;
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::Serialize;

/// The answer of `/healthz`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Health {
    /// `ok` (200) or `unavailable` (503).
    pub status: String,
    /// The server's version; present when `ok`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub version: Option<String>,
    /// Why the server is unavailable (the database takes no write, or the disk is full);
    /// present when `unavailable`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub error: Option<String>,
    /// `ok`, or why the database's write probe failed.
    pub database: String,
    /// Bytes free in the data directory (absent where the store cannot tell).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub free_bytes: Option<u64>,
    /// The reserve below which uploads are refused (`ROTOMETER_MIN_FREE_BYTES`).
    pub min_free_bytes: u64,
    /// True when `free_bytes` is below the reserve: uploads answer 507.
    pub disk_full: bool,
}

#[utoipa::path(get, path = "/healthz", operation_id = "health_healthz", tag = "operations",
    responses((status = 200, description = "serving", body = Health), (status = 503, description = "the database takes no write, or the data directory's disk is full", body = Health)))]
pub async fn healthz(State(st): State<AppState>) -> (StatusCode, Json<Health>) {
    let database = crate::db::ping(&st.pool).await;
    let min_free_bytes = st.config.min_free_bytes;
    let free = st.store.free_bytes();
    let free_bytes = free.as_ref().ok().copied().flatten();
    let disk_full = free_bytes.is_some_and(|f| f < min_free_bytes);
    let mut problems = Vec::new();
    if let Err(e) = &database {
        problems.push(e.to_string());
    }
    match &free {
        Err(e) => problems.push(format!("the data directory's free space cannot be read: {e}")),
        Ok(_) if disk_full => problems.push(format!(
            "the data directory's disk is full: {} bytes free, below the reserve of {min_free_bytes} (ROTOMETER_MIN_FREE_BYTES)",
            free_bytes.unwrap_or(0)
        )),
        Ok(_) => {}
    }
    let ok = problems.is_empty();
    let health = Health {
        status: if ok { "ok" } else { "unavailable" }.into(),
        version: ok.then(|| env!("CARGO_PKG_VERSION").into()),
        error: (!ok).then(|| problems.join("; ")),
        database: match &database {
            Ok(()) => "ok".into(),
            Err(e) => e.to_string(),
        },
        free_bytes,
        min_free_bytes,
        disk_full,
    };
    if !ok {
        tracing::warn!(error = health.error.as_deref().unwrap_or(""), "health check failed");
    }
    let status = if ok {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (status, Json(health))
}
