//! The reference path: what a map says a subject walking the validation course must do.
//!
//! A reference path is an ordered list of *legs* (walking straight, standing, climbing stairs —
//! anything during which the heading the map implies stays constant) and *turns* (a heading
//! change the map implies, signed, positive = left), each with an approximate duration. The
//! durations only need to be roughly right: Dynamic Time Warping ([`super::dtw`]) absorbs
//! differences in walking speed. From the path follow
//!
//! 1. the **reference heading profile** ([`ReferenceProfile::heading_deg`]): constant along
//!    legs, a smooth raised-cosine ramp through each turn (zero rate at both ends, like a human
//!    turn), sampled at a fixed rate; and
//! 2. the **reference events**: the eight counters ([`crate::counter::count_turns`], the very
//!    code that counts the measured turns) run on that profile — exactly the paper's procedure
//!    ("the counting algorithm was then applied on this reference data set").
//!
//! What the map does not know stays out of the reference on purpose: the body rotation while
//! opening a door, trunk sway, corner cutting. The paper's ground truth did not capture those
//! either, and they are part of what the error rate measures.
//!
//! JSON (`deny_unknown_fields`, so a misspelt field is an error, not a silently ignored one):
//!
//! ```json
//! {
//!   "name": "corridor loop",
//!   "walking_speed_m_s": 1.2,
//!   "turn_rate_dps": 60,
//!   "elements": [
//!     {"kind": "leg", "duration_s": 10, "label": "stand at the start"},
//!     {"kind": "leg", "distance_m": 25},
//!     {"kind": "turn", "angle_deg": -90},
//!     {"kind": "turn", "angle_deg": 180, "duration_s": 3}
//!   ]
//! }
//! ```

use crate::counter::{CounterParams, TurnEvent, count_turns};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Version of the reference-path JSON schema.
pub const PATH_SCHEMA_VERSION: u32 = 1;

/// Default speed used to turn a leg's `distance_m` into a duration, m/s. The paper's subjects
/// walked its ~1000 m path in 14.3 min including doors and stairs (≈ 1.17 m/s); 1.2 m/s is a
/// usual adult walking speed.
pub const DEFAULT_WALKING_SPEED_M_S: f64 = 1.2;

/// Default mean turn rate used when a turn has no `duration_s`, °/s: a walking 90° corner
/// takes about 1.5 s.
pub const DEFAULT_TURN_RATE_DPS: f64 = 60.0;

/// Default rate of the reference heading profile, Hz. Equal to the default alignment rate
/// ([`super::dtw::DEFAULT_ALIGN_RATE_HZ`]) so the profile is used for DTW as it is.
pub const DEFAULT_PROFILE_RATE_HZ: f64 = 5.0;

/// Longest reference path accepted, s (a day). Guards against a typo such as a leg of 1e9 s
/// allocating gigabytes for the profile.
pub const MAX_PATH_DURATION_S: f64 = 86_400.0;

/// A whole reference path, as read from JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferencePath {
    #[serde(default = "schema_version")]
    pub schema_version: u32,
    /// Short label used in reports.
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Speed for legs given by distance, m/s (default [`DEFAULT_WALKING_SPEED_M_S`]).
    #[serde(default = "default_speed")]
    pub walking_speed_m_s: f64,
    /// Mean rate for turns without a duration, °/s (default [`DEFAULT_TURN_RATE_DPS`]).
    #[serde(default = "default_turn_rate")]
    pub turn_rate_dps: f64,
    /// Heading at the start, degrees, positive = left (default 0). Only differences matter.
    #[serde(default)]
    pub start_heading_deg: f64,
    pub elements: Vec<PathElement>,
}

fn schema_version() -> u32 {
    PATH_SCHEMA_VERSION
}
fn default_speed() -> f64 {
    DEFAULT_WALKING_SPEED_M_S
}
fn default_turn_rate() -> f64 {
    DEFAULT_TURN_RATE_DPS
}

