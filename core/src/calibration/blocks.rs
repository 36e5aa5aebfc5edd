//! The parts of a calibration session: static faces, rotation blocks, free rotation.
//!
//! A session (ALGORITHM.md §2) is one raw recording of a sensor fixed to a cube: six static
//! orientations (each face down), ten full turns in each direction about each axis on a level
//! surface, and 15–20 s of free rotation in space. [`detect_blocks`] finds these parts by
//! itself; an explicit [block list](BlockList) overrides detection for sessions done differently.
//!
//! Detection works in two passes because the gyroscope bias is not known yet:
//! 1. **Static** blocks are runs where the *spread* (windowed standard deviation) of gyroscope
//!    and accelerometer is small, the mean rate is below any plausible bias and |a| ≈ 1 g, for at
//!    least [`DetectionParams::static_min_s`]. Spread, not the rate itself, is used because the
//!    bias (up to a few °/s) makes a motionless gyroscope read non-zero.
//! 2. The **motion** between two static blocks is integrated (bias removed, interpolated between
//!    the neighbouring static blocks) and classified: a *rotation block* when the total angle is
//!    large and about one sensor axis, *free rotation* when the motion turns about several axes
//!    for long enough, else a *transition* (moving the cube to its next face). Ten turns in one
//!    direction followed at once by ten in the other (no rest between) are split at the reversal.

use super::linalg::{add, angle_deg, scale, sub};
use crate::error::{Issue, IssueList, Location, ReadError};
use crate::sample::{Sample, Vec3, norm};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A sensor axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    pub fn from_index(i: usize) -> Axis {
        match i {
            0 => Axis::X,
            1 => Axis::Y,
            _ => Axis::Z,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }

    /// The unit vector along this axis.
    pub fn unit(self) -> Vec3 {
        let mut v = [0.0; 3];
        v[self.index()] = 1.0;
        v
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A static orientation, named by the sensor axis that points **up** (the accelerometer reads
/// +1 g on it): `"+z"` is "z up" (the cube's −z face down), `"-x"` is "x pointing down".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Face {
    pub axis: Axis,
    /// True when the axis points up (+1 g), false when it points down (−1 g).
    pub positive: bool,
}

impl Face {
    /// All six faces in a fixed order: +x, −x, +y, −y, +z, −z.
    pub const ALL: [Face; 6] = [
        Face::new(Axis::X, true),
        Face::new(Axis::X, false),
        Face::new(Axis::Y, true),
        Face::new(Axis::Y, false),
        Face::new(Axis::Z, true),
        Face::new(Axis::Z, false),
    ];

    pub const fn new(axis: Axis, positive: bool) -> Self {
        Self { axis, positive }
    }

    /// +1 or −1.
    pub fn sign(self) -> f64 {
        if self.positive { 1.0 } else { -1.0 }
    }

    /// The gravity reaction the accelerometer should read, in g: ±1 on the axis.
    pub fn reference_g(self) -> Vec3 {
        scale(self.axis.unit(), self.sign())
    }

    /// The face whose axis is closest to `v` (dominant component and its sign).
    pub fn nearest(v: Vec3) -> Face {
        let i = (0..3).max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs())).unwrap_or(2);
        Face::new(Axis::from_index(i), v[i] >= 0.0)
    }
}

impl fmt::Display for Face {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", if self.positive { '+' } else { '-' }, self.axis)
    }
}

impl From<Face> for String {
    fn from(f: Face) -> String {
        f.to_string()
    }
}

impl TryFrom<String> for Face {
    type Error = String;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

impl std::str::FromStr for Face {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        let (positive, rest) = match t.strip_prefix('-') {
            Some(r) => (false, r),
            None => (true, t.strip_prefix('+').unwrap_or(&t)),
        };
        let axis = match rest {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => {
                return Err(format!(
                    "'{s}' is not a face: expected +x, -x, +y, -y, +z or -z (the axis pointing up)"
                ));
            }
        };
        Ok(Face::new(axis, positive))
    }
}

/// Sense of a rotation block about its sensor axis. `Positive` is counter-clockwise seen from
/// the axis' tip (right-hand rule): the gyroscope reads a positive rate on that axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RotationDirection {
    Positive,
    Negative,
}

