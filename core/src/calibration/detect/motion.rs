//! The motion between two rests: where the cube turned on one of its faces (a rotation block,
//! or a piece of one), and what else it did (moving to the next face, tumbling in the hand).
//!
//! While the cube turns on the table, the accelerometer's reading *along the face's axis*
//! stays what it was at rest on that face: the table holds the cube up, and the centripetal and
//! tangential acceleration of turning are horizontal. Lifting the cube (the hand's vertical
//! acceleration) or tilting it changes that reading. So a rotation block's edges are where the
//! cube came to rest or left its face — whatever the handling next to it looks like, and however
//! short the stop before it was — rather than the next static block's edges, which took in the
//! handling between (issue 25: a lift right after the −z block added 59° to its ten turns).

use super::statics::Prefix;
use crate::calibration::blocks::{
    Axis, BiasTimeline, Block, BlockKind, DetectionParams, Edge, Face, RotationDirection, integrate_rate,
};
use crate::calibration::linalg::{add, angle_deg, dot, scale, sub};
use crate::sample::{Sample, norm};

/// What the motion segmentation needs to know about the session.
pub(super) struct Ctx<'a> {
    pub samples: &'a [Sample],
    pub prefix: &'a Prefix,
    pub bias: &'a BiasTimeline,
    pub p: &'a DetectionParams,
    /// Half-width of the accelerometer window of the face test, samples.
    pub half_face: usize,
    /// Per face ([`Face::ALL`] order): the reading along its axis (signed, ≈ +1 g) at rest on
    /// it, g; `None` when the session never rests on that face.
    pub refs: [Option<f64>; 6],
}

/// Index of a face in [`Face::ALL`].
pub(super) fn face_index(f: Face) -> usize {
    f.axis.index() * 2 + usize::from(!f.positive)
}

impl Ctx<'_> {
    /// The face the cube lies on at sample `k`, if it lies on one (see the module doc).
    fn face_at(&self, k: usize) -> Option<Face> {
        let n = self.prefix.len();
        let (a, b) = (k.saturating_sub(self.half_face), (k + self.half_face).min(n - 1));
        let (mean, _) = self.prefix.acc(a, b);
        let f = Face::nearest(mean);
        let along = f.sign() * mean[f.axis.index()];
        let on = match self.refs[face_index(f)] {
            Some(r) => (along - r).abs() <= self.p.on_face_tol_g,
            // Never at rest on this face: no reference, only a loose test.
            None => angle_deg(mean, f.reference_g()) <= 20.0 && (norm(mean) - 1.0).abs() < 0.1,
        };
        on.then_some(f)
    }

    /// A block of `kind` over `first..=last`.
    fn block(&self, kind: BlockKind, first: usize, last: usize) -> Block {
        Block::detected(kind, self.samples, first, last)
    }

    /// The rotation block over `first..=last` on face `up`, when the turning there is about
    /// the face's axis and at least `min_deg`.
    fn rotation_on(&self, first: usize, last: usize, up: Face, min_deg: f64) -> Option<Block> {
        let (total, abs) = integrate_rate(self.samples, first, last, self.bias);
        let i = up.axis.index();
        let abs_sum: f64 = abs.iter().sum();
        let axis_angle = angle_deg(total, scale(up.axis.unit(), total[i].signum()));
        let turning = total[i].abs() >= min_deg
            && abs_sum > 0.0
            && abs[i] / abs_sum >= self.p.rotation_min_concentration
            && axis_angle <= self.p.rotation_max_axis_angle_deg;
        turning.then(|| Block {
            up: Some(up),
            axis: Some(up.axis),
            direction: Some(RotationDirection::from_sign(total[i])),
            ..self.block(BlockKind::Rotation, first, last)
        })
    }
}

