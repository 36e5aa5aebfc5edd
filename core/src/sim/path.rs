//! The path compiled into a timeline: segments with start/end times, the path-following yaw
//! profile, and the activity quantities (gait level, speed, posture) blended smoothly across
//! transitions.
//!
//! Yaw profiles are smooth so the angular rate is continuous: a turn of angle Δ over duration
//! D follows `ψ = ψ₀ + Δ (u − sin 2πu / 2π)`, u = (t − t₀)/D — a raised-cosine rate profile that
//! starts and ends at zero rate, peak rate 2Δ/D. A door opening is an out-and-back excursion
//! `ψ = ψ₀ + A sin² πu`. Scalars (gait level, speed, …) change across a boundary with a
//! raised-cosine blend centred on it; that blend preserves each quantity's integral, so the
//! distance walked is exactly Σ speed × duration.

use super::gait::{GaitDemand, Subject};
use super::noise::{Stream, normal, rng};
use super::scenario::{PathElement, Posture, Scenario, ScenarioError, positive};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Duration over which a long straight leg brings the heading back onto the map direction after
/// a cut corner, s.
const CORNER_CORRECTION_S: f64 = 3.0;
/// Shortest turn the simulator produces, s (a faster "turn" is a jump, not a human turn).
const MIN_TURN_S: f64 = 0.3;
/// Gait level while opening a door (a shuffle step or two).
const DOOR_GAIT_LEVEL: f64 = 0.3;
/// A corner is never cut by more than this fraction of its angle.
const MAX_CUT_FRACTION: f64 = 0.25;

/// What the subject does during a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActivityKind {
    Walk,
    /// A walking turn (corner).
    Turn,
    /// A turn on the spot.
    TurnOnSpot,
    Stand,
    Sit,
    Lie,
    Door,
    StairsUp,
    StairsDown,
}

impl ActivityKind {
    /// Whether the subject is stepping (walking, turning, on stairs): the ambulation truth.
    pub fn ambulatory(self) -> bool {
        matches!(
            self,
            ActivityKind::Walk
                | ActivityKind::Turn
                | ActivityKind::TurnOnSpot
                | ActivityKind::StairsUp
                | ActivityKind::StairsDown
        )
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum YawProfile {
    Constant,
    /// Raised-cosine turn of `delta` over `dur` from the segment start.
    Turn {
        delta_deg: f64,
        dur_s: f64,
    },
    /// Out-and-back excursion of `amp` over `dur`.
    Bump {
        amp_deg: f64,
        dur_s: f64,
    },
}

/// Blended quantities, in this order.
const LEVEL: usize = 0;
const SPEED: usize = 1;
const CADENCE: usize = 2;
const ACC: usize = 3;
const PITCH: usize = 4;
const WANDER: usize = 5;
type Props = [f64; 6];

#[derive(Debug, Clone)]
pub(crate) struct Segment {
    pub t0_s: f64,
    pub t1_s: f64,
    pub kind: ActivityKind,
    pub indoor: bool,
    /// Distance walked at the segment start, m.
    pub s0_m: f64,
    /// Path yaw at the segment start, degrees.
    yaw0_deg: f64,
    profile: YawProfile,
    props: Props,
    /// Blend width at the segment's start boundary, s.
    ramp_in_s: f64,
    /// Index of the path element this segment came from.
    pub element: usize,
}

/// A turn of the path as the subject walked it (for the ground truth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathTurn {
    /// Index of the element in `scenario.path`.
    pub element: usize,
    pub start_s: f64,
    pub end_s: f64,
    /// The map's angle, degrees, positive = left.
    pub nominal_deg: f64,
    /// The angle actually turned (after corner cutting), degrees.
    pub actual_deg: f64,
    pub on_spot: bool,
}

/// One activity interval (for the ground truth; the ambulation detector's reference).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Activity {
    pub kind: ActivityKind,
    pub start_s: f64,
    pub end_s: f64,
    pub indoor: bool,
    /// Stepping (walk, turns, stairs)?
    pub ambulatory: bool,
    /// Index of the path element in `scenario.path`.
    pub element: usize,
}

