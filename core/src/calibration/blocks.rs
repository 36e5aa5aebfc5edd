//! The parts of a calibration session: static faces, rotation blocks, free rotation.
//!
//! A session (ALGORITHM.md §2) is one raw recording of a sensor fixed to a cube: six static
//! orientations (each face down), ten full turns in each direction about each axis on a level
//! surface, and 15–20 s of free rotation in space. [`detect_blocks`] (in
//! [`super::detect`]) finds these parts by itself; an explicit [block list](BlockList)
//! overrides detection for sessions done differently. This module holds the types, the block
//! list, and the per-block statistics the fits use.

use super::linalg::{add, angle_deg, scale, sub};
use crate::error::{Issue, IssueList, Location, ReadError};
use crate::sample::{Sample, Vec3};
use serde::{Deserialize, Serialize};
use std::fmt;

pub use super::detect::detect_blocks;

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

/// What bounds a detected rotation block at one end: the evidence of whether its edge is where
/// the operator's turns began or ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Edge {
    /// A static block: the cube lay still on its face (the protocol's rest). A clean edge.
    Rest,
    /// The cube left its face right there (lifted, tilted, turned over) with no rest between:
    /// the turns and the handling are told apart by the accelerometer only, so the edge is
    /// less certain.
    Handling,
    /// Back-to-back blocks in opposite senses, split at the reversal.
    Reversal,
    /// A stop too short for a static block, where the gyroscope fit cut a block that took in
    /// handling (the block agrees with the other blocks of its axis when cut there).
    Stop,
    /// The recording's first or last sample.
    Recording,
}

impl Edge {
    pub fn name(self) -> &'static str {
        match self {
            Edge::Rest => "rest",
            Edge::Handling => "handling",
            Edge::Reversal => "reversal",
            Edge::Stop => "stop",
            Edge::Recording => "recording",
        }
    }
}

/// One part of a session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Block {
    pub kind: BlockKind,
    /// Time of the block's first sample, s.
    pub start_s: f64,
    /// Time of the block's last sample, s.
    pub end_s: f64,
    /// Static: the sensor axis pointing up (inferred from the data unless given). Detected
    /// rotation blocks: the sensor axis that was up while turning.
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
    /// Detected rotation blocks: what bounds the block at its start and at its end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_edge: Option<Edge>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_edge: Option<Edge>,
    /// Detected rotation blocks: rests inside the block (the operator paused with the cube on
    /// its face, long enough for a static block; those static blocks are listed too), as
    /// `[start_s, end_s]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pauses_s: Vec<[f64; 2]>,
    /// Index of the first and last sample (inclusive) in the session.
    #[serde(skip)]
    pub first: usize,
    #[serde(skip)]
    pub last: usize,
}

