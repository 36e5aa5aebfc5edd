//! The rotation blocks of a session → the gyroscope scale fit and its findings (ALGORITHM.md
//! §2, step 2; the fit itself is [`super::gyro`]).

use super::blocks::{Axis, BiasTimeline, Block, BlockKind, Edge, integrate_rate};
use super::detect::stops;
use super::gyro::{BlockCut, CutAlternative, GyroScaleFit, RotationObservation, TurnProblem, fit_gyro_scale};
use super::quality::{Reason, ReasonCode, Sensor};
use super::session::CalibrationOptions;
use crate::sample::Sample;

/// Integrates every rotation block, fits the scale, and reports per block.
pub(super) fn fit_turns(
    samples: &[Sample],
    blocks: &[Block],
    timeline: &BiasTimeline,
    has_gyro: bool,
    opts: &CalibrationOptions,
    reasons: &mut Vec<Reason>,
) -> GyroScaleFit {
    let mut obs = Vec::new();
    for (i, b) in blocks.iter().enumerate().filter(|(_, b)| b.kind == BlockKind::Rotation) {
        let (Some(axis), Some(direction)) = (b.axis, b.direction) else {
            continue;
        };
        let (integral, abs) = integrate_rate(samples, b.first, b.last, timeline);
        let dominant = Axis::from_index((0..3).max_by(|&x, &y| abs[x].total_cmp(&abs[y])).unwrap_or(2));
        if dominant != axis && has_gyro {
            reasons.push(
                Reason::fatal(
                    ReasonCode::BlockMismatch,
                    Sensor::Gyroscope,
                    Some(i),
                    format!(
                        "rotation block {i} ({:.1}–{:.1} s) is declared about {axis}, but it turned mostly about {dominant}",
                        b.start_s, b.end_s
                    ),
                )
                .about(axis),
            );
            continue;
        }
        obs.push(RotationObservation {
            block: i,
            axis,
            direction,
            expected_turns: b.turns.unwrap_or(opts.expected_turns),
            integral_deg: integral,
            duration_s: b.duration_s(),
            doubt: doubt(b),
            alternatives: alternatives(samples, b, timeline, &integral, opts),
        });
    }
    let fit = fit_gyro_scale(&obs, &opts.gyro);
    if !has_gyro {
        return fit;
    }
    for (c, o) in fit.checks.iter().zip(&obs) {
        let b = &blocks[c.block];
        let what = format!(
            "rotation block {} ({}{} at {:.1}–{:.1} s)",
            c.block,
            if c.direction.sign() > 0.0 { '+' } else { '-' },
            c.axis,
            b.start_s,
            b.end_s
        );
        let expected_turns = (c.expected_deg.abs() / 360.0).round();
        let fatal = |code, message| Reason::fatal(code, Sensor::Gyroscope, Some(c.block), message).about(c.axis);
        match c.problem {
            Some(TurnProblem::TurnCount) => reasons.push(fatal(
                ReasonCode::TurnCount,
                format!(
                    "{what}: measured {:.2} turns where {expected_turns} were expected — the count was lost; block not used",
                    c.measured_turns
                ),
            )),
            Some(TurnProblem::WrongDirection) => reasons.push(fatal(
                ReasonCode::WrongDirection,
                format!("{what}: turned {:.0}°, against its declared direction; block not used", c.measured_deg),
            )),
            Some(TurnProblem::TurnResidual) => reasons.push(fatal(
                ReasonCode::TurnResidual,
                format!(
                    "{what}: {:.1}° after calibration, {:+.1}° from {expected_turns} whole turns (tolerance ±{}°) — not level, or not aligned with the edge at start and end{}",
                    c.calibrated_deg,
                    c.error_deg,
                    opts.gyro.turn_tolerance_deg,
                    o.doubt.as_ref().map(|d| format!("; {d}, so it may take in handling")).unwrap_or_default()
                ),
            )),
            Some(TurnProblem::Doubtful) => {
                let others: Vec<String> = fit
                    .checks
                    .iter()
                    .filter(|x| x.axis == c.axis && x.used)
                    .map(|x| x.block.to_string())
                    .collect();
                reasons.push(
                    Reason::note(
                        ReasonCode::DoubtfulBlock,
                        Sensor::Gyroscope,
                        Some(c.block),
                        format!(
                            "{what}: measured {:.1}°, {:+.1}° off the turns of the other {} block{} {} (tolerance ±{}°), and {} — it probably takes in handling; left out, the {} scale is from block{} {} alone",
                            c.measured_deg,
                            c.disagreement_deg.unwrap_or(0.0),
                            c.axis,
                            if others.len() > 1 { "s" } else { "" },
                            others.join(", "),
                            opts.gyro.edge_tolerance_deg,
                            o.doubt.as_deref().unwrap_or("an edge is next to handling"),
                            c.axis,
                            if others.len() > 1 { "s" } else { "" },
                            others.join(", ")
                        ),
                    )
                    .about(c.axis),
                );
            }
            None => {}
        }
        if let Some(cut) = c.cut {
            reasons.push(
                Reason::note(
                    ReasonCode::BlockCut,
                    Sensor::Gyroscope,
                    Some(c.block),
                    format!(
                        "{what}: cut at the stop at {:.1}–{:.1} s, now {:.1}–{:.1} s — the {:.1}° beyond it were handling ({}); with them the block was {:+.1}° off the other {} blocks' turns, without them {:+.1}°",
                        cut.stop_start_s,
                        cut.stop_end_s,
                        cut.start_s,
                        cut.end_s,
                        cut.removed_deg.abs(),
                        o.doubt.as_deref().unwrap_or("an edge next to handling"),
                        c.disagreement_deg.unwrap_or(0.0),
                        c.axis,
                        c.error_deg
                    ),
                )
                .about(c.axis),
            );
        }
        if c.axis_angle_deg > opts.gyro.max_axis_angle_deg && c.problem.is_none() {
            reasons.push(
                Reason::note(
                    ReasonCode::RotationAxisTilt,
                    Sensor::Gyroscope,
                    Some(c.block),
                    format!(
                        "{what}: the rotation axis is {:.1}° off the sensor's {} axis (sensor askew on the cube?); the scale estimate allows for it",
                        c.axis_angle_deg, c.axis
                    ),
                )
                .about(c.axis),
            );
        }
    }
    for (axis, dir) in &fit.missing {
        reasons.push(
            Reason::fatal(
                ReasonCode::MissingRotation,
                Sensor::Gyroscope,
                None,
                format!(
                    "no usable rotation block about {axis} in the {} direction: the {axis} axis' scale cannot be fitted over both directions",
                    dir.name()
                ),
            )
            .about(*axis),
        );
    }
    fit
}

