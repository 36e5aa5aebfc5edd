//! The reference a walking detector is scored against: walking bouts and, optionally, turns.
//!
//! Two layouts are read. The plain one, for anyone's own annotations:
//! `{"walking_bouts": [[start_s, end_s], ...], "turns": [{"start": s, "end": s, "angle_deg": a}]}`
//! (`turns` optional; positive angle = left). And the Mobilise-D layout of the shared
//! recordings, `{"standards": {"INDIP": {"walking_bouts": ..., "turns": ...}, "Stereophoto": ...}}`,
//! from which one standard is chosen by name (by default INDIP, else the first one present).
//! Times are seconds from the recording's first sample, as in the analysis report.

use serde_json::Value;

/// One reference turn.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ReferenceTurn {
    pub start_s: f64,
    pub end_s: f64,
    /// Signed angle, degrees: positive = left (counter-clockwise seen from above).
    pub angle_deg: f64,
}

/// Reference walking bouts (and turns) of one recording.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WalkingReference {
    /// The standard the bouts come from (`None` for the plain layout).
    pub standard: Option<String>,
    pub walking_bouts: Vec<(f64, f64)>,
    pub turns: Vec<ReferenceTurn>,
}

/// Why a reference file cannot be used; names the JSON path of the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct ReferenceError {
    pub path: String,
    pub reason: String,
}

fn err<T>(path: impl Into<String>, reason: impl Into<String>) -> Result<T, ReferenceError> {
    Err(ReferenceError {
        path: path.into(),
        reason: reason.into(),
    })
}

/// The standard preferred when none is named: INDIP is Mobilise-D's reference system.
const DEFAULT_STANDARD: &str = "INDIP";

impl WalkingReference {
    /// Parses a reference document; `standard` picks one of `standards.*` (ignored, and an
    /// error if given, for the plain layout).
    pub fn from_json(text: &str, standard: Option<&str>) -> Result<Self, ReferenceError> {
        let v: Value = serde_json::from_str(text).or_else(|e| err("$", format!("not JSON: {e}")))?;
        if !v.is_object() {
            return err("$", "expected a JSON object with 'walking_bouts' or 'standards'");
        }
        if let Some(standards) = v.get("standards") {
            let Some(map) = standards.as_object() else {
                return err("$.standards", "expected an object of standards");
            };
            let name = match standard {
                Some(s) => s.to_string(),
                None if map.contains_key(DEFAULT_STANDARD) => DEFAULT_STANDARD.to_string(),
                None => match map.keys().next() {
                    Some(k) => k.clone(),
                    None => return err("$.standards", "no standard in the file"),
                },
            };
            let Some(std_v) = map.get(&name) else {
                let names: Vec<&str> = map.keys().map(String::as_str).collect();
                return err(
                    format!("$.standards.{name}"),
                    format!("no such standard (the file has: {})", names.join(", ")),
                );
            };
            let base = format!("$.standards.{name}");
            return Ok(Self {
                walking_bouts: bouts(std_v.get("walking_bouts"), &format!("{base}.walking_bouts"))?,
                turns: turns(std_v.get("turns"), &format!("{base}.turns"))?,
                standard: Some(name),
            });
        }
        if let Some(s) = standard {
            return err(
                "$",
                format!("standard '{s}' asked for, but the file has no 'standards'"),
            );
        }
        Ok(Self {
            standard: None,
            walking_bouts: bouts(v.get("walking_bouts"), "$.walking_bouts")?,
            turns: turns(v.get("turns"), "$.turns")?,
        })
    }

    /// Total reference walking time, s.
    pub fn walking_s(&self) -> f64 {
        super::union(&self.walking_bouts).iter().map(|(a, b)| b - a).sum()
    }
}

fn number(v: &Value, path: &str) -> Result<f64, ReferenceError> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => err(path, format!("expected a finite number of seconds, got {v}")),
    }
}

