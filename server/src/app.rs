//! The application: shared state, the router with its middleware, start-up and shutdown.

use crate::config::ServerConfig;
use crate::error::ApiError;
use crate::handlers::{
    calibrations, cohorts, devices, exports, health, jobs, participants, recordings, results, studies, summaries,
    tokens, validations,
};
use crate::jobs::JobQueue;
use crate::storage::{BlobStore, LocalStore};
use anyhow::Context;
use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderName, HeaderValue, Method, Request, StatusCode, Uri, header};
use axum::response::IntoResponse;
use axum::routing::{get, patch, post};
use std::sync::Arc;
use std::time::Duration;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::set_header::SetResponseHeaderLayer;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;

/// Header carrying the request id (set when the client sends none, echoed in the response,
/// logged with every line, stored in the audit log).
pub const REQUEST_ID_HEADER: &str = "x-request-id";

/// What every handler can reach.
#[derive(Debug, Clone)]
pub struct AppState {
    pub pool: crate::db::Pool,
    pub store: Arc<dyn BlobStore>,
    pub config: Arc<ServerConfig>,
    pub jobs: JobQueue,
    /// Serialises adding references to stored objects with deleting unreferenced ones.
    pub objects: Arc<crate::object_refs::ObjectRefs>,
}

impl AppState {
    /// Opens the data directory: database (migrated), file store (staging files of a crashed
    /// run removed, objects no row refers to collected).
    pub async fn open(config: ServerConfig) -> anyhow::Result<Self> {
        std::fs::create_dir_all(&config.store.data_dir)
            .with_context(|| format!("creating data directory {}", config.store.data_dir.display()))?;
        // The store first: it takes the data directory's lock, and a refused second server
        // must not have opened, created or migrated any database.
        let local = LocalStore::open(&config.store.data_dir).context("opening the file store")?;
        let sole_user = local.holds_lock() && config.store.database_url.is_none();
        let store: Arc<dyn BlobStore> = Arc::new(local);
        let pool = crate::db::connect(&config.store.database_url()).await?;
        if sole_user {
            // The data directory's lock is ours, and the database is the data directory's own:
            // a job still `running` belongs to a server that is gone (a crash, a kill).
            let reclaimed = crate::db::jobs::expire_all_leases(&pool).await?;
            if reclaimed > 0 {
                tracing::warn!(
                    reclaimed,
                    "jobs left running by a stopped server are picked up again now"
                );
            }
        }
        let filled = crate::db::recordings::fill_start_utc(&pool).await?;
        if filled > 0 {
            tracing::info!(
                filled,
                "normalised the start times of recordings stored before start_utc existed"
            );
        }
        let bouts = crate::db::results::fill_bouts(&pool).await?;
        if bouts > 0 {
            tracing::info!(
                results = bouts,
                "filled the bout, day and half rows of results stored before they existed"
            );
        }
        let cpu = crate::config::cores();
        let state = Self {
            pool,
            store,
            config: Arc::new(config),
            jobs: JobQueue::new(cpu),
            objects: Arc::default(),
        };
        state.collect_orphans().await?;
        Ok(state)
    }

    /// Sets aside objects that no row refers to (an upload or result interrupted between
    /// writing its file and committing its row leaves one; a database that is not this data
    /// directory's — a typo in its URL, a restored backup — leaves many). They are moved to
    /// `<data-dir>/unreferenced/`, never deleted. Runs before the server accepts requests.
    async fn collect_orphans(&self) -> anyhow::Result<()> {
        let referenced: std::collections::HashSet<String> = crate::db::blobs::referenced_keys(&self.pool)
            .await?
            .into_iter()
            .collect();
        // A database restored from a backup refers to objects an earlier start set aside.
        match self.store.restore_referenced(&referenced).await {
            Ok(keys) if !keys.is_empty() => tracing::warn!(
                restored = keys.len(),
                "stored files set aside as unreferenced are referenced again: moved back from {}/",
                crate::storage::UNREFERENCED_DIR
            ),
            Ok(_) => {}
            Err(e) => {
                tracing::error!(error = %e, "moving referenced files back from the unreferenced directory failed")
            }
        }
        let mut moved = 0usize;
        for key in self.store.list_keys().await? {
            if !referenced.contains(&key) {
                // A file that cannot be moved stays where it is: start-up goes on.
                match self.store.set_aside(&key).await {
                    Ok(Some(to)) => {
                        tracing::warn!(key, to, "stored file no database row refers to: set aside");
                        moved += 1;
                    }
                    Ok(None) => {}
                    Err(e) => {
                        tracing::error!(key, error = %e, "stored file no database row refers to could not be set aside: left in place")
                    }
                }
            }
        }
        if moved > 0 {
            tracing::warn!(
                moved,
                "stored files no database row refers to were moved to {}/; an interrupted upload leaves one, many mean the database is not this data directory's (check ROTOMETER_DATABASE_URL); move them back into blobs/ to restore, or delete them once checked",
                crate::storage::UNREFERENCED_DIR
            );
        }
        Ok(())
    }
}

