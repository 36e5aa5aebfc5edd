//! Step candidates (peaks of the band-passed acceleration norm) and runs of steps.
//!
//! This is the time-domain core of the detector, after the step-based gait-sequence detector
//! of Paraschiv-Ionescu et al. (2019, Mobilise-D "GSDB"): a step is a peak of the band-passed
//! acceleration norm above a height; consecutive steps closer than the longest step interval
//! form a run; a run becomes walking once it holds `min_steps` rhythmic steps. The frequency
//! band, the interval limits (the step frequency must lie in the walking band) and the
//! rhythm test (coefficient of variation of the intervals) play the part of the dominant
//! frequency and autocorrelation tests of window-based detectors (Iluz et al. 2014), but give
//! segment boundaries at the step, not at a window edge.

use super::params::AmbulationParams;
use std::collections::VecDeque;

/// What a run of steps tells the segment assembler, in time order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RunEvent {
    /// A run reached `min_steps` rhythmic steps. `start_s` is already padded.
    Accepted {
        start_s: f64,
        last_step_s: f64,
        end_s: f64,
        steps: u64,
    },
    /// One more step of the accepted run; `end_s` is the provisional padded end.
    Extended { last_step_s: f64, end_s: f64 },
    /// The trunk of the accepted run is turning: the run goes on (without a step) until at
    /// least `end_s`.
    Turning { end_s: f64 },
    /// The accepted run ended; `end_s` is its final padded end.
    Closed { end_s: f64 },
}

/// Finds local maxima in the per-bin band-passed signal. Keeps the last three bins.
#[derive(Debug, Clone)]
pub(crate) struct PeakFinder {
    y: [f64; 3],
    n: u64,
}

impl PeakFinder {
    pub(crate) fn new() -> Self {
        Self { y: [0.0; 3], n: 0 }
    }

    pub(crate) fn reset(&mut self) {
        self.n = 0;
    }

    /// Feeds one bin value; returns `Some((offset_bins, height))` when the *previous* bin is a
    /// peak at least `min_height` high. `offset_bins` ∈ [−0.5, 0.5] refines the peak's position
    /// by a parabola through the three bins, relative to the previous bin's centre.
    #[inline]
    pub(crate) fn push(&mut self, y: f64, min_height: f64) -> Option<(f64, f64)> {
        self.y = [self.y[1], self.y[2], y];
        self.n += 1;
        if self.n < 3 {
            return None;
        }
        let [a, b, c] = self.y;
        if b > a && b >= c && b >= min_height {
            let den = a - 2.0 * b + c;
            let off = if den < 0.0 {
                (0.5 * (a - c) / den).clamp(-0.5, 0.5)
            } else {
                0.0
            };
            Some((off, b))
        } else {
            None
        }
    }
}

/// Most candidate steps the rhythm test looks at (`min_steps` is validated against it).
pub(crate) const MAX_CANDIDATES: usize = 16;

/// Groups step candidates into runs; emits [`RunEvent`]s.
#[derive(Debug, Clone)]
pub(crate) struct StepRuns {
    min_interval_s: f64,
    max_interval_s: f64,
    /// How long after its last step turning keeps an accepted run alive, s.
    turn_max_s: f64,
    min_steps: usize,
    max_cv: f64,
    pad: f64,
    /// Candidate steps of a run not yet accepted (at most `min_steps`): time and height.
    candidates: VecDeque<(f64, f64)>,
    /// Leading candidates below this share of the highest one are not part of the run.
    lead_rel: f64,
    accepted: bool,
    first_s: f64,
    last_s: f64,
    steps: u64,
    /// The last step kept (accepted or candidate).
    last_peak_s: Option<f64>,
    /// The last moment the accepted run's trunk was seen turning (−∞ when not since its
    /// last step).
    last_turn_s: f64,
    /// Start and last moment of the latest turn large enough to count (−∞ when none).
    turn_start_s: f64,
    turn_end_s: f64,
    /// Start of a turn in progress not yet large enough to count (+∞ when not turning).
    pending_turn_start_s: f64,
}

impl StepRuns {
    pub(crate) fn new(p: &AmbulationParams) -> Self {
        Self {
            min_interval_s: p.min_interval_s(),
            max_interval_s: p.max_interval_s(),
            turn_max_s: p.turn_max_s,
            min_steps: p.min_steps as usize,
            max_cv: p.max_interval_cv,
            pad: p.pad_steps,
            candidates: VecDeque::with_capacity(p.min_steps as usize + 1),
            lead_rel: p.step_rel,
            accepted: false,
            first_s: 0.0,
            last_s: 0.0,
            steps: 0,
            last_peak_s: None,
            last_turn_s: f64::NEG_INFINITY,
            turn_start_s: f64::NEG_INFINITY,
            turn_end_s: f64::NEG_INFINITY,
            pending_turn_start_s: f64::INFINITY,
        }
    }

