//! Transparent `.gz` / `.zst` input, streaming, with a guard against compression bombs.
//!
//! Decompression runs inside the reader's `read` calls, so a day-long file never sits in
//! memory. The guard counts decompressed bytes against two limits ([`DecompressionLimits`]): an
//! absolute size and, once past a threshold, a ratio to the compressed bytes consumed so far.
//! Real recordings compress 2–20× (CWA ~2×, CSV 5–15×); a bomb (gigabytes of zeros) reaches
//! 1000× at once. Exceeding a limit fails the read with [`DecompressionBomb`], which the
//! readers report as a specific error, not a generic I/O failure.

use serde::{Deserialize, Serialize};
use std::io::{self, Read};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// gzip magic bytes.
pub const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];
/// zstd frame magic bytes.
pub const ZSTD_MAGIC: [u8; 4] = [0x28, 0xb5, 0x2f, 0xfd];

/// Limits on decompressed input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DecompressionLimits {
    /// Most decompressed bytes accepted (default 16 GiB: a 7-day AX6 CWA is ~0.8 GB, a 7-day
    /// 100 Hz CSV with magnetometer ~5 GB).
    pub max_bytes: u64,
    /// Largest decompressed/compressed ratio accepted (default 250).
    pub max_ratio: f64,
    /// The ratio is checked only after this many decompressed bytes (default 64 MiB), so
    /// small, very regular files are never refused.
    pub ratio_after_bytes: u64,
}

impl Default for DecompressionLimits {
    fn default() -> Self {
        DecompressionLimits {
            max_bytes: 16 << 30,
            max_ratio: 250.0,
            ratio_after_bytes: 64 << 20,
        }
    }
}

/// Which compression an input uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    Gzip,
    Zstd,
}

impl Compression {
    pub fn name(self) -> &'static str {
        match self {
            Compression::Gzip => "gzip",
            Compression::Zstd => "zstd",
        }
    }

    /// Detects compression from the first bytes.
    pub fn sniff(head: &[u8]) -> Option<Self> {
        if head.starts_with(&GZIP_MAGIC) {
            Some(Compression::Gzip)
        } else if head.starts_with(&ZSTD_MAGIC) {
            Some(Compression::Zstd)
        } else {
            None
        }
    }
}

/// The decompressed input exceeded a [`DecompressionLimits`] limit.
#[derive(Debug, Clone, thiserror::Error)]
#[error(
    "{kind} input expands beyond {limit}: {decompressed} bytes from {compressed} compressed bytes \
     (ratio {ratio:.0}:1) — refused as a possible compression bomb"
)]
pub struct DecompressionBomb {
    pub kind: &'static str,
    pub decompressed: u64,
    pub compressed: u64,
    pub ratio: f64,
    pub limit: String,
}

/// Counts bytes read through it (shared, so the guard and progress reports can see it).
#[derive(Debug)]
pub struct CountingReader<R> {
    inner: R,
    count: Arc<AtomicU64>,
}

impl<R> CountingReader<R> {
    pub fn new(inner: R) -> (Self, Arc<AtomicU64>) {
        let count = Arc::new(AtomicU64::new(0));
        (
            CountingReader {
                inner,
                count: count.clone(),
            },
            count,
        )
    }
}

impl<R: Read> Read for CountingReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
}

/// A decompressing reader with the bomb guard.
pub struct Decompressor {
    inner: Box<dyn Read + Send>,
    kind: Compression,
    out_bytes: u64,
    compressed: Arc<AtomicU64>,
    limits: DecompressionLimits,
}

impl std::fmt::Debug for Decompressor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Decompressor")
            .field("kind", &self.kind)
            .field("out_bytes", &self.out_bytes)
            .finish()
    }
}

impl Decompressor {
    /// Wraps `input` (positioned at the compressed stream's first byte).
    pub fn new<R: Read + Send + 'static>(input: R, kind: Compression, limits: DecompressionLimits) -> io::Result<Self> {
        let (counted, compressed) = CountingReader::new(input);
        let inner: Box<dyn Read + Send> = match kind {
            // Multi-member gzip (concatenated files, bgzip) decodes as one stream.
            Compression::Gzip => Box::new(flate2::read::MultiGzDecoder::new(counted)),
            Compression::Zstd => Box::new(zstd::stream::read::Decoder::new(counted)?),
        };
        Ok(Decompressor {
            inner,
            kind,
            out_bytes: 0,
            compressed,
            limits,
        })
    }
}

impl Read for Decompressor {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        // The decoders' own words ("incomplete deflate stream") do not say what happened to
        // the file: say it, with where.
        let n = self.inner.read(buf).map_err(|e| {
            io::Error::new(
                e.kind(),
                format!(
                    "the {} data end early or are damaged after {} compressed bytes ({e}): the file is probably truncated or corrupt",
                    self.kind.name(),
                    self.compressed.load(Ordering::Relaxed)
                ),
            )
        })?;
        self.out_bytes += n as u64;
        let compressed = self.compressed.load(Ordering::Relaxed).max(1);
        let ratio = self.out_bytes as f64 / compressed as f64;
        let over = if self.out_bytes > self.limits.max_bytes {
            Some(format!("the limit of {} bytes", self.limits.max_bytes))
        } else if self.out_bytes > self.limits.ratio_after_bytes && ratio > self.limits.max_ratio {
            Some(format!("{}× its compressed size", self.limits.max_ratio))
        } else {
            None
        };
        if let Some(limit) = over {
            return Err(io::Error::other(DecompressionBomb {
                kind: self.kind.name(),
                decompressed: self.out_bytes,
                compressed,
                ratio,
                limit,
            }));
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn round_trip_and_bomb() {
        let data = b"t_s,acc_x_g\n0,1\n".repeat(100);
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        gz.write_all(&data).unwrap();
        let gz = gz.finish().unwrap();
        assert_eq!(Compression::sniff(&gz), Some(Compression::Gzip));
        let mut out = Vec::new();
        Decompressor::new(
            std::io::Cursor::new(gz.clone()),
            Compression::Gzip,
            DecompressionLimits::default(),
        )
        .unwrap()
        .read_to_end(&mut out)
        .unwrap();
        assert_eq!(out, data);
        let tight = DecompressionLimits {
            max_bytes: 100,
            ..DecompressionLimits::default()
        };
        let err = Decompressor::new(std::io::Cursor::new(gz), Compression::Gzip, tight)
            .unwrap()
            .read_to_end(&mut Vec::new())
            .unwrap_err();
        let bomb = err
            .get_ref()
            .and_then(|e| e.downcast_ref::<DecompressionBomb>())
            .unwrap();
        assert!(bomb.decompressed > 100);
        assert!(err.to_string().contains("compression bomb"));
    }
}
