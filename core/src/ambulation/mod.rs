//! Ambulation segments (ALGORITHM.md §6): count turns only while the participant walks.
//!
//! In a day-long recording most rotation is not walking: the car or tram turns while the
//! passenger sits, the sensor lies on a table and is turned by hand. Turns are counted only
//! inside **walking segments** detected from the body-frame accelerometer and gyroscope:
//!
//! 1. samples are averaged into 50 ms bins (`bin_s`, each sample's time shared between the bins
//!    it overlaps); the norm of each bin's mean acceleration goes through a 0.5–3 Hz band-pass
//!    ([`filter`]); the bins' rates give the trunk's gait-band rotation, its rate about the
//!    vertical and its tilt (`trunk`);
//! 2. peaks of the band-passed norm are steps by a threshold that adapts to the person and the
//!    bout (`threshold`): strong alone, weak with trunk rotation, relative to the recent peak
//!    level and to the person's own step height, while the trunk is upright and keeps its tilt;
//! 3. steps closer than 1/`step_min_hz` form runs; a run of `min_steps` steps whose intervals
//!    are rhythmic (`max_interval_cv`, a missed step allowed) is walking; a turn keeps a run
//!    alive and starts a run that sets off from it ([`steps`]);
//! 4. runs within `merge_gap_s` merge into one segment; segments shorter than `min_segment_s`
//!    are dropped ([`segments`]);
//! 5. long motionless stretches are non-wear ([`wear`]).
//!
//! Everything streams with bounded memory: the pipeline pushes each body-frame sample into a
//! [`WalkingDetector`] and each heading sample into a [`SegmentGate`], which releases the
//! heading samples, in order, with "inside segment" and "segment start" flags once they are
//! decided — at most [`WalkingDetector::max_delay_s`] (≈ 23 s with the defaults) later.
//! [`Ambulation`] bundles the two. [`evaluation`] scores segments and turns against annotated
//! references. See docs/ambulation.md for the figures on real and simulated data.

mod detector;
pub mod evaluation;
mod filter;
mod gate;
pub mod params;
mod segments;
mod steps;
mod summary;
mod threshold;
mod trunk;
pub mod wear;

pub use detector::WalkingDetector;
pub use gate::{GatedSample, SegmentGate};
pub use params::{AmbulationParams, ParamError, ParamsJsonError};
pub use segments::{SegmentEvent, WalkingSegment};
pub use summary::{AmbulationSummary, LevelRates};
pub use wear::{NonWear, WearTracker};

use crate::sample::Vec3;
use serde::{Deserialize, Serialize};

/// Whether the analysis counts only inside walking segments (`on`, the default) or over all
/// data (`off`, the paper's "all data" mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AmbulationMode {
    #[default]
    On,
    Off,
}

impl std::str::FromStr for AmbulationMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "on" => Ok(Self::On),
            "off" => Ok(Self::Off),
            other => Err(format!("ambulation '{other}': expected 'on' or 'off'")),
        }
    }
}

/// A [`WalkingDetector`] and a [`SegmentGate`] together, with the finished segments collected.
#[derive(Debug, Clone)]
pub struct Ambulation {
    detector: WalkingDetector,
    gate: SegmentGate,
    segments: Vec<WalkingSegment>,
    /// Times of samples at which the counters must reset, in order, waiting for the gate to
    /// release those samples (the gate runs seconds behind the samples pushed); the first of
    /// them in `next_reset_s` (infinite when none), so that a sample costs one comparison.
    resets: std::collections::VecDeque<f64>,
    next_reset_s: f64,
}

impl Ambulation {
    pub fn new(params: AmbulationParams) -> Result<Self, ParamError> {
        Ok(Self {
            detector: WalkingDetector::new(params)?,
            gate: SegmentGate::new(),
            segments: Vec::new(),
            resets: std::collections::VecDeque::new(),
            next_reset_s: f64::INFINITY,
        })
    }

    /// Feeds one sample: body-frame acceleration and rate, and the heading at the same time.
    #[inline]
    pub fn push(&mut self, t_s: f64, acc_g: Vec3, gyr_dps: Vec3, heading_deg: f64) {
        self.detector.push(t_s, acc_g, gyr_dps);
        self.gate.push(t_s, heading_deg);
    }

