//! Sensor calibration: the profile type (and, in the calibration issue, computing one from a
//! calibration session).

pub mod profile;

pub use profile::{CalibrationProfile, LinearCalibration, MagnetometerCalibration, ProfileApplier, ProfileError};