/// Splits the motion `first..=last` (bounded by static blocks, or the recording's ends) into
/// rotation blocks on a face and the rest (transition, free rotation). `after_rest` /
/// `before_rest`: a static block bounds it at its start / end.
pub(super) fn segment_motion(
    ctx: &Ctx,
    first: usize,
    last: usize,
    after_rest: bool,
    before_rest: bool,
    out: &mut Vec<Block>,
) {
    let outer = |at_rest: bool| if at_rest { Edge::Rest } else { Edge::Recording };
    // Runs of samples on one face, and the turning pieces among them.
    let mut pieces: Vec<Block> = Vec::new();
    let mut k = first;
    while k <= last {
        let Some(f) = ctx.face_at(k) else {
            k += 1;
            continue;
        };
        let a = k;
        while k < last && ctx.face_at(k + 1) == Some(f) {
            k += 1;
        }
        let run_end = k;
        k += 1;
        for (a, b) in level_parts(ctx, a, run_end, f) {
            if b > a + 1
                && let Some(mut piece) = ctx.rotation_on(a, b, f, ctx.p.rotation_piece_min_deg)
            {
                piece.start_edge = Some(if a == first { outer(after_rest) } else { Edge::Handling });
                piece.end_edge = Some(if b == last { outer(before_rest) } else { Edge::Handling });
                trim_still_ends(ctx, &mut piece);
                pieces.push(piece);
            }
        }
    }
    if pieces.is_empty() {
        // Nothing turned on a face: the whole motion as one (as before face runs existed;
        // keeps rotation blocks made off the table, e.g. about an axis held in the hand).
        let start = out.len();
        classify_motion(ctx, first, last, out);
        for b in out[start..].iter_mut().filter(|b| b.kind == BlockKind::Rotation) {
            b.start_edge = Some(if b.first == first {
                outer(after_rest)
            } else {
                Edge::Reversal
            });
            b.end_edge = Some(if b.last == last {
                outer(before_rest)
            } else {
                Edge::Reversal
            });
        }
        return;
    }
    let mut cursor = first;
    for piece in pieces {
        if piece.first > cursor {
            out.push(classify_one(ctx, cursor, piece.first));
        }
        cursor = piece.last;
        split_at_reversals(ctx, piece, out);
    }
    if cursor < last {
        out.push(classify_one(ctx, cursor, last));
    }
}

/// Largest rotation away from a run's turning axis within [`TILT_WINDOW_S`] before the cube
/// counts as tilted off its face, degrees. Turning on the table turns it about one body axis
/// only; a re-grip rocks it by a few degrees and back. Lifting it tilts it by 10° or more.
const TILT_MAX_DEG: f64 = 8.0;
/// The window of [`TILT_MAX_DEG`], s.
const TILT_WINDOW_S: f64 = 1.0;

/// The parts of a run on one face where the cube did not tilt (by the gyroscope): the
/// accelerometer test misses a tilt when the hand's acceleration happens to make up for it, the
/// gyroscope does not. The run's turning axis is the mean direction of its rate, each sample
/// counted in the sense of the face's axis (so turns both ways add up).
fn level_parts(ctx: &Ctx, a: usize, b: usize, face: Face) -> Vec<(usize, usize)> {
    if b <= a + 2 {
        return vec![(a, b)];
    }
    let e = face.axis.unit();
    let mut sum = [0.0; 3];
    for k in a..=b {
        let w = sub(ctx.samples[k].gyr_dps, ctx.bias.at(ctx.samples[k].t_s));
        let s = if dot(w, e) >= 0.0 { 1.0 } else { -1.0 };
        sum = add(sum, scale(w, s));
    }
    let len = norm(sum);
    if len == 0.0 {
        return vec![(a, b)];
    }
    let n = scale(sum, 1.0 / len);
    // Prefix sums of the rotation perpendicular to n, degrees.
    let mut cum = vec![[0.0; 3]; b - a + 1];
    let perp = |k: usize| {
        let w = sub(ctx.samples[k].gyr_dps, ctx.bias.at(ctx.samples[k].t_s));
        let along = dot(w, n);
        sub(w, scale(n, along))
    };
    let mut prev = perp(a);
    for k in a + 1..=b {
        let cur = perp(k);
        let dt = ctx.samples[k].t_s - ctx.samples[k - 1].t_s;
        let step = scale(add(prev, cur), 0.5 * dt);
        cum[k - a] = add(cum[k - a - 1], step);
        prev = cur;
    }
    let dt = (ctx.samples[b].t_s - ctx.samples[a].t_s) / (b - a) as f64;
    let half = if dt > 0.0 {
        (TILT_WINDOW_S / 2.0 / dt).round() as usize
    } else {
        1
    };
    let tilted = |k: usize| {
        let (x, y) = ((k - a).saturating_sub(half), (k - a + half).min(b - a));
        norm(sub(cum[y], cum[x])) > TILT_MAX_DEG
    };
    let mut out = Vec::new();
    let mut k = a;
    while k <= b {
        if tilted(k) {
            k += 1;
            continue;
        }
        let s = k;
        while k < b && !tilted(k + 1) {
            k += 1;
        }
        out.push((s, k));
        k += 1;
    }
    out
}

