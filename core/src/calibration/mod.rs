//! Sensor calibration (ALGORITHM.md §2): the profile type, and computing one from a raw
//! calibration session recorded with the sensor fixed to a cube.
//!
//! - [`blocks`]: find the session's parts (six static faces, rotation blocks, free rotation),
//!   or take them from an explicit block list;
//! - [`detect`]: how the blocks are found in a raw recording;
//! - [`accel`]: accelerometer bias and scale (and reported-only misalignment) from the faces;
//! - [`gyro`]: gyroscope bias from the rests, scale from the ten-turn integrals;
//! - [`mag`]: magnetometer hard iron by the AN4246 sphere fit, optional soft-iron ellipsoid;
//! - [`quality`]: the report with residuals and the pass/fail verdict; [`check`]: its blocks
//!   on a time line with their verdicts, and the protocol steps to repeat;
//! - [`session`]: [`calibrate`] ties them together into a [`CalibrationProfile`];
//! - [`drift`]: [`GyroBiasTracker`], the run-time zero-rate offset over a long recording;
//! - [`sim_session`]: simulated sessions with known errors, for tests and demos.

pub mod accel;
pub mod blocks;
pub mod check;
pub mod detect;
pub mod drift;
mod faces;
pub mod gyro;
pub(crate) mod linalg;
pub mod mag;
pub mod profile;
pub mod quality;
pub mod session;
pub mod sim_session;
mod turns;

pub use blocks::{Axis, Block, BlockKind, BlockList, Edge, Face, RotationDirection};
pub use drift::{GyroBiasTracker, TrackerParams};
pub use profile::{CalibrationProfile, LinearCalibration, MagnetometerCalibration, ProfileApplier, ProfileError};
pub use quality::{QualityReport, Reason, ReasonCode};
pub use session::{Calibration, CalibrationError, CalibrationOptions, calibrate};

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_operators;
