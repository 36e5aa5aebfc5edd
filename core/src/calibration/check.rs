//! What an operator needs to get a session right the first time: every block on a time line
//! with its verdict, and which protocol step to repeat (`rotometer calibrate --check`, the
//! dashboard's device page). Built from the quality report, so a stored profile's report shows
//! the same time line.

use super::blocks::{Axis, BlockKind, Edge, Face, RotationDirection};
use super::quality::{QualityReport, Reason, ReasonCode};
use serde::{Deserialize, Serialize};

/// How one block fared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockVerdict {
    /// Used by a fit, nothing to say.
    Ok,
    /// Used, or left out on purpose, with a note.
    Warning,
    /// A fatal finding about this block.
    Failed,
    /// Not used by any fit (a transition), nothing wrong with it.
    Unused,
}

/// One block on the time line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimelineEntry {
    /// Index in the report's `blocks`.
    pub block: usize,
    pub kind: BlockKind,
    pub start_s: f64,
    pub end_s: f64,
    /// Static: the face up; rotation: the face it turned on, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up: Option<Face>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<RotationDirection>,
    /// Rotation: turns as measured by the uncalibrated gyroscope.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turns: Option<f64>,
    /// Rotation: calibrated angle minus the whole turns, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_edge: Option<Edge>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_edge: Option<Edge>,
    /// Entered a fit (accelerometer, gyroscope bias or scale, magnetometer).
    pub used: bool,
    pub verdict: BlockVerdict,
    /// The findings about this block (codes and messages).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reasons: Vec<ReasonCode>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// A protocol step (docs/calibration.md "Doing a session") to do again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepeatStep {
    /// 1 = six faces, 2 = ten turns each way about an axis, 3 = free rotation; 0 = the whole
    /// session.
    pub step: u8,
    /// Step 2: the axis to turn about.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// False for advice that would improve a session that passed (or a part that is optional,
    /// like the magnetometer without `--require-magnetometer`).
    pub required: bool,
    /// The blocks concerned.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub blocks: Vec<usize>,
    /// What to do, and why.
    pub message: String,
}

/// What `rotometer calibrate --check --json` prints: the verdicts, the time line and the steps
/// to repeat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionCheck {
    /// The session file.
    pub session: String,
    pub passed: bool,
    pub accelerometer_passed: bool,
    pub gyroscope_passed: bool,
    pub magnetometer_passed: bool,
    pub samples: usize,
    pub duration_s: f64,
    pub timeline: Vec<TimelineEntry>,
    pub repeat: Vec<RepeatStep>,
    /// Every finding (those about a block are in the time line too).
    pub reasons: Vec<Reason>,
}

/// The check of a report (its stored time line, or one built from its blocks).
pub fn session_check(r: &QualityReport, session: &str) -> SessionCheck {
    SessionCheck {
        session: session.to_string(),
        passed: r.verdict.passed,
        accelerometer_passed: r.verdict.accelerometer_passed,
        gyroscope_passed: r.verdict.gyroscope_passed,
        magnetometer_passed: r.verdict.magnetometer_passed,
        samples: r.samples,
        duration_s: r.duration_s,
        timeline: if r.timeline.is_empty() {
            timeline(r)
        } else {
            r.timeline.clone()
        },
        repeat: if r.repeat.is_empty() {
            repeat_steps(r)
        } else {
            r.repeat.clone()
        },
        reasons: r.verdict.reasons.clone(),
    }
}

/// The time line of a report's blocks.
pub fn timeline(r: &QualityReport) -> Vec<TimelineEntry> {
    r.blocks
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let reasons: Vec<&Reason> = r.verdict.reasons.iter().filter(|x| x.block == Some(i)).collect();
            let turn = r.gyroscope.turns.iter().find(|t| t.block == i);
            let used = match b.kind {
                BlockKind::Static => true,
                BlockKind::Rotation => turn.is_some_and(|t| t.used),
                BlockKind::FreeRotation => r.magnetometer.as_ref().is_some_and(|m| m.samples > 0),
                BlockKind::Transition => false,
            };
            let verdict = if reasons.iter().any(|x| x.fatal) {
                BlockVerdict::Failed
            } else if !reasons.is_empty() || (b.kind == BlockKind::Rotation && !used) {
                BlockVerdict::Warning
            } else if used {
                BlockVerdict::Ok
            } else {
                BlockVerdict::Unused
            };
            let reason = (!reasons.is_empty()).then(|| {
                reasons
                    .iter()
                    .map(|x| x.message.as_str())
                    .collect::<Vec<_>>()
                    .join("; ")
            });
            TimelineEntry {
                block: i,
                kind: b.kind,
                start_s: b.start_s,
                end_s: b.end_s,
                up: b.up,
                axis: b.axis,
                direction: b.direction,
                turns: turn.map(|t| t.measured_turns),
                error_deg: turn.map(|t| t.error_deg),
                start_edge: b.start_edge,
                end_edge: b.end_edge,
                used,
                verdict,
                reasons: reasons.iter().map(|x| x.code).collect(),
                reason,
            }
        })
        .collect()
}