impl RotationDirection {
    pub fn sign(self) -> f64 {
        match self {
            RotationDirection::Positive => 1.0,
            RotationDirection::Negative => -1.0,
        }
    }

    pub fn from_sign(x: f64) -> Self {
        if x >= 0.0 {
            RotationDirection::Positive
        } else {
            RotationDirection::Negative
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            RotationDirection::Positive => "positive",
            RotationDirection::Negative => "negative",
        }
    }
}

/// What a part of the session is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockKind {
    /// Motionless on one face.
    Static,
    /// Whole turns about one sensor axis on a level surface.
    Rotation,
    /// Tumbling in space (for the magnetometer's sphere fit).
    FreeRotation,
    /// Anything else (moving the cube to its next face); not used by any fit.
    Transition,
}

/// Whether a block was found in the data or given by the user.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockSource {
    Detected,
    Explicit,
}

/// One part of a session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Block {
    pub kind: BlockKind,
    /// Time of the block's first sample, s.
    pub start_s: f64,
    /// Time of the block's last sample, s.
    pub end_s: f64,
    /// Static: the sensor axis pointing up (inferred from the data unless given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up: Option<Face>,
    /// Rotation: the sensor axis turned about.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// Rotation: its sense about `axis`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<RotationDirection>,
    /// Rotation: number of whole turns the operator made, when given in a block list.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turns: Option<u32>,
    pub source: BlockSource,
    /// Index of the first and last sample (inclusive) in the session.
    #[serde(skip)]
    pub first: usize,
    #[serde(skip)]
    pub last: usize,
}

impl Block {
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// Thresholds of [`detect_blocks`]. Defaults suit a hand-operated cube and a consumer MEMS IMU.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DetectionParams {
    /// Length of the centred window for the stillness statistics, s. Default 0.5 s.
    pub window_s: f64,
    /// Largest gyroscope spread (norm of the per-axis standard deviations) still static, °/s.
    /// Default 1.0 °/s: MEMS noise is ~0.05–0.2 °/s, a hand holding the cube ≳ 2 °/s.
    pub static_gyro_std_dps: f64,
    /// Largest mean rate (norm) still static, °/s, counted from the session's zero-rate
    /// offset (the per-axis median mean rate of the windows that pass the spread tests), not
    /// from zero: it keeps out a slow, smooth rotation about the vertical (which the
    /// accelerometer cannot see), and a gyroscope whose offset is itself several °/s — within
    /// common MEMS specifications of ±5–10 °/s; the paper's worst was 2.4 °/s — still finds
    /// its static faces (found in review: an offset of 3.5 °/s per axis, norm 6.1, found none).
    /// Default 6 °/s.
    pub static_gyro_max_dps: f64,
    /// Largest accelerometer spread (norm of per-axis standard deviations) still static, g.
    /// Default 0.015 g.
    pub static_acc_std_g: f64,
    /// Largest deviation of the windowed mean |a| from 1 g still static, g. Default 0.1 g
    /// (generous: the accelerometer's scale and bias are not known yet).
    pub static_acc_norm_tol_g: f64,
    /// Shortest static block, s. Default 2 s (ALGORITHM.md §2).
    pub static_min_s: f64,
    /// Smallest total angle of a rotation block, degrees. Default 540° (1.5 turns): moving the
    /// cube to its next face turns it by 90–180°, a rotation block by ~3600°.
    pub rotation_min_deg: f64,
    /// Largest angle between a rotation block's integrated rate vector and its sensor axis, °.
    /// Default 25°.
    pub rotation_max_axis_angle_deg: f64,
    /// Smallest share of the absolute angle (Σ|ω_i|dt) carried by the rotation axis. Default 0.8.
    pub rotation_min_concentration: f64,
    /// Shortest free rotation, s. Default 5 s (the protocol asks for 15–20 s).
    pub free_min_s: f64,
    /// Smallest absolute angle of a free rotation about its second most rotated axis, degrees.
    /// Default 180°: tumbling turns the cube about several axes.
    pub free_min_second_axis_deg: f64,
}

impl Default for DetectionParams {
    fn default() -> Self {
        Self {
            window_s: 0.5,
            static_gyro_std_dps: 1.0,
            static_gyro_max_dps: 6.0,
            static_acc_std_g: 0.015,
            static_acc_norm_tol_g: 0.1,
            static_min_s: 2.0,
            rotation_min_deg: 540.0,
            rotation_max_axis_angle_deg: 25.0,
            rotation_min_concentration: 0.8,
            free_min_s: 5.0,
            free_min_second_axis_deg: 180.0,
        }
    }
}

