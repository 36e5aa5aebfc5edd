//! One error type for the whole API, rendered as RFC 9457 `application/problem+json`.
//!
//! Handlers return `Result<_, ApiError>`; every variant maps to one HTTP status and a stable
//! `type` tag, so clients can branch on `type` and show `detail` to people. Internal errors are
//! logged with the request id and answered with a generic detail (no SQL or paths leak out).

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

/// Everything a request can fail with.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// No or malformed `Authorization: Bearer` header, or an unknown/revoked token.
    #[error("{0}")]
    Unauthorized(String),
    /// The token is valid but its role does not allow this action.
    #[error("{0}")]
    Forbidden(String),
    /// The resource does not exist, or the token has no role in the study that owns it (the two
    /// are indistinguishable on purpose, so ids of other studies cannot be probed).
    #[error("{0}")]
    NotFound(String),
    /// The route exists but not with this method (the `Allow` header lists the methods it has).
    #[error("{0}")]
    MethodNotAllowed(String),
    /// The request is syntactically fine but violates a uniqueness or state rule.
    #[error("{0}")]
    Conflict(String),
    /// Malformed JSON, query or header.
    #[error("{0}")]
    BadRequest(String),
    /// The uploaded file (or profile) is not a usable recording; `issues` lists where and why.
    #[error("{detail}")]
    Unprocessable {
        detail: String,
        issues: Vec<rotometer_core::Issue>,
    },
    /// A field of a request body holds a value it cannot mean (a participant code with a
    /// zero-width space, a date that is no date); `issues` names the field.
    #[error("{detail}")]
    InvalidValue {
        detail: String,
        issues: Vec<rotometer_core::Issue>,
    },
    /// The disk of the database or of the file store is full: nothing was stored.
    #[error("{0}")]
    InsufficientStorage(String),
    /// The body exceeds the configured limit.
    #[error("{0}")]
    PayloadTooLarge(String),
    /// The request did not complete within the configured time.
    #[error("{0}")]
    Timeout(String),
    /// The client's digest does not match the bytes received.
    #[error("{0}")]
    DigestMismatch(String),
    /// A feature this build does not have yet.
    #[error("{0}")]
    NotImplemented(String),
    /// A bug or an infrastructure failure; details go to the log only.
    #[error("internal error: {0:#}")]
    Internal(#[from] anyhow::Error),
}

impl ApiError {
    pub fn not_found(what: impl std::fmt::Display) -> Self {
        ApiError::NotFound(format!("{what} not found"))
    }
    pub fn bad_request(msg: impl Into<String>) -> Self {
        ApiError::BadRequest(msg.into())
    }
    /// 422 for one field: the detail is `field: reason`, the one issue names the field.
    pub fn invalid_value(field: &str, reason: String) -> Self {
        ApiError::InvalidValue {
            detail: format!("{field}: {reason}"),
            issues: vec![rotometer_core::Issue {
                at: rotometer_core::error::Location {
                    file: "request".into(),
                    field: Some(field.to_string()),
                    ..Default::default()
                },
                reason,
            }],
        }
    }

