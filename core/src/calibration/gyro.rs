//! Gyroscope bias and scale (ALGORITHM.md §2, steps 1–2).
//!
//! **Bias**: the mean rate over the static blocks (every block weighted by its samples).
//!
//! **Scale**: each rotation block is integrated by the trapezoid rule (bias removed, taken from
//! the rests right before and after the block) and compared with the operator's ±N·360°. The
//! angle used is the *length* of the integrated rate vector, signed by its component on the
//! block's axis, rather than that component alone: turning on a table is a rotation about one
//! body-fixed axis, so the integral's length is the true angle whatever that axis' direction in
//! the sensor frame. A table that is not level, or a sensor glued onto the cube a degree or two
//! askew, therefore does not bias the scale (the component alone would lose 1 − cos α). Per axis,
//! K_ii is the least-squares slope through the origin over all blocks of that axis, both
//! directions: `K = Σ A_j E_j / Σ E_j²`. Using both directions cancels a residual bias to first
//! order, as the paper intends.
//!
//! A block is flagged when the measured turns are off the expected count by more than a
//! plausible scale error (the operator lost count: such a block is left out of the fit), when
//! its calibrated angle is more than a tolerance from the expected whole turns (not level, or not
//! aligned with the edge at start and end), or when it turned the wrong way.

use super::blocks::{Axis, RotationDirection, StaticStats};
use super::linalg::{add, angle_deg, dot, scale};
use crate::sample::{Vec3, norm};
use serde::{Deserialize, Serialize};

/// The zero-rate offset from static blocks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GyroBiasFit {
    /// Mean rate at rest, °/s.
    pub bias_dps: Vec3,
    /// Static blocks averaged.
    pub blocks_used: usize,
    /// Largest distance of one block's mean from the overall mean, °/s: how stable the bias was
    /// during the session.
    pub spread_dps: f64,
}

/// Sample-weighted mean of the static blocks' mean rates; `None` without static blocks.
pub fn fit_gyro_bias(stats: &[StaticStats]) -> Option<GyroBiasFit> {
    let n: usize = stats.iter().map(|s| s.n).sum();
    if n == 0 {
        return None;
    }
    let sum = stats
        .iter()
        .fold([0.0; 3], |acc, s| add(acc, scale(s.mean_gyr_dps, s.n as f64)));
    let bias_dps = scale(sum, 1.0 / n as f64);
    let spread_dps = stats
        .iter()
        .map(|s| norm(super::linalg::sub(s.mean_gyr_dps, bias_dps)))
        .fold(0.0, f64::max);
    Some(GyroBiasFit {
        bias_dps,
        blocks_used: stats.len(),
        spread_dps,
    })
}

/// Thresholds of the turn checks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GyroScaleParams {
    /// Largest plausible gyroscope scale error, fraction. A block whose raw integral is further
    /// than this from the expected turns is a counting error, not a scale error. Default 0.04
    /// (MEMS gyroscopes are specified to ±1–3 %; 10 turns ± 4 % stays clear of 9 or 11).
    pub max_scale_error: f64,
    /// Largest difference between a block's calibrated angle and the expected whole turns,
    /// degrees. Default 10° (0.28 % of 3600°; the paper's manual method has 0.12 % SD).
    pub turn_tolerance_deg: f64,
    /// Largest angle between a block's rotation axis and its sensor axis before it is flagged
    /// (informational: the scale estimate does not depend on it), degrees. Default 10°.
    pub max_axis_angle_deg: f64,
}

impl Default for GyroScaleParams {
    fn default() -> Self {
        Self {
            max_scale_error: 0.04,
            turn_tolerance_deg: 10.0,
            max_axis_angle_deg: 10.0,
        }
    }
}

/// One rotation block's integral, ready for the scale fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationObservation {
    /// Index of the block in the session's block list.
    pub block: usize,
    pub axis: Axis,
    pub direction: RotationDirection,
    /// Whole turns the operator made (10 in the protocol).
    pub expected_turns: u32,
    /// Trapezoid integral of the bias-corrected rate vector, degrees.
    pub integral_deg: Vec3,
    pub duration_s: f64,
}

/// What went wrong with one rotation block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TurnProblem {
    /// The raw integral is not the expected number of turns (lost count); not used in the fit.
    TurnCount,
    /// Calibrated angle more than the tolerance from the expected whole turns.
    TurnResidual,
    /// Turned against the declared direction; not used in the fit.
    WrongDirection,
}

/// Per-block result of the scale fit (part of the quality report).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TurnCheck {
    pub block: usize,
    pub axis: Axis,
    pub direction: RotationDirection,
    pub duration_s: f64,
    /// ±N·360°, degrees.
    pub expected_deg: f64,
    /// Signed length of the integrated rate vector before scale correction, degrees.
    pub measured_deg: f64,
    /// |measured| / 360: turns as the uncalibrated gyroscope saw them.
    pub measured_turns: f64,
    /// measured / K, degrees.
    pub calibrated_deg: f64,
    /// calibrated − expected, degrees.
    pub error_deg: f64,
    /// Angle between the integrated rate vector and the sensor axis, degrees.
    pub axis_angle_deg: f64,
    /// True when the block entered the scale fit.
    pub used: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub problem: Option<TurnProblem>,
}