/// Trimmed means of one static block: what the accelerometer and gyroscope fits use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticStats {
    pub mean_acc_g: Vec3,
    pub mean_gyr_dps: Vec3,
    /// Samples averaged.
    pub n: usize,
    /// Mid-time of the averaged samples, s.
    pub t_mid_s: f64,
}

/// Seconds cut from each end of a static block before averaging, so that the settling after
/// putting the cube down does not enter the means. The cut never takes more than a quarter of
/// the block from each end.
pub const STATIC_TRIM_S: f64 = 0.25;

/// Means over a static block's samples `first..=last`, trimmed by [`STATIC_TRIM_S`].
pub fn static_stats(samples: &[Sample], first: usize, last: usize) -> StaticStats {
    let (t0, t1) = (samples[first].t_s, samples[last].t_s);
    let trim = STATIC_TRIM_S.min((t1 - t0) / 4.0);
    let mut acc = [0.0; 3];
    let mut gyr = [0.0; 3];
    let mut n = 0usize;
    let mut tsum = 0.0;
    for s in &samples[first..=last] {
        if s.t_s < t0 + trim || s.t_s > t1 - trim {
            continue;
        }
        acc = add(acc, s.acc_g);
        gyr = add(gyr, s.gyr_dps);
        tsum += s.t_s;
        n += 1;
    }
    if n == 0 {
        // A block shorter than a sample period: use its samples untrimmed.
        for s in &samples[first..=last] {
            acc = add(acc, s.acc_g);
            gyr = add(gyr, s.gyr_dps);
            tsum += s.t_s;
            n += 1;
        }
    }
    let k = 1.0 / n as f64;
    StaticStats {
        mean_acc_g: scale(acc, k),
        mean_gyr_dps: scale(gyr, k),
        n,
        t_mid_s: tsum * k,
    }
}

/// The gyroscope zero-rate offset over the session: piecewise linear between the static
/// blocks' means (at their mid-times), constant before the first and after the last. Removing
/// it from a rotation block uses the rests right before and after it, so slow drift during the
/// session does not leak into the turn integrals.
#[derive(Debug, Clone, Default)]
pub struct BiasTimeline {
    points: Vec<(f64, Vec3)>,
}

impl BiasTimeline {
    /// From `(time, offset)` points in increasing time.
    pub fn new(mut points: Vec<(f64, Vec3)>) -> Self {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { points }
    }

    /// The offset at time `t_s`, °/s (zero when there are no points).
    pub fn at(&self, t_s: f64) -> Vec3 {
        let p = &self.points;
        match p.len() {
            0 => [0.0; 3],
            _ if t_s <= p[0].0 => p[0].1,
            _ if t_s >= p[p.len() - 1].0 => p[p.len() - 1].1,
            _ => {
                let j = p.partition_point(|q| q.0 <= t_s);
                let (ta, a) = p[j - 1];
                let (tb, b) = p[j];
                let w = if tb > ta { (t_s - ta) / (tb - ta) } else { 0.0 };
                add(a, scale(sub(b, a), w))
            }
        }
    }
}

/// Trapezoid integral of the bias-corrected rate over samples `first..=last`, degrees, and the
/// integral of its absolute value per axis.
pub fn integrate_rate(samples: &[Sample], first: usize, last: usize, bias: &BiasTimeline) -> (Vec3, Vec3) {
    let mut total = [0.0; 3];
    let mut abs = [0.0; 3];
    if last <= first {
        return (total, abs);
    }
    let mut prev = sub(samples[first].gyr_dps, bias.at(samples[first].t_s));
    for k in first + 1..=last {
        let cur = sub(samples[k].gyr_dps, bias.at(samples[k].t_s));
        let dt = samples[k].t_s - samples[k - 1].t_s;
        for i in 0..3 {
            let area = 0.5 * (prev[i] + cur[i]) * dt;
            total[i] += area;
            abs[i] += 0.5 * (prev[i].abs() + cur[i].abs()) * dt;
        }
        prev = cur;
    }
    (total, abs)
}