/// The protocol step a finding asks to repeat.
fn step_of(code: ReasonCode) -> Option<u8> {
    use ReasonCode::*;
    match code {
        NoStaticBlocks => Some(0),
        MissingFace | FaceResidual | GResidual | FaceTilted => Some(1),
        MissingRotation | TurnCount | TurnResidual | WrongDirection | DoubtfulBlock | RotationAxisTilt | BlockCut => {
            Some(2)
        }
        NoFreeRotation | MagTooFewSamples | MagCoverage | MagFitResidual | MagFitFailed => Some(3),
        // Not a handling problem: the device, the place or an explicit block list.
        BlockMismatch | NoGyroscope | BiasUnstable | MagFieldStrength | SoftIronFailed => None,
    }
}

/// Which steps to repeat: every fatal finding's step (per axis for the turns), and as advice
/// the steps of notes that mean a part was weak (a doubtful block left out, the magnetometer
/// not passed).
pub fn repeat_steps(r: &QualityReport) -> Vec<RepeatStep> {
    let mut out: Vec<RepeatStep> = Vec::new();
    let advice = |code: ReasonCode| matches!(code, ReasonCode::DoubtfulBlock) || is_mag(code);
    for reason in &r.verdict.reasons {
        let Some(step) = step_of(reason.code) else { continue };
        if !reason.fatal && !advice(reason.code) {
            continue;
        }
        let axis = if step == 2 {
            reason
                .axis
                .or_else(|| reason.block.and_then(|b| r.blocks.get(b)).and_then(|b| b.axis))
        } else {
            None
        };
        let required = reason.fatal;
        match out.iter_mut().find(|s| s.step == step && s.axis == axis) {
            Some(s) => {
                s.required |= required;
                s.blocks.extend(reason.block);
            }
            None => out.push(RepeatStep {
                step,
                axis,
                required,
                blocks: reason.block.into_iter().collect(),
                message: String::new(),
            }),
        }
    }
    if out.iter().any(|s| s.step == 0) {
        out.retain(|s| s.step == 0);
    }
    for s in &mut out {
        s.blocks.sort_unstable();
        s.blocks.dedup();
        let codes: Vec<ReasonCode> = r
            .verdict
            .reasons
            .iter()
            .filter(|x| {
                step_of(x.code) == Some(s.step)
                    && (s.step != 2
                        || x.axis
                            .or_else(|| x.block.and_then(|b| r.blocks.get(b)).and_then(|b| b.axis))
                            == s.axis)
            })
            .map(|x| x.code)
            .collect();
        s.message = step_message(s, &codes);
    }
    out.sort_by_key(|s| (s.step, s.axis));
    out
}

fn is_mag(code: ReasonCode) -> bool {
    matches!(
        code,
        ReasonCode::NoFreeRotation
            | ReasonCode::MagTooFewSamples
            | ReasonCode::MagCoverage
            | ReasonCode::MagFitResidual
            | ReasonCode::MagFitFailed
    )
}