/// The router: `/healthz`, `/api/openapi.json`, `/api/v1/…`, and the dashboard at `/`.
pub fn router(state: AppState) -> Router {
    let cfg = state.config.clone();
    let timeout = Duration::from_secs_f64(cfg.request_timeout_s.max(1.0));

    // Streamed uploads: no overall timeout (an idle timeout applies), no axum body limit (the
    // configured upload limit is enforced while streaming).
    let uploads = Router::new()
        .route(
            "/api/v1/studies/{study}/participants/{participant}/recordings",
            axum::routing::put(recordings::upload_raw).post(recordings::upload_multipart),
        )
        .route("/api/v1/devices/{device}/calibrations", post(calibrations::create))
        .layer(DefaultBodyLimit::disable());

    let api = Router::new()
        .route("/api/v1/me", get(tokens::me))
        .route("/api/v1/tokens", post(tokens::create))
        .route("/api/v1/tokens/{token_id}", axum::routing::delete(tokens::revoke))
        .route("/api/v1/studies", get(studies::list).post(studies::create))
        .route("/api/v1/studies/{study}", get(studies::get).patch(studies::update))
        .route("/api/v1/studies/{study}/audit", get(studies::audit))
        .route(
            "/api/v1/studies/{study}/tokens",
            get(tokens::list_for_study).post(tokens::create_for_study),
        )
        .route(
            "/api/v1/studies/{study}/cohorts",
            get(cohorts::list).post(cohorts::create),
        )
        .route(
            "/api/v1/studies/{study}/cohorts/{cohort}",
            get(cohorts::get).patch(cohorts::update).delete(cohorts::delete),
        )
        .route(
            "/api/v1/studies/{study}/participants",
            get(participants::list).post(participants::create),
        )
        .route(
            "/api/v1/studies/{study}/participants/{participant}",
            get(participants::get)
                .patch(participants::update)
                .delete(participants::delete),
        )
        .route(
            "/api/v1/studies/{study}/devices",
            get(devices::list).post(devices::create),
        )
        .route(
            "/api/v1/studies/{study}/devices/{device}",
            get(devices::get).merge(patch(devices::update)).delete(devices::delete),
        )
        .route("/api/v1/studies/{study}/recordings", get(recordings::list))
        .route("/api/v1/studies/{study}/jobs", get(jobs::list))
        .route("/api/v1/devices/{device}/calibrations", get(calibrations::list))
        .route(
            "/api/v1/devices/{device}/calibrations/{calibration}",
            get(calibrations::get),
        )
        .route(
            "/api/v1/recordings/{recording}",
            get(recordings::get).delete(recordings::delete),
        )
        .route("/api/v1/recordings/{recording}/jobs", get(recordings::jobs))
        .route("/api/v1/recordings/{recording}/analyses", post(recordings::reanalyze))
        .route("/api/v1/recordings/{recording}/result", get(results::get))
        .route("/api/v1/recordings/{recording}/results", get(results::list))
        .route("/api/v1/recordings/{recording}/heading", get(results::heading))
        .route("/api/v1/jobs/{job}", get(jobs::get))
        .route(
            "/api/v1/studies/{study}/reference-paths",
            get(validations::list_paths).post(validations::create_path),
        )
        .route(
            "/api/v1/studies/{study}/reference-paths/{reference_path}",
            get(validations::get_path),
        )
        .route(
            "/api/v1/studies/{study}/validations",
            get(validations::list).post(validations::create),
        )
        .route("/api/v1/validations/{validation}", get(validations::get))
        .route(
            "/api/v1/studies/{study}/participants/{participant}/summary",
            get(summaries::participant),
        )
        .route(
            "/api/v1/studies/{study}/cohorts/{cohort}/summary",
            get(summaries::cohort),
        )
        .route("/api/v1/studies/{study}/compare", get(summaries::compare))
        .route("/api/v1/studies/{study}/export/turns.csv", get(exports::turns))
        .route("/api/v1/studies/{study}/export/summary.csv", get(exports::summary))
        .route("/api/v1/studies/{study}/export/days.csv", get(exports::days))
        .route("/api/v1/studies/{study}/export/turn_list.csv", get(exports::turn_list))
        .route(
            "/api/v1/studies/{study}/export/reliability.csv",
            get(exports::reliability),
        )
        .route("/api/openapi.json", get(crate::openapi::document))
        .route("/healthz", get(health::healthz))
        .layer(DefaultBodyLimit::max(cfg.max_json_bytes))
        .layer(TimeoutLayer::with_status_code(StatusCode::REQUEST_TIMEOUT, timeout))
        .layer(axum::middleware::map_response(
            move |resp: axum::response::Response| async move { timeout_problem(resp, timeout) },
        ));

    // Unknown paths and methods answer with problem documents too (axum's own answers have
    // empty bodies). The 405 fallback applies to the routes registered above.
    let mut app = uploads.merge(api).method_not_allowed_fallback(method_not_allowed);
    if cfg.web_dir.is_dir() {
        let files = tower::ServiceBuilder::new()
            .layer(SetResponseHeaderLayer::overriding(
                header::CONTENT_SECURITY_POLICY,
                HeaderValue::from_static(DASHBOARD_CSP),
            ))
            // Revalidated (ETag, Last-Modified) rather than not stored: an upgrade's new files
            // are seen at the next load.
            .layer(SetResponseHeaderLayer::overriding(
                header::CACHE_CONTROL,
                HeaderValue::from_static("no-cache"),
            ))
            .service(
                tower_http::services::ServeDir::new(&cfg.web_dir)
                    .append_index_html_on_directories(true)
                    .call_fallback_on_method_not_allowed(true)
                    .not_found_service(axum::handler::HandlerWithoutStateExt::into_service(not_found)),
            );
        app = app.fallback(move |req: Request<axum::body::Body>| {
            let files = files.clone();
            async move {
                if is_api_path(req.uri().path()) {
                    return not_found(req.method().clone(), req.uri().clone()).await.into_response();
                }
                match tower::ServiceExt::oneshot(files, req).await {
                    Ok(resp) => resp.into_response(),
                    Err(never) => match never {},
                }
            }
        });
    } else {
        app = app.fallback(not_found);
    }
    let request_id = HeaderName::from_static(REQUEST_ID_HEADER);
    app.with_state(state)
        .layer(PropagateRequestIdLayer::new(request_id.clone()))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(|req: &Request<_>| {
                    let id = req
                        .headers()
                        .get(REQUEST_ID_HEADER)
                        .and_then(|v| v.to_str().ok())
                        .unwrap_or("-");
                    tracing::info_span!("request", request_id = %id, method = %req.method(), path = %req.uri().path())
                })
                // One line per request (status, latency) inside its span, so with its request id.
                .on_response(tower_http::trace::DefaultOnResponse::new().level(tracing::Level::INFO)),
        )
        .layer(SetRequestIdLayer::new(request_id, MakeRequestUuid))
        .layer(SetResponseHeaderLayer::overriding(
            header::X_CONTENT_TYPE_OPTIONS,
            HeaderValue::from_static("nosniff"),
        ))
        .layer(SetResponseHeaderLayer::overriding(
            header::REFERRER_POLICY,
            HeaderValue::from_static("no-referrer"),
        ))
        .layer(SetResponseHeaderLayer::overriding(
            header::X_FRAME_OPTIONS,
            HeaderValue::from_static("DENY"),
        ))
        // The dashboard's files set their own policy and caching (above); every other answer
        // is the API's: nothing in it may load or frame anything, and nothing is stored.
        .layer(SetResponseHeaderLayer::if_not_present(
            header::CONTENT_SECURITY_POLICY,
            HeaderValue::from_static(API_CSP),
        ))
        .layer(SetResponseHeaderLayer::if_not_present(
            header::CACHE_CONTROL,
            HeaderValue::from_static("no-store"),
        ))
}