/// The path-following state at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PathState {
    /// Path yaw (without gait sway), degrees, unwrapped, positive = left.
    pub yaw_deg: f64,
    /// Its rate, °/s.
    pub yaw_rate_dps: f64,
    /// Forward speed, m/s, and its rate of change, m/s².
    pub speed_m_s: f64,
    pub accel_m_s2: f64,
    pub demand: GaitDemand,
    /// Posture pitch (lean, sitting, lying), degrees.
    pub pitch_offset_deg: f64,
    /// Index of the segment containing the instant.
    pub segment: usize,
}

/// The compiled path.
#[derive(Debug, Clone)]
pub(crate) struct Timeline {
    pub segments: Vec<Segment>,
    pub duration_s: f64,
    pub turns: Vec<PathTurn>,
    cursor: usize,
}

fn props(kind: ActivityKind, s: &Subject) -> Props {
    let upright = s.lean_deg;
    let mut p = [0.0, 0.0, 1.0, 1.0, upright, 1.0];
    match kind {
        ActivityKind::Walk => {
            p[LEVEL] = 1.0;
            p[SPEED] = s.speed_m_s;
        }
        ActivityKind::Turn => {
            p[LEVEL] = 1.0;
            p[SPEED] = s.speed_m_s * s.turn_speed_factor;
        }
        ActivityKind::TurnOnSpot => p[LEVEL] = s.spot_turn_gait_level,
        ActivityKind::Stand => {}
        ActivityKind::Sit => p[PITCH] = -s.sit_pelvic_tilt_deg,
        ActivityKind::Lie => {
            p[PITCH] = -90.0;
            p[WANDER] = 0.0;
        }
        ActivityKind::Door => p[LEVEL] = DOOR_GAIT_LEVEL,
        ActivityKind::StairsUp | ActivityKind::StairsDown => {
            p[LEVEL] = 1.0;
            p[SPEED] = s.stairs_speed_m_s;
            p[CADENCE] = s.stairs_cadence_factor;
            p[ACC] = s.stairs_acc_factor;
            p[PITCH] += if kind == ActivityKind::StairsUp {
                s.stairs_lean_up_deg
            } else {
                s.stairs_lean_down_deg
            };
        }
    }
    p
}

/// Raised-cosine blend weight and its derivative with respect to u.
#[inline]
fn blend_weight(u: f64) -> (f64, f64) {
    let u = u.clamp(0.0, 1.0);
    (0.5 * (1.0 - (PI * u).cos()), 0.5 * PI * (PI * u).sin())
}

