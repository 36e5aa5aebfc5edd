//! The streaming walking detector: body-frame samples in, finalised segments out.

use super::filter::BandPass;
use super::params::{AmbulationParams, ParamError};
use super::segments::{SegmentAssembler, SegmentEvent};
use super::steps::{PeakFinder, RunEvent, StepRuns};
use super::wear::WearTracker;
use crate::sample::Vec3;
use std::collections::VecDeque;

/// Detects walking in a stream of body-frame samples (mounting applied, body z up).
///
/// Per sample it only adds the sample into a fixed-rate bin (and the non-wear sums); every
/// 50 ms bin it runs the band-pass, the peak test, the run logic and the segment logic. Memory
/// is a few hundred bytes whatever the recording's length (plus the list of non-wear periods).
///
/// Decisions are final in time order: every time before [`decided_until_s`] has its final
/// inside/outside status, and [`pop_event`] yields segment starts and ends as they become
/// final. The decision lags the newest sample by at most [`max_delay_s`].
///
/// The gyroscope is accepted but not used: the acceleration alone separates walking from
/// rides, rest and a sensor handled on a table on all the test data (the step rhythm is what
/// vehicles and hands lack), and accelerometer-only loggers (AX3) must work the same way.
///
/// [`decided_until_s`]: WalkingDetector::decided_until_s
/// [`pop_event`]: WalkingDetector::pop_event
/// [`max_delay_s`]: WalkingDetector::max_delay_s
#[derive(Debug, Clone)]
pub struct WalkingDetector {
    p: AmbulationParams,
    // Binning (relative to the current stretch's first sample).
    epoch_t0_s: f64,
    bin_index: u64,
    bin_end_s: f64,
    /// Sum of the bin's acceleration vectors (the norm is taken of the bin mean: no square
    /// root per sample, and vibration above the bin rate averages out before the norm).
    sum_acc: Vec3,
    count: u32,
    last_norm: f64,
    last_up: f64,
    last_t_s: Option<f64>,
    // Per bin.
    band: BandPass,
    settled: bool,
    peaks: PeakFinder,
    up_lp: f64,
    up_alpha: f64,
    prev_up: f64,
    runs: StepRuns,
    run_events: VecDeque<RunEvent>,
    segments: SegmentAssembler,
    wear: WearTracker,
    finished: bool,
}

impl WalkingDetector {
    /// A detector with checked parameters.
    pub fn new(p: AmbulationParams) -> Result<Self, ParamError> {
        p.validate()?;
        let fs = 1.0 / p.bin_s;
        Ok(Self {
            epoch_t0_s: 0.0,
            bin_index: 0,
            bin_end_s: f64::NEG_INFINITY,
            sum_acc: [0.0; 3],
            count: 0,
            last_norm: 1.0,
            last_up: 1.0,
            last_t_s: None,
            band: BandPass::new(p.band_low_hz, p.band_high_hz, fs),
            settled: false,
            peaks: PeakFinder::new(),
            up_lp: 1.0,
            up_alpha: 1.0 - (-p.bin_s / p.upright_tau_s).exp(),
            prev_up: 1.0,
            runs: StepRuns::new(&p),
            run_events: VecDeque::new(),
            segments: SegmentAssembler::new(&p),
            wear: WearTracker::new(&p),
            finished: false,
            p,
        })
    }

    pub fn params(&self) -> &AmbulationParams {
        &self.p
    }

    /// The longest time between a sample and the moment its inside/outside status is final, s:
    /// merge gap + minimum segment + (min_steps − 1 + pad) longest step intervals (a run must
    /// be accepted before its start is known) + two bins + the peak delay.
    pub fn max_delay_s(&self) -> f64 {
        let p = &self.p;
        p.merge_gap_s
            + p.min_segment_s
            + (p.min_steps as f64 - 1.0 + p.pad_steps) * p.max_interval_s()
            + 2.0 * p.bin_s
            + p.peak_delay_s
    }

    /// Every time strictly before this has its final status.
    pub fn decided_until_s(&self) -> f64 {
        self.segments.decided_until_s()
    }

    /// The next segment start or end that became final, in time order.
    pub fn pop_event(&mut self) -> Option<SegmentEvent> {
        self.segments.events.pop_front()
    }

    /// Non-wear bookkeeping (complete after [`finish`](Self::finish)).
    pub fn wear(&self) -> &WearTracker {
        &self.wear
    }

