//! # rotometer-core
//!
//! The science of rotometer, pure and synchronous: readers for recording formats, calibration,
//! orientation (Madgwick), tilt-robust heading, the eight turn counters, ambulation segments,
//! laterality statistics, validation on a known path and a simulator.
//!
//! Data flows one way: bytes → [`formats`] readers ([`source::SampleSource`]) → [`sample::Sample`]s →
//! [`calibration`] → [`mounting`] → [`orientation`] → [`heading`] → [`ambulation`] segments →
//! [`counter`] events → [`report`] / [`stats`]. [`pipeline::analyze`] runs it all, streaming.
//!
//! Conventions (ALGORITHM.md §1): time in seconds (f64); acceleration in g; angular rate in °/s
//! as recorded, rad/s inside the filter; magnetic field in µT. Earth z up; a **left turn is
//! counter-clockwise seen from above** — a positive heading change — everywhere.
//!
//! Feature `utoipa` (off by default): the report and statistics types derive
//! `utoipa::ToSchema` for the server's OpenAPI document. It is the only trace of HTTP here; the
//! core builds and tests without it.

pub mod ambulation;
pub mod calibration;
pub mod checks;
pub mod counter;
pub mod error;
pub mod formats;
pub mod heading;
pub mod mounting;
pub mod orientation;
pub mod pipeline;
pub mod recording;
pub mod report;
pub mod sample;
pub mod sim;
pub mod source;
pub mod source_thread;
pub mod stats;
pub mod turn_list;
pub mod validation;

pub use error::{Issue, Location, ReadError, Warning};
pub use pipeline::{AnalysisConfig, analyze};
pub use recording::RecordingMeta;
pub use report::AnalysisReport;
pub use sample::Sample;
pub use source::SampleSource;
