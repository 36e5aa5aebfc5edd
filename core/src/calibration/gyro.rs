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
//!
//! **Doubtful blocks.** Both directions about one axis must give the same K (up to the
//! operator's alignment error, a degree or two in 3600°). A block whose edge is not at a rest
//! (the cube was lifted or tilted right before or after it: detection tells the turns from the
//! handling by the accelerometer only) and that disagrees with the axis' clean blocks by more
//! than [`GyroScaleParams::edge_tolerance_deg`] is left out ([`TurnProblem::Doubtful`]): the
//! axis' scale then comes from the clean blocks, with a warning, rather than from a mix that
//! fails both blocks (issue 25: a −z block that took in 59° of handling made +z and −z both
//! −29° off, and a good session was refused). A block at rests on both sides is never left out
//! this way: when clean blocks disagree, the turns really were not whole, and the session fails.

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

/// Thresholds of the turn checks. Fields missing from a stored report take their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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
    /// Largest difference between a block with an edge next to handling and the clean blocks
    /// of its axis before it is left out as doubtful, degrees. Default 4°: two clean blocks
    /// differ by the operator's alignment errors (SD ~0.5–1° each) and a residual bias
    /// (< 0.5°); leaving a good block out costs little (one direction's scale, ~0.01 % from
    /// the residual bias), keeping a bad one costs its extra angle / 7200° in K.
    pub edge_tolerance_deg: f64,
}

impl Default for GyroScaleParams {
    fn default() -> Self {
        Self {
            max_scale_error: 0.04,
            turn_tolerance_deg: 10.0,
            max_axis_angle_deg: 10.0,
            edge_tolerance_deg: 4.0,
        }
    }
}

/// One rotation block's integral, ready for the scale fit.
#[derive(Debug, Clone, PartialEq)]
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
    /// Why the block's edges are uncertain (an edge next to handling), `None` when it lies
    /// between rests.
    pub doubt: Option<String>,
    /// The block cut at its stops next to a handling edge (see [`super::detect::stops`]): what
    /// a doubtful block may really have been.
    pub alternatives: Vec<CutAlternative>,
}

/// A rotation block cut at a stop: its integral without the part beyond the stop.
#[derive(Debug, Clone, PartialEq)]
pub struct CutAlternative {
    /// Trapezoid integral of the bias-corrected rate over the cut block, degrees.
    pub integral_deg: Vec3,
    pub cut: BlockCut,
}

/// Where a block was cut, and what was left out.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BlockCut {
    /// The block's extent after the cut, s.
    pub start_s: f64,
    pub end_s: f64,
    /// The stop the block was cut at, s.
    pub stop_start_s: f64,
    pub stop_end_s: f64,
    /// How much less the cut block turned, degrees (the handling left out).
    pub removed_deg: f64,
    /// The cut block's first and last sample.
    #[serde(skip)]
    pub first: usize,
    #[serde(skip)]
    pub last: usize,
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
    /// An edge next to handling, and the block disagrees with the axis' clean blocks; not used
    /// in the fit (the clean blocks give the scale).
    Doubtful,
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
    /// Doubtful blocks: how far the block is from the clean blocks' turns, degrees (measured
    /// / K_clean − expected).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disagreement_deg: Option<f64>,
    /// A doubtful block cut at a stop, which made it agree with the clean blocks: the
    /// measurement above is the cut block's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cut: Option<BlockCut>,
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

/// The integral's length, signed by its component on `axis` (see the module doc).
fn signed_length(integral_deg: Vec3, axis: Axis) -> f64 {
    integral_deg[axis.index()].signum() * norm(integral_deg)
}

/// Least-squares slope through the origin, measured against expected; `None` without blocks.
fn slope(used: &[&TurnCheck]) -> Option<f64> {
    let (num, den) = used.iter().fold((0.0, 0.0), |(n, d), c| {
        (n + c.measured_deg * c.expected_deg, d + c.expected_deg * c.expected_deg)
    });
    (den > 0.0).then(|| num / den)
}

