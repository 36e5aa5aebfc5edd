//! The reader abstraction: every recording format delivers samples through [`SampleSource`].

use crate::error::{ReadError, Warning};
use crate::recording::RecordingMeta;
use crate::sample::Sample;

/// A streaming source of samples. Readers fill caller-owned buffers block by block so that a
/// day-long file is never held in memory and the hot loop allocates nothing.
///
/// Contract for implementors:
/// - samples come in strictly increasing `t_s`, seconds from the recording's first sample;
/// - problems that make the recording unusable are collected (up to a limit) and returned as
///   [`ReadError::Invalid`] from the call that reaches the end of input — the caller must then
///   discard everything it computed (a rejected recording is never half-analysed);
/// - non-fatal findings (gaps, skipped corrupt sectors, truncation) go to [`warnings`](Self::warnings).
pub trait SampleSource {
    /// Metadata known so far (complete after the header was read, i.e. after construction).
    fn meta(&self) -> &RecordingMeta;

    /// Appends up to `max` samples to `out` and returns how many were appended.
    /// `Ok(0)` means the end of the recording.
    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError>;

    /// Non-fatal findings so far.
    fn warnings(&self) -> &[Warning];

    /// Fraction of the input consumed, 0..=1, where the reader can tell (for job progress).
    fn progress(&self) -> Option<f64> {
        None
    }

    /// Reads up to `max` samples as [`read_block`](Self::read_block) does — the same checks,
    /// the same errors — but keeps only how many there were and their first and last time
    /// (what a file check needs). `scratch` is a buffer the default uses for the samples;
    /// readers that can skip converting values override this.
    fn skim_block(&mut self, scratch: &mut Vec<Sample>, max: usize) -> Result<Skimmed, ReadError> {
        scratch.clear();
        let n = self.read_block(scratch, max)?;
        let mut skimmed = Skimmed::default();
        if let (Some(first), Some(last)) = (scratch.first(), scratch.last()) {
            skimmed.add_run(n, first.t_s, last.t_s);
        }
        Ok(skimmed)
    }
}

/// What [`SampleSource::skim_block`] kept of the samples it read.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Skimmed {
    /// Samples read (0 at the end of the recording).
    pub samples: usize,
    /// Times of the first and last of them, seconds; `None` when there were none.
    pub span_s: Option<(f64, f64)>,
}

impl Skimmed {
    /// Counts one more sample, at `t_s`.
    #[inline]
    pub fn add(&mut self, t_s: f64) {
        self.add_run(1, t_s, t_s);
    }

    /// Counts `samples` more (≥ 1), the first at `first_t_s` and the last at `last_t_s`.
    #[inline]
    pub fn add_run(&mut self, samples: usize, first_t_s: f64, last_t_s: f64) {
        self.samples += samples;
        self.span_s = Some((self.span_s.map_or(first_t_s, |(first, _)| first), last_t_s));
    }
}

impl<S: SampleSource + ?Sized> SampleSource for Box<S> {
    fn meta(&self) -> &RecordingMeta {
        (**self).meta()
    }
    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        (**self).read_block(out, max)
    }
    fn warnings(&self) -> &[Warning] {
        (**self).warnings()
    }
    fn progress(&self) -> Option<f64> {
        (**self).progress()
    }
    fn skim_block(&mut self, scratch: &mut Vec<Sample>, max: usize) -> Result<Skimmed, ReadError> {
        (**self).skim_block(scratch, max)
    }
}

/// A source over samples already in memory (tests, the simulator).
#[derive(Debug, Clone)]
pub struct VecSource {
    meta: RecordingMeta,
    samples: Vec<Sample>,
    pos: usize,
}

impl VecSource {
    pub fn new(meta: RecordingMeta, samples: Vec<Sample>) -> Self {
        Self { meta, samples, pos: 0 }
    }
}

impl SampleSource for VecSource {
    fn meta(&self) -> &RecordingMeta {
        &self.meta
    }
    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        let end = (self.pos + max).min(self.samples.len());
        out.extend_from_slice(&self.samples[self.pos..end]);
        let n = end - self.pos;
        self.pos = end;
        Ok(n)
    }
    fn warnings(&self) -> &[Warning] {
        &[]
    }
    fn progress(&self) -> Option<f64> {
        Some(if self.samples.is_empty() {
            1.0
        } else {
            self.pos as f64 / self.samples.len() as f64
        })
    }
}

/// Reads a whole source into memory. For tests and small files only; the pipeline streams.
pub fn read_all<S: SampleSource + ?Sized>(src: &mut S) -> Result<Vec<Sample>, ReadError> {
    let mut out = Vec::new();
    while src.read_block(&mut out, 65_536)? > 0 {}
    Ok(out)
}