/// One element of a reference path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathElement {
    /// Constant heading: walking straight, standing, stairs, a door. Give `duration_s`, or
    /// `distance_m` (converted at `walking_speed_m_s`).
    Leg {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f64>,
        /// Free text (e.g. "stairs up", "door"), for people reading the file.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        label: Option<String>,
    },
    /// A heading change, degrees, positive = left (counter-clockwise seen from above).
    Turn {
        angle_deg: f64,
        /// Default `|angle_deg| / turn_rate_dps`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        label: Option<String>,
    },
}

/// Why a reference path is not usable: the file, the place in it and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// Not JSON, or JSON the format refuses (an unknown or missing field, a wrong type).
    #[error("{file}: not a valid reference path: {}", json_reason(.field.as_deref(), .reason))]
    Json {
        file: String,
        /// JSON path of the offending value, e.g. `elements[2].duraton_s` for a misspelt field
        /// of the third element; `None` when the text is not JSON to begin with (or the
        /// problem is the document as a whole).
        field: Option<String>,
        /// 1-based line of the problem in the text, where serde_json knows it.
        line: Option<u64>,
        /// serde_json's message (with its line and column).
        reason: String,
    },
    #[error("{file}: {field}: {reason}")]
    Invalid {
        file: String,
        /// JSON path of the offending value, e.g. `elements[3].duration_s`.
        field: String,
        reason: String,
    },
}

/// A turn of the path with the time the profile gives it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceTurn {
    /// Index of the element in `elements`.
    pub element: usize,
    pub start_s: f64,
    pub end_s: f64,
    /// Signed, degrees, positive = left.
    pub angle_deg: f64,
}

/// The reference heading profile and the reference events that follow from a path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceProfile {
    /// Sampling rate of `heading_deg`, Hz; sample k is at `k / rate_hz` s.
    pub rate_hz: f64,
    /// Expected heading, unwrapped, degrees, positive = left.
    pub heading_deg: Vec<f64>,
    /// Total duration of the path, s.
    pub duration_s: f64,
    /// The path's turns with their times.
    pub turns: Vec<ReferenceTurn>,
    /// The counters run on the profile: the events the map implies.
    pub events: Vec<TurnEvent>,
}

fn json_reason(field: Option<&str>, reason: &str) -> String {
    match field {
        Some(f) => format!("{f}: {reason}"),
        None => reason.to_string(),
    }
}

/// The JSON path of the value a deserialization error is about. serde_path_to_error gives the
/// path of the object being read; for an unknown or missing field the field itself is the
/// offending value, so its name (from serde's message) is appended. An element whose `kind` is
/// unknown names `elements[i].kind`. An empty path (the document as a whole) gives `None`.
fn json_field(path: &serde_path_to_error::Path, message: &str) -> Option<String> {
    let named = |prefix: &str| {
        let rest = message.strip_prefix(prefix)?;
        rest.split_once('`').map(|(name, _)| name.to_string())
    };
    let last = path.iter().next_back();
    let leaf = named("unknown field `")
        .or_else(|| named("missing field `"))
        .or_else(|| {
            // Only `PathElement` is an enum (tagged by `kind`) in the format.
            let in_element = matches!(last, Some(serde_path_to_error::Segment::Seq { .. }));
            (in_element && message.starts_with("unknown variant `")).then(|| "kind".to_string())
        });
    // A struct's unknown key is in the path already; a tagged element's is not (serde reads
    // the element whole before it looks at its fields).
    let leaf = leaf.filter(|l| !matches!(last, Some(serde_path_to_error::Segment::Map { key }) if key == l));
    // `elements[2].label`; a segment serde_path_to_error could not name (`?`, e.g. where the
    // text stops being JSON) ends the path.
    let mut base = String::new();
    for segment in path.iter() {
        match segment {
            serde_path_to_error::Segment::Seq { index } => base.push_str(&format!("[{index}]")),
            serde_path_to_error::Segment::Map { key } | serde_path_to_error::Segment::Enum { variant: key } => {
                if !base.is_empty() {
                    base.push('.');
                }
                base.push_str(key);
            }
            serde_path_to_error::Segment::Unknown => break,
        }
    }
    let base = (!base.is_empty()).then_some(base);
    match (base, leaf) {
        (Some(b), Some(l)) => Some(format!("{b}.{l}")),
        (Some(b), None) => Some(b),
        (None, l) => l,
    }
}