    fn status_and_type(&self) -> (StatusCode, &'static str, &'static str) {
        match self {
            ApiError::Unauthorized(_) => (StatusCode::UNAUTHORIZED, "unauthorized", "Unauthorized"),
            ApiError::Forbidden(_) => (StatusCode::FORBIDDEN, "forbidden", "Forbidden"),
            ApiError::NotFound(_) => (StatusCode::NOT_FOUND, "not-found", "Not found"),
            ApiError::MethodNotAllowed(_) => (
                StatusCode::METHOD_NOT_ALLOWED,
                "method-not-allowed",
                "Method not allowed",
            ),
            ApiError::Conflict(_) => (StatusCode::CONFLICT, "conflict", "Conflict"),
            ApiError::BadRequest(_) => (StatusCode::BAD_REQUEST, "bad-request", "Bad request"),
            ApiError::Unprocessable { .. } => (
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid-recording",
                "Input not usable",
            ),
            ApiError::InvalidValue { .. } => (StatusCode::UNPROCESSABLE_ENTITY, "invalid-value", "Invalid value"),
            ApiError::InsufficientStorage(_) => (
                StatusCode::INSUFFICIENT_STORAGE,
                "insufficient-storage",
                "Insufficient storage",
            ),
            ApiError::PayloadTooLarge(_) => (StatusCode::PAYLOAD_TOO_LARGE, "payload-too-large", "Payload too large"),
            ApiError::Timeout(_) => (StatusCode::REQUEST_TIMEOUT, "request-timeout", "Request timeout"),
            ApiError::DigestMismatch(_) => (StatusCode::UNPROCESSABLE_ENTITY, "digest-mismatch", "Digest mismatch"),
            ApiError::NotImplemented(_) => (StatusCode::NOT_IMPLEMENTED, "not-implemented", "Not implemented"),
            ApiError::Internal(_) => (StatusCode::INTERNAL_SERVER_ERROR, "internal", "Internal server error"),
        }
    }
}

/// The problem document (RFC 9457). `type` is a relative URI naming the error kind.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Problem {
    #[serde(rename = "type")]
    pub kind: String,
    pub title: String,
    pub status: u16,
    pub detail: String,
    /// Where and why an input was rejected (file, line, field, reason), for invalid recordings.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[schema(value_type = Vec<Object>)]
    pub issues: Vec<rotometer_core::Issue>,
}

/// Media type of error bodies.
pub const PROBLEM_JSON: &str = "application/problem+json";

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        // A full disk surfaces wherever a write happens, usually wrapped as an internal error:
        // it is the operator's to fix, and the client's to know that nothing was stored.
        let this = match self {
            ApiError::Internal(e) => match storage_full(&e) {
                Some(what) => {
                    tracing::error!(error = %format!("{e:#}"), "disk full");
                    ApiError::InsufficientStorage(what)
                }
                None => ApiError::Internal(e),
            },
            other => other,
        };
        let (status, kind, title) = this.status_and_type();
        let detail = match &this {
            ApiError::Internal(e) => {
                tracing::error!(error = %format!("{e:#}"), "internal error");
                "an internal error occurred; see the server log".to_string()
            }
            other => other.to_string(),
        };
        let issues = match this {
            ApiError::Unprocessable { issues, .. } | ApiError::InvalidValue { issues, .. } => issues,
            _ => Vec::new(),
        };
        let body = Problem {
            kind: format!("/problems/{kind}"),
            title: title.to_string(),
            status: status.as_u16(),
            detail,
            issues,
        };
        let mut resp = (status, axum::Json(body)).into_response();
        resp.headers_mut()
            .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if status == StatusCode::UNAUTHORIZED {
            // RFC 9110 §11.6.1: a 401 says which scheme it wants.
            resp.headers_mut()
                .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        resp
    }
}

/// Whether an error chain is a full disk, and whose: the database's (SQLite's `SQLITE_FULL`)
/// or the file store's (`ENOSPC` / `EDQUOT` from a write of the data directory).
pub fn storage_full(e: &anyhow::Error) -> Option<String> {
    for cause in e.chain() {
        if let Some(sqlx::Error::Database(d)) = cause.downcast_ref::<sqlx::Error>()
            && is_sqlite_full(d.code().as_deref())
        {
            return Some(
                "the database's disk is full: nothing was stored; free space in the data directory (delete recordings or old exports) and retry".into(),
            );
        }
        if let Some(io) = cause.downcast_ref::<std::io::Error>()
            && is_disk_full(io)
        {
            return Some(
                "the file store's disk is full (no space left in the data directory): nothing was stored; free space and retry".into(),
            );
        }
    }
    None
}