/// Finds the session's blocks (static, rotation, free rotation, transition), in time order.
pub fn detect_blocks(samples: &[Sample], p: &DetectionParams) -> Vec<Block> {
    let statics = detect_static(samples, p);
    let bias = BiasTimeline::new(
        statics
            .iter()
            .map(|b| {
                let st = static_stats(samples, b.first, b.last);
                (st.t_mid_s, st.mean_gyr_dps)
            })
            .collect(),
    );
    let mut out = Vec::new();
    let mut cursor = 0usize;
    for st in statics {
        if st.first > cursor {
            classify_motion(samples, cursor, st.first, &bias, p, &mut out);
        }
        cursor = st.last;
        out.push(st);
    }
    if samples.len() > 1 && cursor < samples.len() - 1 {
        classify_motion(samples, cursor, samples.len() - 1, &bias, p, &mut out);
    }
    out
}

/// Static runs, with the face pointing up.
fn detect_static(samples: &[Sample], p: &DetectionParams) -> Vec<Block> {
    let n = samples.len();
    if n < 3 {
        return Vec::new();
    }
    let half = (p.window_s / 2.0 / median_dt(samples)).round().max(1.0) as usize;
    let prefix = Prefix::new(samples);
    // Pass 1: windows quiet by their spread alone, with their mean rates.
    let mut window_mean: Vec<Option<Vec3>> = Vec::with_capacity(n);
    for k in 0..n {
        let a = k.saturating_sub(half);
        let b = (k + half).min(n - 1);
        let (g_mean, g_std) = prefix.gyr(a, b);
        let (a_mean, a_std) = prefix.acc(a, b);
        let quiet = g_std < p.static_gyro_std_dps
            && a_std < p.static_acc_std_g
            && (norm(a_mean) - 1.0).abs() < p.static_acc_norm_tol_g;
        window_mean.push(quiet.then_some(g_mean));
    }
    // The session's zero-rate offset: per axis, the median mean rate of the quiet windows
    // (most of a session lies still on its faces).
    let quiet: Vec<Vec3> = window_mean.iter().flatten().copied().collect();
    let offset: Vec3 = std::array::from_fn(|i| {
        let mut v: Vec<f64> = quiet.iter().map(|m| m[i]).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    });
    // Pass 2: static = quiet, turning no faster than the limit about the offset.
    let is_static: Vec<bool> = window_mean
        .iter()
        .map(|m| m.is_some_and(|m| norm(sub(m, offset)) < p.static_gyro_max_dps))
        .collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < n {
        if !is_static[k] {
            k += 1;
            continue;
        }
        let first = k;
        while k + 1 < n && is_static[k + 1] {
            k += 1;
        }
        let last = k;
        k += 1;
        if samples[last].t_s - samples[first].t_s >= p.static_min_s {
            let st = static_stats(samples, first, last);
            out.push(Block {
                kind: BlockKind::Static,
                start_s: samples[first].t_s,
                end_s: samples[last].t_s,
                up: Some(Face::nearest(st.mean_acc_g)),
                axis: None,
                direction: None,
                turns: None,
                source: BlockSource::Detected,
                first,
                last,
            });
        }
    }
    out
}

fn median_dt(samples: &[Sample]) -> f64 {
    let mut dts: Vec<f64> = samples.windows(2).map(|w| w[1].t_s - w[0].t_s).collect();
    let mid = dts.len() / 2;
    let (_, m, _) = dts.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    if *m > 0.0 && m.is_finite() { *m } else { 0.01 }
}

/// Prefix sums for windowed means and standard deviations in O(1) per window.
struct Prefix {
    gyr: Vec<[f64; 6]>,
    acc: Vec<[f64; 6]>,
}

impl Prefix {
    fn new(samples: &[Sample]) -> Self {
        let mut gyr = Vec::with_capacity(samples.len() + 1);
        let mut acc = Vec::with_capacity(samples.len() + 1);
        let (mut g, mut a) = ([0.0; 6], [0.0; 6]);
        gyr.push(g);
        acc.push(a);
        for s in samples {
            for i in 0..3 {
                g[i] += s.gyr_dps[i];
                g[i + 3] += s.gyr_dps[i] * s.gyr_dps[i];
                a[i] += s.acc_g[i];
                a[i + 3] += s.acc_g[i] * s.acc_g[i];
            }
            gyr.push(g);
            acc.push(a);
        }
        Self { gyr, acc }
    }