/// Content-Security-Policy of the dashboard's files: scripts, styles, data and images from the
/// server itself only — no inline script, style element or attribute, no `eval` (the dashboard
/// sets styles through the CSSOM, which the policy allows) — and no framing (clickjacking).
/// `data:` images: the page's empty favicon.
pub const DASHBOARD_CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; \
     connect-src 'self'; font-src 'self'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// Content-Security-Policy of every other answer (JSON, CSV, problem documents).
pub const API_CSP: &str = "default-src 'none'; frame-ancestors 'none'";

/// Paths the dashboard's files never answer for.
fn is_api_path(path: &str) -> bool {
    path == "/api" || path.starts_with("/api/") || path == "/healthz"
}

/// 404 for a path no route (and no dashboard file) matches.
async fn not_found(method: Method, uri: Uri) -> ApiError {
    ApiError::NotFound(format!("no route for {method} {}", uri.path()))
}

/// 405 for a route that exists without this method.
async fn method_not_allowed(method: Method, uri: Uri) -> ApiError {
    ApiError::MethodNotAllowed(format!("{} does not support {method}", uri.path()))
}

/// Runs the server until SIGINT/SIGTERM: HTTP stops accepting, running jobs get the grace
/// period to finish and otherwise return to the queue.
pub async fn serve(config: ServerConfig) -> anyhow::Result<()> {
    let workers = config.worker_count();
    let bind = config.bind;
    let state = AppState::open(config).await?;
    let listener = tokio::net::TcpListener::bind(bind)
        .await
        .with_context(|| format!("binding {bind}"))?;
    let addr = listener.local_addr()?;
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    let handles = crate::jobs::spawn_workers(state.clone(), workers, stop_rx);
    tracing::info!(%addr, workers, data_dir = %state.config.store.data_dir.display(), "rotometer server listening");
    // Tests and scripts read this line to find the port when binding port 0.
    println!("listening on http://{addr}");
    let app = router(state.clone());
    // Without TCP_NODELAY, a response written in two segments waits for the client's delayed
    // ACK (~40 ms on Linux): small JSON answers would take 40 ms instead of < 1 ms.
    use axum::serve::ListenerExt;
    let listener = listener.tap_io(|tcp| {
        if let Err(e) = tcp.set_nodelay(true) {
            tracing::warn!(error = %e, "setting TCP_NODELAY failed");
        }
    });
    let stop_tx2 = stop_tx.clone();
    let (asked_tx, asked_rx) = tokio::sync::oneshot::channel::<()>();
    let mut http = tokio::spawn(
        axum::serve(listener, app)
            .with_graceful_shutdown(async move {
                shutdown_signal().await;
                tracing::info!("shutdown requested");
                let _ = stop_tx2.send(true);
                let _ = asked_tx.send(());
            })
            .into_future(),
    );
    // Requests in flight get the grace period, like running jobs, and no more: a client that
    // trickles an upload (or holds a download open) must not keep the process past the
    // container's stop_grace_period, after which it is killed mid-write. Cut off, an upload's
    // staging file is deleted and nothing is registered; the client sees the connection close.
    let grace = Duration::from_secs_f64(state.config.shutdown_grace_s);
    tokio::select! {
        served = &mut http => served.context("the HTTP server task failed")??,
        () = async {
            if asked_rx.await.is_ok() {
                tokio::time::sleep(grace).await;
            } else {
                std::future::pending::<()>().await;
            }
        } => {
            tracing::warn!(grace_s = grace.as_secs_f64(), "requests still in flight after the shutdown grace period: closing their connections");
            http.abort();
            let _ = http.await;
        }
    }
    let _ = stop_tx.send(true);
    for h in handles {
        let _ = h.await;
    }
    state.pool.close().await;
    tracing::info!("stopped");
    Ok(())
}

async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        if let Ok(mut s) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            s.recv().await;
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! { _ = ctrl_c => {}, _ = term => {} }
}

/// The timeout layer's own 408 has an empty body; every error is a problem document.
fn timeout_problem(resp: axum::response::Response, timeout: Duration) -> axum::response::Response {
    if resp.status() == StatusCode::REQUEST_TIMEOUT && !resp.headers().contains_key(axum::http::header::CONTENT_TYPE) {
        return ApiError::Timeout(format!(
            "the request did not complete within {} s (ROTOMETER_REQUEST_TIMEOUT_S)",
            timeout.as_secs_f64()
        ))
        .into_response();
    }
    resp
}
