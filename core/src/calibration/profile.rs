//! A device's calibration profile: `s_m = K · s_t + b`, applied as `s_t = K⁻¹ (s_m − b)`.

use crate::sample::{Sample, Vec3};
use serde::{Deserialize, Serialize};

/// Version of the profile JSON schema; bumped on incompatible changes.
pub const PROFILE_SCHEMA_VERSION: u32 = 1;

/// Scale (possibly with cross-axis terms) and bias of one triaxial sensor, in the sensor's own
/// units (g, °/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearCalibration {
    /// K: measured = K · true + b. Identity when uncalibrated.
    pub k: [[f64; 3]; 3],
    /// b, in the sensor's unit.
    pub b: Vec3,
}

impl Default for LinearCalibration {
    fn default() -> Self {
        Self {
            k: IDENTITY3,
            b: [0.0; 3],
        }
    }
}

/// Magnetometer: hard-iron bias (µT) and an optional soft-iron matrix.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MagnetometerCalibration {
    /// Hard-iron offset, µT.
    pub b_ut: Vec3,
    /// Soft-iron matrix W with `m_true = W⁻¹ (m − b)`... stored as the inverse already applied:
    /// `m_true = soft_iron · (m − b)`. `None` = identity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soft_iron: Option<[[f64; 3]; 3]>,
    /// True when the calibration session judged the magnetometer fit usable (MARG default).
    #[serde(default)]
    pub passed: bool,
}

/// A calibration profile as stored and exchanged (JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationProfile {
    pub schema_version: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub device_id: Option<String>,
    /// When the calibration session was recorded (ISO-8601), where known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibrated_at: Option<String>,
    /// When the profile was computed (ISO-8601 UTC), where known. Added in the calibration
    /// issue; optional, so older profiles still read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub created_at: Option<String>,
    pub accelerometer: LinearCalibration,
    /// Gyroscope K and b, b in °/s.
    pub gyroscope: LinearCalibration,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnetometer: Option<MagnetometerCalibration>,
    /// The quality report of the session that produced the profile
    /// ([`QualityReport`](super::quality::QualityReport) as JSON; kept untyped so that a profile
    /// written by a newer tool with extra report fields still reads — see [`Self::quality_report`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quality: Option<serde_json::Value>,
    /// Version of the tool that wrote the profile.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool_version: Option<String>,
}

pub const IDENTITY3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Why a profile cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    #[error("calibration profile: unsupported schema_version {0} (this build reads {PROFILE_SCHEMA_VERSION})")]
    Schema(u32),
    #[error("calibration profile: {0} scale matrix K is singular or not finite")]
    Singular(&'static str),
    #[error("calibration profile: {0}")]
    Json(#[from] serde_json::Error),
    /// A value no real sensor's calibration has: applied, it would not correct the data but
    /// change what it says (a reflection swaps left and right turns).
    #[error("calibration profile: {field}: {reason}")]
    Implausible { field: String, reason: String },
}

/// Bounds a profile's values must keep to be a calibration of a real MEMS sensor rather than a
/// typo or a corrupt file. Generous: real scale errors are a few percent, cross-axis terms a
/// few percent, zero-g offsets below 0.1 g, zero-rate offsets a few °/s.
pub mod bounds {
    /// Diagonal of a scale matrix K (accelerometer and gyroscope): `measured = K · true`.
    pub const SCALE_DIAGONAL: (f64, f64) = (0.5, 2.0);
    /// Largest |off-diagonal| term of K (cross-axis sensitivity, misalignment).
    pub const SCALE_CROSS_MAX: f64 = 0.3;
    /// Largest |accelerometer bias| per axis, g.
    pub const ACC_BIAS_MAX_G: f64 = 0.5;
    /// Largest |gyroscope bias| per axis, °/s.
    pub const GYRO_BIAS_MAX_DPS: f64 = 50.0;
    /// Largest |magnetometer hard-iron offset| per axis, µT (a battery next to the sensor
    /// gives hundreds; wearable magnetometers measure up to ~±4900 µT).
    pub const MAG_BIAS_MAX_UT: f64 = 2000.0;
    /// Diagonal of a soft-iron matrix (the field's ellipsoid, mapped back to a sphere).
    pub const SOFT_IRON_DIAGONAL: (f64, f64) = (0.2, 5.0);
}

/// The first value of a 3×3 scale matrix outside the bounds, or a reflection.
fn check_scale(name: &str, k: &[[f64; 3]; 3], diagonal: (f64, f64), cross_max: f64) -> Result<(), ProfileError> {
    let bad = |reason: String| {
        Err(ProfileError::Implausible {
            field: format!("{name}.k"),
            reason,
        })
    };
    for (r, row) in k.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                return bad(format!("k[{r}][{c}] = {v} is not a number"));
            }
            if r == c && !(diagonal.0..=diagonal.1).contains(&v) {
                return bad(format!(
                    "k[{r}][{c}] = {v}: a scale outside {}–{} is no sensor's calibration",
                    diagonal.0, diagonal.1
                ));
            }
            if r != c && v.abs() > cross_max {
                return bad(format!("k[{r}][{c}] = {v}: a cross-axis term beyond ±{cross_max}"));
            }
        }
    }
    let det = nalgebra::Matrix3::from_fn(|r, c| k[r][c]).determinant();
    if det <= 0.0 {
        return bad(format!(
            "determinant {det:.3} ≤ 0: the matrix mirrors the axes, which would swap left and right turns"
        ));
    }
    Ok(())
}