/// SQLite's primary result code 13, `SQLITE_FULL` (sqlx reports the extended code as text).
fn is_sqlite_full(code: Option<&str>) -> bool {
    code.and_then(|c| c.parse::<i32>().ok()).is_some_and(|c| c & 0xff == 13)
}

/// `ENOSPC` or `EDQUOT`.
pub fn is_disk_full(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded
    )
}

/// One problem (an unrecognised format, a decompression failure, a truncated stream, a profile
/// value) as the one issue, so that `issues` is never empty for refused input.
fn single_issue(detail: String, file: String, field: Option<String>, reason: String) -> ApiError {
    ApiError::Unprocessable {
        detail,
        issues: vec![rotometer_core::Issue {
            at: rotometer_core::error::Location {
                file,
                field,
                ..Default::default()
            },
            reason,
        }],
    }
}

/// The one bridge from core's input errors to HTTP: a recording, session, profile or reference
/// path that core refuses is 422 with every issue core names (file, line, field, reason).
impl From<rotometer_core::error::ReadError> for ApiError {
    fn from(e: rotometer_core::error::ReadError) -> Self {
        use rotometer_core::error::ReadError;
        match e {
            ReadError::Invalid { issues, .. } => {
                let detail = ReadError::Invalid {
                    file: String::new(),
                    total: issues.len(),
                    issues: issues.clone(),
                }
                .to_string();
                ApiError::Unprocessable {
                    detail: detail.trim_start_matches(": ").to_string(),
                    issues,
                }
            }
            ReadError::Unsupported { file, reason } => single_issue(format!("{file}: {reason}"), file, None, reason),
            ReadError::Io { file, error } => single_issue(format!("{file}: {error}"), file, None, error.to_string()),
        }
    }
}

impl From<rotometer_core::validation::PathError> for ApiError {
    fn from(e: rotometer_core::validation::PathError) -> Self {
        use rotometer_core::validation::PathError;
        let detail = e.to_string();
        let issue = match e {
            PathError::Json {
                file,
                field,
                line,
                reason,
            } => rotometer_core::Issue {
                at: rotometer_core::error::Location {
                    file,
                    line,
                    field,
                    ..Default::default()
                },
                reason,
            },
            PathError::Invalid { file, field, reason } => rotometer_core::Issue {
                at: rotometer_core::error::Location {
                    file,
                    field: Some(field),
                    ..Default::default()
                },
                reason,
            },
        };
        ApiError::Unprocessable {
            detail,
            issues: vec![issue],
        }
    }
}

impl From<rotometer_core::calibration::ProfileError> for ApiError {
    fn from(e: rotometer_core::calibration::ProfileError) -> Self {
        use rotometer_core::calibration::ProfileError;
        let field = match &e {
            ProfileError::Implausible { field, .. } => Some(field.clone()),
            ProfileError::Schema(_) => Some("schema_version".to_string()),
            ProfileError::Singular(what) => Some(format!("{what}.k")),
            ProfileError::Json(_) => None,
        };
        let detail = e.to_string();
        single_issue(detail.clone(), "profile".into(), field, detail)
    }
}

impl From<rotometer_core::calibration::CalibrationError> for ApiError {
    fn from(e: rotometer_core::calibration::CalibrationError) -> Self {
        let detail = e.to_string();
        single_issue(detail.clone(), "session".into(), None, detail)
    }
}

impl From<sqlx::Error> for ApiError {
    fn from(e: sqlx::Error) -> Self {
        ApiError::Internal(anyhow::Error::new(e))
    }
}

impl From<std::io::Error> for ApiError {
    fn from(e: std::io::Error) -> Self {
        ApiError::Internal(anyhow::Error::new(e))
    }
}

/// Converts axum's own rejections (bad JSON, bad query, bad path) into problem documents.
pub fn rejection(msg: impl std::fmt::Display) -> ApiError {
    ApiError::BadRequest(msg.to_string())
}

/// Result alias used by handlers.
pub type ApiResult<T> = Result<T, ApiError>;
