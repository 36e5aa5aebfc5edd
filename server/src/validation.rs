//! The bridge to `rotometer_core::validation`: recordings walked on a known path → the
//! `ValidationReport` (docs/validation.md). `rotometer validate` and the server's `validate` job
//! both call [`validate_recordings`], so a stored report is exactly what the command prints for
//! the same files and options. Synchronous and CPU-bound; the server runs it on the blocking
//! pool.

use anyhow::Context;
use rotometer_core::calibration::CalibrationProfile;
use rotometer_core::formats::BoxedSource;
use rotometer_core::mounting::MountingSpec;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::AnalysisConfig;
use rotometer_core::validation::{
    self, DecimatedHeading, MethodRun, RecordingValidation, ReferencePath, ValidationParams, ValidationReport,
    analyze_with_heading,
};

/// Opens a recording afresh (every method reads the file again: streaming, bounded memory).
pub type Opener<'a> = Box<dyn Fn() -> anyhow::Result<BoxedSource> + Send + 'a>;

/// One recording of a validation.
pub struct ValidationInput<'a> {
    /// Its label in the report (`recordings[].source`): the path given to the command, the
    /// uploaded file name on the server.
    pub source: String,
    pub open: Opener<'a>,
    /// The device's profile: applied as `rotometer analyze --calibration` applies it.
    pub calibration: Option<CalibrationProfile>,
    pub mounting: MountingSpec,
}

impl std::fmt::Debug for ValidationInput<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ValidationInput")
            .field("source", &self.source)
            .field("calibration", &self.calibration.is_some())
            .field("mounting", &self.mounting)
            .finish()
    }
}

/// The choices of a validation besides its recordings and reference path.
#[derive(Debug, Clone, Default)]
pub struct ValidationOptions {
    /// Methods compared (the table's columns). Empty = marg,imu,mag,raw when every recording
    /// has a magnetometer, else imu,raw.
    pub methods: Vec<Method>,
    /// Method whose heading is aligned to the reference (its warp is used for every method).
    /// `None` = each recording's `analyze` default (MARG with a profile whose magnetometer
    /// passed, else IMU).
    pub align_method: Option<Method>,
    pub params: ValidationParams,
}

/// The methods a validation compares: those given, or what every recording supports.
pub fn default_methods(given: &[Method], has_magnetometer: &[bool]) -> Vec<Method> {
    if !given.is_empty() {
        given.to_vec()
    } else if has_magnetometer.iter().all(|&m| m) {
        vec![Method::Marg, Method::Imu, Method::Mag, Method::Raw]
    } else {
        vec![Method::Imu, Method::Raw]
    }
}

/// Validates `inputs` against `reference` (named `reference_label` in errors). `progress` is
/// told the fraction of (recording, method) analyses done.
pub fn validate_recordings(
    reference: &ReferencePath,
    reference_label: &str,
    inputs: &[ValidationInput<'_>],
    options: &ValidationOptions,
    progress: &mut dyn FnMut(f64),
) -> anyhow::Result<ValidationReport> {
    let params = &options.params;
    let profile = reference.profile(params.align.rate_hz, &params.counter);

    let mut has_mag = Vec::with_capacity(inputs.len());
    for input in inputs {
        has_mag.push((input.open)()?.meta().has_magnetometer);
    }
    let methods = default_methods(&options.methods, &has_mag);

    let steps = inputs.len() * (methods.len() + 1);
    let mut done = 0usize;
    let mut recordings: Vec<RecordingValidation> = Vec::with_capacity(inputs.len());
    for (input, &mag) in inputs.iter().zip(&has_mag) {
        let base = AnalysisConfig {
            calibration: input.calibration.clone(),
            mounting: input.mounting.clone(),
            counter: params.counter.clone(),
            ..AnalysisConfig::default()
        };
        let align_method = match options.align_method {
            Some(m) => m,
            None => base.resolve_method(mag).0,
        };
        let mut runs = Vec::new();
        let mut heading: Option<DecimatedHeading> = None;
        let mut duration_s = 0.0;
        let mut todo = methods.clone();
        if !todo.contains(&align_method) {
            todo.push(align_method);
        }
        for m in todo {
            let mut src = (input.open)()?;
            let config = AnalysisConfig {
                method: Some(m),
                ..base.clone()
            };
            let (rep, h) = analyze_with_heading(&mut src, &config, params.align.rate_hz)
                .with_context(|| format!("{}: method {m}", input.source))?;
            duration_s = rep.input.duration_s;
            if m == align_method {
                heading = Some(h);
            }
            if methods.contains(&m) {
                runs.push(MethodRun {
                    method: m.name().to_string(),
                    events: rep.turns,
                });
            }
            done += 1;
            progress(done as f64 / steps.max(1) as f64);
        }
        let heading = heading.context("alignment heading missing")?;
        let v = validation::validate_recording(
            &input.source,
            duration_s,
            &profile,
            align_method.name(),
            &heading,
            &runs,
            params,
        )
        .with_context(|| format!("{}: aligning to {reference_label}", input.source))?;
        recordings.push(v);
    }
    let names: Vec<String> = methods.iter().map(|m| m.name().to_string()).collect();
    Ok(validation::report(reference, &profile, params, recordings, &names))
}
