//! `GET /healthz`: the process is up and the database answers.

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
    /// Why the database does not answer; present when `unavailable`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub error: Option<String>,
}

#[utoipa::path(get, path = "/healthz", operation_id = "health_healthz", tag = "operations",
    responses((status = 200, description = "serving", body = Health), (status = 503, description = "database unavailable", body = Health)))]
pub async fn healthz(State(st): State<AppState>) -> (StatusCode, Json<Health>) {
    match crate::db::ping(&st.pool).await {
        Ok(_) => (
            StatusCode::OK,
            Json(Health {
                status: "ok".into(),
                version: Some(env!("CARGO_PKG_VERSION").into()),
                error: None,
            }),
        ),
        Err(e) => (
            StatusCode::SERVICE_UNAVAILABLE,
            Json(Health {
                status: "unavailable".into(),
                version: None,
                error: Some(e.to_string()),
            }),
        ),
    }
}
