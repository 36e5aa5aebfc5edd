//! From runs of steps to walking segments: merging across short pauses, dropping short
//! segments, and the time up to which every decision is final.

use super::params::AmbulationParams;
use super::steps::RunEvent;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// One finalised walking segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WalkingSegment {
    /// Start, s (half-padded before the first step).
    pub start_s: f64,
    /// End, s (padded after the last step).
    pub end_s: f64,
    /// Steps detected in the segment (all merged runs).
    pub steps: u64,
}

impl WalkingSegment {
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// What the detector tells a [`SegmentGate`](super::SegmentGate), in time order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentEvent {
    /// A segment is confirmed (it is long enough); its end is not known yet.
    Start { start_s: f64 },
    /// The segment that started last is final.
    End(WalkingSegment),
}

#[derive(Debug, Clone, Copy)]
struct Open {
    start_s: f64,
    end_s: f64,
    last_step_s: f64,
    steps: u64,
    confirmed: bool,
    run_active: bool,
}

/// Merges runs into segments. Decisions become final in time order; [`decided_until_s`]
/// says how far.
///
/// [`decided_until_s`]: SegmentAssembler::decided_until_s
#[derive(Debug, Clone)]
pub(crate) struct SegmentAssembler {
    merge_gap_s: f64,
    min_segment_s: f64,
    open: Option<Open>,
    /// Every time before this has its final inside/outside status.
    decided_s: f64,
    /// Segments may not start before the current stretch of data (recording start or the
    /// first sample after a gap).
    epoch_start_s: f64,
    pub(crate) events: VecDeque<SegmentEvent>,
}

impl SegmentAssembler {
    pub(crate) fn new(p: &AmbulationParams) -> Self {
        Self {
            merge_gap_s: p.merge_gap_s,
            min_segment_s: p.min_segment_s,
            open: None,
            decided_s: f64::NEG_INFINITY,
            epoch_start_s: f64::NEG_INFINITY,
            events: VecDeque::new(),
        }
    }

    pub(crate) fn decided_until_s(&self) -> f64 {
        self.decided_s
    }

    /// A new stretch of data starts at `t_s` (recording start or after a gap).
    pub(crate) fn start_epoch(&mut self, t_s: f64) {
        self.epoch_start_s = t_s;
        // Nothing exists before the first sample of a stretch: all of that is decided.
        self.decided_s = self.decided_s.max(t_s);
    }

    fn confirm_if_long(&mut self) {
        if let Some(o) = &mut self.open
            && !o.confirmed
            && o.end_s - o.start_s >= self.min_segment_s
        {
            o.confirmed = true;
            self.events.push_back(SegmentEvent::Start { start_s: o.start_s });
        }
    }

    fn close_open(&mut self) {
        if let Some(o) = self.open.take() {
            if !o.confirmed && o.end_s - o.start_s >= self.min_segment_s {
                self.events.push_back(SegmentEvent::Start { start_s: o.start_s });
            }
            if o.confirmed || o.end_s - o.start_s >= self.min_segment_s {
                self.events.push_back(SegmentEvent::End(WalkingSegment {
                    start_s: o.start_s,
                    end_s: o.end_s,
                    steps: o.steps,
                }));
            }
        }
    }

    pub(crate) fn on_run(&mut self, ev: RunEvent) {
        match ev {
            RunEvent::Accepted {
                start_s,
                last_step_s,
                end_s,
                steps,
            } => {
                // Never before the current stretch of data, never before what is decided.
                let start_s = start_s.max(self.epoch_start_s).max(self.decided_s);
                match &mut self.open {
                    Some(o) if start_s - o.end_s <= self.merge_gap_s => {
                        o.end_s = o.end_s.max(end_s);
                        o.last_step_s = last_step_s;
                        o.steps += steps;
                        o.run_active = true;
                    }
                    _ => {
                        self.close_open();
                        self.open = Some(Open {
                            start_s,
                            end_s,
                            last_step_s,
                            steps,
                            confirmed: false,
                            run_active: true,
                        });
                    }
                }
                self.confirm_if_long();
            }
            RunEvent::Extended { last_step_s, end_s } => {
                if let Some(o) = &mut self.open {
                    o.last_step_s = last_step_s;
                    o.end_s = o.end_s.max(end_s);
                    o.steps += 1;
                }
                self.confirm_if_long();
            }
            RunEvent::Turning { end_s } => {
                if let Some(o) = &mut self.open {
                    o.end_s = o.end_s.max(end_s);
                }
                self.confirm_if_long();
            }
            RunEvent::Closed { end_s } => {
                if let Some(o) = &mut self.open {
                    o.end_s = o.end_s.max(end_s);
                    o.run_active = false;
                }
                self.confirm_if_long();
            }
        }
    }