impl ReferencePath {
    /// Parses and checks a reference path. `file` names the input in every error, and every
    /// error about a value names its JSON path (e.g. `elements[2].duraton_s`).
    pub fn from_json(text: &str, file: &str) -> Result<Self, PathError> {
        let json_error = |field: Option<String>, e: serde_json::Error| PathError::Json {
            file: file.to_string(),
            field,
            line: (e.line() > 0).then_some(e.line() as u64),
            // serde_json's message carries line and column.
            reason: e.to_string(),
        };
        let mut de = serde_json::Deserializer::from_str(text);
        let path: ReferencePath = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let field = json_field(e.path(), &e.inner().to_string());
            json_error(field, e.into_inner())
        })?;
        // Trailing characters after the document (as `serde_json::from_str` refuses them).
        de.end().map_err(|e| json_error(None, e))?;
        path.validate(file)?;
        Ok(path)
    }

    /// Pretty JSON (the documented format).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// Checks every value; the first problem is returned with its JSON path.
    pub fn validate(&self, file: &str) -> Result<(), PathError> {
        let bad = |field: String, reason: &str| PathError::Invalid {
            file: file.to_string(),
            field,
            reason: reason.to_string(),
        };
        if self.schema_version != PATH_SCHEMA_VERSION {
            return Err(bad(
                "schema_version".into(),
                &format!(
                    "version {} is not supported (expected {PATH_SCHEMA_VERSION})",
                    self.schema_version
                ),
            ));
        }
        if !(self.walking_speed_m_s.is_finite() && self.walking_speed_m_s > 0.0) {
            return Err(bad("walking_speed_m_s".into(), "must be a positive number"));
        }
        if !(self.turn_rate_dps.is_finite() && self.turn_rate_dps > 0.0) {
            return Err(bad("turn_rate_dps".into(), "must be a positive number"));
        }
        if !self.start_heading_deg.is_finite() {
            return Err(bad("start_heading_deg".into(), "must be a finite number"));
        }
        if self.elements.is_empty() {
            return Err(bad("elements".into(), "the path has no elements"));
        }
        let mut total = 0.0;
        for (i, e) in self.elements.iter().enumerate() {
            let f = |name: &str| format!("elements[{i}].{name}");
            match e {
                PathElement::Leg {
                    duration_s, distance_m, ..
                } => match (duration_s, distance_m) {
                    (Some(_), Some(_)) => {
                        return Err(bad(format!("elements[{i}]"), "give duration_s or distance_m, not both"));
                    }
                    (None, None) => {
                        return Err(bad(format!("elements[{i}]"), "a leg needs duration_s or distance_m"));
                    }
                    (Some(d), None) if !(d.is_finite() && *d > 0.0) => {
                        return Err(bad(f("duration_s"), "must be a positive number of seconds"));
                    }
                    (None, Some(d)) if !(d.is_finite() && *d > 0.0) => {
                        return Err(bad(f("distance_m"), "must be a positive number of metres"));
                    }
                    _ => {}
                },
                PathElement::Turn {
                    angle_deg, duration_s, ..
                } => {
                    if !(angle_deg.is_finite() && *angle_deg != 0.0) {
                        return Err(bad(
                            f("angle_deg"),
                            "must be a non-zero finite number (positive = left)",
                        ));
                    }
                    if let Some(d) = duration_s
                        && !(d.is_finite() && *d > 0.0)
                    {
                        return Err(bad(f("duration_s"), "must be a positive number of seconds"));
                    }
                }
            }
            total += self.element_duration_s(e);
        }
        if total > MAX_PATH_DURATION_S {
            return Err(bad(
                "elements".into(),
                &format!("the path lasts {total:.0} s, more than the {MAX_PATH_DURATION_S:.0} s accepted"),
            ));
        }
        Ok(())
    }

    /// Duration of one element, s (validated paths only).
    pub fn element_duration_s(&self, e: &PathElement) -> f64 {
        match e {
            PathElement::Leg {
                duration_s: Some(d), ..
            } => *d,
            PathElement::Leg {
                distance_m: Some(m), ..
            } => m / self.walking_speed_m_s,
            PathElement::Leg { .. } => 0.0,
            PathElement::Turn {
                angle_deg, duration_s, ..
            } => duration_s.unwrap_or(angle_deg.abs() / self.turn_rate_dps),
        }
    }

    /// Total duration, s.
    pub fn duration_s(&self) -> f64 {
        self.elements.iter().map(|e| self.element_duration_s(e)).sum()
    }

    /// The heading profile at `rate_hz` and the events the counters find on it.
    pub fn profile(&self, rate_hz: f64, counter: &CounterParams) -> ReferenceProfile {
        let rate_hz = if rate_hz.is_finite() && rate_hz > 0.0 {
            rate_hz
        } else {
            DEFAULT_PROFILE_RATE_HZ
        };
        let duration_s = self.duration_s();
        // Element start times and headings.
        let mut turns = Vec::new();
        let mut spans = Vec::with_capacity(self.elements.len());
        let (mut t, mut h) = (0.0, self.start_heading_deg);
        for (i, e) in self.elements.iter().enumerate() {
            let d = self.element_duration_s(e);
            let delta = match e {
                PathElement::Turn { angle_deg, .. } => {
                    turns.push(ReferenceTurn {
                        element: i,
                        start_s: t,
                        end_s: t + d,
                        angle_deg: *angle_deg,
                    });
                    *angle_deg
                }
                PathElement::Leg { .. } => 0.0,
            };
            spans.push((t, d, h, delta));
            t += d;
            h += delta;
        }
        let n = (duration_s * rate_hz).floor() as usize + 1;
        let mut heading_deg = Vec::with_capacity(n);
        let mut k_span = 0;
        for k in 0..n {
            let tk = k as f64 / rate_hz;
            while k_span + 1 < spans.len() && tk >= spans[k_span].0 + spans[k_span].1 {
                k_span += 1;
            }
            let (t0, d, h0, delta) = spans[k_span];
            let u = if d > 0.0 { ((tk - t0) / d).clamp(0.0, 1.0) } else { 1.0 };
            heading_deg.push(h0 + delta * raised_cosine(u));
        }
        let times: Vec<f64> = (0..n).map(|k| k as f64 / rate_hz).collect();
        let events = count_turns(&times, &heading_deg, counter);
        ReferenceProfile {
            rate_hz,
            heading_deg,
            duration_s,
            turns,
            events,
        }
    }
}

