//! Reading on a second thread: parsing (≈ 0.35 s per day of canonical CSV) overlaps with the
//! sequential filter chain instead of adding to it. Blocks are recycled, so memory stays at a few
//! blocks whatever the recording's length.

use crate::error::{ReadError, Warning};
use crate::recording::RecordingMeta;
use crate::sample::Sample;
use crate::source::SampleSource;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

/// Samples per block passed between the threads.
const BLOCK: usize = 16_384;
/// Blocks in flight (bounded: the reader waits when the pipeline is behind).
const IN_FLIGHT: usize = 4;

enum Msg {
    Block(Vec<Sample>, Option<f64>),
    End(Result<(), ReadError>, Vec<Warning>),
}

/// A [`SampleSource`] whose reading runs on its own thread.
#[derive(Debug)]
pub struct ThreadedSource {
    meta: RecordingMeta,
    rx: Receiver<Msg>,
    recycle: SyncSender<Vec<Sample>>,
    current: Vec<Sample>,
    pos: usize,
    done: bool,
    warnings: Vec<Warning>,
    progress: Option<f64>,
}

impl std::fmt::Debug for Msg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Msg")
    }
}

impl ThreadedSource {
    /// Moves `src` to a reader thread.
    pub fn spawn(mut src: Box<dyn SampleSource + Send>) -> Self {
        let meta = src.meta().clone();
        let (tx, rx) = sync_channel::<Msg>(IN_FLIGHT);
        let (recycle, recycled) = sync_channel::<Vec<Sample>>(IN_FLIGHT + 2);
        std::thread::Builder::new()
            .name("rotometer-reader".into())
            .spawn(move || {
                loop {
                    let mut buf = recycled.try_recv().unwrap_or_else(|_| Vec::with_capacity(BLOCK));
                    buf.clear();
                    match src.read_block(&mut buf, BLOCK) {
                        Ok(0) => {
                            let _ = tx.send(Msg::End(Ok(()), src.warnings().to_vec()));
                            return;
                        }
                        Ok(_) => {
                            if tx.send(Msg::Block(buf, src.progress())).is_err() {
                                return;
                            }
                        }
                        Err(e) => {
                            let _ = tx.send(Msg::End(Err(e), src.warnings().to_vec()));
                            return;
                        }
                    }
                }
            })
            .expect("spawning the reader thread");
        Self {
            meta,
            rx,
            recycle,
            current: Vec::new(),
            pos: 0,
            done: false,
            warnings: Vec::new(),
            progress: None,
        }
    }
}

impl SampleSource for ThreadedSource {
    fn meta(&self) -> &RecordingMeta {
        &self.meta
    }

    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        loop {
            if self.pos < self.current.len() {
                let end = (self.pos + max).min(self.current.len());
                out.extend_from_slice(&self.current[self.pos..end]);
                let n = end - self.pos;
                self.pos = end;
                return Ok(n);
            }
            if self.done {
                return Ok(0);
            }
            match self.rx.recv() {
                Ok(Msg::Block(b, p)) => {
                    let old = std::mem::replace(&mut self.current, b);
                    let _ = self.recycle.try_send(old);
                    self.pos = 0;
                    self.progress = p;
                }
                Ok(Msg::End(result, warnings)) => {
                    self.done = true;
                    self.warnings = warnings;
                    result?;
                }
                Err(_) => {
                    self.done = true;
                    return Err(ReadError::Unsupported {
                        file: self.meta.source.clone(),
                        reason: "the reader thread stopped unexpectedly".into(),
                    });
                }
            }
        }
    }

    fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    fn progress(&self) -> Option<f64> {
        self.progress
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::{VecSource, read_all};

    #[test]
    fn delivers_every_sample_in_order() {
        let samples: Vec<Sample> = (0..100_000)
            .map(|i| Sample {
                t_s: i as f64 * 0.01,
                ..Default::default()
            })
            .collect();
        let src = VecSource::new(RecordingMeta::default(), samples.clone());
        let mut t = ThreadedSource::spawn(Box::new(src));
        let got = read_all(&mut t).unwrap();
        assert_eq!(got, samples);
    }

    #[test]
    fn forwards_reader_errors() {
        let text = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n0,0,0,1,0,0,0\n0,x,0,1,0,0,0\n";
        let r =
            crate::formats::CanonicalCsvReader::new(std::io::Cursor::new(text.as_bytes().to_vec()), "e.csv").unwrap();
        let mut t = ThreadedSource::spawn(Box::new(r));
        let err = read_all(&mut t).unwrap_err().to_string();
        assert!(err.contains("e.csv:3 [acc_x_g]"), "{err}");
    }
}