/// The block cut at each stop inside it, on the side(s) next to handling: the start moved to
/// a stop's middle when the start is next to handling, the end when the end is.
fn alternatives(
    samples: &[Sample],
    b: &Block,
    timeline: &BiasTimeline,
    full: &crate::sample::Vec3,
    opts: &CalibrationOptions,
) -> Vec<CutAlternative> {
    let start = b.start_edge == Some(Edge::Handling);
    let end = b.end_edge == Some(Edge::Handling);
    if !(start || end) {
        return Vec::new();
    }
    let found = stops(samples, b.first, b.last, timeline, &opts.detection);
    let mid = |(a, z): (usize, usize)| (a + z) / 2;
    let starts: Vec<Option<(usize, usize)>> = std::iter::once(None)
        .chain(found.iter().copied().filter(|_| start).map(Some))
        .collect();
    let ends: Vec<Option<(usize, usize)>> = std::iter::once(None)
        .chain(found.iter().copied().filter(|_| end).map(Some))
        .collect();
    let length = crate::sample::norm(*full);
    let mut out = Vec::new();
    for s in &starts {
        for e in &ends {
            let (first, last) = (s.map_or(b.first, mid), e.map_or(b.last, mid));
            if (s.is_none() && e.is_none()) || last <= first + 1 {
                continue;
            }
            // The stop the cut is at (the end's when both).
            let Some(stop) = e.or(*s) else { continue };
            let (integral, _) = integrate_rate(samples, first, last, timeline);
            out.push(CutAlternative {
                integral_deg: integral,
                cut: BlockCut {
                    start_s: samples[first].t_s,
                    end_s: samples[last].t_s,
                    stop_start_s: samples[stop.0].t_s,
                    stop_end_s: samples[stop.1].t_s,
                    removed_deg: length - crate::sample::norm(integral),
                    first,
                    last,
                },
            });
        }
    }
    out
}

/// Why a detected block's edges are uncertain: an edge where the cube left (or reached) its
/// face with no rest between.
fn doubt(b: &Block) -> Option<String> {
    let start = b.start_edge == Some(Edge::Handling);
    let end = b.end_edge == Some(Edge::Handling);
    match (start, end) {
        (false, false) => None,
        (true, false) => Some(format!(
            "its start ({:.1} s) is not at a rest: the cube was handled right before it",
            b.start_s
        )),
        (false, true) => Some(format!(
            "its end ({:.1} s) is not at a rest: the cube was handled right after it",
            b.end_s
        )),
        (true, true) => Some(format!(
            "neither its start ({:.1} s) nor its end ({:.1} s) is at a rest: the cube was handled right before and after it",
            b.start_s, b.end_s
        )),
    }
}