/// Below this rate (bias removed, averaged over 0.1 s) the cube is still, °/s: 25 times the
/// averaged noise (0.07 °/s per sample), and low enough that a stroke's ramp below it holds
/// < 0.05° even for a slow (40 °/s) stroke.
const STILL_DPS: f64 = 0.5;

/// Largest turning about the block's axis in what lies between a handling edge and the stop
/// next to it for that part to be cut off as the handling's onset, degrees: lifting and tilting
/// turn the cube about a horizontal axis, while a nudge onto the line after a stop turns it
/// about the block's own axis (and is kept).
const ONSET_MAX_DEG: f64 = 2.0;

/// Moves a piece's edges that are next to handling inward: past the still samples there (a
/// short stop after the cube was set down, before the first stroke), and past the onset of the
/// handling beyond the stop nearest to that edge. The block then starts at its first stroke and
/// ends at its last, not where the cube touched the table or was lifted.
fn trim_still_ends(ctx: &Ctx, piece: &mut Block) {
    let Some(axis) = piece.axis else { return };
    let i = axis.index();
    let inner = super::stops::stops(ctx.samples, piece.first, piece.last, ctx.bias, ctx.p);
    let about_axis = |a: usize, b: usize| integrate_rate(ctx.samples, a, b, ctx.bias).0[i].abs();
    // Cut at a stop's middle: the stroke's last ramp (below the stop's rate) stays in.
    let mid = |(a, b): (usize, usize)| (a + b) / 2;
    if piece.end_edge == Some(Edge::Handling)
        && let Some(&stop) = inner.last()
        && about_axis(mid(stop), piece.last) <= ONSET_MAX_DEG
    {
        piece.last = mid(stop);
    }
    if piece.start_edge == Some(Edge::Handling)
        && let Some(&stop) = inner.first()
        && mid(stop) < piece.last
        && about_axis(piece.first, mid(stop)) <= ONSET_MAX_DEG
    {
        piece.first = mid(stop);
    }
    let moving = |k: usize| {
        let (a, b) = (
            k.saturating_sub(ctx.half_face / 2),
            (k + ctx.half_face / 2).min(ctx.prefix.len() - 1),
        );
        let (mean, _) = ctx.prefix.gyr(a, b);
        norm(sub(mean, ctx.bias.at(ctx.samples[k].t_s))) >= STILL_DPS
    };
    let (mut a, mut b) = (piece.first, piece.last);
    if piece.start_edge == Some(Edge::Handling) {
        while a + 1 < b && !moving(a) {
            a += 1;
        }
    }
    if piece.end_edge == Some(Edge::Handling) {
        while b > a + 1 && !moving(b) {
            b -= 1;
        }
    }
    (piece.first, piece.last) = (a, b);
    (piece.start_s, piece.end_s) = (ctx.samples[a].t_s, ctx.samples[b].t_s);
}

/// Pushes a rotation piece, split where back-to-back blocks in opposite senses turn round.
fn split_at_reversals(ctx: &Ctx, piece: Block, out: &mut Vec<Block>) {
    let Some(up) = piece.up else {
        out.push(piece);
        return;
    };
    match reversal_split(ctx, piece.first, piece.last) {
        Some(k) => {
            let halves = [(piece.first, k), (k, piece.last)];
            for (j, (a, b)) in halves.into_iter().enumerate() {
                let min = ctx.p.rotation_piece_min_deg;
                let mut half = ctx
                    .rotation_on(a, b, up, min)
                    .unwrap_or_else(|| ctx.block(BlockKind::Transition, a, b));
                if half.kind == BlockKind::Rotation {
                    half.start_edge = if j == 0 { piece.start_edge } else { Some(Edge::Reversal) };
                    half.end_edge = if j == 1 { piece.end_edge } else { Some(Edge::Reversal) };
                }
                split_at_reversals(ctx, half, out);
            }
        }
        None => out.push(piece),
    }
}