    /// Updates the decision horizon. `earliest_future_start_s` is the earliest padded start a
    /// run not yet accepted could still get (from [`super::steps::StepRuns`]).
    pub(crate) fn on_time(&mut self, earliest_future_start_s: f64) {
        let efs = earliest_future_start_s.max(self.epoch_start_s);
        if let Some(o) = &self.open
            && !o.run_active
            && efs - o.end_s > self.merge_gap_s
        {
            self.close_open();
        }
        let horizon = match &self.open {
            None => efs,
            Some(o) if !o.confirmed => o.start_s,
            Some(o) if o.run_active => o.last_step_s,
            Some(o) => o.end_s,
        };
        self.decided_s = self.decided_s.max(horizon);
    }

    /// The data ends (or a gap starts) after `last_t_s`; `next_t_s` is the first time after
    /// it (`+∞` at the end). Closes everything; nothing is merged across.
    pub(crate) fn close_all(&mut self, last_t_s: f64, next_t_s: f64) {
        if let Some(o) = &mut self.open {
            o.end_s = o.end_s.min(last_t_s).max(o.start_s);
        }
        self.close_open();
        let decided = if next_t_s.is_finite() {
            0.5 * (last_t_s + next_t_s)
        } else {
            f64::INFINITY
        };
        self.decided_s = self.decided_s.max(decided);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accepted(start_s: f64, last: f64, steps: u64) -> RunEvent {
        RunEvent::Accepted {
            start_s,
            last_step_s: last,
            end_s: last + 0.1,
            steps,
        }
    }

    #[test]
    fn runs_closer_than_the_merge_gap_become_one_segment() {
        let mut a = SegmentAssembler::new(&AmbulationParams::default());
        a.start_epoch(0.0);
        a.on_run(accepted(1.0, 3.0, 4));
        assert_eq!(a.events.pop_front(), Some(SegmentEvent::Start { start_s: 1.0 }));
        a.on_run(RunEvent::Closed { end_s: 3.1 });
        a.on_time(4.0);
        assert_eq!(a.decided_until_s(), 3.1, "the pause after the run is undecided");
        a.on_run(accepted(5.5, 7.0, 4)); // 2.4 s after the end: merged
        a.on_run(RunEvent::Closed { end_s: 7.1 });
        a.on_time(7.5);
        assert!(a.events.is_empty());
        a.on_time(10.2); // 3.1 s after 7.1: nothing can merge any more
        assert_eq!(
            a.events.pop_front(),
            Some(SegmentEvent::End(WalkingSegment {
                start_s: 1.0,
                end_s: 7.1,
                steps: 8
            }))
        );
        assert_eq!(a.decided_until_s(), 10.2);
    }

    #[test]
    fn a_short_segment_is_dropped_and_never_reported_as_started() {
        let mut a = SegmentAssembler::new(&AmbulationParams::default());
        a.start_epoch(0.0);
        a.on_run(accepted(1.0, 1.9, 4)); // 1.0 s < 1.5 s
        a.on_run(RunEvent::Closed { end_s: 2.0 });
        a.on_time(3.0);
        assert_eq!(a.decided_until_s(), 1.0, "nothing after the possible start is decided");
        a.on_time(5.5);
        assert!(a.events.is_empty());
        assert_eq!(a.decided_until_s(), 5.5);
    }
}
