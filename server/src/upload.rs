//! Receiving a large request body: streamed chunk by chunk into a staging file, hashed on the
//! way, with the size limit enforced as bytes arrive (memory stays at one chunk plus the
//! staging buffer, whatever the file size), an idle timeout instead of a total one, and the
//! client's digest verified.

use crate::app::AppState;
use crate::error::{ApiError, ApiResult};
use crate::storage::{Staged, StagingWriter};
use axum::body::Body;
use axum::http::HeaderMap;
use futures_util::StreamExt;
use std::time::Duration;

/// Header carrying the client's SHA-256 of the body (hex), verified when present.
pub const SHA256_HEADER: &str = "x-content-sha256";
/// A body that sends nothing for this long is abandoned (slow but live uploads are fine).
pub const IDLE_TIMEOUT: Duration = Duration::from_secs(60);

/// A body that exceeds the limit by at most this much is read to its end (and discarded) before
/// the 413 is sent, so ordinary clients see the answer instead of a reset connection; larger
/// bodies are cut off at once.
pub const DRAIN_CAP_BYTES: u64 = 16 * 1024 * 1024;

/// Refuses early when `Content-Length` exceeds the limit by more than the drain cap.
pub fn check_declared_length(headers: &HeaderMap, limit: u64) -> ApiResult<()> {
    if let Some(len) = headers
        .get(axum::http::header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok())
        && len > limit.saturating_add(DRAIN_CAP_BYTES)
    {
        return Err(too_large(limit));
    }
    Ok(())
}

fn too_large(limit: u64) -> ApiError {
    ApiError::PayloadTooLarge(format!(
        "the upload exceeds the limit of {limit} bytes (ROTOMETER_MAX_UPLOAD_BYTES)"
    ))
}

/// The client's digest, if it sent one (must be 64 hex digits).
pub fn client_digest(headers: &HeaderMap) -> ApiResult<Option<String>> {
    match headers.get(SHA256_HEADER) {
        None => Ok(None),
        Some(v) => {
            let s = v
                .to_str()
                .map_err(|_| ApiError::bad_request(format!("{SHA256_HEADER} is not ASCII")))?
                .trim()
                .to_ascii_lowercase();
            if s.len() != 64 || !s.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(ApiError::bad_request(format!("{SHA256_HEADER} must be 64 hex digits")));
            }
            Ok(Some(s))
        }
    }
}

/// Streams a stream of byte chunks into a staging file.
pub async fn stage_stream<S, E>(state: &AppState, mut stream: S, expected_sha256: Option<&str>) -> ApiResult<Staged>
where
    S: futures_util::Stream<Item = Result<bytes_like::Bytes, E>> + Unpin,
    E: std::fmt::Display,
{
    let limit = state.config.max_upload_bytes;
    let mut w = StagingWriter::new(state.store.staging_dir()).await?;
    loop {
        let next = tokio::time::timeout(IDLE_TIMEOUT, stream.next()).await.map_err(|_| {
            ApiError::bad_request(format!(
                "no data received for {} s; upload abandoned",
                IDLE_TIMEOUT.as_secs()
            ))
        })?;
        match next {
            None => break,
            Some(Err(e)) => {
                let msg = e.to_string();
                // axum reports its own length limit as an error of the body stream.
                if msg.contains("length limit") {
                    return Err(too_large(limit));
                }
                return Err(ApiError::bad_request(format!("reading the request body failed: {msg}")));
            }
            Some(Ok(chunk)) => {
                if w.size() + chunk.len() as u64 > limit {
                    drain(&mut stream, w.size() + chunk.len() as u64, limit).await;
                    return Err(too_large(limit));
                }
                w.write(&chunk).await?;
            }
        }
    }
    let staged = w.finish().await?;
    if let Some(exp) = expected_sha256
        && exp != staged.sha256
    {
        return Err(ApiError::DigestMismatch(format!(
            "the body's SHA-256 is {} but {SHA256_HEADER} says {exp}",
            staged.sha256
        )));
    }
    if staged.size == 0 {
        return Err(ApiError::bad_request("the request body is empty"));
    }
    Ok(staged)
}

/// Reads and discards the rest of a too-large body, up to the drain cap.
async fn drain<S, E>(stream: &mut S, mut seen: u64, limit: u64)
where
    S: futures_util::Stream<Item = Result<bytes_like::Bytes, E>> + Unpin,
{
    while seen <= limit.saturating_add(DRAIN_CAP_BYTES) {
        match tokio::time::timeout(IDLE_TIMEOUT, stream.next()).await {
            Ok(Some(Ok(chunk))) => seen += chunk.len() as u64,
            _ => break,
        }
    }
}

/// Streams a raw request body into a staging file.
pub async fn stage_body(state: &AppState, headers: &HeaderMap, body: Body) -> ApiResult<Staged> {
    check_declared_length(headers, state.config.max_upload_bytes)?;
    let digest = client_digest(headers)?;
    stage_stream(state, body.into_data_stream(), digest.as_deref()).await
}

/// Re-export so the signature above reads plainly.
mod bytes_like {
    pub use axum::body::Bytes;
}
