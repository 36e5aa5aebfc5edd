//! Receiving a large request body: streamed chunk by chunk into a staging file, hashed on the
//! way, with the size limit enforced as bytes arrive (memory stays at one chunk plus the
//! staging buffer, whatever the file size), an idle timeout instead of a total one, and the
//! client's digest verified. The SHA-256 is computed by the thread that reads the bytes for the
//! full-file check ([`ChannelReader`]).

use crate::app::AppState;
use crate::error::{ApiError, ApiResult};
use crate::storage::{Staged, StagingWriter};
use axum::body::Body;
use axum::http::HeaderMap;
use bytes::Bytes;
use futures_util::StreamExt;
use sha2::{Digest, Sha256};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Header carrying the client's SHA-256 of the body (hex), verified when present.
pub const SHA256_HEADER: &str = "x-content-sha256";
/// A body that sends nothing for this long is abandoned (slow but live uploads are fine).
pub const IDLE_TIMEOUT: Duration = Duration::from_secs(60);

/// A body that exceeds the limit by at most this much is read to its end (and discarded) before
/// the 413 is sent, so ordinary clients see the answer instead of a reset connection; larger
/// bodies are cut off at once.
pub const DRAIN_CAP_BYTES: u64 = 16 * 1024 * 1024;

/// The body's `Content-Length`, when the client declared one.
fn declared_length(headers: &HeaderMap) -> Option<u64> {
    headers
        .get(axum::http::header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok())
}

/// Refuses early when `Content-Length` exceeds the limit by more than the drain cap.
pub fn check_declared_length(headers: &HeaderMap, limit: u64) -> ApiResult<()> {
    if let Some(len) = declared_length(headers)
        && len > limit.saturating_add(DRAIN_CAP_BYTES)
    {
        return Err(too_large(limit));
    }
    Ok(())
}

/// How often a streaming upload re-checks the free space, bytes.
pub const FREE_SPACE_CHECK_BYTES: u64 = 8 * 1024 * 1024;