    fn stats(sums: &[[f64; 6]], a: usize, b: usize) -> (Vec3, f64) {
        let n = (b - a + 1) as f64;
        let mut mean = [0.0; 3];
        let mut var = 0.0;
        for i in 0..3 {
            let s1 = sums[b + 1][i] - sums[a][i];
            let s2 = sums[b + 1][i + 3] - sums[a][i + 3];
            mean[i] = s1 / n;
            var += (s2 / n - mean[i] * mean[i]).max(0.0);
        }
        (mean, var.sqrt())
    }

    fn gyr(&self, a: usize, b: usize) -> (Vec3, f64) {
        Self::stats(&self.gyr, a, b)
    }

    fn acc(&self, a: usize, b: usize) -> (Vec3, f64) {
        Self::stats(&self.acc, a, b)
    }
}

/// Classifies the motion `first..=last` (bounded by static samples or the recording's ends),
/// splitting it at a reversal of rotation when both halves are rotation blocks.
fn classify_motion(
    samples: &[Sample],
    first: usize,
    last: usize,
    bias: &BiasTimeline,
    p: &DetectionParams,
    out: &mut Vec<Block>,
) {
    if let Some(split) = reversal_split(samples, first, last, bias, p) {
        classify_motion(samples, first, split, bias, p, out);
        classify_motion(samples, split, last, bias, p, out);
        return;
    }
    out.push(classify_one(samples, first, last, bias, p));
}

fn classify_one(samples: &[Sample], first: usize, last: usize, bias: &BiasTimeline, p: &DetectionParams) -> Block {
    let (total, abs) = integrate_rate(samples, first, last, bias);
    let mut block = Block {
        kind: BlockKind::Transition,
        start_s: samples[first].t_s,
        end_s: samples[last].t_s,
        up: None,
        axis: None,
        direction: None,
        turns: None,
        source: BlockSource::Detected,
        first,
        last,
    };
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
fn reversal_split(
    samples: &[Sample],
    first: usize,
    last: usize,
    bias: &BiasTimeline,
    p: &DetectionParams,
) -> Option<usize> {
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
            let a = classify_one(samples, first, k, bias, p);
            let b = classify_one(samples, k, last, bias, p);
            if a.kind == BlockKind::Rotation && b.kind == BlockKind::Rotation {
                return Some(k);
            }
        }
    }
    None
}

/// One entry of a user's block list (JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSpec {
    pub start_s: f64,
    pub end_s: f64,
    pub kind: BlockKind,
    /// Static blocks: the axis pointing up; inferred from the data when absent.
    #[serde(default)]
    pub up: Option<Face>,
    /// Rotation blocks: required.
    #[serde(default)]
    pub axis: Option<Axis>,
    /// Rotation blocks: required.
    #[serde(default)]
    pub direction: Option<RotationDirection>,
    /// Rotation blocks: whole turns made; the session's expected number (10) when absent.
    #[serde(default)]
    pub turns: Option<u32>,
}

/// A user's block list: `{"blocks": [...]}` (or a bare array of blocks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockList {
    pub blocks: Vec<BlockSpec>,
}

