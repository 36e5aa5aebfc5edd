//! What the analysis report says about ambulation.

use super::params::AmbulationParams;
use super::segments::WalkingSegment;
use super::wear::{NonWear, WearTracker};
use crate::report::LevelCounts;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Turn rates per hour of walking for one level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct LevelRates {
    pub left_per_h: f64,
    pub right_per_h: f64,
}

/// The report's `ambulation` object (present when ambulation detection ran).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct AmbulationSummary {
    /// Total duration of the walking segments, s.
    pub walking_s: f64,
    /// Time covered by data minus non-wear, s.
    pub wear_s: f64,
    /// Non-wear time, s.
    pub nonwear_s: f64,
    /// The non-wear periods.
    // Declared as a report Gap: the same shape (`start_s`, `end_s`), one schema for both.
    #[cfg_attr(feature = "utoipa", schema(value_type = Vec<crate::report::Gap>))]
    pub nonwear: Vec<NonWear>,
    /// Steps detected in all segments.
    pub steps: u64,
    /// Keys "90", "180", "270", "360": counted turns per hour of walking (`null` rates when
    /// there was no walking).
    #[cfg_attr(feature = "utoipa", schema(schema_with = rates_per_level))]
    pub counts_per_walking_hour: BTreeMap<String, Option<LevelRates>>,
    /// True when `walking_s` is below `min_walking_s_for_laterality`: the laterality indices
    /// rest on too few turns to be trusted.
    pub walking_too_short: bool,
    pub min_walking_s_for_laterality: f64,
    /// Longest delay between a sample and its ambulation decision, s (a property of the
    /// parameters).
    pub max_decision_delay_s: f64,
    /// The ambulation detector's parameters.
    #[cfg_attr(feature = "utoipa", schema(value_type = Object))]
    pub params: AmbulationParams,
}

/// The schema of `counts_per_walking_hour`, `{level: LevelRates | null}`: utoipa cannot derive
/// a map of optional references. [`LevelRates`] itself must be listed in the document's
/// components, since nothing derived refers to it.
#[cfg(feature = "utoipa")]
fn rates_per_level() -> utoipa::openapi::Object {
    use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, OneOfBuilder, Schema, Type};
    use utoipa::openapi::{Ref, RefOr};
    let value = OneOfBuilder::new()
        .item(Ref::from_schema_name(<LevelRates as utoipa::ToSchema>::name()))
        .item(ObjectBuilder::new().schema_type(Type::Null))
        .build();
    ObjectBuilder::new()
        .description(Some(
            "Keys \"90\", \"180\", \"270\", \"360\": counted turns per hour of walking (`null` rates when \
             there was no walking).",
        ))
        .additional_properties(Some(AdditionalProperties::RefOr(RefOr::T(Schema::OneOf(value)))))
        .build()
}

impl AmbulationSummary {
    /// Builds the summary from the segments, the wear tracker and the per-level counts.
    pub fn new(
        params: &AmbulationParams,
        segments: &[WalkingSegment],
        wear: &WearTracker,
        counts: &BTreeMap<String, LevelCounts>,
        max_decision_delay_s: f64,
    ) -> Self {
        let walking_s: f64 = segments.iter().map(|s| s.duration_s()).sum();
        let steps = segments.iter().map(|s| s.steps).sum();
        let hours = walking_s / 3600.0;
        let counts_per_walking_hour = counts
            .iter()
            .map(|(k, c)| {
                let r = (hours > 0.0).then(|| LevelRates {
                    left_per_h: c.left as f64 / hours,
                    right_per_h: c.right as f64 / hours,
                });
                (k.clone(), r)
            })
            .collect();
        Self {
            walking_s,
            wear_s: (wear.covered_s() - wear.nonwear_s()).max(0.0),
            nonwear_s: wear.nonwear_s(),
            nonwear: wear.periods().to_vec(),
            steps,
            counts_per_walking_hour,
            walking_too_short: walking_s < params.min_walking_s_for_laterality,
            min_walking_s_for_laterality: params.min_walking_s_for_laterality,
            max_decision_delay_s,
            params: params.clone(),
        }
    }
}