/// Leaves out the doubtful blocks of `axis` that disagree with its clean blocks, when the clean
/// blocks agree among themselves (see the module doc).
fn leave_out_doubtful(obs: &[RotationObservation], checks: &mut [TurnCheck], axis: Axis, p: &GyroScaleParams) {
    let on_axis: Vec<usize> = (0..checks.len())
        .filter(|&j| checks[j].axis == axis && checks[j].used)
        .collect();
    let (doubtful, clean): (Vec<usize>, Vec<usize>) = on_axis.into_iter().partition(|&j| obs[j].doubt.is_some());
    if doubtful.is_empty() || clean.is_empty() {
        return;
    }
    let clean_refs: Vec<&TurnCheck> = clean.iter().map(|&j| &checks[j]).collect();
    let Some(k) = slope(&clean_refs) else { return };
    let off = |c: &TurnCheck| c.measured_deg / k - c.expected_deg;
    if clean_refs.iter().any(|c| off(c).abs() > p.turn_tolerance_deg) {
        return;
    }
    for j in doubtful {
        let d = off(&checks[j]);
        if d.abs() <= p.edge_tolerance_deg {
            continue;
        }
        checks[j].disagreement_deg = Some(d);
        // Cut at a stop, when that makes it agree (the least turning left out).
        let o = &obs[j];
        let best = o
            .alternatives
            .iter()
            .map(|alt| (alt, signed_length(alt.integral_deg, o.axis)))
            .filter(|(_, m)| (m / k - checks[j].expected_deg).abs() <= p.edge_tolerance_deg)
            .min_by(|a, b| a.0.cut.removed_deg.abs().total_cmp(&b.0.cut.removed_deg.abs()));
        match best {
            Some((alt, measured_deg)) => {
                let c = &mut checks[j];
                c.measured_deg = measured_deg;
                c.measured_turns = measured_deg.abs() / 360.0;
                c.axis_angle_deg = angle_deg(alt.integral_deg, scale(o.axis.unit(), o.direction.sign()));
                c.cut = Some(alt.cut);
            }
            None => {
                checks[j].used = false;
                checks[j].problem = Some(TurnProblem::Doubtful);
            }
        }
    }
}

/// Least-squares per-axis scale from rotation blocks, with per-block checks.
pub fn fit_gyro_scale(obs: &[RotationObservation], p: &GyroScaleParams) -> GyroScaleFit {
    let mut checks: Vec<TurnCheck> = obs
        .iter()
        .map(|o| {
            let measured_deg = signed_length(o.integral_deg, o.axis);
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
                disagreement_deg: None,
                cut: None,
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
        leave_out_doubtful(obs, &mut checks, axis, p);
        let used: Vec<&TurnCheck> = checks.iter().filter(|c| c.axis == axis && c.used).collect();
        if let Some(k) = slope(&used) {
            k_diag[axis.index()] = k;
        }
        for dir in [RotationDirection::Positive, RotationDirection::Negative] {
            let doubtful = checks
                .iter()
                .any(|c| c.axis == axis && c.direction == dir && c.problem == Some(TurnProblem::Doubtful));
            if !doubtful && !used.iter().any(|c| c.direction == dir) {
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
            doubt: None,
            alternatives: Vec::new(),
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
    fn a_doubtful_block_that_disagrees_is_left_out_and_the_clean_one_gives_the_scale() {
        use RotationDirection::*;
        let mut doubtful = obs(1, Axis::Z, Negative, 1.0097, 10.0 + 59.0 / 360.0, [0.0; 3]);
        doubtful.doubt = Some("its end is next to handling".into());
        let o = vec![obs(0, Axis::Z, Positive, 1.0097, 10.0, [0.0; 3]), doubtful.clone()];
        let fit = fit_gyro_scale(&o, &GyroScaleParams::default());
        assert!((fit.k_diag[2] - 1.0097).abs() < 1e-9, "{:?}", fit.k_diag);
        assert_eq!(fit.checks[1].problem, Some(TurnProblem::Doubtful));
        assert!(!fit.checks[1].used && fit.checks[0].used);
        assert!(
            (fit.checks[1].disagreement_deg.unwrap() + 59.0).abs() < 0.5,
            "{:?}",
            fit.checks[1]
        );
        assert!(!fit.missing.contains(&(Axis::Z, Negative)), "{:?}", fit.missing);
        // Without the doubt both blocks stay, and both fail.
        let o = vec![
            o[0].clone(),
            RotationObservation {
                doubt: None,
                ..doubtful
            },
        ];
        let fit = fit_gyro_scale(&o, &GyroScaleParams::default());
        assert!(
            fit.checks.iter().all(|c| c.problem == Some(TurnProblem::TurnResidual)),
            "{:?}",
            fit.checks
        );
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
