//! A bounded delay line that releases heading samples once their ambulation status is final.

use super::detector::WalkingDetector;
use super::segments::SegmentEvent;
use std::collections::VecDeque;

/// A heading sample with its ambulation status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GatedSample {
    pub t_s: f64,
    pub heading_deg: f64,
    /// Inside a walking segment: feed it to the turn counters.
    pub inside: bool,
    /// The first sample of a segment: reset the counters before feeding it.
    pub segment_start: bool,
    /// Turns in progress are void at this sample (the filter restarted here, e.g. after a
    /// mounting change): reset the counters before feeding it. Set by [`super::Ambulation`].
    pub reset_counters: bool,
}

#[derive(Debug, Clone, Copy)]
struct Span {
    start_s: f64,
    end_s: f64,
    flagged: bool,
}

/// Holds `(t_s, heading_deg)` samples until a [`WalkingDetector`] has decided them, then
/// releases them in order with their status.
///
/// The queue holds at most [`WalkingDetector::max_delay_s`] of samples (≈ 2 300 samples of 16
/// bytes at 100 Hz with the default parameters).
#[derive(Debug, Clone, Default)]
pub struct SegmentGate {
    queue: VecDeque<(f64, f64)>,
    spans: VecDeque<Span>,
    decided_s: f64,
}

impl SegmentGate {
    pub fn new() -> Self {
        Self {
            queue: VecDeque::with_capacity(2048),
            spans: VecDeque::new(),
            decided_s: f64::NEG_INFINITY,
        }
    }

    /// Queues one heading sample (same time stamps as the samples given to the detector).
    #[inline]
    pub fn push(&mut self, t_s: f64, heading_deg: f64) {
        self.queue.push_back((t_s, heading_deg));
    }

    /// Takes the detector's new decisions.
    #[inline]
    pub fn sync(&mut self, det: &mut WalkingDetector) {
        while let Some(ev) = det.pop_event() {
            self.take_event(ev);
        }
        self.set_decided(det.decided_until_s());
    }

    /// Takes one event (for callers that also keep the events, like [`super::Ambulation`]).
    #[inline]
    pub fn take_event(&mut self, ev: SegmentEvent) {
        {
            match ev {
                SegmentEvent::Start { start_s } => self.spans.push_back(Span {
                    start_s,
                    end_s: f64::INFINITY,
                    flagged: false,
                }),
                SegmentEvent::End(seg) => match self.spans.back_mut() {
                    Some(s) if s.start_s == seg.start_s && s.end_s.is_infinite() => s.end_s = seg.end_s,
                    _ => self.spans.push_back(Span {
                        start_s: seg.start_s,
                        end_s: seg.end_s,
                        flagged: false,
                    }),
                },
            }
        }
    }

    /// Everything before `t_s` is decided.
    #[inline]
    pub fn set_decided(&mut self, t_s: f64) {
        self.decided_s = self.decided_s.max(t_s);
    }

    /// The next decided sample, in order.
    #[inline]
    pub fn pop(&mut self) -> Option<GatedSample> {
        let &(t_s, heading_deg) = self.queue.front()?;
        if t_s >= self.decided_s {
            return None;
        }
        self.queue.pop_front();
        while let Some(s) = self.spans.front()
            && s.end_s < t_s
        {
            self.spans.pop_front();
        }
        let (inside, segment_start) = match self.spans.front_mut() {
            Some(s) if s.start_s <= t_s => {
                let first = !s.flagged;
                s.flagged = true;
                (true, first)
            }
            _ => (false, false),
        };
        Some(GatedSample {
            t_s,
            heading_deg,
            inside,
            segment_start,
            reset_counters: false,
        })
    }

    /// Every sample before this may be released.
    #[inline]
    pub fn decided_until_s(&self) -> f64 {
        self.decided_s
    }

    /// Samples waiting for a decision.
    pub fn pending(&self) -> usize {
        self.queue.len()
    }

    /// Time span of the waiting samples, s (0 when at most one waits).
    pub fn pending_span_s(&self) -> f64 {
        match (self.queue.front(), self.queue.back()) {
            (Some(a), Some(b)) => b.0 - a.0,
            _ => 0.0,
        }
    }
}