impl Timeline {
    /// Compiles the scenario's path (repeated or cut to `scenario.duration_s`).
    pub fn compile(sc: &Scenario) -> Result<Timeline, ScenarioError> {
        let s = &sc.subject;
        let mut rng = rng(sc.seed, Stream::Path);
        let limit = sc.duration_s.unwrap_or(f64::INFINITY);
        let mut segs: Vec<Segment> = Vec::new();
        let mut turns = Vec::new();
        let (mut t, mut yaw, mut dist) = (0.0_f64, sc.start_heading_deg, 0.0_f64);
        let mut indoor = false;
        // Heading offset (actual − map) left by the last cut corner.
        let mut offset = 0.0_f64;
        let mut pass = 0usize;
        'outer: loop {
            let t_pass_start = t;
            for (i, el) in sc.path.iter().enumerate() {
                if t >= limit {
                    break 'outer;
                }
                let field = |name: &str| format!("path[{i}].{name}");
                let (kind, dur, profile) = match el {
                    PathElement::Indoors => {
                        indoor = true;
                        continue;
                    }
                    PathElement::Outdoors => {
                        indoor = false;
                        continue;
                    }
                    PathElement::Walk { duration_s, distance_m } => {
                        let dur = match (duration_s, distance_m) {
                            (Some(d), None) => positive(field("duration_s"), *d)?,
                            (None, Some(m)) => positive(field("distance_m"), *m)? / s.speed_m_s,
                            _ => {
                                return Err(ScenarioError::new(
                                    format!("path[{i}]"),
                                    "a walk needs exactly one of duration_s and distance_m",
                                ));
                            }
                        };
                        let profile = if offset != 0.0 && dur >= s.corner_recover_s {
                            let p = YawProfile::Turn {
                                delta_deg: -offset,
                                dur_s: CORNER_CORRECTION_S.min(dur),
                            };
                            offset = 0.0;
                            p
                        } else {
                            YawProfile::Constant
                        };
                        (ActivityKind::Walk, dur, profile)
                    }
                    PathElement::Turn {
                        angle_deg,
                        on_spot,
                        duration_s,
                        rate_dps,
                    } => {
                        if !angle_deg.is_finite() || angle_deg.abs() > 3600.0 {
                            return Err(ScenarioError::new(
                                field("angle_deg"),
                                format!("must be a finite angle within ±3600°, got {angle_deg}"),
                            ));
                        }
                        let nominal = *angle_deg;
                        let actual = if *on_spot {
                            let a = nominal - offset;
                            offset = 0.0;
                            a
                        } else {
                            let mut cut = s.corner_cut_mean_deg;
                            if s.corner_cut_sd_deg > 0.0 {
                                cut += s.corner_cut_sd_deg * normal(&mut rng);
                            }
                            let lim = MAX_CUT_FRACTION * nominal.abs();
                            let eps = -nominal.signum() * cut.clamp(-lim, lim);
                            let a = nominal + eps - offset;
                            offset = eps;
                            a
                        };
                        let default_rate = if *on_spot {
                            s.spot_turn_rate_dps
                        } else {
                            s.walk_turn_rate_dps
                        };
                        let dur = match (duration_s, rate_dps) {
                            (Some(d), None) => positive(field("duration_s"), *d)?,
                            (None, Some(r)) => actual.abs() / positive(field("rate_dps"), *r)?,
                            (None, None) => actual.abs() / default_rate,
                            _ => {
                                return Err(ScenarioError::new(
                                    format!("path[{i}]"),
                                    "a turn takes at most one of duration_s and rate_dps",
                                ));
                            }
                        }
                        .max(MIN_TURN_S);
                        turns.push(PathTurn {
                            element: i,
                            start_s: t,
                            end_s: (t + dur).min(limit),
                            nominal_deg: nominal,
                            actual_deg: actual,
                            on_spot: *on_spot,
                        });
                        let kind = if *on_spot {
                            ActivityKind::TurnOnSpot
                        } else {
                            ActivityKind::Turn
                        };
                        (
                            kind,
                            dur,
                            YawProfile::Turn {
                                delta_deg: actual,
                                dur_s: dur,
                            },
                        )
                    }
                    PathElement::Pause { duration_s, posture } => {
                        let kind = match posture {
                            Posture::Stand => ActivityKind::Stand,
                            Posture::Sit => ActivityKind::Sit,
                            Posture::Lie => ActivityKind::Lie,
                        };
                        (kind, positive(field("duration_s"), *duration_s)?, YawProfile::Constant)
                    }
                    PathElement::Door {
                        side,
                        angle_deg,
                        duration_s,
                    } => {
                        let amp = match angle_deg {
                            Some(a) if a.is_finite() && a.abs() <= 180.0 => *a,
                            Some(a) => {
                                return Err(ScenarioError::new(
                                    field("angle_deg"),
                                    format!("must be a finite angle within ±180°, got {a}"),
                                ));
                            }
                            None => {
                                let a = s.door_rotation_deg + s.door_rotation_sd_deg * normal(&mut rng);
                                side.sign() * a.clamp(0.0, 120.0)
                            }
                        };
                        let dur = match duration_s {
                            Some(d) => positive(field("duration_s"), *d)?,
                            None => s.door_duration_s,
                        };
                        (
                            ActivityKind::Door,
                            dur,
                            YawProfile::Bump {
                                amp_deg: amp,
                                dur_s: dur,
                            },
                        )
                    }
                    PathElement::Stairs { steps, up } => {
                        if *steps == 0 {
                            return Err(ScenarioError::new(field("steps"), "must be at least 1"));
                        }
                        let cadence = s.step_frequency_hz * s.stairs_cadence_factor;
                        let kind = if *up {
                            ActivityKind::StairsUp
                        } else {
                            ActivityKind::StairsDown
                        };
                        (kind, *steps as f64 / cadence, YawProfile::Constant)
                    }
                };
                let props = props(kind, s);
                let t1 = (t + dur).min(limit);
                let ramp_in = match segs.last() {
                    Some(prev) => s.transition_s.min(prev.t1_s - prev.t0_s).min(t1 - t),
                    None => 0.0,
                };
                // A cut last segment keeps its shape (the profile uses the full duration).
                segs.push(Segment {
                    t0_s: t,
                    t1_s: t1,
                    kind,
                    indoor,
                    s0_m: dist,
                    yaw0_deg: yaw,
                    profile,
                    props,
                    ramp_in_s: ramp_in,
                    element: i,
                });
                yaw += match profile {
                    YawProfile::Turn { delta_deg, .. } => delta_deg,
                    _ => 0.0,
                };
                dist += props[SPEED] * (t1 - t);
                t = t1;
            }
            pass += 1;
            if t <= t_pass_start {
                return Err(ScenarioError::new(
                    "path",
                    "has no element with a duration (only indoors/outdoors markers)",
                ));
            }
            if !limit.is_finite() {
                break;
            }
            // Guard against absurd repetition counts (e.g. a 1 s path for 31 days is fine;
            // a runaway is not).
            if pass > 10_000_000 {
                return Err(ScenarioError::new(
                    "duration_s",
                    "needs too many repetitions of the path",
                ));
            }
        }
        // The last segment's exit blend would reach past the end: clamp ramps to half of the
        // shorter neighbour so consecutive blend windows never overlap.
        for k in 1..segs.len() {
            let a = segs[k - 1].t1_s - segs[k - 1].t0_s;
            let b = segs[k].t1_s - segs[k].t0_s;
            segs[k].ramp_in_s = segs[k].ramp_in_s.min(a).min(b);
        }
        for k in 0..segs.len() {
            let dur = segs[k].t1_s - segs[k].t0_s;
            let next = segs.get(k + 1).map(|n| n.ramp_in_s).unwrap_or(0.0);
            if segs[k].ramp_in_s + next > dur {
                let f = dur / (segs[k].ramp_in_s + next);
                segs[k].ramp_in_s *= f;
                if let Some(n) = segs.get_mut(k + 1) {
                    n.ramp_in_s *= f;
                }
            }
        }
        Ok(Timeline {
            duration_s: t,
            segments: segs,
            turns,
            cursor: 0,
        })
    }

    /// Total distance walked, m.
    #[cfg(test)]
    pub fn distance_m(&self) -> f64 {
        self.segments
            .last()
            .map(|s| s.s0_m + s.props[SPEED] * (s.t1_s - s.t0_s))
            .unwrap_or(0.0)
    }

    /// The activity intervals.
    pub fn activities(&self) -> Vec<Activity> {
        self.segments
            .iter()
            .map(|s| Activity {
                kind: s.kind,
                start_s: s.t0_s,
                end_s: s.t1_s,
                indoor: s.indoor,
                ambulatory: s.kind.ambulatory(),
                element: s.element,
            })
            .collect()
    }

    /// Distance ranges `(from, to, indoor)` of the segments, for placing magnetic anomalies.
    pub fn distance_ranges(&self) -> Vec<(f64, f64, bool)> {
        self.segments
            .iter()
            .map(|s| (s.s0_m, s.s0_m + s.props[SPEED] * (s.t1_s - s.t0_s), s.indoor))
            .collect()
    }

    fn locate(&mut self, t: f64) -> usize {
        let n = self.segments.len();
        if self.cursor >= n || self.segments[self.cursor].t0_s > t {
            self.cursor = 0;
        }
        while self.cursor + 1 < n && self.segments[self.cursor].t1_s <= t {
            self.cursor += 1;
        }
        self.cursor
    }

    /// The path state at `t` (cheap when `t` increases from call to call).
    pub fn eval(&mut self, t: f64) -> PathState {
        let i = self.locate(t);
        let seg = &self.segments[i];
        // Yaw profile.
        let tau = (t - seg.t0_s).max(0.0);
        let (dyaw, rate) = match seg.profile {
            YawProfile::Constant => (0.0, 0.0),
            YawProfile::Turn { delta_deg, dur_s } => {
                if tau >= dur_s {
                    (delta_deg, 0.0)
                } else {
                    let u = tau / dur_s;
                    (
                        delta_deg * (u - (2.0 * PI * u).sin() / (2.0 * PI)),
                        delta_deg / dur_s * (1.0 - (2.0 * PI * u).cos()),
                    )
                }
            }
            YawProfile::Bump { amp_deg, dur_s } => {
                if tau >= dur_s {
                    (0.0, 0.0)
                } else {
                    let u = tau / dur_s;
                    (
                        amp_deg * (PI * u).sin().powi(2),
                        amp_deg * PI / dur_s * (2.0 * PI * u).sin(),
                    )
                }
            }
        };
        // Blended scalars.
        let (p, dspeed) = {
            let r_in = seg.ramp_in_s;
            let next = self.segments.get(i + 1);
            let r_out = next.map(|n| n.ramp_in_s).unwrap_or(0.0);
            if i > 0 && r_in > 0.0 && t - seg.t0_s < 0.5 * r_in {
                let prev = &self.segments[i - 1];
                blend(&prev.props, &seg.props, (t - (seg.t0_s - 0.5 * r_in)) / r_in, r_in)
            } else if let Some(n) = next.filter(|_| r_out > 0.0 && seg.t1_s - t < 0.5 * r_out) {
                blend(&seg.props, &n.props, (t - (seg.t1_s - 0.5 * r_out)) / r_out, r_out)
            } else {
                (seg.props, 0.0)
            }
        };
        PathState {
            yaw_deg: seg.yaw0_deg + dyaw,
            yaw_rate_dps: rate,
            speed_m_s: p[SPEED],
            accel_m_s2: dspeed,
            demand: GaitDemand {
                level: p[LEVEL],
                cadence_factor: p[CADENCE],
                acc_factor: p[ACC],
                wander_factor: p[WANDER],
            },
            pitch_offset_deg: p[PITCH],
            segment: i,
        }
    }
}

