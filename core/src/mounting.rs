//! Mounting: how sensor axes map to body axes (body x forward, y left, z up).

use crate::sample::{Sample, Vec3};
use serde::{Deserialize, Serialize};

/// A proper rotation (right-handed) from sensor to body coordinates: `v_body = m · v_sensor`.
/// Signed axis permutations are the common case; any rotation matrix is accepted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mounting {
    pub matrix: [[f64; 3]; 3],
}

impl Default for Mounting {
    fn default() -> Self {
        Self {
            matrix: crate::calibration::profile::IDENTITY3,
        }
    }
}

/// How the mounting is chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MountingSpec {
    /// Vertical axis from mean gravity (see [`detect_vertical`]).
    Auto,
    /// Given explicitly.
    Fixed(Mounting),
}

/// Why a mounting description is not usable.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MountingError {
    #[error("mounting '{0}': expected 'auto' or three signed sensor axes for body x,y,z such as '-z,y,x'")]
    Syntax(String),
    #[error("mounting '{0}': the axes do not form a right-handed frame (left/right would be swapped)")]
    NotProper(String),
}

impl std::str::FromStr for MountingSpec {
    type Err = MountingError;
    /// `auto`, or `"X,Y,Z"` where each of X, Y, Z is a signed sensor axis (`x`, `-y`, `+z`…)
    /// giving body x (forward), body y (left) and body z (up). Example: the shared lower-back
    /// sample (sensor +x up) is `-z,y,x` or `y,z,x`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        if t == "auto" {
            return Ok(MountingSpec::Auto);
        }
        let parts: Vec<&str> = t.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(MountingError::Syntax(s.to_string()));
        }
        let mut m = [[0.0; 3]; 3];
        for (row, p) in parts.iter().enumerate() {
            let (sign, axis) = match p.strip_prefix('-') {
                Some(rest) => (-1.0, rest),
                None => (1.0, p.strip_prefix('+').unwrap_or(p)),
            };
            let col = match axis {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                _ => return Err(MountingError::Syntax(s.to_string())),
            };
            m[row][col] = sign;
        }
        let det = det3(&m);
        if (det - 1.0).abs() > 1e-9 {
            return Err(MountingError::NotProper(s.to_string()));
        }
        Ok(MountingSpec::Fixed(Mounting { matrix: m }))
    }
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

impl Mounting {
    #[inline]
    pub fn to_body(&self, v: Vec3) -> Vec3 {
        crate::calibration::profile::mat_vec(&self.matrix, v)
    }

    /// Rotates all channels of a sample into the body frame.
    #[inline]
    pub fn apply(&self, s: &Sample) -> Sample {
        Sample {
            t_s: s.t_s,
            acc_g: self.to_body(s.acc_g),
            gyr_dps: self.to_body(s.gyr_dps),
            mag_ut: s.mag_ut.map(|m| self.to_body(m)),
        }
    }

    /// Describes the mounting as signed axes (`"-z,y,x"`) when it is a signed permutation,
    /// else as a matrix.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        for row in &self.matrix {
            let mut found = None;
            for (c, &v) in row.iter().enumerate() {
                if (v.abs() - 1.0).abs() < 1e-12 {
                    found = Some((v, c));
                } else if v.abs() > 1e-12 {
                    found = None;
                    break;
                }
            }
            match found {
                Some((v, c)) => parts.push(format!("{}{}", if v < 0.0 { "-" } else { "" }, ["x", "y", "z"][c])),
                None => return format!("{:?}", self.matrix),
            }
        }
        parts.join(",")
    }
}

/// Picks the body vertical as the sensor axis (with sign) closest to the mean accelerometer
/// vector — which points up, as the accelerometer measures the reaction to gravity — and
/// completes a right-handed frame with the remaining axes in cyclic order. The forward/left
/// choice does not change yaw differences; only right-handedness matters for the sign.
pub fn detect_vertical(mean_acc_g: Vec3) -> Mounting {
    let mut axis = 0;
    for i in 1..3 {
        if mean_acc_g[i].abs() > mean_acc_g[axis].abs() {
            axis = i;
        }
    }
    let sign = if mean_acc_g[axis] < 0.0 { -1.0 } else { 1.0 };
    // Cyclic order keeps det = +1: body z = s·e_a, body x = s·e_(a+1), body y = e_(a+2).
    let a1 = (axis + 1) % 3;
    let a2 = (axis + 2) % 3;
    let mut m = [[0.0; 3]; 3];
    m[0][a1] = sign;
    m[1][a2] = 1.0;
    m[2][axis] = sign;
    Mounting { matrix: m }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_signed_axes_and_rejects_left_handed() {
        let MountingSpec::Fixed(m) = "-z,y,x".parse::<MountingSpec>().unwrap() else {
            panic!()
        };
        assert_eq!(m.to_body([1.0, 0.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(m.describe(), "-z,y,x");
        assert_eq!(
            "x,y,-z".parse::<MountingSpec>(),
            Err(MountingError::NotProper("x,y,-z".into()))
        );
        assert!(matches!("x,q,z".parse::<MountingSpec>(), Err(MountingError::Syntax(_))));
        assert_eq!("AUTO".parse::<MountingSpec>().unwrap(), MountingSpec::Auto);
    }

    #[test]
    fn vertical_detection_is_right_handed_for_every_axis_and_sign() {
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut g = [0.05, -0.03, 0.02];
                g[axis] = sign * 0.97;
                let m = detect_vertical(g);
                assert!((det3(&m.matrix) - 1.0).abs() < 1e-12);
                let body = m.to_body(g);
                assert!(body[2] > 0.9, "gravity must map to body +z, got {body:?}");
            }
        }
    }
}