/// Fraction of a turn completed at fraction `u` of its duration: `u − sin(2πu)/2π`, whose rate
/// is a raised cosine (zero at both ends, peak twice the mean in the middle).
fn raised_cosine(u: f64) -> f64 {
    u - (2.0 * PI * u).sin() / (2.0 * PI)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counter::Direction;

    fn leg(d: f64) -> PathElement {
        PathElement::Leg {
            duration_s: Some(d),
            distance_m: None,
            label: None,
        }
    }
    fn turn(a: f64) -> PathElement {
        PathElement::Turn {
            angle_deg: a,
            duration_s: None,
            label: None,
        }
    }
    fn path(elements: Vec<PathElement>) -> ReferencePath {
        ReferencePath {
            schema_version: PATH_SCHEMA_VERSION,
            name: "t".into(),
            description: String::new(),
            walking_speed_m_s: DEFAULT_WALKING_SPEED_M_S,
            turn_rate_dps: DEFAULT_TURN_RATE_DPS,
            start_heading_deg: 0.0,
            elements,
        }
    }

    #[test]
    fn profile_follows_the_legs_and_turns() {
        let p = path(vec![leg(10.0), turn(-90.0), leg(5.0), turn(180.0)]);
        assert_eq!(p.duration_s(), 10.0 + 1.5 + 5.0 + 3.0);
        let prof = p.profile(4.0, &CounterParams::default());
        assert_eq!(prof.heading_deg.len(), 79);
        assert_eq!(prof.heading_deg[20], 0.0);
        // Middle of the right turn (t = 10.75 s): half way.
        assert!((prof.heading_deg[43] - (-45.0)).abs() < 1e-9);
        assert!((prof.heading_deg[66] - (-90.0)).abs() < 1e-9);
        assert!((prof.heading_deg[78] - 90.0).abs() < 1e-9);
        assert_eq!(prof.turns.len(), 2);
        assert_eq!(prof.turns[1].start_s, 16.5);
        // Events: a right 90, then the left 180 gives one left 180 and two left 90s.
        let lv = |l, d| {
            prof.events
                .iter()
                .filter(|e| e.level_deg == l && e.direction == d)
                .count()
        };
        assert_eq!(lv(90, Direction::Right), 1);
        assert_eq!(lv(90, Direction::Left), 2);
        assert_eq!(lv(180, Direction::Left), 1);
        assert_eq!(lv(180, Direction::Right), 0);
        assert_eq!(prof.events.len(), 4);
    }

    #[test]
    fn distance_legs_use_the_walking_speed_and_turns_the_turn_rate() {
        let mut p = path(vec![
            PathElement::Leg {
                duration_s: None,
                distance_m: Some(24.0),
                label: None,
            },
            turn(45.0),
        ]);
        p.walking_speed_m_s = 1.5;
        p.turn_rate_dps = 30.0;
        assert_eq!(p.duration_s(), 16.0 + 1.5);
    }

    #[test]
    fn json_round_trip_and_documented_example() {
        let text = r#"{
          "name": "corridor loop",
          "walking_speed_m_s": 1.2,
          "turn_rate_dps": 60,
          "elements": [
            {"kind": "leg", "duration_s": 10, "label": "stand at the start"},
            {"kind": "leg", "distance_m": 25},
            {"kind": "turn", "angle_deg": -90},
            {"kind": "turn", "angle_deg": 180, "duration_s": 3}
          ]
        }"#;
        let p = ReferencePath::from_json(text, "loop.json").unwrap();
        assert_eq!(p.elements.len(), 4);
        let back = ReferencePath::from_json(&p.to_json(), "again").unwrap();
        assert_eq!(p, back);
    }

    /// Which `field` a refused path names, and its reason.
    fn json_refusal(text: &str) -> (Option<String>, Option<u64>, String) {
        match ReferencePath::from_json(text, "p.json").unwrap_err() {
            PathError::Json {
                file,
                field,
                line,
                reason,
            } => {
                assert_eq!(file, "p.json");
                (field, line, reason)
            }
            other => panic!("not a JSON refusal: {other}"),
        }
    }

    /// docs/validation.md: every error names the JSON path of the value — a misspelt field
    /// too, not only the values `validate` checks (serde's "unknown field …
    /// at line 13 column 4" named no path, and the server's 422 issue had no `field`).
    #[test]
    fn json_errors_name_the_json_path() {
        let text = r#"{
          "name": "corridor loop",
          "elements": [
            {"kind": "leg", "duration_s": 10},
            {"kind": "turn", "angle_deg": -90},
            {"kind": "leg", "duraton_s": 5}
          ]
        }"#;
        let (field, line, reason) = json_refusal(text);
        assert_eq!(field.as_deref(), Some("elements[2].duraton_s"), "{reason}");
        // serde_json reads a tagged element whole, so it places the problem at the element's
        // end (line 7 here), not at the field.
        assert!(matches!(line, Some(6 | 7)), "{reason}");
        assert!(reason.contains("unknown field `duraton_s`"), "{reason}");
        for accepted in ["`duration_s`", "`distance_m`", "`label`"] {
            assert!(reason.contains(accepted), "{reason}");
        }
        let e = ReferencePath::from_json(text, "p.json").unwrap_err().to_string();
        assert!(
            e.starts_with("p.json: ") && e.contains("elements[2].duraton_s: unknown field"),
            "{e}"
        );

        let cases = [
            (
                r#"{"name":"x","nmae":"y","elements":[]}"#,
                Some("nmae"),
                "unknown field",
            ),
            (
                r#"{"elements":[{"kind":"leg","duration_s":1}]}"#,
                Some("name"),
                "missing field",
            ),
            (
                r#"{"name":"x","elements":[{"kind":"turn"}]}"#,
                Some("elements[0].angle_deg"),
                "missing field",
            ),
            (
                r#"{"name":"x","elements":[{"duration_s":1}]}"#,
                Some("elements[0].kind"),
                "missing field",
            ),
            (
                r#"{"name":"x","elements":[{"kind":"trun","angle_deg":9}]}"#,
                Some("elements[0].kind"),
                "unknown variant",
            ),
            (
                r#"{"name":"x","walking_speed_m_s":"fast","elements":[]}"#,
                Some("walking_speed_m_s"),
                "invalid type",
            ),
            (
                r#"{"name":"x","elements":[{"kind":"leg","duration_s":1},{"kind":"leg","duration_s":"5"}]}"#,
                Some("elements[1]"),
                "invalid type",
            ),
            (r#"{"name":"x","elements":{}}"#, Some("elements"), "invalid type"),
            ("not json", None, "expected"),
            ("{", None, "EOF"),
            (
                r#"{"name":"x","elements":[{"kind":"leg","duration_s":1},"#,
                Some("elements"),
                "EOF",
            ),
        ];
        for (text, want, why) in cases {
            let (field, _, reason) = json_refusal(text);
            assert_eq!(field.as_deref(), want, "{text}: {reason}");
            assert!(reason.contains(why), "{text}: {reason}");
        }
    }

    #[test]
    fn bad_paths_name_the_field_and_reason() {
        let err = |text: &str| ReferencePath::from_json(text, "p.json").unwrap_err().to_string();
        let e = err(r#"{"name":"x","elements":[{"kind":"leg","duration_s":5},{"kind":"turn","angle_deg":0}]}"#);
        assert!(e.contains("p.json") && e.contains("elements[1].angle_deg"), "{e}");
        let e = err(r#"{"name":"x","elements":[{"kind":"leg"}]}"#);
        assert!(
            e.contains("elements[0]") && e.contains("duration_s or distance_m"),
            "{e}"
        );
        let e = err(r#"{"name":"x","elements":[{"kind":"leg","duration_s":-1}]}"#);
        assert!(e.contains("elements[0].duration_s"), "{e}");
        let e = err(r#"{"name":"x","elements":[{"kind":"leg","duration":5}]}"#);
        assert!(e.contains("unknown field") && e.contains("line"), "{e}");
        assert!(e.contains("elements[0].duration:"), "{e}");
        let e = err(r#"{"name":"x","elements":[{"kind":"leg","duration_s":5}]} x"#);
        assert!(e.contains("trailing characters"), "{e}");
        let e = err(r#"{"name":"x","elements":[]}"#);
        assert!(e.contains("no elements"), "{e}");
        let e = err(r#"{"name":"x","walking_speed_m_s":0,"elements":[{"kind":"leg","distance_m":5}]}"#);
        assert!(e.contains("walking_speed_m_s"), "{e}");
        let e = err(r#"{"name":"x","elements":[{"kind":"leg","duration_s":1e9}]}"#);
        assert!(e.contains("more than"), "{e}");
        let e = err(r#"{"name":"x","schema_version":7,"elements":[{"kind":"leg","duration_s":1}]}"#);
        assert!(e.contains("schema_version"), "{e}");
    }
}