/// Refuses with 507 when `incoming` more bytes would leave the data directory less than its
/// reserve (`ROTOMETER_MIN_FREE_BYTES`): the database must keep room for its own writes, or
/// every small request fails next. A store that cannot tell its free space is not refused.
pub fn check_free_space(state: &AppState, incoming: u64) -> ApiResult<()> {
    let reserve = state.config.min_free_bytes;
    match state.store.free_bytes() {
        Ok(Some(free)) if free < reserve.saturating_add(incoming) => Err(ApiError::InsufficientStorage(format!(
            "the data directory's disk is full: {free} bytes free, this upload needs {incoming} more and {reserve} stay in reserve (ROTOMETER_MIN_FREE_BYTES); nothing was stored"
        ))),
        Ok(_) => Ok(()),
        Err(e) => {
            tracing::warn!(error = %e, "the data directory's free space cannot be read");
            Ok(())
        }
    }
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

/// The SHA-256 of an upload so far and the bytes it covers, shared by the reader that computes
/// it and the staging that needs it at the end.
///
/// Why the reader hashes: with a hashing thread of its own, each chunk of a
/// 24-hour upload was read by three threads — the hasher, the full-file check and the writer.
/// With the check's thread hashing each chunk as it takes it (in its cache for the check),
/// three alternating runs of `scripts/bench-upload-ab.py` (6, 6 and 4 rounds, different bytes
/// per upload) gave medians of 0.67–0.81 s per upload against 0.82–0.99 s, and 0.88–1.14 s of
/// server CPU against 0.93–1.37 s (docs/server.md "Benchmark").
#[derive(Debug, Clone, Default)]
struct SharedDigest(Arc<Mutex<DigestState>>);

#[derive(Debug, Default)]
struct DigestState {
    hasher: Sha256,
    bytes: u64,
}

impl SharedDigest {
    fn update(&self, chunk: &[u8]) {
        // A panic cannot happen while the lock is held (hashing does not panic), so a poisoned
        // lock still holds a consistent state.
        let mut st = self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        st.hasher.update(chunk);
        st.bytes += chunk.len() as u64;
    }

    /// The hex digest of what was hashed, and how many bytes that was.
    fn current(&self) -> (String, u64) {
        let st = self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        (hex::encode(st.hasher.clone().finalize()), st.bytes)
    }
}

/// Where [`stage_stream_tee`] sends the chunks it stages: the sender of a [`ChannelReader`],
/// which hashes them.
#[derive(Debug)]
pub struct Tee {
    tx: Option<tokio::sync::mpsc::Sender<Bytes>>,
    digest: SharedDigest,
    /// Resolves when the reader has seen the end of input or is gone, i.e. has hashed all it
    /// ever will.
    reader_done: tokio::sync::oneshot::Receiver<()>,
}

impl Tee {
    /// A tee whose only reader hashes (uploads that are checked after staging).
    pub fn hash_only() -> Self {
        let (tee, reader) = ChannelReader::pair();
        tokio::task::spawn_blocking(move || reader.hash_to_end());
        tee
    }

    /// Sends a chunk to the reader. A reader that stopped (the check already refused a line)
    /// is not an error: the digest is then taken from the staged file ([`Self::finish`]).
    async fn send(&mut self, chunk: Bytes) {
        if let Some(tx) = &self.tx
            && tx.send(chunk).await.is_err()
        {
            self.tx = None;
        }
    }

    /// The SHA-256 of the `size` bytes in `file` (everything staged). The reader's digest when
    /// it took every byte; otherwise (it stopped early) the file is hashed again.
    pub async fn finish(mut self, file: &std::path::Path, size: u64) -> std::io::Result<String> {
        self.tx = None;
        // The sender is gone, so the reader sees the end; wait until it has taken the last chunk
        // (not for the rest of the check: a duplicate is answered without it).
        let _ = (&mut self.reader_done).await;
        let (hex, hashed) = self.digest.current();
        if hashed == size {
            // The reader takes chunks in the order they were staged and misses, when it stops
            // early, only a suffix: the same count means the same bytes.
            return Ok(hex);
        }
        tracing::debug!(hashed, size, "the reader stopped early: hashing the staged file again");
        let file = file.to_path_buf();
        tokio::task::spawn_blocking(move || {
            let mut f = std::fs::File::open(file)?;
            let mut hasher = Sha256::new();
            let mut buf = vec![0u8; 1 << 20];
            loop {
                match std::io::Read::read(&mut f, &mut buf)? {
                    0 => break,
                    n => hasher.update(&buf[..n]),
                }
            }
            Ok(hex::encode(hasher.finalize()))
        })
        .await
        .map_err(std::io::Error::other)?
    }
}

/// A `Read` over the chunks a [`stage_stream_tee`] sends, hashing each chunk as it takes it;
/// end of input when the sender is gone.
#[derive(Debug)]
pub struct ChannelReader {
    rx: tokio::sync::mpsc::Receiver<Bytes>,
    chunk: Bytes,
    pos: usize,
    digest: SharedDigest,
    /// Sent at the end of input, or dropped with the reader: tells [`Tee::finish`] that the
    /// reader has hashed all it will.
    done: Option<tokio::sync::oneshot::Sender<()>>,
}

impl ChannelReader {
    /// A sender for [`stage_stream_tee`] and the reader that receives from it.
    pub fn pair() -> (Tee, Self) {
        let (tx, rx) = tokio::sync::mpsc::channel(TEE_CHUNKS);
        let (done_tx, done_rx) = tokio::sync::oneshot::channel();
        let digest = SharedDigest::default();
        (
            Tee {
                tx: Some(tx),
                digest: digest.clone(),
                reader_done: done_rx,
            },
            Self {
                rx,
                chunk: Bytes::new(),
                pos: 0,
                digest,
                done: Some(done_tx),
            },
        )
    }

    /// Hashes every chunk without reading it out (blocking: call from a blocking thread).
    pub fn hash_to_end(mut self) {
        while let Some(c) = self.rx.blocking_recv() {
            self.digest.update(&c);
        }
    }
}

impl std::io::Read for ChannelReader {
    /// Blocks on the next chunk: call it from a blocking thread only.
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        while self.pos == self.chunk.len() {
            match self.rx.blocking_recv() {
                Some(c) => {
                    // Hashed here, while the chunk is in this core's cache for the check.
                    self.digest.update(&c);
                    self.chunk = c;
                    self.pos = 0;
                }
                None => {
                    if let Some(done) = self.done.take() {
                        let _ = done.send(());
                    }
                    return Ok(0);
                }
            }
        }
        let n = buf.len().min(self.chunk.len() - self.pos);
        buf[..n].copy_from_slice(&self.chunk[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }
}

/// Streams a stream of byte chunks into a staging file, sending every chunk to `tee`, whose
/// reader hashes them (and may check them).
pub async fn stage_stream_tee<S, E>(
    state: &AppState,
    mut stream: S,
    expected_sha256: Option<&str>,
    mut tee: Tee,
) -> ApiResult<Staged>
where
    S: futures_util::Stream<Item = Result<Bytes, E>> + Unpin,
    E: std::fmt::Display,
{
    let limit = state.config.max_upload_bytes;
    check_free_space(state, 0)?;
    let mut w = StagingWriter::new(state.store.staging_dir()).await?;
    let mut checked_at = 0u64;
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
                if w.size() - checked_at >= FREE_SPACE_CHECK_BYTES {
                    checked_at = w.size();
                    if let Err(full) = check_free_space(state, 0) {
                        drain(&mut stream, w.size(), w.size()).await;
                        return Err(full);
                    }
                }
                if let Err(e) = w.write(chunk.clone()).await {
                    if crate::error::is_disk_full(&e) {
                        drain(&mut stream, w.size(), w.size()).await;
                    }
                    return Err(e.into());
                }
                tee.send(chunk).await;
            }
        }
    }
    let written = w.finish().await?;
    let sha256 = tee.finish(&written.file, written.size).await?;
    let staged = written.hashed(sha256);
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
    stage_body_tee(state, headers, body, Tee::hash_only()).await
}

