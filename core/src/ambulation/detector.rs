//! The streaming walking detector: body-frame samples in, finalised segments out.

use super::filter::BandPass;
use super::params::{AmbulationParams, ParamError};
use super::segments::{SegmentAssembler, SegmentEvent};
use super::steps::{PeakFinder, RunEvent, StepRuns};
use super::threshold::StepThreshold;
use super::trunk::{Trunk, TrunkBin};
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
/// The gyroscope corroborates weak steps (gait-band trunk rotation, `threshold.rs`) and
/// keeps a walk going through a turn (rotation about the vertical, `trunk.rs`); without one
/// (an accelerometer-only logger: zeros) only strong steps count and turns bridge nothing.
///
/// [`decided_until_s`]: WalkingDetector::decided_until_s
/// [`pop_event`]: WalkingDetector::pop_event
/// [`max_delay_s`]: WalkingDetector::max_delay_s
#[derive(Debug, Clone)]
pub struct WalkingDetector {
    p: AmbulationParams,
    /// `max_gap_s` with the rounding slack of [`crate::checks::gap_limit_s`].
    gap_limit_s: f64,
    // Binning (relative to the current stretch's first sample).
    epoch_t0_s: f64,
    bin_index: u64,
    bin_end_s: f64,
    /// Weighted sums of the current bin and of the next one: acceleration x, y, z, its weight,
    /// angular rate x, y, z, its weight (the norm is taken of the bin mean: no square root per
    /// sample, and vibration above the bin rate averages out before the norm).
    ///
    /// A sample stands for the time from half-way to the previous sample to as far after it,
    /// and a bin takes the share of that time that falls inside it. So the bin means change
    /// continuously with the time stamps: a sample that sits on a bin edge (every fifth one
    /// at 100 Hz) does not jump between bins when its time is rounded differently (the
    /// 1 ms-rounded times of a converted file against those of the original).
    cur: [f64; 8],
    next: [f64; 8],
    last_mean: Vec3,
    last_gyr: Vec3,
    last_t_s: Option<f64>,
    // Per bin.
    band: BandPass,
    settled: bool,
    peaks: PeakFinder,
    trunk: Trunk,
    threshold: StepThreshold,
    /// The previous bin's trunk figures (a peak is found one bin late).
    prev_trunk: TrunkBin,
    yaw_delay_s: f64,
    /// Cosine of `posture_change_max_deg`.
    posture_min_cos: f64,
    /// Signed angle turned since the current turn began (rate above `turn_min_dps` in one
    /// direction), degrees, and when it began (delay-corrected).
    turned_deg: f64,
    turn_began_s: f64,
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
            gap_limit_s: crate::checks::gap_limit_s(p.max_gap_s),
            epoch_t0_s: 0.0,
            bin_index: 0,
            bin_end_s: f64::NEG_INFINITY,
            cur: [0.0; 8],
            next: [0.0; 8],
            last_mean: [0.0, 0.0, 1.0],
            last_gyr: [0.0; 3],
            last_t_s: None,
            band: BandPass::new(p.band_low_hz, p.band_high_hz, fs),
            settled: false,
            peaks: PeakFinder::new(),
            trunk: Trunk::new(
                p.bin_s,
                p.upright_tau_s,
                p.posture_tau_s,
                p.rotation_tau_s,
                p.rotation_band_low_hz,
                p.turn_lp_hz,
            ),
            threshold: StepThreshold::new(&p),
            prev_trunk: TrunkBin::UPRIGHT,
            posture_min_cos: p.posture_change_max_deg.to_radians().cos(),
            yaw_delay_s: Trunk::yaw_delay_s(p.turn_lp_hz),
            turned_deg: 0.0,
            turn_began_s: 0.0,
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
    /// be accepted before its start is known) + two bins + the peak delay + twice the longest
    /// a turn keeps a run alive after its last step or moves its start before its first step.
    pub fn max_delay_s(&self) -> f64 {
        let p = &self.p;
        p.merge_gap_s
            + p.min_segment_s
            + (p.min_steps as f64 - 1.0 + p.pad_steps) * p.max_interval_s()
            + 2.0 * p.bin_s
            + p.peak_delay_s
            + 2.0 * p.turn_max_s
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
    pub fn push(&mut self, t_s: f64, acc_g: Vec3, gyr_dps: Vec3) {
        if !t_s.is_finite() || self.finished {
            return;
        }
        match self.last_t_s {
            None => self.start_epoch(t_s),
            Some(last) if t_s < last => return,
            Some(last) if t_s - last > self.gap_limit_s => {
                self.gap(last, t_s);
                self.start_epoch(t_s);
            }
            Some(_) => {}
        }
        // The sample's share of time: half the interval before it on each side (at most a bin).
        // (After a gap the bin starts at this sample, and all of its share falls inside.)
        let half_s = match self.last_t_s {
            Some(last) if t_s > last => 0.5 * (t_s - last).min(self.p.bin_s),
            _ => 0.0,
        };
        while t_s - half_s >= self.bin_end_s {
            self.close_bin();
        }
        let x = if (acc_g[0] + acc_g[1] + acc_g[2] + gyr_dps[0] + gyr_dps[1] + gyr_dps[2]).is_finite() {
            [
                acc_g[0], acc_g[1], acc_g[2], 1.0, gyr_dps[0], gyr_dps[1], gyr_dps[2], 1.0,
            ]
        } else {
            // (Rare: a channel is missing or broken; the other one still counts.)
            let fin = |v: Vec3| v[0].is_finite() && v[1].is_finite() && v[2].is_finite();
            let (a, wa) = if fin(acc_g) { (acc_g, 1.0) } else { ([0.0; 3], 0.0) };
            let (g, wg) = if fin(gyr_dps) { (gyr_dps, 1.0) } else { ([0.0; 3], 0.0) };
            [a[0], a[1], a[2], wa, g[0], g[1], g[2], wg]
        };
        if t_s + half_s <= self.bin_end_s {
            // The common case: the sample's time lies wholly inside the current bin.
            for k in 0..8 {
                self.cur[k] += x[k];
            }
        } else {
            let f = ((self.bin_end_s - t_s) / (2.0 * half_s) + 0.5).clamp(0.0, 1.0);
            for k in 0..8 {
                self.cur[k] += f * x[k];
                self.next[k] += (1.0 - f) * x[k];
            }
        }
        self.wear.push(t_s, acc_g);
        self.last_t_s = Some(t_s);
    }

    fn start_epoch(&mut self, t_s: f64) {
        self.epoch_t0_s = t_s;
        self.bin_index = 0;
        self.bin_end_s = t_s + self.p.bin_s;
        self.cur = [0.0; 8];
        self.next = [0.0; 8];
        self.settled = false;
        self.peaks.reset();
        self.trunk.reset();
        self.threshold.reset();
        self.turned_deg = 0.0;
        self.segments.start_epoch(t_s);
    }

    /// Closes the current bin and runs the per-bin chain.
    fn close_bin(&mut self) {
        let c = &self.cur;
        // A bin that holds (almost) no sample time keeps the previous values (a rate below
        // 20 Hz, jitter).
        let mean = if c[3] > 1e-6 {
            let k = 1.0 / c[3];
            [c[0] * k, c[1] * k, c[2] * k]
        } else {
            self.last_mean
        };
        let gyr = if c[7] > 1e-6 {
            let k = 1.0 / c[7];
            [c[4] * k, c[5] * k, c[6] * k]
        } else {
            self.last_gyr
        };
        let norm = crate::sample::norm(mean);
        self.last_mean = mean;
        self.last_gyr = gyr;
        self.cur = std::mem::replace(&mut self.next, [0.0; 8]);
        let bin_s = self.p.bin_s;
        let centre_s = self.epoch_t0_s + (self.bin_index as f64 + 0.5) * bin_s;
        self.bin_index += 1;
        self.bin_end_s = self.epoch_t0_s + (self.bin_index + 1) as f64 * bin_s;

        if !self.settled {
            self.band.settle(norm);
            self.settled = true;
        }
        let y = self.band.step(norm);
        let trunk = self.trunk.step(mean, gyr);
        let prev = std::mem::replace(&mut self.prev_trunk, trunk);
        if let Some((off, h)) = self.peaks.push(y, self.threshold.floor_g()) {
            let t_peak = centre_s - bin_s + off * bin_s - self.p.peak_delay_s;
            if self
                .threshold
                .judge(t_peak, h, prev.rotation_rms_dps(), self.runs.in_run())
            {
                let upright = prev.up_cos() >= self.p.upright_min_cos && prev.posture_cos() >= self.posture_min_cos;
                self.runs.on_peak(t_peak, h, upright, &mut self.run_events);
            }
        }
        let turning = trunk.yaw_dps.abs() >= self.p.turn_min_dps && trunk.up_cos() >= self.p.upright_min_cos;
        let seen_s = centre_s - self.yaw_delay_s;
        if !turning || trunk.yaw_dps * self.turned_deg < 0.0 {
            self.turned_deg = 0.0;
        }
        if turning {
            if self.turned_deg == 0.0 {
                self.turn_began_s = seen_s;
            }
            self.turned_deg += trunk.yaw_dps * bin_s;
            if self.turned_deg.abs() >= self.p.turn_min_deg {
                self.runs.on_turning(self.turn_began_s, seen_s, &mut self.run_events);
            } else {
                self.runs.set_pending_turn(Some(self.turn_began_s));
            }
        } else {
            self.runs.set_pending_turn(None);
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
        if self.cur[3] + self.cur[7] > 0.0 || self.next[3] + self.next[7] > 0.0 {
            self.close_bin();
        }
        if self.cur[3] + self.cur[7] > 0.0 {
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