    /// Marks the sample at `t_s` (about to be pushed) as one where turns in progress are
    /// void: its [`GatedSample::reset_counters`] is set when the gate releases it. Resetting the
    /// counters when the sample is pushed would be early by the gate's delay, and the samples
    /// still held before it would be counted from the new origin.
    pub fn reset_counters_at(&mut self, t_s: f64) {
        if self.next_reset_s == f64::INFINITY {
            self.next_reset_s = t_s;
        } else {
            self.resets.push_back(t_s);
        }
    }

    /// The next decided heading sample, in order.
    #[inline]
    pub fn pop(&mut self) -> Option<GatedSample> {
        let mut g = self.pop_decided()?;
        if g.t_s >= self.next_reset_s {
            g.reset_counters = true;
            self.next_reset_s = self.resets.pop_front().unwrap_or(f64::INFINITY);
        }
        Some(g)
    }

    #[inline]
    fn pop_decided(&mut self) -> Option<GatedSample> {
        if let Some(g) = self.gate.pop() {
            return Some(g);
        }
        // Events only matter once the decision horizon moves past them (a segment's start or
        // end is always final before the horizon passes it), so syncing when the horizon has
        // moved is enough — and keeps the common path to one comparison.
        if self.detector.decided_until_s() > self.gate.decided_until_s() {
            self.sync();
            self.gate.pop()
        } else {
            None
        }
    }

    fn sync(&mut self) {
        while let Some(ev) = self.detector.pop_event() {
            if let SegmentEvent::End(seg) = ev {
                self.segments.push(seg);
            }
            self.gate.take_event(ev);
        }
        self.gate.set_decided(self.detector.decided_until_s());
    }

    /// The end of the data: every remaining sample becomes decided (drain with [`pop`](Self::pop)).
    pub fn finish(&mut self) {
        self.detector.finish();
    }

    pub fn detector(&self) -> &WalkingDetector {
        &self.detector
    }

    pub fn gate(&self) -> &SegmentGate {
        &self.gate
    }

    /// The segments finalised so far.
    pub fn segments(&self) -> &[WalkingSegment] {
        &self.segments
    }
}