fn bouts(v: Option<&Value>, path: &str) -> Result<Vec<(f64, f64)>, ReferenceError> {
    let Some(v) = v else {
        return err(path, "missing (expected [[start_s, end_s], ...])");
    };
    let Some(arr) = v.as_array() else {
        return err(path, "expected an array of [start_s, end_s] pairs");
    };
    let mut out = Vec::with_capacity(arr.len());
    for (i, b) in arr.iter().enumerate() {
        let p = format!("{path}[{i}]");
        let pair = match b.as_array() {
            Some(p2) if p2.len() == 2 => p2,
            _ => return err(p, format!("expected [start_s, end_s], got {b}")),
        };
        let (a, e) = (
            number(&pair[0], &format!("{p}[0]"))?,
            number(&pair[1], &format!("{p}[1]"))?,
        );
        if e < a {
            return err(p, format!("ends ({e}) before it starts ({a})"));
        }
        out.push((a, e));
    }
    Ok(out)
}

fn turns(v: Option<&Value>, path: &str) -> Result<Vec<ReferenceTurn>, ReferenceError> {
    let Some(v) = v else {
        return Ok(Vec::new());
    };
    let Some(arr) = v.as_array() else {
        return err(path, "expected an array of {start, end, angle_deg}");
    };
    let mut out = Vec::with_capacity(arr.len());
    for (i, t) in arr.iter().enumerate() {
        let p = format!("{path}[{i}]");
        let field = |k: &str| match t.get(k) {
            Some(x) => number(x, &format!("{p}.{k}")),
            None => err(format!("{p}.{k}"), "missing"),
        };
        let (start_s, end_s, angle_deg) = (field("start")?, field("end")?, field("angle_deg")?);
        if end_s < start_s {
            return err(p, format!("ends ({end_s}) before it starts ({start_s})"));
        }
        out.push(ReferenceTurn {
            start_s,
            end_s,
            angle_deg,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_layout_and_standards_layout_are_read() {
        let r = WalkingReference::from_json(r#"{"walking_bouts": [[1, 5.5], [8, 9]]}"#, None).unwrap();
        assert_eq!(r.walking_bouts, vec![(1.0, 5.5), (8.0, 9.0)]);
        assert!(r.turns.is_empty() && r.standard.is_none());
        let text = r#"{"standards": {"Stereophoto": {"walking_bouts": [[2, 3]],
            "turns": [{"start": 2.1, "end": 2.9, "angle_deg": -90}]},
            "INDIP": {"walking_bouts": [[1, 4]]}}}"#;
        let r = WalkingReference::from_json(text, None).unwrap();
        assert_eq!(r.standard.as_deref(), Some("INDIP"));
        assert_eq!(r.walking_bouts, vec![(1.0, 4.0)]);
        let r = WalkingReference::from_json(text, Some("Stereophoto")).unwrap();
        assert_eq!(r.turns[0].angle_deg, -90.0);
    }

    #[test]
    fn errors_name_the_path() {
        let e = WalkingReference::from_json(r#"{"walking_bouts": [[1, 2], [3]]}"#, None).unwrap_err();
        assert_eq!(e.path, "$.walking_bouts[1]");
        let e = WalkingReference::from_json(r#"{"walking_bouts": [[5, 2]]}"#, None).unwrap_err();
        assert!(e.reason.contains("before"), "{e}");
        let e = WalkingReference::from_json(r#"{"standards": {"INDIP": {}}}"#, Some("X")).unwrap_err();
        assert!(e.reason.contains("INDIP"), "{e}");
        let e = WalkingReference::from_json(r#"{"bouts": []}"#, None).unwrap_err();
        assert_eq!(e.path, "$.walking_bouts");
        assert!(WalkingReference::from_json("[1]", None).is_err());
        let e = WalkingReference::from_json(r#"{"walking_bouts": [["a", 2]]}"#, None).unwrap_err();
        assert_eq!(e.path, "$.walking_bouts[0][0]");
    }
}
