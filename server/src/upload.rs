//! Receiving a large request body: streamed chunk by chunk into a staging file, hashed on the
//! way, with the size limit enforced as bytes arrive (memory stays at one chunk plus the
//! staging buffer, whatever the file size), an idle timeout instead of a total one, and the
//! client's digest verified.

use crate::app::AppState;
use crate::error::{ApiError, ApiResult};
use crate::storage::{Staged, StagingWriter};
use axum::body::Body;
use axum::http::HeaderMap;
use bytes::Bytes;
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

/// Bytes of an upload handed to a blocking reader while they are staged (the full-file check
/// runs alongside the transfer instead of after it). Bounded: a slow check slows the upload
/// down rather than buffering it in memory.
pub const TEE_CHUNKS: usize = 32;

/// Where [`stage_stream_tee`] sends the chunks it stages (the sender of a [`ChannelReader`]).
pub type Tee = tokio::sync::mpsc::Sender<Bytes>;

/// A `Read` over the chunks a [`stage_stream_tee`] sends; end of input when the sender is gone.
#[derive(Debug)]
pub struct ChannelReader {
    rx: tokio::sync::mpsc::Receiver<Bytes>,
    chunk: Bytes,
    pos: usize,
}

impl ChannelReader {
    /// A sender for [`stage_stream_tee`] and the reader that receives from it.
    pub fn pair() -> (Tee, Self) {
        let (tx, rx) = tokio::sync::mpsc::channel(TEE_CHUNKS);
        (
            tx,
            Self {
                rx,
                chunk: Bytes::new(),
                pos: 0,
            },
        )
    }
}

impl std::io::Read for ChannelReader {
    /// Blocks on the next chunk: call it from a blocking thread only.
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        while self.pos == self.chunk.len() {
            match self.rx.blocking_recv() {
                Some(c) => {
                    self.chunk = c;
                    self.pos = 0;
                }
                None => return Ok(0),
            }
        }
        let n = buf.len().min(self.chunk.len() - self.pos);
        buf[..n].copy_from_slice(&self.chunk[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }
}

/// Streams a stream of byte chunks into a staging file, and sends every chunk to `tee` (when
/// given). A closed receiver (the check already stopped at a bad line) is not an error:
/// staging goes on.
pub async fn stage_stream_tee<S, E>(
    state: &AppState,
    mut stream: S,
    expected_sha256: Option<&str>,
    mut tee: Option<Tee>,
) -> ApiResult<Staged>
where
    S: futures_util::Stream<Item = Result<Bytes, E>> + Unpin,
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
                w.write(chunk.clone()).await?;
                if let Some(t) = &tee
                    && t.send(chunk).await.is_err()
                {
                    tee = None;
                }
            }
        }
    }
    drop(tee);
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
    S: futures_util::Stream<Item = Result<Bytes, E>> + Unpin,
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
    stage_body_tee(state, headers, body, None).await
}

/// [`stage_body`] that also sends the bytes to `tee`.
pub async fn stage_body_tee(state: &AppState, headers: &HeaderMap, body: Body, tee: Option<Tee>) -> ApiResult<Staged> {
    check_declared_length(headers, state.config.max_upload_bytes)?;
    let digest = client_digest(headers)?;
    stage_stream_tee(state, body.into_data_stream(), digest.as_deref(), tee).await
}