/// [`stage_body`] that sends the bytes to `tee` (whose reader hashes and checks them).
pub async fn stage_body_tee(state: &AppState, headers: &HeaderMap, body: Body, tee: Tee) -> ApiResult<Staged> {
    check_declared_length(headers, state.config.max_upload_bytes)?;
    let mut stream = body.into_data_stream();
    if let Some(len) = declared_length(headers)
        && let Err(full) = check_free_space(state, len)
    {
        // Read (and discard) a body up to the drain cap first, as for 413: ordinary clients
        // see the answer instead of a broken pipe.
        drain(&mut stream, 0, 0).await;
        return Err(full);
    }
    let digest = client_digest(headers)?;
    stage_stream_tee(state, stream, digest.as_deref(), tee).await
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    /// Chunks of uneven sizes, about 1 MB in all.
    fn chunks() -> Vec<Bytes> {
        (0..40u32)
            .map(|k| {
                let len = 1 + (k as usize * 7919) % 50_000;
                Bytes::from(
                    (0..len)
                        .map(|i| (i as u32 ^ k.wrapping_mul(2_654_435_761)) as u8)
                        .collect::<Vec<u8>>(),
                )
            })
            .collect()
    }

    fn sha_hex(bytes: &[u8]) -> String {
        hex::encode(Sha256::digest(bytes))
    }

    /// A staged file of `size` bytes that are *not* the bytes sent: a digest equal to the sent
    /// bytes' then proves it came from the reader, one equal to this file's that the file was
    /// hashed again.
    fn decoy_file(dir: &std::path::Path, size: usize) -> (std::path::PathBuf, String) {
        let p = dir.join("staged");
        let bytes = vec![b'x'; size];
        std::fs::write(&p, &bytes).unwrap();
        (p, sha_hex(&bytes))
    }

    /// The check's reader hashes every chunk it takes, in order: its digest is the upload's.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_reader_hashes_every_chunk_it_takes() {
        let (mut tee, mut reader) = ChannelReader::pair();
        let read = tokio::task::spawn_blocking(move || {
            let mut all = Vec::new();
            reader.read_to_end(&mut all).unwrap();
            all
        });
        let sent: Vec<u8> = chunks().concat();
        for c in chunks() {
            tee.send(c).await;
        }
        let dir = tempfile::tempdir().unwrap();
        let (file, _) = decoy_file(dir.path(), sent.len());
        let digest = tee.finish(&file, sent.len() as u64).await.unwrap();
        assert_eq!(digest, sha_hex(&sent));
        assert_eq!(read.await.unwrap(), sent, "the reader got every byte, in order");
    }

    /// A check that stops at a bad line takes no more chunks; the digest then still covers
    /// every staged byte (the staged file is hashed again).
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_reader_that_stops_early_still_gives_the_digest_of_every_byte() {
        let (mut tee, mut reader) = ChannelReader::pair();
        let stopped = tokio::task::spawn_blocking(move || {
            let mut first = [0u8; 10];
            reader.read_exact(&mut first).unwrap();
            // dropped here, like a check that refused the first line
        });
        let all = chunks();
        let size: usize = all.iter().map(Bytes::len).sum();
        for c in all {
            tee.send(c).await;
        }
        stopped.await.unwrap();
        let dir = tempfile::tempdir().unwrap();
        let (file, file_digest) = decoy_file(dir.path(), size);
        assert_eq!(tee.finish(&file, size as u64).await.unwrap(), file_digest);
    }

    /// The digest is ready once the reader has seen the end of input, while the check may
    /// still be busy with what it read (a duplicate is answered without waiting for it).
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_digest_does_not_wait_for_the_rest_of_the_check() {
        let (mut tee, mut reader) = ChannelReader::pair();
        let (release, still_checking) = std::sync::mpsc::channel::<()>();
        let check = tokio::task::spawn_blocking(move || {
            let mut all = Vec::new();
            reader.read_to_end(&mut all).unwrap();
            still_checking.recv().unwrap(); // the check goes on, holding its reader
            drop(reader);
            all.len()
        });
        let sent: Vec<u8> = chunks().concat();
        for c in chunks() {
            tee.send(c).await;
        }
        let dir = tempfile::tempdir().unwrap();
        let (file, _) = decoy_file(dir.path(), sent.len());
        let digest = tokio::time::timeout(Duration::from_secs(10), tee.finish(&file, sent.len() as u64))
            .await
            .expect("the digest came without waiting for the check to end")
            .unwrap();
        assert_eq!(digest, sha_hex(&sent));
        release.send(()).unwrap();
        assert_eq!(check.await.unwrap(), sent.len());
    }

    /// Staging without a check hashes on a thread of its own, every byte.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn hash_only_covers_every_byte() {
        let mut tee = Tee::hash_only();
        let sent: Vec<u8> = chunks().concat();
        for c in chunks() {
            tee.send(c).await;
        }
        let dir = tempfile::tempdir().unwrap();
        let (file, _) = decoy_file(dir.path(), sent.len());
        assert_eq!(tee.finish(&file, sent.len() as u64).await.unwrap(), sha_hex(&sent));
    }
}