/// Runs a detector over body-frame samples already in memory and returns the segments
/// (tests, evaluation, small files; the pipeline streams instead).
pub fn detect_segments<'a>(
    samples: impl IntoIterator<Item = &'a crate::sample::Sample>,
    params: AmbulationParams,
) -> Result<Vec<WalkingSegment>, ParamError> {
    let mut det = WalkingDetector::new(params)?;
    let mut out = Vec::new();
    for s in samples {
        det.push(s.t_s, s.acc_g, s.gyr_dps);
        while let Some(ev) = det.pop_event() {
            if let SegmentEvent::End(seg) = ev {
                out.push(seg);
            }
        }
    }
    det.finish();
    while let Some(ev) = det.pop_event() {
        if let SegmentEvent::End(seg) = ev {
            out.push(seg);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Sample;
    use std::f64::consts::PI;

    /// Upright walking at 1.8 steps/s in `[a, b)`, standing still elsewhere, 100 Hz, with the
    /// samples in `[gap.0, gap.1)` missing.
    fn walk(total_s: f64, walks: &[(f64, f64)], gap: (f64, f64)) -> Vec<Sample> {
        (0..(total_s * 100.0) as usize)
            .map(|k| k as f64 / 100.0)
            .filter(|t| !(gap.0..gap.1).contains(t))
            .map(|t| {
                let w = walks.iter().any(|&(a, b)| (a..b).contains(&t));
                let v = if w { 0.2 * (2.0 * PI * 1.8 * t).sin() } else { 0.0 };
                Sample {
                    t_s: t,
                    acc_g: [0.0, 0.0, 1.0 + v],
                    gyr_dps: [0.0; 3],
                    mag_ut: None,
                }
            })
            .collect()
    }

    /// Feeds every sample (heading 0) and drains the gate, to the end. `before_push` sees each
    /// sample's time and how many samples the gate had released by then.
    fn gate_all(
        amb: &mut Ambulation,
        samples: &[Sample],
        mut before_push: impl FnMut(&mut Ambulation, f64, usize),
    ) -> Vec<GatedSample> {
        let mut out = Vec::new();
        for s in samples {
            before_push(amb, s.t_s, out.len());
            amb.push(s.t_s, s.acc_g, s.gyr_dps, 0.0);
            while let Some(g) = amb.pop() {
                out.push(g);
            }
        }
        amb.finish();
        while let Some(g) = amb.pop() {
            out.push(g);
        }
        out
    }

    #[test]
    fn a_gap_ends_the_segment_and_the_next_one_starts_with_a_flag() {
        // One walk 5–25 s with a 1.5 s hole at 14 s (longer than max_gap_s = 0.5 s): two
        // segments, never merged across the gap, each flagged at its first sample.
        let samples = walk(30.0, &[(5.0, 25.0)], (14.0, 15.5));
        let mut amb = Ambulation::new(AmbulationParams::default()).unwrap();
        let out = gate_all(&mut amb, &samples, |_, _, _| {});
        let segs = amb.segments();
        assert_eq!(segs.len(), 2, "{segs:?}");
        assert!(segs[0].end_s < 14.0 && segs[1].start_s >= 15.5, "{segs:?}");
        assert!(
            (segs[0].start_s - 5.0).abs() < 0.5 && (segs[1].end_s - 25.0).abs() < 0.5,
            "{segs:?}"
        );
        let starts: Vec<f64> = out.iter().filter(|g| g.segment_start).map(|g| g.t_s).collect();
        assert_eq!(starts.len(), 2);
        assert!(starts[1] >= 15.5);
        assert_eq!(out.len(), samples.len());
        // Steps: 1.8/s over the walking time on both sides of the gap, within 3 steps each.
        let want = [(14.0 - 5.0) * 1.8, (25.0 - 15.5) * 1.8];
        for (s, w) in segs.iter().zip(want) {
            assert!((s.steps as f64 - w).abs() <= 3.0, "{s:?} vs {w}");
        }
    }

    #[test]
    fn a_counter_reset_travels_with_its_sample_through_the_gate() {
        // Resets marked at 12.00 s and 18.50 s, inside a walk 5–25 s: each comes out on exactly
        // that sample — released seconds after it was pushed — and on no other.
        let samples = walk(30.0, &[(5.0, 25.0)], (f64::NAN, f64::NAN));
        let mut amb = Ambulation::new(AmbulationParams::default()).unwrap();
        let mut held_at_reset = Vec::new();
        let out = gate_all(&mut amb, &samples, |amb, t_s, released| {
            if t_s == 12.0 || t_s == 18.5 {
                amb.reset_counters_at(t_s);
                held_at_reset.push(released);
            }
        });
        assert_eq!(out.len(), samples.len());
        let resets: Vec<f64> = out.iter().filter(|g| g.reset_counters).map(|g| g.t_s).collect();
        assert_eq!(resets, [12.0, 18.5]);
        // When the resets were marked, the gate still held earlier samples (the reason the
        // reset must not be applied to the counters at push time).
        for (n, t) in held_at_reset.iter().zip([12.0, 18.5]) {
            assert!(out[*n].t_s < t - 0.1, "the first sample held at {t} is {}", out[*n].t_s);
        }
    }

    #[test]
    fn without_steps_nothing_is_walking_and_decisions_still_advance() {
        let samples = walk(60.0, &[], (f64::NAN, f64::NAN));
        let mut det = WalkingDetector::new(AmbulationParams::default()).unwrap();
        for s in &samples {
            det.push(s.t_s, s.acc_g, s.gyr_dps);
            assert!(det.decided_until_s() >= s.t_s - det.max_delay_s());
        }
        det.finish();
        assert!(det.pop_event().is_none());
        assert_eq!(det.decided_until_s(), f64::INFINITY);
    }

    #[test]
    fn mode_parses() {
        assert_eq!("OFF".parse::<AmbulationMode>(), Ok(AmbulationMode::Off));
        assert_eq!("on".parse::<AmbulationMode>(), Ok(AmbulationMode::On));
        assert!("maybe".parse::<AmbulationMode>().is_err());
        assert_eq!(serde_json::to_string(&AmbulationMode::Off).unwrap(), "\"off\"");
    }
}