/// The first bias component beyond `max`, or not finite.
fn check_bias(field: &str, b: &Vec3, max: f64, unit: &str) -> Result<(), ProfileError> {
    match b.iter().position(|v| !v.is_finite() || v.abs() > max) {
        None => Ok(()),
        Some(i) => Err(ProfileError::Implausible {
            field: format!("{field}[{i}]"),
            reason: format!("{} {unit} is beyond the ±{max} {unit} of any sensor's offset", b[i]),
        }),
    }
}

impl CalibrationProfile {
    /// An identity profile (nothing corrected).
    pub fn identity() -> Self {
        Self {
            schema_version: PROFILE_SCHEMA_VERSION,
            device_id: None,
            calibrated_at: None,
            created_at: None,
            accelerometer: LinearCalibration::default(),
            gyroscope: LinearCalibration::default(),
            magnetometer: None,
            quality: None,
            tool_version: None,
        }
    }

    /// Parses and checks a profile JSON document.
    pub fn from_json(text: &str) -> Result<Self, ProfileError> {
        let p: CalibrationProfile = serde_json::from_str(text)?;
        if p.schema_version != PROFILE_SCHEMA_VERSION {
            return Err(ProfileError::Schema(p.schema_version));
        }
        p.check_plausible()?;
        p.applier()?;
        Ok(p)
    }

    /// Refuses values no real sensor's calibration has ([`bounds`]): a gyroscope K of −I would
    /// swap every left turn for a right one, a scale of 10⁻³ make a thousand turns of sway, a
    /// bias of 100 °/s turn a walk into circles — each analysed without a word before.
    pub fn check_plausible(&self) -> Result<(), ProfileError> {
        use bounds::*;
        // The validity of a profile starts at its calibration time when none is given: a text
        // that is no time ("yesterday") was dropped without a word and the profile dated now.
        if let Some(at) = self.calibrated_at.as_deref()
            && !crate::formats::timefmt::is_readable_instant(at.trim())
        {
            return Err(ProfileError::Implausible {
                field: "calibrated_at".into(),
                reason: format!(
                    "'{}' is not a date or an RFC 3339 instant (e.g. 2024-03-01 or 2024-03-01T10:00:00Z)",
                    crate::formats::shown(at.as_bytes())
                ),
            });
        }
        check_scale("accelerometer", &self.accelerometer.k, SCALE_DIAGONAL, SCALE_CROSS_MAX)?;
        check_bias("accelerometer.b", &self.accelerometer.b, ACC_BIAS_MAX_G, "g")?;
        check_scale("gyroscope", &self.gyroscope.k, SCALE_DIAGONAL, SCALE_CROSS_MAX)?;
        check_bias("gyroscope.b", &self.gyroscope.b, GYRO_BIAS_MAX_DPS, "°/s")?;
        if let Some(m) = &self.magnetometer {
            check_bias("magnetometer.b_ut", &m.b_ut, MAG_BIAS_MAX_UT, "µT")?;
            if let Some(w) = &m.soft_iron {
                // Soft iron may be strongly anisotropic: only the diagonal and handedness.
                check_scale("magnetometer.soft_iron", w, SOFT_IRON_DIAGONAL, f64::INFINITY).map_err(|e| match e {
                    ProfileError::Implausible { reason, .. } => ProfileError::Implausible {
                        field: "magnetometer.soft_iron".into(),
                        reason,
                    },
                    other => other,
                })?;
            }
        }
        Ok(())
    }