    fn mean_interval(&self) -> f64 {
        (self.last_s - self.first_s) / (self.steps.max(2) - 1) as f64
    }

    fn end_s(&self) -> f64 {
        (self.last_s + self.pad * self.mean_interval()).max(self.last_turn_s)
    }

    /// The last sign of walking: the last step or, after it, the last turning.
    fn last_activity_s(&self) -> Option<f64> {
        self.last_peak_s.map(|p| p.max(self.last_turn_s))
    }

    /// A turn large enough to count, begun at `start_s`, is still going on at `t_s` (both
    /// already corrected for the turn filter's delay). An accepted run stays alive through it,
    /// up to `turn_max_s` after its last step; a run accepted soon after it starts at the
    /// turn's start (at most `turn_max_s` before its first step). A turn with few clear step
    /// peaks, on the spot, or while setting off belongs to the walk around it.
    pub(crate) fn on_turning(&mut self, start_s: f64, t_s: f64, out: &mut VecDeque<RunEvent>) {
        // Turns in quick succession (left then right around an obstacle) are one episode.
        if start_s - self.turn_end_s > self.max_interval_s {
            self.turn_start_s = start_s;
        }
        self.turn_end_s = t_s;
        self.pending_turn_start_s = f64::INFINITY;
        if self.accepted && t_s > self.last_s && t_s - self.last_s <= self.turn_max_s && t_s > self.last_turn_s {
            self.last_turn_s = t_s;
            out.push_back(RunEvent::Turning { end_s: self.end_s() });
        }
    }

    /// A turn is in progress since `start_s` but not yet large enough (`None`: no turn).
    pub(crate) fn set_pending_turn(&mut self, start_s: Option<f64>) {
        self.pending_turn_start_s = start_s.unwrap_or(f64::INFINITY);
    }

    /// Where a run whose first step is at `first_s` starts: `pad` step intervals before it, or
    /// at the start of a turn that ended at most one longest step interval before it.
    fn start_with_turn(&self, first_s: f64, padded_s: f64) -> f64 {
        if self.turn_end_s >= first_s - self.max_interval_s {
            padded_s.min(self.turn_start_s.max(first_s - self.turn_max_s))
        } else {
            padded_s
        }
    }

    /// One step candidate at `t_s` of height `h_g`; `upright` tells whether the trunk was
    /// upright then.
    pub(crate) fn on_peak(&mut self, t_s: f64, h_g: f64, upright: bool, out: &mut VecDeque<RunEvent>) {
        if !upright {
            self.close(out);
            return;
        }
        if let Some(last) = self.last_peak_s {
            if t_s - last < self.min_interval_s {
                return; // a second peak of the same step
            }
            if t_s - self.last_activity_s().unwrap_or(last) > self.max_interval_s {
                self.close(out);
            }
        }
        self.last_peak_s = Some(t_s);
        if self.accepted {
            self.steps += 1;
            self.last_s = t_s;
            self.last_turn_s = f64::NEG_INFINITY;
            out.push_back(RunEvent::Extended {
                last_step_s: t_s,
                end_s: self.end_s(),
            });
            return;
        }
        self.candidates.push_back((t_s, h_g));
        if self.candidates.len() < self.min_steps {
            return;
        }
        if self.rhythmic() {
            // Weak peaks before the first clear step of the run are weight shifts of gait
            // initiation, not steps (their rhythm passed, but the run's own height says no).
            let top = self.candidates.iter().map(|c| c.1).fold(0.0, f64::max);
            let lead = self
                .candidates
                .iter()
                .position(|c| c.1 >= self.lead_rel * top)
                .unwrap_or(0);
            self.accepted = true;
            self.first_s = self.candidates[lead].0;
            self.last_s = t_s;
            self.steps = (self.candidates.len() - lead) as u64;
            self.candidates.clear();
            let t = self.mean_interval();
            out.push_back(RunEvent::Accepted {
                start_s: self.start_with_turn(self.first_s, self.first_s - self.pad * t),
                last_step_s: t_s,
                end_s: self.end_s(),
                steps: self.steps,
            });
        } else {
            self.candidates.pop_front();
        }
    }