impl BlockList {
    /// Parses a block list; `file` names the input in errors.
    pub fn from_json(text: &str, file: &str) -> Result<Self, ReadError> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Either {
            Object(BlockList),
            Array(Vec<BlockSpec>),
        }
        let parsed: Either = serde_json::from_str(text).map_err(|e| {
            // Untagged enums hide the inner error; re-parse as the object form for a precise one.
            let detail = match serde_json::from_str::<BlockList>(text) {
                Err(inner) => inner,
                Ok(_) => e,
            };
            ReadError::Invalid {
                file: file.to_string(),
                issues: vec![Issue {
                    at: Location {
                        file: file.to_string(),
                        line: Some(detail.line() as u64),
                        ..Location::default()
                    },
                    reason: format!("not a block list ({{\"blocks\": [...]}}): {detail}"),
                }],
                total: 1,
            }
        })?;
        Ok(match parsed {
            Either::Object(b) => b,
            Either::Array(blocks) => BlockList { blocks },
        })
    }

    /// Resolves the list against a session's samples: checks every entry (reporting each
    /// problem with its block index and field) and maps times to sample indices.
    pub fn resolve(&self, samples: &[Sample], file: &str) -> Result<Vec<Block>, ReadError> {
        let mut issues = IssueList::default();
        let mut out = Vec::new();
        let (t_first, t_last) = match (samples.first(), samples.last()) {
            (Some(a), Some(b)) => (a.t_s, b.t_s),
            _ => (0.0, 0.0),
        };
        let issue = |i: usize, field: &str, reason: String| Issue {
            at: Location {
                file: file.to_string(),
                field: Some(format!("blocks[{i}].{field}")),
                ..Location::default()
            },
            reason,
        };
        for (i, b) in self.blocks.iter().enumerate() {
            if !(b.start_s.is_finite() && b.end_s.is_finite() && b.end_s > b.start_s) {
                issues.push(issue(
                    i,
                    "end_s",
                    format!("end_s ({}) must be after start_s ({})", b.end_s, b.start_s),
                ));
                continue;
            }
            if b.start_s < t_first - 1e-9 || b.end_s > t_last + 1e-9 {
                issues.push(issue(
                    i,
                    "start_s",
                    format!(
                        "block {}–{} s lies outside the recording ({t_first}–{t_last} s)",
                        b.start_s, b.end_s
                    ),
                ));
                continue;
            }
            let first = samples.partition_point(|s| s.t_s < b.start_s);
            let last = samples.partition_point(|s| s.t_s <= b.end_s).saturating_sub(1);
            if last <= first {
                issues.push(issue(i, "end_s", "block holds fewer than two samples".into()));
                continue;
            }
            match b.kind {
                BlockKind::Rotation => {
                    if b.axis.is_none() {
                        issues.push(issue(i, "axis", "a rotation block needs \"axis\": x, y or z".into()));
                    }
                    if b.direction.is_none() {
                        issues.push(issue(
                            i,
                            "direction",
                            "a rotation block needs \"direction\": positive or negative".into(),
                        ));
                    }
                    if b.turns == Some(0) {
                        issues.push(issue(i, "turns", "turns must be at least 1".into()));
                    }
                }
                _ => {
                    for (field, present) in [
                        ("axis", b.axis.is_some()),
                        ("direction", b.direction.is_some()),
                        ("turns", b.turns.is_some()),
                    ] {
                        if present {
                            issues.push(issue(i, field, format!("only rotation blocks take \"{field}\"")));
                        }
                    }
                }
            }
            if b.up.is_some() && b.kind != BlockKind::Static {
                issues.push(issue(i, "up", "only static blocks take \"up\"".into()));
            }
            let up = match b.kind {
                BlockKind::Static => {
                    b.up.or_else(|| Some(Face::nearest(static_stats(samples, first, last).mean_acc_g)))
                }
                _ => None,
            };
            out.push(Block {
                kind: b.kind,
                start_s: samples[first].t_s,
                end_s: samples[last].t_s,
                up,
                axis: b.axis,
                direction: b.direction,
                turns: b.turns,
                source: BlockSource::Explicit,
                first,
                last,
            });
        }
        issues.into_result(file)?;
        out.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
        Ok(out)
    }
}