    /// The typed quality report, when the profile has one this build understands.
    pub fn quality_report(&self) -> Option<super::quality::QualityReport> {
        self.quality
            .as_ref()
            .and_then(|q| serde_json::from_value(q.clone()).ok())
    }

    /// Whether the session that produced this profile passed its checks (`None` without a
    /// readable quality report, e.g. a hand-written profile).
    pub fn session_passed(&self) -> Option<bool> {
        self.quality
            .as_ref()
            .and_then(|q| q.get("verdict")?.get("passed")?.as_bool())
    }

    /// True when the profile carries a magnetometer calibration that passed its checks.
    pub fn magnetometer_passed(&self) -> bool {
        self.magnetometer.map(|m| m.passed).unwrap_or(false)
    }

    /// Precomputes `K⁻¹` for fast per-sample application.
    pub fn applier(&self) -> Result<ProfileApplier, ProfileError> {
        Ok(ProfileApplier {
            acc_kinv: invert3(&self.accelerometer.k).ok_or(ProfileError::Singular("accelerometer"))?,
            acc_b: self.accelerometer.b,
            gyr_kinv: invert3(&self.gyroscope.k).ok_or(ProfileError::Singular("gyroscope"))?,
            gyr_b: self.gyroscope.b,
            mag_b: self.magnetometer.map(|m| m.b_ut).unwrap_or([0.0; 3]),
            mag_w: self.magnetometer.and_then(|m| m.soft_iron).unwrap_or(IDENTITY3),
        })
    }
}

/// A profile ready to apply: inverses precomputed.
#[derive(Debug, Clone, Copy)]
pub struct ProfileApplier {
    acc_kinv: [[f64; 3]; 3],
    acc_b: Vec3,
    gyr_kinv: [[f64; 3]; 3],
    gyr_b: Vec3,
    mag_b: Vec3,
    mag_w: [[f64; 3]; 3],
}

impl ProfileApplier {
    /// `s_t = K⁻¹ (s_m − b)` for accelerometer and gyroscope; `W (m − b)` for the magnetometer.
    #[inline]
    pub fn apply(&self, s: &Sample) -> Sample {
        Sample {
            t_s: s.t_s,
            acc_g: mat_vec(&self.acc_kinv, sub(s.acc_g, self.acc_b)),
            gyr_dps: mat_vec(&self.gyr_kinv, sub(s.gyr_dps, self.gyr_b)),
            mag_ut: s.mag_ut.map(|m| mat_vec(&self.mag_w, sub(m, self.mag_b))),
        }
    }
}