/// Classifies the motion `first..=last` as a whole (no face information), splitting it at a
/// reversal of rotation when both halves are rotation blocks.
fn classify_motion(ctx: &Ctx, first: usize, last: usize, out: &mut Vec<Block>) {
    if let Some(split) = reversal_split(ctx, first, last) {
        classify_motion(ctx, first, split, out);
        classify_motion(ctx, split, last, out);
        return;
    }
    out.push(classify_one(ctx, first, last));
}

/// A rotation block when the motion turns a lot about one sensor axis, free rotation when it
/// turns about several for long enough, else a transition.
fn classify_one(ctx: &Ctx, first: usize, last: usize) -> Block {
    let p = ctx.p;
    let (total, abs) = integrate_rate(ctx.samples, first, last, ctx.bias);
    let mut block = ctx.block(BlockKind::Transition, first, last);
    let dom = (0..3).max_by(|&a, &b| abs[a].total_cmp(&abs[b])).unwrap_or(2);
    let abs_sum: f64 = abs.iter().sum();
    let axis = Axis::from_index(dom);
    let axis_angle = angle_deg(total, scale(axis.unit(), total[dom].signum()));
    if total[dom].abs() >= p.rotation_min_deg
        && abs_sum > 0.0
        && abs[dom] / abs_sum >= p.rotation_min_concentration
        && axis_angle <= p.rotation_max_axis_angle_deg
    {
        block.kind = BlockKind::Rotation;
        block.axis = Some(axis);
        block.direction = Some(RotationDirection::from_sign(total[dom]));
        return block;
    }
    let mut sorted = abs;
    sorted.sort_by(|a, b| b.total_cmp(a));
    if block.duration_s() >= p.free_min_s && sorted[1] >= p.free_min_second_axis_deg {
        block.kind = BlockKind::FreeRotation;
    }
    block
}

/// Where back-to-back rotations in opposite senses (no rest between) turn round: the extreme of
/// the cumulative angle about the dominant axis, when both sides are rotation blocks.
fn reversal_split(ctx: &Ctx, first: usize, last: usize) -> Option<usize> {
    let (samples, bias, p) = (ctx.samples, ctx.bias, ctx.p);
    if last < first + 4 {
        return None;
    }
    let (_, abs) = integrate_rate(samples, first, last, bias);
    let dom = (0..3).max_by(|&a, &b| abs[a].total_cmp(&abs[b])).unwrap_or(2);
    // Cumulative angle about the dominant axis.
    let (mut c, mut cmax, mut cmin) = (0.0, 0.0, 0.0);
    let (mut kmax, mut kmin) = (first, first);
    let mut prev = samples[first].gyr_dps[dom] - bias.at(samples[first].t_s)[dom];
    for k in first + 1..=last {
        let cur = samples[k].gyr_dps[dom] - bias.at(samples[k].t_s)[dom];
        c += 0.5 * (prev + cur) * (samples[k].t_s - samples[k - 1].t_s);
        prev = cur;
        if c > cmax {
            cmax = c;
            kmax = k;
        }
        if c < cmin {
            cmin = c;
            kmin = k;
        }
    }
    let end = c;
    for (k, excursion_before, excursion_after) in [(kmax, cmax, cmax - end), (kmin, -cmin, end - cmin)] {
        if k > first && k < last && excursion_before >= p.rotation_min_deg && excursion_after >= p.rotation_min_deg {
            let a = classify_one(ctx, first, k);
            let b = classify_one(ctx, k, last);
            if a.kind == BlockKind::Rotation && b.kind == BlockKind::Rotation {
                return Some(k);
            }
        }
    }
    None
}
