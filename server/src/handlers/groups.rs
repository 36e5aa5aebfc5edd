//! Which participants a summary or comparison takes: a cohort and/or what the participants
//! carry (handedness, sex, age band, diagnosis, affected side, a free attribute).
//!
//! The paper's comparisons are between groups that are not always cohorts: left- against
//! right-handed controls, Parkinson's patients with left against right onset. A filter selects
//! participants by exact value; `/compare` splits by one field (`by`) into two values.

use crate::db::participants::Participant;
use crate::error::{ApiError, ApiResult};
use serde::{Deserialize, Serialize};

/// Participant fields a filter may name (besides `attr.KEY`).
pub const FIELDS: [&str; 5] = ["handedness", "sex", "age_band", "diagnosis", "affected_side"];

/// Exact-value filters on participant fields; all given ones must hold.
#[derive(Debug, Clone, Default, Deserialize, Serialize, utoipa::IntoParams, utoipa::ToSchema)]
#[into_params(parameter_in = Query)]
pub struct GroupFilter {
    /// Only participants with this handedness (`right`, `left`, `ambidextrous`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub handedness: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sex: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub age_band: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnosis: Option<String>,
    /// `left`, `right` or `none`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub affected_side: Option<String>,
    /// A free attribute as `KEY:VALUE` (`onset:left`, `medicated:true`, `hoehn_yahr:2`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attribute: Option<String>,
}

impl GroupFilter {
    /// Refuses an attribute filter that is not `KEY:VALUE` with an identifier key.
    pub fn check(&self) -> ApiResult<()> {
        if let Some(a) = self.attribute.as_deref() {
            parse_attribute(a)?;
        }
        Ok(())
    }

    /// Whether a participant passes every given filter.
    pub fn admits(&self, p: &Participant) -> bool {
        let eq = |want: &Option<String>, have: &Option<String>| want.as_ref().is_none_or(|w| have.as_ref() == Some(w));
        eq(&self.handedness, &p.handedness)
            && eq(&self.sex, &p.sex)
            && eq(&self.age_band, &p.age_band)
            && eq(&self.diagnosis, &p.diagnosis)
            && eq(&self.affected_side, &p.affected_side)
            && self
                .attribute
                .as_deref()
                .and_then(|a| parse_attribute(a).ok())
                .is_none_or(|(k, v)| attribute_text(p, k).as_deref() == Some(v))
    }

    pub fn is_empty(&self) -> bool {
        self.handedness.is_none()
            && self.sex.is_none()
            && self.age_band.is_none()
            && self.diagnosis.is_none()
            && self.affected_side.is_none()
            && self.attribute.is_none()
    }
}

/// `KEY:VALUE` of an attribute filter.
fn parse_attribute(a: &str) -> ApiResult<(&str, &str)> {
    match a.split_once(':') {
        Some((k, v)) if super::participants::is_attribute_key(k) => Ok((k, v)),
        _ => Err(ApiError::bad_request(format!(
            "attribute filter '{a}' is not KEY:VALUE with an identifier key (e.g. onset:left)"
        ))),
    }
}

/// A participant's value of field `by` (one of [`FIELDS`] or `attr.KEY`) as text: strings as
/// they are, numbers and booleans as JSON writes them.
pub fn value_of(p: &Participant, by: &str) -> Option<String> {
    match by {
        "handedness" => p.handedness.clone(),
        "sex" => p.sex.clone(),
        "age_band" => p.age_band.clone(),
        "diagnosis" => p.diagnosis.clone(),
        "affected_side" => p.affected_side.clone(),
        _ => by.strip_prefix("attr.").and_then(|k| attribute_text(p, k)),
    }
}

/// Refuses a `by` that names no field.
pub fn check_by(by: &str) -> ApiResult<()> {
    let ok = FIELDS.contains(&by)
        || by
            .strip_prefix("attr.")
            .is_some_and(super::participants::is_attribute_key);
    if ok {
        Ok(())
    } else {
        Err(ApiError::bad_request(format!(
            "by '{by}': one of {} or attr.KEY",
            FIELDS.join(", ")
        )))
    }
}

fn attribute_text(p: &Participant, key: &str) -> Option<String> {
    match p.attributes.as_ref()?.get(key)? {
        serde_json::Value::String(s) => Some(s.clone()),
        v @ (serde_json::Value::Number(_) | serde_json::Value::Bool(_)) => Some(v.to_string()),
        _ => None,
    }
}
