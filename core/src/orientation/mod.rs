//! Orientation estimation: the Madgwick filter in the paper's four sensor combinations.

pub mod madgwick;
pub mod quaternion;

pub use madgwick::Madgwick;
pub use quaternion::Quaternion;

use crate::sample::{Sample, Vec3};
use serde::{Deserialize, Serialize};

/// The paper's four sensor combinations (ALGORITHM.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Calibrated gyroscope + accelerometer + magnetometer.
    Marg,
    /// Calibrated gyroscope + accelerometer.
    Imu,
    /// Like IMU, on uncalibrated data (the baseline that shows what calibration buys).
    Raw,
    /// Accelerometer + magnetometer only: gyroscope forced to zero, β = 1 (the old vests).
    Mag,
}

impl Method {
    pub const ALL: [Method; 4] = [Method::Marg, Method::Imu, Method::Raw, Method::Mag];

    pub fn name(self) -> &'static str {
        match self {
            Method::Marg => "marg",
            Method::Imu => "imu",
            Method::Raw => "raw",
            Method::Mag => "mag",
        }
    }

    /// The method's default β (rad/s): 0.03 after Madgwick, 1.0 for MAG.
    pub fn default_beta(self) -> f64 {
        match self {
            Method::Mag => 1.0,
            _ => 0.03,
        }
    }

    pub fn uses_magnetometer(self) -> bool {
        matches!(self, Method::Marg | Method::Mag)
    }

    /// RAW skips calibration on purpose.
    pub fn applies_calibration(self) -> bool {
        !matches!(self, Method::Raw)
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "marg" => Ok(Method::Marg),
            "imu" => Ok(Method::Imu),
            "raw" => Ok(Method::Raw),
            "mag" => Ok(Method::Mag),
            other => Err(format!("unknown method '{other}' (expected marg, imu, raw or mag)")),
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The orientation whose earth-frame z is along `acc` (gravity reaction, "up") and, when a
/// magnetometer sample is given, whose earth-frame x points to magnetic north's horizontal
/// component. Used to start the filter converged (no lost first turns).
pub fn initial_orientation(acc: Vec3, mag: Option<Vec3>) -> Quaternion {
    let Some(up) = unit(acc) else {
        return Quaternion::IDENTITY;
    };
    // Earth x in body coordinates: magnetic north projected on the horizontal plane, or the
    // body x axis projected when there is no usable magnetometer.
    let reference = mag.and_then(unit).unwrap_or([1.0, 0.0, 0.0]);
    let mut north = sub(reference, scale(up, dot(reference, up)));
    if unit(north).is_none() {
        // Reference parallel to up: pick any horizontal direction.
        let alt = if up[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        north = sub(alt, scale(up, dot(alt, up)));
    }
    let Some(ex) = unit(north) else {
        return Quaternion::IDENTITY;
    };
    let ez = up;
    let ey = cross(ez, ex);
    // Rows of R (earth ← body) are the earth axes expressed in body coordinates.
    quaternion_from_matrix([ex, ey, ez])
}

/// Quaternion of a proper rotation matrix (Shepperd's method, numerically safe branch choice).
pub fn quaternion_from_matrix(m: [[f64; 3]; 3]) -> Quaternion {
    let tr = m[0][0] + m[1][1] + m[2][2];
    let q = if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        Quaternion::new(
            0.25 * s,
            (m[2][1] - m[1][2]) / s,
            (m[0][2] - m[2][0]) / s,
            (m[1][0] - m[0][1]) / s,
        )
    } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
        let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
        Quaternion::new(
            (m[2][1] - m[1][2]) / s,
            0.25 * s,
            (m[0][1] + m[1][0]) / s,
            (m[0][2] + m[2][0]) / s,
        )
    } else if m[1][1] > m[2][2] {
        let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
        Quaternion::new(
            (m[0][2] - m[2][0]) / s,
            (m[0][1] + m[1][0]) / s,
            0.25 * s,
            (m[1][2] + m[2][1]) / s,
        )
    } else {
        let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
        Quaternion::new(
            (m[1][0] - m[0][1]) / s,
            (m[0][2] + m[2][0]) / s,
            (m[1][2] + m[2][1]) / s,
            0.25 * s,
        )
    };
    q.normalized()
}