#[inline]
fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn mat_vec(m: &[[f64; 3]; 3], v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// Inverse of a 3×3 matrix, `None` when singular or not finite.
pub fn invert3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let inv = nalgebra::Matrix3::from_fn(|r, c| m[r][c]).try_inverse()?;
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = inv[(r, c)];
        }
    }
    out.iter().flatten().all(|v| v.is_finite()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apply_inverts_the_sensor_model() {
        let mut p = CalibrationProfile::identity();
        p.accelerometer.k = [[1.02, 0.01, 0.0], [0.0, 0.98, 0.0], [0.0, 0.0, 1.01]];
        p.accelerometer.b = [0.01, -0.02, 0.03];
        p.gyroscope.k = [[1.01, 0.0, 0.0], [0.0, 0.99, 0.0], [0.0, 0.0, 1.005]];
        p.gyroscope.b = [0.5, -0.3, 1.2];
        let truth = Sample {
            t_s: 1.0,
            acc_g: [0.1, 0.2, 0.97],
            gyr_dps: [10.0, -20.0, 30.0],
            mag_ut: None,
        };
        let measured = Sample {
            acc_g: {
                let v = mat_vec(&p.accelerometer.k, truth.acc_g);
                [v[0] + 0.01, v[1] - 0.02, v[2] + 0.03]
            },
            gyr_dps: {
                let v = mat_vec(&p.gyroscope.k, truth.gyr_dps);
                [v[0] + 0.5, v[1] - 0.3, v[2] + 1.2]
            },
            ..truth
        };
        let back = p.applier().unwrap().apply(&measured);
        for i in 0..3 {
            assert!((back.acc_g[i] - truth.acc_g[i]).abs() < 1e-12);
            assert!((back.gyr_dps[i] - truth.gyr_dps[i]).abs() < 1e-12);
        }
    }

    /// Values no sensor's calibration has are refused with the field (each
    /// of these was applied without a word — −I swapped every left turn for a right one).
    #[test]
    fn implausible_profiles_are_refused_with_the_field() {
        type Edit = fn(&mut CalibrationProfile);
        let cases: [(Edit, &str, &str); 10] = [
            (
                |p| p.calibrated_at = Some("yesterday".into()),
                "calibrated_at",
                "not a date",
            ),
            (
                |p| p.gyroscope.k = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
                "gyroscope.k",
                "scale outside",
            ),
            (
                |p| p.gyroscope.k = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
                "gyroscope.k",
                "scale outside",
            ),
            (|p| p.gyroscope.k[0][0] = 1e-3, "gyroscope.k", "k[0][0] = 0.001"),
            (|p| p.accelerometer.k[1][2] = 0.5, "accelerometer.k", "cross-axis"),
            (|p| p.gyroscope.b = [100.0, 0.0, 0.0], "gyroscope.b[0]", "±50 °/s"),
            (|p| p.gyroscope.b = [0.0, 1e308, 0.0], "gyroscope.b[1]", "offset"),
            (|p| p.accelerometer.b = [0.0, 0.0, 10.0], "accelerometer.b[2]", "±0.5 g"),
            (
                |p| {
                    p.magnetometer = Some(MagnetometerCalibration {
                        b_ut: [0.0; 3],
                        soft_iron: Some([[0.0; 3]; 3]),
                        passed: true,
                    })
                },
                "magnetometer.soft_iron",
                "scale outside",
            ),
            (
                |p| {
                    p.magnetometer = Some(MagnetometerCalibration {
                        b_ut: [0.0; 3],
                        soft_iron: Some([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]).map(|mut w| {
                            w[2][2] = 1.0;
                            w[0][1] = 3.0;
                            w[1][0] = 3.0;
                            w
                        }),
                        passed: true,
                    })
                },
                "magnetometer.soft_iron",
                "mirrors the axes",
            ),
        ];
        for (edit, field, reason) in cases {
            let mut p = CalibrationProfile::identity();
            edit(&mut p);
            let text = serde_json::to_string(&p).unwrap();
            match CalibrationProfile::from_json(&text) {
                Err(e @ ProfileError::Implausible { .. }) => {
                    let msg = e.to_string();
                    assert!(msg.contains(field) && msg.contains(reason), "{msg}");
                }
                other => panic!("{field}: expected Implausible, got {other:?}"),
            }
        }
        // Real calibrations (a few percent of scale and cross-axis, small offsets) pass.
        let mut p = CalibrationProfile::identity();
        p.accelerometer.k = [[1.02, 0.01, 0.0], [0.0, 0.98, 0.0], [0.0, 0.0, 1.01]];
        p.gyroscope.b = [0.5, -0.3, 1.2];
        p.magnetometer = Some(MagnetometerCalibration {
            b_ut: [-150.0, 40.0, 12.0],
            soft_iron: Some([[1.1, 0.05, 0.0], [0.05, 0.9, 0.0], [0.0, 0.0, 1.0]]),
            passed: true,
        });
        assert!(CalibrationProfile::from_json(&serde_json::to_string(&p).unwrap()).is_ok());
    }

    #[test]
    fn json_round_trip_and_schema_check() {
        let p = CalibrationProfile::identity();
        let text = serde_json::to_string(&p).unwrap();
        assert_eq!(CalibrationProfile::from_json(&text).unwrap(), p);
        let bad = text.replace("\"schema_version\":1", "\"schema_version\":99");
        assert!(matches!(
            CalibrationProfile::from_json(&bad),
            Err(ProfileError::Schema(99))
        ));
    }

    #[test]
    fn singular_scale_is_refused() {
        let mut p = CalibrationProfile::identity();
        p.gyroscope.k = [[0.0; 3]; 3];
        assert!(matches!(p.applier(), Err(ProfileError::Singular("gyroscope"))));
    }
}
