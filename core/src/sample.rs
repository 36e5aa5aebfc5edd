//! One inertial sample as the readers deliver it, in physical units.

/// A three-component vector in a sensor or body frame. Plain arrays keep the hot loops
/// free of abstraction; `nalgebra` is used where matrices are solved (calibration).
pub type Vec3 = [f64; 3];

/// One sample of a recording, in the units the core works in.
///
/// The gyroscope stays in degrees per second as recorded (that is what users read in files and
/// what calibration profiles are written in); the orientation filter converts to rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Seconds from the recording's first sample (f64: f32 loses ms resolution after hours).
    pub t_s: f64,
    /// Accelerometer in g (1 g = 9.80665 m/s²).
    pub acc_g: Vec3,
    /// Gyroscope in degrees per second.
    pub gyr_dps: Vec3,
    /// Magnetometer in microtesla; `None` when the device has none (AX3/AX6) or the channel
    /// is missing.
    pub mag_ut: Option<Vec3>,
}

/// Standard gravity, m/s² per g.
pub const STANDARD_GRAVITY_MS2: f64 = 9.80665;

/// Euclidean norm of a 3-vector.
#[inline]
pub fn norm(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}