fn step_message(s: &RepeatStep, codes: &[ReasonCode]) -> String {
    use ReasonCode::*;
    let blocks = if s.blocks.is_empty() {
        String::new()
    } else {
        format!(
            " (block{} {})",
            if s.blocks.len() > 1 { "s" } else { "" },
            s.blocks.iter().map(|b| b.to_string()).collect::<Vec<_>>().join(", ")
        )
    };
    let lead = if s.required { "repeat" } else { "advice: repeat" };
    match s.step {
        0 => format!("{lead} the whole session: no static block was found (is this a calibration session?)"),
        1 => {
            let why = if codes.contains(&FaceResidual) {
                "on a level table (check it with a spirit level) and with the cube's faces flat on it"
            } else if codes.contains(&MissingFace) {
                "with every face down once, at least 3 s each"
            } else {
                "keeping the cube still for at least 3 s on each face"
            };
            format!("{lead} step 1, the six faces, {why}{blocks}")
        }
        2 => {
            let axis = s.axis.map(|a| a.name()).unwrap_or("the failing axis");
            let why = if codes.contains(&TurnCount) {
                "count exactly ten whole turns each way"
            } else if codes.contains(&DoubtfulBlock) {
                "a block took in handling: stop on the line and wait 3 s before lifting the cube"
            } else if codes.contains(&MissingRotation) {
                "ten turns each way, then wait 3 s"
            } else {
                "start and stop on the line, the cube flat on the table, and wait 3 s after each block"
            };
            format!("{lead} step 2, ten turns each way about {axis} with {axis} up ({why}){blocks}")
        }
        _ => format!(
            "{lead} step 3, the free rotation: 15–20 s tumbling the cube in all directions, away from metal{}{blocks}",
            if s.required {
                ""
            } else {
                " (the magnetometer did not pass; MARG will not be the default)"
            }
        ),
    }
}

/// The `--check` listing: the time line as a table and the steps to repeat.
pub fn render(r: &QualityReport, source: &str) -> String {
    let mut s = String::new();
    let part = |ok: bool| if ok { "passed" } else { "FAILED" };
    s.push_str(&format!(
        "{source}: {} samples, {:.1} s — {} (accelerometer {}, gyroscope {}, magnetometer {})\n",
        r.samples,
        r.duration_s,
        if r.verdict.passed { "PASSED" } else { "FAILED" },
        part(r.verdict.accelerometer_passed),
        part(r.verdict.gyroscope_passed),
        match &r.magnetometer {
            None => "none",
            Some(_) if r.verdict.magnetometer_passed => "passed",
            Some(_) => "not passed",
        }
    ));
    s.push_str("block   start s    end s  kind           what          turns   error°  edges              verdict\n");
    let entries = if r.timeline.is_empty() {
        timeline(r)
    } else {
        r.timeline.clone()
    };
    for e in &entries {
        let what = match e.kind {
            BlockKind::Static => e.up.map(|f| format!("{f} up")).unwrap_or_default(),
            BlockKind::Rotation => match (e.axis, e.direction) {
                (Some(a), Some(d)) => format!(
                    "{}{a}{}",
                    if d.sign() > 0.0 { '+' } else { '-' },
                    e.up.map(|f| format!(", {f} up")).unwrap_or_default()
                ),
                _ => String::new(),
            },
            _ => String::new(),
        };
        let kind = serde_json::to_value(e.kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let edges = match (e.start_edge, e.end_edge) {
            (Some(a), Some(b)) => format!("{}/{}", a.name(), b.name()),
            _ => String::new(),
        };
        let verdict = match e.verdict {
            BlockVerdict::Ok => "ok",
            BlockVerdict::Warning => "WARNING",
            BlockVerdict::Failed => "FAILED",
            BlockVerdict::Unused => "-",
        };
        s.push_str(&format!(
            "{:>5} {:>9.2} {:>8.2}  {:<14} {:<12} {:>6} {:>8}  {:<18} {}\n",
            e.block,
            e.start_s,
            e.end_s,
            kind,
            what,
            e.turns.map(|t| format!("{t:.2}")).unwrap_or_default(),
            e.error_deg.map(|x| format!("{x:+.1}")).unwrap_or_default(),
            edges,
            verdict
        ));
        if let Some(reason) = &e.reason {
            s.push_str(&format!("      └ {reason}\n"));
        }
    }
    for x in r.verdict.reasons.iter().filter(|x| x.block.is_none()) {
        s.push_str(&format!("{} {}\n", if x.fatal { "FAIL:" } else { "note:" }, x.message));
    }
    let steps = if r.repeat.is_empty() {
        repeat_steps(r)
    } else {
        r.repeat.clone()
    };
    if steps.is_empty() {
        s.push_str("nothing to repeat\n");
    }
    for st in &steps {
        s.push_str(&format!("{}\n", st.message));
    }
    s
}
