//! `GET /healthz`: the process is up and the database answers.

use crate::app::AppState;
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;

#[utoipa::path(get, path = "/healthz", operation_id = "health_healthz", tag = "operations",
    responses((status = 200, description = "serving"), (status = 503, description = "database unavailable")))]
pub async fn healthz(State(st): State<AppState>) -> (StatusCode, Json<serde_json::Value>) {
    match crate::db::ping(&st.pool).await {
        Ok(_) => (
            StatusCode::OK,
            Json(serde_json::json!({"status": "ok", "version": env!("CARGO_PKG_VERSION")})),
        ),
        Err(e) => (
            StatusCode::SERVICE_UNAVAILABLE,
            Json(serde_json::json!({"status": "unavailable", "error": e.to_string()})),
        ),
    }
}