impl Block {
    /// A detected block of `kind` over samples `first..=last`, with nothing else known yet.
    pub fn detected(kind: BlockKind, samples: &[Sample], first: usize, last: usize) -> Self {
        Self {
            kind,
            start_s: samples[first].t_s,
            end_s: samples[last].t_s,
            up: None,
            axis: None,
            direction: None,
            turns: None,
            source: BlockSource::Detected,
            start_edge: None,
            end_edge: None,
            pauses_s: Vec::new(),
            first,
            last,
        }
    }

    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// Thresholds of [`detect_blocks`]. Defaults suit a hand-operated cube and a consumer MEMS IMU.
/// Fields missing from a stored report take their defaults (reports older than a field).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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
    /// its static faces (an offset of 3.5 °/s per axis, norm 6.1, found none).
    /// Default 6 °/s.
    pub static_gyro_max_dps: f64,
    /// Largest deviation of a window's mean rate from its static block's median rate, °/s.
    /// A rest's windows agree to ~0.01 °/s (noise) and drift far less; the slow ends of a slow
    /// stroke (rate ramping through 0–6 °/s) do not, and are cut off, so creeping rotation
    /// neither passes for a rest nor spoils the bias. Default 0.5 °/s.
    pub static_rate_dev_dps: f64,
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
    /// Half-width of the window over which the accelerometer is averaged to tell whether the
    /// cube lies on a face while it turns, s. Default 0.1 s.
    pub face_window_s: f64,
    /// The cube lies on face f while the accelerometer's mean reading along f's axis stays
    /// within this of its reading at rest on f, g. Turning on the table leaves that reading
    /// alone (centripetal and tangential acceleration are horizontal, perpendicular to the
    /// axis); lifting the cube (the hand's vertical acceleration, typically 0.05–0.3 g) or
    /// tilting it by more than ~10° (1 − cos 10° = 15 mg) does not. Default 0.015 g: noise
    /// (~1 mg over the window), a 5° table with a 1° askew sensor (3 mg) and a 4° rocking
    /// re-grip (2.4 mg) stay well inside.
    pub on_face_tol_g: f64,
    /// Smallest angle of turning on one face that is kept as a piece of a rotation block, °.
    /// Pieces of one block separated by a rest (a pause inside the block) are joined when
    /// together they make the expected whole turns. Default 90°.
    pub rotation_piece_min_deg: f64,
    /// Whole turns per rotation block (the protocol's ten): decides whether pieces separated by
    /// a rest are one block with a pause in it or two blocks. `calibrate` sets it from
    /// [`super::CalibrationOptions::expected_turns`]. Default 10.
    pub expected_turns: u32,
    /// Largest plausible gyroscope scale error, fraction (as
    /// [`super::gyro::GyroScaleParams::max_scale_error`]): pieces join into a block when they
    /// make the expected turns within it. Default 0.04.
    pub max_scale_error: f64,
    /// A stop inside a block (see [`super::detect::stops`]): the rate, bias removed and averaged
    /// over 0.1 s, below this, °/s. Default 3 °/s (a still cube reads its noise, ~0.07 °/s; a
    /// stroke's rate ramps through it within ~0.1 s).
    pub stop_max_dps: f64,
    /// Shortest stop, s. Default 0.5 s (a stop shorter than that is a quick re-grip).
    pub stop_min_s: f64,
}

impl Default for DetectionParams {
    fn default() -> Self {
        Self {
            window_s: 0.5,
            static_gyro_std_dps: 1.0,
            static_gyro_max_dps: 6.0,
            static_rate_dev_dps: 0.5,
            static_acc_std_g: 0.015,
            static_acc_norm_tol_g: 0.1,
            static_min_s: 2.0,
            rotation_min_deg: 540.0,
            rotation_max_axis_angle_deg: 25.0,
            rotation_min_concentration: 0.8,
            free_min_s: 5.0,
            free_min_second_axis_deg: 180.0,
            face_window_s: 0.1,
            on_face_tol_g: 0.015,
            rotation_piece_min_deg: 90.0,
            expected_turns: 10,
            max_scale_error: 0.04,
            stop_max_dps: 3.0,
            stop_min_s: 0.5,
        }
    }
}

/// Trimmed means of one static block: what the accelerometer and gyroscope fits use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticStats {
    pub mean_acc_g: Vec3,
    pub mean_gyr_dps: Vec3,
    /// Per-axis standard deviation of the averaged accelerometer samples, g.
    pub std_acc_g: Vec3,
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
    let block = &samples[first..=last];
    let inside = |s: &&Sample| s.t_s >= t0 + trim && s.t_s <= t1 - trim;
    // A block shorter than a sample period: use its samples untrimmed.
    let use_all = !block.iter().any(|s| inside(&s));
    let chosen = || block.iter().filter(move |s| use_all || inside(s));
    let mut acc = [0.0; 3];
    let mut acc2 = [0.0; 3];
    let mut gyr = [0.0; 3];
    let mut n = 0usize;
    let mut tsum = 0.0;
    for s in chosen() {
        acc = add(acc, s.acc_g);
        gyr = add(gyr, s.gyr_dps);
        for (q, a) in acc2.iter_mut().zip(s.acc_g) {
            *q += a * a;
        }
        tsum += s.t_s;
        n += 1;
    }
    let k = 1.0 / n.max(1) as f64;
    let mean_acc_g = scale(acc, k);
    StaticStats {
        mean_acc_g,
        mean_gyr_dps: scale(gyr, k),
        std_acc_g: std::array::from_fn(|i| (acc2[i] * k - mean_acc_g[i] * mean_acc_g[i]).max(0.0).sqrt()),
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
                up,
                axis: b.axis,
                direction: b.direction,
                turns: b.turns,
                source: BlockSource::Explicit,
                ..Block::detected(b.kind, samples, first, last)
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