    /// Coefficient of variation of the candidates' intervals within the limit. An interval
    /// close to twice the median one (a step whose peak was too weak to be seen) counts as
    /// two steps of half its length: whether one weak peak in the middle reaches its threshold
    /// or not must not decide whether the run is walking.
    fn rhythmic(&self) -> bool {
        let n = self.candidates.len() - 1;
        if n < 2 {
            return true;
        }
        let mut d = [0.0f64; MAX_CANDIDATES];
        let n = n.min(MAX_CANDIDATES);
        for i in 0..n {
            d[i] = self.candidates[i + 1].0 - self.candidates[i].0;
        }
        let mut sorted = d;
        sorted[..n].sort_by(f64::total_cmp);
        let median = sorted[n / 2];
        let (mut sum, mut sum2, mut k) = (0.0, 0.0, 0.0);
        for &x in &d[..n] {
            let parts = if median > 0.0 && x > 1.5 * median && x < 2.5 * median {
                2.0
            } else {
                1.0
            };
            let x = x / parts;
            sum += parts * x;
            sum2 += parts * x * x;
            k += parts;
        }
        let mean = sum / k;
        let var = (sum2 / k - mean * mean).max(0.0);
        var.sqrt() <= self.max_cv * mean
    }

    /// Every step peak up to `horizon_s` is known: a run whose last step is older than the
    /// longest interval has ended.
    pub(crate) fn on_time(&mut self, horizon_s: f64, out: &mut VecDeque<RunEvent>) {
        if let Some(last) = self.last_activity_s()
            && horizon_s - last > self.max_interval_s
        {
            self.close(out);
        }
    }

    /// Ends the current run (a pause, a non-upright step, a gap, the end of the data).
    pub(crate) fn close(&mut self, out: &mut VecDeque<RunEvent>) {
        if self.accepted {
            out.push_back(RunEvent::Closed { end_s: self.end_s() });
        }
        self.accepted = false;
        self.candidates.clear();
        self.last_peak_s = None;
        self.last_turn_s = f64::NEG_INFINITY;
    }

    /// Whether an accepted run is in progress.
    pub(crate) fn in_run(&self) -> bool {
        self.accepted
    }