/// The result of [`fit_gyro_scale`].
#[derive(Debug, Clone, PartialEq)]
pub struct GyroScaleFit {
    /// K_ii per axis; 1 where no block was usable.
    pub k_diag: Vec3,
    pub checks: Vec<TurnCheck>,
    /// Axis–direction pairs without a usable block.
    pub missing: Vec<(Axis, RotationDirection)>,
}

/// Least-squares per-axis scale from rotation blocks, with per-block checks.
pub fn fit_gyro_scale(obs: &[RotationObservation], p: &GyroScaleParams) -> GyroScaleFit {
    let mut checks: Vec<TurnCheck> = obs
        .iter()
        .map(|o| {
            let i = o.axis.index();
            let along = o.integral_deg[i];
            let measured_deg = along.signum() * norm(o.integral_deg);
            let expected_deg = o.direction.sign() * o.expected_turns as f64 * 360.0;
            let axis_angle_deg = angle_deg(o.integral_deg, scale(o.axis.unit(), o.direction.sign()));
            let ratio = measured_deg / expected_deg;
            let problem = if dot(o.integral_deg, o.axis.unit()) * o.direction.sign() <= 0.0 {
                Some(TurnProblem::WrongDirection)
            } else if (ratio - 1.0).abs() > p.max_scale_error {
                Some(TurnProblem::TurnCount)
            } else {
                None
            };
            TurnCheck {
                block: o.block,
                axis: o.axis,
                direction: o.direction,
                duration_s: o.duration_s,
                expected_deg,
                measured_deg,
                measured_turns: measured_deg.abs() / 360.0,
                calibrated_deg: measured_deg,
                error_deg: 0.0,
                axis_angle_deg,
                used: problem.is_none(),
                problem,
            }
        })
        .collect();
    let mut k_diag = [1.0; 3];
    let mut missing = Vec::new();
    for axis in Axis::ALL {
        let used: Vec<&TurnCheck> = checks.iter().filter(|c| c.axis == axis && c.used).collect();
        let (num, den) = used.iter().fold((0.0, 0.0), |(n, d), c| {
            (n + c.measured_deg * c.expected_deg, d + c.expected_deg * c.expected_deg)
        });
        if den > 0.0 {
            k_diag[axis.index()] = num / den;
        }
        for dir in [RotationDirection::Positive, RotationDirection::Negative] {
            if !used.iter().any(|c| c.direction == dir) {
                missing.push((axis, dir));
            }
        }
    }
    for c in &mut checks {
        c.calibrated_deg = c.measured_deg / k_diag[c.axis.index()];
        c.error_deg = c.calibrated_deg - c.expected_deg;
        if c.problem.is_none() && c.error_deg.abs() > p.turn_tolerance_deg {
            c.problem = Some(TurnProblem::TurnResidual);
        }
    }
    GyroScaleFit {
        k_diag,
        checks,
        missing,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(block: usize, axis: Axis, dir: RotationDirection, k: f64, turns: f64, tilt: Vec3) -> RotationObservation {
        let mut v = tilt;
        v[axis.index()] += dir.sign();
        let n = norm(v);
        RotationObservation {
            block,
            axis,
            direction: dir,
            expected_turns: 10,
            integral_deg: scale(v, k * turns * 360.0 / n),
            duration_s: 30.0,
        }
    }

    #[test]
    fn scale_from_both_directions_ignores_axis_tilt() {
        use RotationDirection::*;
        let tilt = [0.03, -0.02, 0.0];
        let o = vec![
            obs(0, Axis::Z, Positive, 1.009, 10.0, tilt),
            obs(1, Axis::Z, Negative, 1.009, 10.0, tilt),
        ];
        let fit = fit_gyro_scale(&o, &GyroScaleParams::default());
        assert!((fit.k_diag[2] - 1.009).abs() < 1e-12, "{:?}", fit.k_diag);
        assert_eq!(fit.k_diag[0], 1.0);
        assert!(
            fit.checks
                .iter()
                .all(|c| c.problem.is_none() && c.error_deg.abs() < 1e-9)
        );
        assert_eq!(fit.missing.len(), 4);
    }

    #[test]
    fn nine_turns_is_a_count_error_and_left_out() {
        use RotationDirection::*;
        let o = vec![
            obs(0, Axis::X, Positive, 1.005, 9.0, [0.0; 3]),
            obs(1, Axis::X, Negative, 1.005, 10.0, [0.0; 3]),
        ];
        let fit = fit_gyro_scale(&o, &GyroScaleParams::default());
        assert_eq!(fit.checks[0].problem, Some(TurnProblem::TurnCount));
        assert!(!fit.checks[0].used);
        assert!((fit.k_diag[0] - 1.005).abs() < 1e-12);
        assert!(fit.missing.contains(&(Axis::X, Positive)));
    }

    #[test]
    fn small_extra_angle_is_a_residual_problem() {
        use RotationDirection::*;
        let o = vec![
            obs(0, Axis::Y, Positive, 1.0, 10.0 + 25.0 / 360.0, [0.0; 3]),
            obs(1, Axis::Y, Negative, 1.0, 10.0, [0.0; 3]),
        ];
        let fit = fit_gyro_scale(&o, &GyroScaleParams::default());
        assert_eq!(fit.checks[0].problem, Some(TurnProblem::TurnResidual));
        assert_eq!(fit.checks[1].problem, Some(TurnProblem::TurnResidual));
    }
}
