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

/// Groups step candidates into runs; emits [`RunEvent`]s.
#[derive(Debug, Clone)]
pub(crate) struct StepRuns {
    min_interval_s: f64,
    max_interval_s: f64,
    min_steps: usize,
    max_cv: f64,
    pad: f64,
    /// Candidate steps of a run not yet accepted (at most `min_steps`).
    candidates: VecDeque<f64>,
    accepted: bool,
    first_s: f64,
    last_s: f64,
    steps: u64,
    /// The last step kept (accepted or candidate).
    last_peak_s: Option<f64>,
}

impl StepRuns {
    pub(crate) fn new(p: &AmbulationParams) -> Self {
        Self {
            min_interval_s: p.min_interval_s(),
            max_interval_s: p.max_interval_s(),
            min_steps: p.min_steps as usize,
            max_cv: p.max_interval_cv,
            pad: p.pad_steps,
            candidates: VecDeque::with_capacity(p.min_steps as usize + 1),
            accepted: false,
            first_s: 0.0,
            last_s: 0.0,
            steps: 0,
            last_peak_s: None,
        }
    }

    fn mean_interval(&self) -> f64 {
        (self.last_s - self.first_s) / (self.steps.max(2) - 1) as f64
    }

    fn end_s(&self) -> f64 {
        self.last_s + self.pad * self.mean_interval()
    }

    /// One step candidate at `t_s`; `upright` tells whether the trunk was upright then.
    pub(crate) fn on_peak(&mut self, t_s: f64, upright: bool, out: &mut VecDeque<RunEvent>) {
        if !upright {
            self.close(out);
            return;
        }
        if let Some(last) = self.last_peak_s {
            let d = t_s - last;
            if d < self.min_interval_s {
                return; // a second peak of the same step
            }
            if d > self.max_interval_s {
                self.close(out);
            }
        }
        self.last_peak_s = Some(t_s);
        if self.accepted {
            self.steps += 1;
            self.last_s = t_s;
            out.push_back(RunEvent::Extended {
                last_step_s: t_s,
                end_s: self.end_s(),
            });
            return;
        }
        self.candidates.push_back(t_s);
        if self.candidates.len() < self.min_steps {
            return;
        }
        if self.rhythmic() {
            self.accepted = true;
            self.first_s = self.candidates[0];
            self.last_s = t_s;
            self.steps = self.candidates.len() as u64;
            self.candidates.clear();
            let t = self.mean_interval();
            out.push_back(RunEvent::Accepted {
                start_s: self.first_s - self.pad * t,
                last_step_s: t_s,
                end_s: self.end_s(),
                steps: self.steps,
            });
        } else {
            self.candidates.pop_front();
        }
    }

    /// Coefficient of variation of the candidates' intervals within the limit.
    fn rhythmic(&self) -> bool {
        let n = self.candidates.len() - 1;
        if n < 2 {
            return true;
        }
        let mut sum = 0.0;
        let mut sum2 = 0.0;
        for i in 0..n {
            let d = self.candidates[i + 1] - self.candidates[i];
            sum += d;
            sum2 += d * d;
        }
        let mean = sum / n as f64;
        let var = (sum2 / n as f64 - mean * mean).max(0.0);
        var.sqrt() <= self.max_cv * mean
    }

    /// Every step peak up to `horizon_s` is known: a run whose last step is older than the
    /// longest interval has ended.
    pub(crate) fn on_time(&mut self, horizon_s: f64, out: &mut VecDeque<RunEvent>) {
        if let Some(last) = self.last_peak_s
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
    }

    /// Whether an accepted run is in progress.
    pub(crate) fn in_run(&self) -> bool {
        self.accepted
    }

    /// The earliest padded start a run not yet accepted could still get, given that every
    /// peak up to `horizon_s` is known.
    pub(crate) fn earliest_future_start(&self, horizon_s: f64) -> f64 {
        let first = self.candidates.front().copied().unwrap_or(horizon_s).min(horizon_s);
        first - self.pad * self.max_interval_s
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
            r.on_peak(t, true, &mut out);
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