    /// Feeds one body-frame sample. Samples must come in increasing time (a sample older than
    /// the previous one is ignored); a step longer than `max_gap_s` is a gap.
    #[inline]
    pub fn push(&mut self, t_s: f64, acc_g: Vec3, _gyr_dps: Vec3) {
        if !t_s.is_finite() || self.finished {
            return;
        }
        match self.last_t_s {
            None => self.start_epoch(t_s),
            Some(last) if t_s < last => return,
            Some(last) if t_s - last > crate::checks::gap_limit_s(self.p.max_gap_s) => {
                self.gap(last, t_s);
                self.start_epoch(t_s);
            }
            Some(_) => {}
        }
        while t_s >= self.bin_end_s {
            self.close_bin();
        }
        if acc_g[0].is_finite() && acc_g[1].is_finite() && acc_g[2].is_finite() {
            self.sum_acc = [
                self.sum_acc[0] + acc_g[0],
                self.sum_acc[1] + acc_g[1],
                self.sum_acc[2] + acc_g[2],
            ];
            self.count += 1;
        }
        self.wear.push(t_s, acc_g);
        self.last_t_s = Some(t_s);
    }

    fn start_epoch(&mut self, t_s: f64) {
        self.epoch_t0_s = t_s;
        self.bin_index = 0;
        self.bin_end_s = t_s + self.p.bin_s;
        self.sum_acc = [0.0; 3];
        self.count = 0;
        self.settled = false;
        self.peaks.reset();
        self.segments.start_epoch(t_s);
    }

    /// Closes the current bin and runs the per-bin chain.
    fn close_bin(&mut self) {
        let (norm, up) = if self.count > 0 {
            let k = 1.0 / self.count as f64;
            let m = [self.sum_acc[0] * k, self.sum_acc[1] * k, self.sum_acc[2] * k];
            let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
            let up = if norm > 0.0 { m[2] / norm } else { 0.0 };
            (norm, up)
        } else {
            (self.last_norm, self.last_up) // no sample in this bin (rate below 20 Hz, jitter)
        };
        self.last_norm = norm;
        self.last_up = up;
        self.sum_acc = [0.0; 3];
        self.count = 0;
        let bin_s = self.p.bin_s;
        let centre_s = self.epoch_t0_s + (self.bin_index as f64 + 0.5) * bin_s;
        self.bin_index += 1;
        self.bin_end_s = self.epoch_t0_s + (self.bin_index + 1) as f64 * bin_s;

        if !self.settled {
            self.band.settle(norm);
            self.up_lp = up;
            self.settled = true;
        }
        let y = self.band.step(norm);
        let up_prev_bin = self.prev_up;
        self.up_lp += self.up_alpha * (up - self.up_lp);
        self.prev_up = self.up_lp;
        if let Some((off, _h)) = self.peaks.push(y, self.p.step_min_g) {
            let t_peak = centre_s - bin_s + off * bin_s - self.p.peak_delay_s;
            let upright = up_prev_bin >= self.p.upright_min_cos;
            self.runs.on_peak(t_peak, upright, &mut self.run_events);
        }
        // Every peak before this is known: the next one can be found at the next bin at the
        // earliest, half a bin before its centre, minus the delay correction.
        let horizon_s = centre_s - 0.5 * bin_s - self.p.peak_delay_s - 1e-9;
        self.runs.on_time(horizon_s, &mut self.run_events);
        self.drain_runs();
        let efs = self.runs.earliest_future_start(horizon_s);
        self.segments.on_time(efs);
    }

    fn drain_runs(&mut self) {
        while let Some(ev) = self.run_events.pop_front() {
            self.segments.on_run(ev);
        }
    }

    /// Data stops after `last_s` and resumes at `next_s` (`+∞` at the end).
    fn gap(&mut self, last_s: f64, next_s: f64) {
        if self.count > 0 {
            self.close_bin();
        }
        self.runs.close(&mut self.run_events);
        self.drain_runs();
        self.segments.close_all(last_s, next_s);
        self.wear.break_continuity();
    }

    /// The end of the recording: finalises everything (idempotent).
    pub fn finish(&mut self) {
        if self.finished {
            return;
        }
        if let Some(last) = self.last_t_s {
            self.gap(last, f64::INFINITY);
        } else {
            self.segments.close_all(f64::NEG_INFINITY, f64::INFINITY);
        }
        self.finished = true;
    }

    /// Whether an accepted run of steps is in progress (for observers and tests).
    pub fn walking_now(&self) -> bool {
        self.runs.in_run()
    }
}
