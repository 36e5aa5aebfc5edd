//! Ambulation segments (ALGORITHM.md §6): count turns only while the participant walks.
//!
//! In a day-long recording most rotation is not walking: the car or tram turns while the
//! passenger sits, the sensor lies on a table and is turned by hand. Turns are counted only
//! inside **walking segments** detected from the body-frame accelerometer:
//!
//! 1. samples are averaged into 50 ms bins (`bin_s`); the norm of each bin's mean acceleration goes
//!    through a 0.5–3 Hz band-pass ([`filter`]);
//! 2. peaks of the band-passed norm above `step_min_g` are step candidates, kept while the trunk
//!    is upright (`upright_min_cos`); candidates closer than 1/`step_max_hz` are one step;
//! 3. steps closer than 1/`step_min_hz` form runs; a run of `min_steps` steps whose intervals
//!    are rhythmic (`max_interval_cv`) is walking ([`steps`]);
//! 4. runs within `merge_gap_s` merge into one segment; segments shorter than `min_segment_s`
//!    are dropped ([`segments`]);
//! 5. long motionless stretches are non-wear ([`wear`]).
//!
//! Everything streams with bounded memory: the pipeline pushes each body-frame sample into a
//! [`WalkingDetector`] and each heading sample into a [`SegmentGate`], which releases the
//! heading samples, in order, with "inside segment" and "segment start" flags once they are
//! decided — at most [`WalkingDetector::max_delay_s`] (≈ 10 s with the defaults) later.
//! [`Ambulation`] bundles the two. See docs/ambulation.md for the figures on real data.

mod detector;
pub mod evaluation;
mod filter;
mod gate;
pub mod params;
mod segments;
mod steps;
mod summary;
pub mod wear;

pub use detector::WalkingDetector;
pub use gate::{GatedSample, SegmentGate};
pub use params::{AmbulationParams, ParamError};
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
}

impl Ambulation {
    pub fn new(params: AmbulationParams) -> Result<Self, ParamError> {
        Ok(Self {
            detector: WalkingDetector::new(params)?,
            gate: SegmentGate::new(),
            segments: Vec::new(),
        })
    }

    /// Feeds one sample: body-frame acceleration and rate, and the heading at the same time.
    #[inline]
    pub fn push(&mut self, t_s: f64, acc_g: Vec3, gyr_dps: Vec3, heading_deg: f64) {
        self.detector.push(t_s, acc_g, gyr_dps);
        self.gate.push(t_s, heading_deg);
    }

    /// The next decided heading sample, in order.
    #[inline]
    pub fn pop(&mut self) -> Option<GatedSample> {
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