/// How far a static block's mean acceleration is from its face's axis, degrees: large when the
/// cube rested on an edge or was held in the hand rather than lying on a face.
pub fn face_tilt_deg(mean_acc_g: Vec3, face: Face) -> f64 {
    angle_deg(mean_acc_g, face.reference_g())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(t0: f64, n: usize, acc: Vec3, gyr: Vec3) -> Vec<Sample> {
        (0..n)
            .map(|k| Sample {
                t_s: t0 + k as f64 * 0.01,
                acc_g: acc,
                gyr_dps: gyr,
                mag_ut: None,
            })
            .collect()
    }

    #[test]
    fn face_parse_and_display_round_trip() {
        for f in Face::ALL {
            assert_eq!(f.to_string().parse::<Face>().unwrap(), f);
        }
        assert_eq!("z".parse::<Face>().unwrap(), Face::new(Axis::Z, true));
        assert!("+w".parse::<Face>().is_err());
        assert_eq!(Face::nearest([0.1, -0.98, 0.2]), Face::new(Axis::Y, false));
    }

    #[test]
    fn bias_timeline_interpolates_and_holds() {
        let b = BiasTimeline::new(vec![(10.0, [1.0, 0.0, 0.0]), (20.0, [2.0, 0.0, -1.0])]);
        assert_eq!(b.at(0.0), [1.0, 0.0, 0.0]);
        assert_eq!(b.at(15.0), [1.5, 0.0, -0.5]);
        assert_eq!(b.at(99.0), [2.0, 0.0, -1.0]);
    }

    #[test]
    fn detects_static_then_rotation_then_static() {
        let bias = [0.5, -0.3, 0.2];
        let mut s = still(0.0, 300, [0.0, 0.0, 1.0], bias);
        // 4 s at 180 °/s about z: two turns.
        let t0 = s.last().unwrap().t_s + 0.01;
        for k in 0..400 {
            s.push(Sample {
                t_s: t0 + k as f64 * 0.01,
                acc_g: [0.0, 0.0, 1.0],
                gyr_dps: [bias[0], bias[1], bias[2] - 180.0],
                mag_ut: None,
            });
        }
        let t1 = s.last().unwrap().t_s + 0.01;
        s.extend(still(t1, 300, [0.0, 0.0, 1.0], bias));
        let blocks = detect_blocks(&s, &DetectionParams::default());
        let kinds: Vec<_> = blocks.iter().map(|b| b.kind).collect();
        assert_eq!(kinds, vec![BlockKind::Static, BlockKind::Rotation, BlockKind::Static]);
        assert_eq!(blocks[0].up, Some(Face::new(Axis::Z, true)));
        assert_eq!(blocks[1].axis, Some(Axis::Z));
        assert_eq!(blocks[1].direction, Some(RotationDirection::Negative));
    }

    #[test]
    fn back_to_back_rotations_are_split_at_the_reversal() {
        let bias = [0.2, 0.1, -0.4];
        let mut s = still(0.0, 300, [1.0, 0.0, 0.0], bias);
        let t0 = s.last().unwrap().t_s + 0.01;
        // +3 turns then −3 turns about x without a rest: rate 270·sin(πk/400)… as one smooth
        // up-and-down profile over 8 s.
        for k in 0..800 {
            let phase = std::f64::consts::PI * k as f64 / 400.0;
            s.push(Sample {
                t_s: t0 + k as f64 * 0.01,
                acc_g: [1.0, 0.0, 0.0],
                gyr_dps: [bias[0] + 270.0 * phase.sin(), bias[1], bias[2]],
                mag_ut: None,
            });
        }
        let t1 = s.last().unwrap().t_s + 0.01;
        s.extend(still(t1, 300, [1.0, 0.0, 0.0], bias));
        let blocks = detect_blocks(&s, &DetectionParams::default());
        let rot: Vec<_> = blocks.iter().filter(|b| b.kind == BlockKind::Rotation).collect();
        assert_eq!(rot.len(), 2, "{blocks:?}");
        assert_eq!(rot[0].direction, Some(RotationDirection::Positive));
        assert_eq!(rot[1].direction, Some(RotationDirection::Negative));
        assert!((rot[0].end_s - (t0 + 4.0)).abs() < 0.05, "split at {}", rot[0].end_s);
    }

    #[test]
    fn block_list_errors_name_block_and_field() {
        let s = still(0.0, 1000, [0.0, 0.0, 1.0], [0.0; 3]);
        let list = BlockList::from_json(
            r#"{"blocks":[{"start_s":1,"end_s":5,"kind":"rotation","axis":"z"},
                {"start_s":2,"end_s":50,"kind":"static"}]}"#,
            "b.json",
        )
        .unwrap();
        let err = list.resolve(&s, "b.json").unwrap_err().to_string();
        assert!(err.contains("blocks[0].direction"), "{err}");
        assert!(err.contains("blocks[1].start_s"), "{err}");
        let bad = BlockList::from_json(r#"{"blocks":[{"start_s":1,"end_s":5,"kind":"spin"}]}"#, "b.json");
        assert!(bad.unwrap_err().to_string().contains("b.json"));
        let ok = BlockList::from_json(r#"[{"start_s":1,"end_s":5,"kind":"static","up":"-x"}]"#, "b.json")
            .unwrap()
            .resolve(&s, "b.json")
            .unwrap();
        assert_eq!(ok[0].up, Some(Face::new(Axis::X, false)));
        assert_eq!(ok[0].source, BlockSource::Explicit);
    }
}