/// Blends two property sets at u ∈ [0, 1] across a window of width `r_s`; also returns the
/// speed's time derivative.
fn blend(a: &Props, b: &Props, u: f64, r_s: f64) -> (Props, f64) {
    let (w, dw) = blend_weight(u);
    let mut p = [0.0; 6];
    for k in 0..6 {
        p[k] = a[k] + (b[k] - a[k]) * w;
    }
    (p, (b[SPEED] - a[SPEED]) * dw / r_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::Scenario;

    fn scenario(path: Vec<PathElement>) -> Scenario {
        let mut sc = crate::sim::presets::walk();
        sc.path = path;
        sc
    }

    #[test]
    fn turn_profile_reaches_the_angle_with_zero_end_rates() {
        let sc = scenario(vec![
            PathElement::Walk {
                duration_s: Some(5.0),
                distance_m: None,
            },
            PathElement::Turn {
                angle_deg: -90.0,
                on_spot: false,
                duration_s: Some(2.0),
                rate_dps: None,
            },
            PathElement::Walk {
                duration_s: Some(5.0),
                distance_m: None,
            },
        ]);
        let mut tl = Timeline::compile(&sc).unwrap();
        assert!((tl.duration_s - 12.0).abs() < 1e-12);
        let a = tl.eval(5.0);
        let mid = tl.eval(6.0);
        let b = tl.eval(7.0);
        assert!((a.yaw_deg - sc.start_heading_deg).abs() < 1e-9 && a.yaw_rate_dps.abs() < 1e-9);
        assert!((mid.yaw_deg - (sc.start_heading_deg - 45.0)).abs() < 1e-9);
        assert!((mid.yaw_rate_dps + 90.0).abs() < 1e-9, "peak = 2 × mean");
        assert!((b.yaw_deg - (sc.start_heading_deg - 90.0)).abs() < 1e-9 && b.yaw_rate_dps.abs() < 1e-9);
        // Distance: 5 s + 5 s at full speed and 2 s at the turn speed factor.
        let s = &sc.subject;
        let expect = 10.0 * s.speed_m_s + 2.0 * s.speed_m_s * s.turn_speed_factor;
        assert!((tl.distance_m() - expect).abs() < 1e-9);
    }

    #[test]
    fn corner_cutting_is_compensated_by_the_next_turn_or_a_long_leg() {
        let mut sc = scenario(vec![
            PathElement::Turn {
                angle_deg: -90.0,
                on_spot: false,
                duration_s: None,
                rate_dps: None,
            },
            PathElement::Walk {
                duration_s: Some(2.0),
                distance_m: None,
            },
            PathElement::Turn {
                angle_deg: 90.0,
                on_spot: false,
                duration_s: None,
                rate_dps: None,
            },
            PathElement::Walk {
                duration_s: Some(20.0),
                distance_m: None,
            },
        ]);
        sc.subject.corner_cut_mean_deg = 5.0;
        sc.subject.corner_cut_sd_deg = 0.0;
        let mut tl = Timeline::compile(&sc).unwrap();
        assert_eq!(tl.turns.len(), 2);
        // Right 90 cut to 85; the left turn then turns 90 − 5 (its own cut) + 5 (the carried
        // offset, here a right offset of +5 that must be undone) … net: heading on the map.
        assert!((tl.turns[0].actual_deg + 85.0).abs() < 1e-9);
        assert!((tl.turns[1].actual_deg - 80.0).abs() < 1e-9, "{:?}", tl.turns[1]);
        let end = tl.eval(tl.duration_s - 0.01);
        assert!(
            (end.yaw_deg - sc.start_heading_deg).abs() < 1e-9,
            "map heading regained after the long leg"
        );
    }

    #[test]
    fn blends_are_continuous_across_boundaries() {
        let sc = scenario(vec![
            PathElement::Pause {
                duration_s: 3.0,
                posture: Posture::Sit,
            },
            PathElement::Walk {
                duration_s: Some(3.0),
                distance_m: None,
            },
        ]);
        let mut tl = Timeline::compile(&sc).unwrap();
        let mut prev = tl.eval(0.0);
        let mut t = 0.0;
        while t < 6.0 {
            t += 0.001;
            let p = tl.eval(t);
            assert!((p.speed_m_s - prev.speed_m_s).abs() < 0.01);
            assert!((p.pitch_offset_deg - prev.pitch_offset_deg).abs() < 0.1);
            assert!((p.demand.level - prev.demand.level).abs() < 0.01);
            prev = p;
        }
    }

    #[test]
    fn errors_name_the_element_and_field() {
        let sc = scenario(vec![PathElement::Pause {
            duration_s: -1.0,
            posture: Posture::Stand,
        }]);
        let e = Timeline::compile(&sc).unwrap_err();
        assert_eq!(e.field, "path[0].duration_s");
        let sc = scenario(vec![PathElement::Walk {
            duration_s: Some(1.0),
            distance_m: Some(1.0),
        }]);
        assert_eq!(Timeline::compile(&sc).unwrap_err().field, "path[0]");
        let sc = scenario(vec![PathElement::Indoors]);
        assert_eq!(Timeline::compile(&sc).unwrap_err().field, "path");
    }

    #[test]
    fn duration_repeats_or_cuts_the_path() {
        let mut sc = scenario(vec![PathElement::Walk {
            duration_s: Some(10.0),
            distance_m: None,
        }]);
        sc.duration_s = Some(35.0);
        let tl = Timeline::compile(&sc).unwrap();
        assert_eq!(tl.segments.len(), 4);
        assert!((tl.duration_s - 35.0).abs() < 1e-12);
        sc.duration_s = Some(4.0);
        let tl = Timeline::compile(&sc).unwrap();
        assert_eq!(tl.segments.len(), 1);
        assert!((tl.duration_s - 4.0).abs() < 1e-12);
    }
}