    /// The earliest padded start a run not yet accepted could still get, given that every
    /// peak up to `horizon_s` is known.
    pub(crate) fn earliest_future_start(&self, horizon_s: f64) -> f64 {
        let first = self.candidates.front().map(|c| c.0).unwrap_or(horizon_s).min(horizon_s);
        let padded = self.start_with_turn(first, first - self.pad * self.max_interval_s);
        padded.min(self.pending_turn_start_s.max(first - self.turn_max_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(peaks: &[f64]) -> Vec<RunEvent> {
        let p = AmbulationParams::default();
        let mut r = StepRuns::new(&p);
        let mut out = VecDeque::new();
        for &t in peaks {
            r.on_time(t, &mut out);
            r.on_peak(t, 0.2, true, &mut out);
        }
        r.close(&mut out);
        out.into_iter().collect()
    }

    #[test]
    fn four_rhythmic_steps_make_a_run_with_padded_ends() {
        let ev = run(&[1.0, 1.5, 2.0, 2.5, 3.0]);
        assert_eq!(
            ev[0],
            RunEvent::Accepted {
                start_s: 1.0 - 0.25 * 0.5,
                last_step_s: 2.5,
                end_s: 2.5 + 0.25 * 0.5,
                steps: 4
            }
        );
        assert!(matches!(ev[1], RunEvent::Extended { last_step_s, .. } if last_step_s == 3.0));
        assert!(matches!(ev[2], RunEvent::Closed { end_s } if (end_s - 3.125).abs() < 1e-12));
    }

    #[test]
    fn three_steps_are_not_a_run_and_a_long_pause_splits() {
        assert!(run(&[1.0, 1.5, 2.0]).is_empty());
        // Pause of 2 s (> 1/0.6 s) between two groups of three: never four in a row.
        assert!(run(&[1.0, 1.5, 2.0, 4.0, 4.5, 5.0]).is_empty());
    }

    #[test]
    fn irregular_peaks_are_rejected_but_a_rhythm_after_them_is_found() {
        // Intervals 0.35, 1.5, 0.4: CV ≈ 0.7 → not rhythmic; then a steady 0.55 s rhythm.
        let ev = run(&[0.0, 0.35, 1.85, 2.25, 2.8, 3.35, 3.9]);
        let RunEvent::Accepted { start_s, steps, .. } = ev[0] else {
            panic!("{ev:?}")
        };
        assert_eq!(steps, 4);
        assert!(
            start_s > 1.7 && start_s < 1.85,
            "the run must start at the 1.85 s step: {start_s}"
        );
    }

    #[test]
    fn turning_keeps_an_accepted_run_alive_without_steps() {
        let p = AmbulationParams::default();
        let mut r = StepRuns::new(&p);
        let mut out = VecDeque::new();
        for t in [1.0, 1.5, 2.0, 2.5] {
            r.on_peak(t, 0.2, true, &mut out);
        }
        // Turning from 2.6 s to 5.0 s, no step peaks; steps again at 6.0 s (3.5 s after the
        // last step: longer than the longest step interval, but within 1/step_min_hz of the
        // end of the turn).
        let mut t = 2.6;
        while t <= 5.0 {
            r.on_turning(2.6, t, &mut out);
            r.on_time(t, &mut out);
            t += 0.05;
        }
        r.on_time(5.9, &mut out);
        assert!(r.in_run(), "{out:?}");
        r.on_peak(6.0, 0.2, true, &mut out);
        r.close(&mut out);
        assert_eq!(
            out.iter().filter(|e| matches!(e, RunEvent::Accepted { .. })).count(),
            1,
            "one run: {out:?}"
        );
        // Without turning the same peaks are two candidate groups, and the second is no run.
        let ev = run(&[1.0, 1.5, 2.0, 2.5, 6.0]);
        assert!(
            matches!(ev.last(), Some(RunEvent::Closed { end_s }) if *end_s < 3.0),
            "{ev:?}"
        );
        // Turning long after the last step does not revive a run.
        let mut r = StepRuns::new(&p);
        let mut out = VecDeque::new();
        for t in [1.0, 1.5, 2.0, 2.5] {
            r.on_peak(t, 0.2, true, &mut out);
        }
        r.on_turning(2.5 + p.turn_max_s, 2.5 + p.turn_max_s + 0.1, &mut out);
        assert!(!out.iter().any(|e| matches!(e, RunEvent::Turning { .. })));
    }

    #[test]
    fn a_run_that_sets_off_from_a_turn_starts_at_the_turn() {
        let p = AmbulationParams::default();
        let mut r = StepRuns::new(&p);
        let mut out = VecDeque::new();
        // Turning on the spot 1.0–3.0 s, then steps from 3.5 s.
        r.set_pending_turn(Some(1.0));
        assert!(
            r.earliest_future_start(1.5) <= 1.0,
            "a turn in progress may start a run"
        );
        r.on_turning(1.0, 3.0, &mut out);
        r.set_pending_turn(None);
        for t in [3.5, 4.0, 4.5, 5.0] {
            r.on_peak(t, 0.2, true, &mut out);
        }
        assert!(
            matches!(out[0], RunEvent::Accepted { start_s, .. } if start_s == 1.0),
            "{out:?}"
        );
        // A turn that ended long before the first step does not.
        let ev = {
            let mut r = StepRuns::new(&p);
            let mut out = VecDeque::new();
            r.on_turning(1.0, 3.0, &mut out);
            for t in [6.0, 6.5, 7.0, 7.5] {
                r.on_peak(t, 0.2, true, &mut out);
            }
            out
        };
        assert!(
            matches!(ev[0], RunEvent::Accepted { start_s, .. } if start_s > 5.8),
            "{ev:?}"
        );
    }

    #[test]
    fn a_step_missing_in_the_middle_does_not_break_the_rhythm() {
        // 0.7 s steps with one not seen (a 1.4 s interval): still a run.
        let ev = run(&[1.0, 1.7, 3.1, 3.8]);
        assert!(matches!(ev[0], RunEvent::Accepted { steps: 4, .. }), "{ev:?}");
        // But a long pause of 3× is not a missed step.
        assert!(run(&[1.0, 1.5, 3.0, 3.5]).is_empty());
    }

    #[test]
    fn double_peaks_of_one_step_are_ignored() {
        let ev = run(&[1.0, 1.1, 1.5, 1.6, 2.0, 2.5]);
        assert!(matches!(ev[0], RunEvent::Accepted { steps: 4, .. }));
    }

    #[test]
    fn peak_finder_refines_position() {
        let mut f = PeakFinder::new();
        assert_eq!(f.push(0.0, 0.1), None);
        assert_eq!(f.push(0.2, 0.1), None);
        let (off, h) = f.push(0.1, 0.1).unwrap();
        assert_eq!(h, 0.2);
        assert!(
            (off - 1.0 / 6.0).abs() < 1e-12,
            "the vertex leans toward the higher neighbour: {off}"
        );
        // Below the height: nothing.
        let mut f = PeakFinder::new();
        f.push(0.0, 0.3);
        f.push(0.2, 0.3);
        assert_eq!(f.push(0.1, 0.3), None);
    }
}
