//! Pieces of one rotation block separated by a rest: an operator who pauses inside a block (to
//! recount, to re-grip with both hands) leaves a static block in the middle of it, which splits
//! the turns into pieces that are each short of the whole turns. Pieces on the same face, about
//! the same axis and in the same sense, with only rests on that face (or a brief lift) between
//! them, are joined into one block when together they make the expected whole turns and alone
//! they do not; ten turns, a rest and ten more in the same sense stay two blocks (a repeated
//! block). Pieces still below a rotation block's minimum angle afterwards are transitions.

use super::motion::Ctx;
use crate::calibration::blocks::{Block, BlockKind, integrate_rate};
use crate::sample::norm;

/// Largest total turning (all axes) of a transition between two pieces of one block, degrees:
/// lifting the cube to re-grip and setting it down (its turning about the axis still counts
/// towards the block). Moving to another face turns it by ≥ 90° about another axis, and the
/// pieces around it are then on different faces anyway.
const MAX_LIFT_DEG: f64 = 180.0;

/// Joins paused pieces (see the module doc) in a time-ordered block list.
pub(super) fn join_paused_pieces(ctx: &Ctx, blocks: Vec<Block>) -> Vec<Block> {
    let rot: Vec<usize> = (0..blocks.len())
        .filter(|&i| blocks[i].kind == BlockKind::Rotation)
        .collect();
    // Chains of joinable consecutive pieces (indices into `blocks`).
    let mut chains: Vec<Vec<usize>> = Vec::new();
    for (j, &i) in rot.iter().enumerate() {
        let joinable = j > 0 && {
            let prev = rot[j - 1];
            same_turning(&blocks[prev], &blocks[i])
                && blocks[prev + 1..i].iter().all(|m| between_ok(ctx, m, &blocks[i]))
        };
        match chains.last_mut() {
            Some(c) if joinable => c.push(i),
            _ => chains.push(vec![i]),
        }
    }
    let n_turns = ctx.p.expected_turns.max(1) as f64;
    let expected = n_turns * 360.0;
    let whole = |a: usize, b: usize| {
        let (total, _) = integrate_rate(ctx.samples, blocks[a].first, blocks[b].last, ctx.bias);
        (norm(total) / expected - 1.0).abs() <= ctx.p.max_scale_error
    };
    // Groups to join: (first piece, last piece) in `blocks`.
    let mut groups: Vec<(usize, usize)> = Vec::new();
    for chain in chains.iter().filter(|c| c.len() > 1) {
        groups.extend(best_partition(chain, &whole));
    }
    let mut out = Vec::with_capacity(blocks.len());
    let mut skip_until = 0;
    for (i, b) in blocks.iter().enumerate() {
        if i < skip_until {
            // Inside a joined block: rests stay (bias, accelerometer), the rest is the block's.
            if b.kind == BlockKind::Static {
                out.push(b.clone());
            }
            continue;
        }
        if let Some(&(a, z)) = groups.iter().find(|g| g.0 == i) {
            let mut joined = blocks[a].clone();
            let last = &blocks[z];
            joined.last = last.last;
            joined.end_s = last.end_s;
            joined.end_edge = last.end_edge;
            joined.pauses_s = blocks[a..=z]
                .iter()
                .filter(|m| m.kind == BlockKind::Static)
                .map(|m| [m.start_s, m.end_s])
                .collect();
            out.push(joined);
            skip_until = z + 1;
            continue;
        }
        out.push(b.clone());
    }
    // Pieces too small to be a block on their own.
    for b in &mut out {
        if b.kind == BlockKind::Rotation {
            let (total, _) = integrate_rate(ctx.samples, b.first, b.last, ctx.bias);
            let along = b.axis.map_or(0.0, |a| total[a.index()].abs());
            if along < ctx.p.rotation_min_deg {
                *b = Block::detected(BlockKind::Transition, ctx.samples, b.first, b.last);
            }
        }
    }
    out.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
    out
}

fn same_turning(a: &Block, b: &Block) -> bool {
    a.up.is_some() && a.up == b.up && a.axis == b.axis && a.direction == b.direction
}

/// A block between two pieces of `next`'s block: a rest on its face, or a brief lift.
fn between_ok(ctx: &Ctx, m: &Block, next: &Block) -> bool {
    match m.kind {
        BlockKind::Static => m.up == next.up,
        BlockKind::Transition => {
            let (_, abs) = integrate_rate(ctx.samples, m.first, m.last, ctx.bias);
            abs.iter().sum::<f64>() <= MAX_LIFT_DEG
        }
        _ => false,
    }
}

/// The partition of a chain into runs of consecutive pieces that joins the most pieces into
/// whole-turn blocks, never joining pieces that are whole-turn blocks alone. Returns the runs
/// of two or more pieces to join, as (first, last) indices into the block list.
fn best_partition(chain: &[usize], whole: &impl Fn(usize, usize) -> bool) -> Vec<(usize, usize)> {
    let m = chain.len();
    let alone: Vec<bool> = chain.iter().map(|&i| whole(i, i)).collect();
    // best[j]: (whole-turn groups, pieces left over, runs joined) for the first j pieces;
    // maximise groups, then minimise left-overs.
    type Best = (usize, usize, Vec<(usize, usize)>);
    let mut best: Vec<Best> = vec![(0, 0, Vec::new())];
    for j in 1..=m {
        let mut cand = {
            let (g, l, v) = &best[j - 1];
            (g + usize::from(alone[j - 1]), l + usize::from(!alone[j - 1]), v.clone())
        };
        for i in (0..j - 1).rev() {
            // Join pieces i..j−1 (two or more); none of them whole alone.
            if alone[i..j].iter().any(|&w| w) {
                break;
            }
            if whole(chain[i], chain[j - 1]) {
                let (g, l, v) = &best[i];
                if (g + 1, std::cmp::Reverse(*l)) > (cand.0, std::cmp::Reverse(cand.1)) {
                    let mut v = v.clone();
                    v.push((chain[i], chain[j - 1]));
                    cand = (g + 1, *l, v);
                }
            }
        }
        best.push(cand);
    }
    best.pop().map(|b| b.2).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::best_partition;

    /// Pieces with these turns; a run is whole when it sums to 10 ± 0.4.
    fn partition(turns: &[f64]) -> Vec<(usize, usize)> {
        let chain: Vec<usize> = (0..turns.len()).collect();
        let whole = |a: usize, b: usize| (turns[a..=b].iter().sum::<f64>() - 10.0).abs() <= 0.4;
        best_partition(&chain, &whole)
    }

    #[test]
    fn pieces_join_into_whole_blocks_but_whole_blocks_stay_apart() {
        // A pause after four turns.
        assert_eq!(partition(&[4.0, 6.0]), vec![(0, 1)]);
        // Two pauses.
        assert_eq!(partition(&[3.0, 3.5, 3.5]), vec![(0, 2)]);
        // A block repeated: ten and ten stay two blocks.
        assert_eq!(partition(&[10.0, 10.0]), Vec::<(usize, usize)>::new());
        // A whole block, then one with a pause in it.
        assert_eq!(partition(&[10.0, 2.0, 8.0]), vec![(1, 2)]);
        // Nothing adds up: nothing joined (the pieces stay, and fail on their own).
        assert_eq!(partition(&[4.0, 4.0]), Vec::<(usize, usize)>::new());
    }
}
