//! The simulator as a [`SampleSource`], so the pipeline can analyse a simulated recording
//! straight from memory (no CSV in between), streaming.

use super::generator::{SimOptions, Simulator};
use super::scenario::{Scenario, ScenarioError};
use super::truth::GroundTruth;
use crate::error::{ReadError, Warning};
use crate::recording::RecordingMeta;
use crate::sample::Sample;
use crate::source::SampleSource;

/// Streams the measured samples of a scenario; the ground truth is available at the end.
#[derive(Debug)]
pub struct SimSource {
    meta: RecordingMeta,
    sim: Simulator,
    truth: Option<GroundTruth>,
    total: u64,
    delivered: u64,
}

impl SimSource {
    pub fn new(scenario: &Scenario, options: SimOptions) -> Result<Self, ScenarioError> {
        let sim = Simulator::new(scenario, options)?;
        Ok(Self {
            meta: sim.meta(),
            total: sim.len(),
            sim,
            truth: None,
            delivered: 0,
        })
    }

    /// The ground truth (generating the rest of the recording first if it was not read to the
    /// end).
    pub fn into_truth(self) -> GroundTruth {
        match self.truth {
            Some(t) => t,
            None => self.sim.finish(),
        }
    }
}

impl SampleSource for SimSource {
    fn meta(&self) -> &RecordingMeta {
        &self.meta
    }

    fn read_block(&mut self, out: &mut Vec<Sample>, max: usize) -> Result<usize, ReadError> {
        if self.truth.is_some() {
            return Ok(0);
        }
        let mut n = 0;
        while n < max {
            match self.sim.next_sample() {
                Some(s) => {
                    out.push(s.sample);
                    n += 1;
                }
                None => {
                    self.truth = Some(self.sim.take_truth());
                    break;
                }
            }
        }
        self.delivered += n as u64;
        Ok(n)
    }

    fn warnings(&self) -> &[Warning] {
        &[]
    }

    fn progress(&self) -> Option<f64> {
        Some(if self.total == 0 {
            1.0
        } else {
            self.delivered as f64 / self.total as f64
        })
    }
}