/// Length of the start-up window whose mean accelerometer (and magnetometer) reading sets the
/// initial orientation, s (default 1 s, as ALGORITHM.md §3 suggests).
pub const INIT_WINDOW_S: f64 = 1.0;

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: Vec3, k: f64) -> Vec3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: Vec3) -> Option<Vec3> {
    let n = dot(a, a).sqrt();
    (n > 1e-12 && n.is_finite()).then(|| scale(a, 1.0 / n))
}

/// Degrees to radians for one vector.
#[inline]
pub fn dps_to_rad(v: Vec3) -> Vec3 {
    let k = std::f64::consts::PI / 180.0;
    [v[0] * k, v[1] * k, v[2] * k]
}

/// The filter in one of the paper's modes. Feed it body-frame samples (mounting applied,
/// calibrated unless the mode is RAW — the caller decides what to apply).
#[derive(Debug, Clone, Copy)]
pub struct OrientationFilter {
    pub method: Method,
    pub filter: Madgwick,
}

impl OrientationFilter {
    pub fn new(method: Method, beta: f64) -> Self {
        Self {
            method,
            filter: Madgwick::new(beta),
        }
    }

    /// Starts from the orientation implied by mean accelerometer (and magnetometer) readings.
    pub fn initialise(&mut self, acc_mean: Vec3, mag_mean: Option<Vec3>) {
        let mag = if self.method.uses_magnetometer() {
            mag_mean
        } else {
            None
        };
        self.filter.q = initial_orientation(acc_mean, mag);
    }

    /// Starts from the mean accelerometer (and, for MARG/MAG, magnetometer) reading of the
    /// samples in the first [`INIT_WINDOW_S`] of `head` (body frame, i.e. mounting and
    /// calibration already applied). With β = 0.03 the filter would need tens of seconds to
    /// converge from identity and would misread the first turns (ALGORITHM.md §3); the mean
    /// over a second of walking is close to gravity because step accelerations average out.
    /// Samples with non-finite values are ignored. Returns `false` (filter left at its current
    /// orientation) when the window holds no usable accelerometer sample.
    pub fn initialise_from_samples(&mut self, head: &[Sample]) -> bool {
        let Some(first) = head.first() else {
            return false;
        };
        let end_s = first.t_s + INIT_WINDOW_S;
        let (mut acc, mut n_acc) = ([0.0; 3], 0usize);
        let (mut mag, mut n_mag) = ([0.0; 3], 0usize);
        for s in head.iter().take_while(|s| s.t_s < end_s) {
            if s.acc_g.iter().all(|v| v.is_finite()) {
                acc = add(acc, s.acc_g);
                n_acc += 1;
            }
            if let Some(m) = s.mag_ut.filter(|m| m.iter().all(|v| v.is_finite())) {
                mag = add(mag, m);
                n_mag += 1;
            }
        }
        if n_acc == 0 || unit(acc).is_none() {
            return false;
        }
        self.initialise(acc, (n_mag > 0).then_some(mag));
        true
    }

    /// One update; returns the new orientation.
    ///
    /// Always inlined, with [`Madgwick::update_imu`]/`update_marg`: as calls, their inputs and
    /// the new quaternion went through memory written in one grouping of 8- and 16-byte stores
    /// and read back in another, and each such load waited for the stores to retire (`perf
    /// annotate` of `rotometer bench`: ~9 % of the filter's time on the input loads, ~12 % on
    /// reading the quaternion back).
    #[inline(always)]
    pub fn update(&mut self, s: &Sample, gyr_rad_s: Vec3, dt_s: f64) -> Quaternion {
        // MAG: the gyroscope forced to zero. One call site per update kind, so both inline
        // here once (see `Madgwick::update_imu`).
        let gyr = if self.method == Method::Mag {
            [0.0; 3]
        } else {
            gyr_rad_s
        };
        match (self.method, s.mag_ut) {
            (Method::Marg | Method::Mag, Some(m)) => self.filter.update_marg(gyr, s.acc_g, m, dt_s),
            _ => self.filter.update_imu(gyr, s.acc_g, dt_s),
        }
        self.filter.q
    }

    pub fn quaternion(&self) -> Quaternion {
        self.filter.q
    }
}
