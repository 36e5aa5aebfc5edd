//! Simulator: a walking subject along a path, a belt-worn IMU with realistic errors, and the
//! ground truth (true heading, true turn events, true sensor errors).
//!
//! - [`scenario`]: the serde JSON description (path, subject, device, mounting, field, seed);
//! - [`path`]: the path compiled into a smooth yaw profile and activity timeline;
//! - [`gait`]: pelvic sway and trunk accelerations of walking, with sources for every figure;
//! - [`magnetic`]: the Earth's field and indoor disturbances;
//! - [`sensor_errors`]: K, b, noise, drift, quantisation — and the matching calibration profile;
//! - [`generator`]: the streaming [`Simulator`] (constant memory, any duration);
//! - [`truth`]: the [`GroundTruth`] document;
//! - [`csv_writer`]: the canonical CSV writer; [`source`]: the simulator as a `SampleSource`;
//! - [`presets`]: `walk`, `day24h`, `paper-path`;
//! - [`day`]: a synthetic day with a car ride and a sensor on a table (ambulation tests);
//! - [`gaits`], [`activities`]: slow, shuffling, frozen, rollator, asymmetric and impaired
//!   gaits and the activities that are not walking, one recording each with ground truth
//!   (walking-detector evaluation).
//!
//! Deterministic: the same scenario (including its seed) gives bit-identical output.
//! User documentation: `docs/simulator.md`.

pub mod activities;
pub mod csv_writer;
pub mod day;
pub mod gait;
pub mod gaits;
pub mod generator;
pub mod magnetic;
mod noise;
pub mod path;
pub mod presets;
pub mod scenario;
pub mod sensor_errors;
pub mod source;
pub mod truth;

pub use csv_writer::{CanonicalCsvWriter, CsvFormat};
pub use gait::{Subject, SubjectPopulation};
pub use generator::{SimOptions, SimSample, Simulator, TruthSample, simulate};
pub use magnetic::{Anomaly, MagneticParams};
pub use path::{Activity, ActivityKind, PathTurn};
pub use presets::{PathBuilder, preset};
pub use scenario::{PathElement, Posture, Scenario, ScenarioError, Side, SimMounting};
pub use sensor_errors::{CalibrationResiduals, SensorErrors, TriaxialErrors};
pub use source::SimSource;
pub use truth::GroundTruth;

use std::io::Write;

/// Generates a whole recording as canonical CSV into `csv` (metadata as `#` header comments,
/// then the header and rows), streaming (constant memory), and returns the ground truth and the
/// number of bytes written. The caller decides where the bytes go (a file, a pipe, a counter).
pub fn write_recording<W: Write>(
    scenario: &Scenario,
    options: SimOptions,
    csv: W,
) -> Result<(GroundTruth, u64), WriteError> {
    let mut sim = Simulator::new(scenario, options)?;
    let mut w = CanonicalCsvWriter::with_comments(
        csv,
        scenario.magnetometer,
        CsvFormat::for_rate(scenario.rate_hz, scenario.timestamp_jitter_s),
        &crate::formats::canonical_writer::header_comments(&sim.meta()),
    )?;
    while let Some(s) = sim.next_sample() {
        w.write(&s.sample)?;
    }
    let (_, bytes) = w.finish()?;
    Ok((sim.finish(), bytes))
}

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("writing the recording: {0}")]
    Io(#[from] std::io::Error),
}
