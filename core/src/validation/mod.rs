//! Validation on a known path: the paper's Table 2 method (ALGORITHM.md §8).
//!
//! - [`path`]: the reference path JSON (legs and turns from a map) → reference heading profile
//!   → reference events (the counters run on the profile);
//! - [`align`] and [`dtw`]: the measured heading, decimated, aligned onto the reference heading
//!   by Dynamic Time Warping within a Sakoe–Chiba band (walking speed differs between subjects
//!   and along the path);
//! - [`classify`]: every measured event true or false (false positive), every unmatched
//!   reference event false (missed), per level and direction; eq. 5 error rates;
//! - [`table`]: the paper's Table 2 layout over recordings (mean, SD), text and JSON;
//! - [`campaign`]: the simulated validation campaign and the six-sensor agreement experiment.
//!
//! One alignment per recording: as in the paper (which aligned "the heading profile of each
//! subject (based on the MARG algorithm)"), the time warp is computed once, from one method's
//! heading, and applied to the events of every method — the warp describes how the *subject*
//! walked, not how a filter saw it. A method whose heading drifts (RAW, MAG indoors) is thus
//! judged on its events, not on how badly it would align.
//!
//! User documentation: `docs/validation.md`.

pub mod align;
pub mod classify;
pub mod dtw;
pub mod path;
pub mod table;

pub use align::{AlignParams, Alignment, DecimatedHeading, HeadingDecimator, align};
pub use classify::{Classification, ClassifyParams, LevelResult, Tally, classify};
pub use dtw::{DtwError, Warp, dtw};
pub use path::{PathElement, PathError, ReferencePath, ReferenceProfile};
pub use table::Table;

use crate::counter::{CounterParams, LEVELS_DEG, TurnEvent};
use crate::pipeline::{AnalysisConfig, AnalysisError, analyze};
use crate::report::{AnalysisReport, LevelCounts, count_levels};
use crate::source::SampleSource;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Everything that decides a validation's result besides the data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ValidationParams {
    /// Counters used on the reference profile (and, by the caller, on the recordings).
    pub counter: CounterParams,
    pub align: AlignParams,
    pub classify: ClassifyParams,
}

/// The events of one method on one recording.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRun {
    /// Column label: "marg", "imu", "raw", "mag" (or e.g. "truth" in the simulated campaign).
    pub method: String,
    pub events: Vec<TurnEvent>,
}

/// One method's result on one recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodResult {
    pub method: String,
    /// Measured counts (keys "90" … "360").
    pub counts: BTreeMap<String, LevelCounts>,
    pub classification: Classification,
}

/// One recording's validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingValidation {
    pub source: String,
    pub duration_s: f64,
    /// Method whose heading was aligned to the reference.
    pub alignment_method: String,
    pub alignment: Option<Alignment>,
    pub methods: Vec<MethodResult>,
}

/// Summary of the reference a validation used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceSummary {
    pub name: String,
    pub duration_s: f64,
    pub turns: usize,
    /// Reference counts (keys "90" … "360").
    pub counts: BTreeMap<String, LevelCounts>,
}

impl ReferenceSummary {
    pub fn of(path: &ReferencePath, profile: &ReferenceProfile) -> Self {
        Self {
            name: path.name.clone(),
            duration_s: profile.duration_s,
            turns: profile.turns.len(),
            counts: count_levels(&profile.events),
        }
    }
}

/// The `rotometer validate --json` document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationReport {
    pub reference: ReferenceSummary,
    pub params: ValidationParams,
    pub recordings: Vec<RecordingValidation>,
    pub table: Table,
}

/// Validates one recording: aligns `alignment_heading` (the decimated heading of the
/// `alignment_method`) onto the reference and classifies each run's events with that warp.
pub fn validate_recording(
    source: &str,
    duration_s: f64,
    reference: &ReferenceProfile,
    alignment_method: &str,
    alignment_heading: &DecimatedHeading,
    runs: &[MethodRun],
    params: &ValidationParams,
) -> Result<RecordingValidation, DtwError> {
    let alignment = align(alignment_heading, reference, &params.align)?;
    let methods = runs
        .iter()
        .map(|run| {
            let aligned: Vec<f64> = run.events.iter().map(|e| alignment.to_reference_s(e.end_s)).collect();
            MethodResult {
                method: run.method.clone(),
                counts: count_levels(&run.events),
                classification: classify(&run.events, &aligned, &reference.events, &LEVELS_DEG, &params.classify),
            }
        })
        .collect();
    Ok(RecordingValidation {
        source: source.to_string(),
        duration_s,
        alignment_method: alignment_method.to_string(),
        alignment: Some(alignment),
        methods,
    })
}

/// Runs the pipeline on a source and also returns its heading decimated for alignment.
pub fn analyze_with_heading<S: SampleSource + ?Sized>(
    src: &mut S,
    config: &AnalysisConfig,
    align_rate_hz: f64,
) -> Result<(AnalysisReport, DecimatedHeading), AnalysisError> {
    let mut dec = HeadingDecimator::new(align_rate_hz);
    let report = analyze(src, config, &mut dec)?;
    Ok((report, dec.finish()))
}

/// Builds the whole report from per-recording results.
pub fn report(
    path: &ReferencePath,
    profile: &ReferenceProfile,
    params: &ValidationParams,
    recordings: Vec<RecordingValidation>,
    methods: &[String],
) -> ValidationReport {
    let table = Table::build(&recordings, methods, &LEVELS_DEG);
    ValidationReport {
        reference: ReferenceSummary::of(path, profile),
        params: params.clone(),
        recordings,
        table,
    }
}
