//! `/api/v1/recordings/{rec}/result(s)` and the heading series.

use super::PageQuery;
use super::recordings::recording_for;
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, results::ResultRow};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ResultQuery {
    /// A specific result id (default: the newest result of the recording — the analysis
    /// requested last, as in the summaries).
    pub result: Option<String>,
}

async fn pick(st: &AppState, rec: &str, q: &ResultQuery) -> ApiResult<ResultRow> {
    let r = match &q.result {
        Some(id) => db::results::get(&st.pool, id).await?.filter(|r| r.recording_id == rec),
        None => db::results::latest_for_recording(&st.pool, rec).await?,
    };
    r.ok_or_else(|| ApiError::not_found(format_args!("result of recording '{rec}'")))
}

/// Where a result came from: the `provenance` object `GET …/result` adds to the report.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Provenance {
    pub result_id: String,
    pub job_id: String,
    pub recording_id: String,
    pub study_id: String,
    pub participant_id: String,
    /// SHA-256 of the recording's bytes (hex).
    pub sha256: String,
    pub algorithm_version: String,
    pub method: String,
    /// The analysis parameters the job ran with.
    #[schema(value_type = Object)]
    pub params: serde_json::Value,
    #[schema(required = true)]
    pub calibration_profile_id: Option<String>,
    /// Why the calibration is doubtful (missing, too old), if it is.
    #[schema(required = true)]
    pub calibration_warning: Option<String>,
    pub created_at: String,
}

/// The `rotometer analyze --json` document of a recording (heading series included), plus a
/// `provenance` object: result, job, recording, file hash, algorithm version, parameters and
/// the calibration profile used (with its warning).
#[utoipa::path(get, path = "/api/v1/recordings/{recording}/result", operation_id = "results_get", tag = "results", params(("recording" = String, Path, description = "recording id"), ResultQuery),
    responses((status = 200, description = "the analysis document with its provenance", body = ResultDocument), (status = 404, description = "not found, or not visible to this token (problem+json)", body = crate::error::Problem)))]
pub async fn get(
    State(st): State<AppState>,
    auth: Auth,
    Path(rec): Path<String>,
    Query(q): Query<ResultQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    let recording = recording_for(&st, &auth, &rec, Role::Viewer).await?;
    let row = pick(&st, &rec, &q).await?;
    let mut doc: serde_json::Value =
        serde_json::from_str(&row.report_json).map_err(|e| ApiError::Internal(e.into()))?;
    let heading: serde_json::Value =
        serde_json::from_slice(&st.store.read(&row.heading_key).await?).map_err(|e| ApiError::Internal(e.into()))?;
    let params: serde_json::Value = serde_json::from_str(&row.params_json).unwrap_or_default();
    if let Some(obj) = doc.as_object_mut() {
        obj.insert("heading".into(), heading);
        let provenance = Provenance {
            result_id: row.id,
            job_id: row.job_id,
            recording_id: row.recording_id,
            study_id: row.study_id,
            participant_id: row.participant_id,
            sha256: recording.sha256,
            algorithm_version: row.algorithm_version,
            method: row.method,
            params,
            calibration_profile_id: row.calibration_profile_id,
            calibration_warning: row.calibration_warning,
            created_at: row.created_at,
        };
        obj.insert(
            "provenance".into(),
            serde_json::to_value(provenance).map_err(|e| ApiError::Internal(e.into()))?,
        );
    }
    Ok(Json(doc))
}

/// Every result of a recording, newest first (provenance only): a bare JSON array (not
/// `{items, …}`), one page of `limit`/`offset` as for every list.
#[utoipa::path(get, path = "/api/v1/recordings/{recording}/results", operation_id = "results_list", tag = "results",
    params(("recording" = String, Path, description = "recording id"), PageQuery),
    responses((status = 200, description = "the recording's results, newest first, a bare array paged by limit/offset", body = Vec<ResultRow>)))]
pub async fn list(
    State(st): State<AppState>,
    auth: Auth,
    Path(rec): Path<String>,
    Query(q): Query<PageQuery>,
) -> ApiResult<Json<Vec<ResultRow>>> {
    recording_for(&st, &auth, &rec, Role::Viewer).await?;
    let page = q.page()?;
    Ok(Json(db::results::page_for_recording(&st.pool, &rec, page).await?))
}

/// The decimated heading series of a result: `{t0_s, rate_hz, deg: […]}` (positive = left).
#[utoipa::path(get, path = "/api/v1/recordings/{recording}/heading", operation_id = "results_heading", tag = "results", params(("recording" = String, Path, description = "recording id"), ResultQuery),
    responses((status = 200, description = "the decimated heading series", body = HeadingSeriesSchema)))]
pub async fn heading(
    State(st): State<AppState>,
    auth: Auth,
    Path(rec): Path<String>,
    Query(q): Query<ResultQuery>,
) -> ApiResult<Json<serde_json::Value>> {
    recording_for(&st, &auth, &rec, Role::Viewer).await?;
    let row = pick(&st, &rec, &q).await?;
    let v =
        serde_json::from_slice(&st.store.read(&row.heading_key).await?).map_err(|e| ApiError::Internal(e.into()))?;
    Ok(Json(v))
}

// The schema of the stored report (`rotometer_core::report::AnalysisReport`, README "Output
// fields"). The core does not depend on utoipa, so these mirror its JSON; the e2e test
// `server_openapi` holds them to a real result, key by key at every depth.

/// `GET …/result`: the `rotometer analyze --json` document plus `provenance`.
#[derive(Debug, utoipa::ToSchema)]
#[allow(dead_code)] // schema only
pub struct ResultDocument {
    pub input: InputSchema,
    pub method: MethodSchema,
    /// Ambulation segments (or, with ambulation off, the stretches between gaps).
    pub segments: Vec<SegmentSchema>,
    pub turns: Vec<TurnSchema>,
    /// Counts per level, keyed by the level in degrees ("90", "180", "270", "360").
    pub counts: BTreeMap<String, LevelCountsSchema>,
    pub heading: HeadingSeriesSchema,
    /// Walking time, wear time, steps, counts per hour of walking and the quality flag;
    /// absent when the analysis ran with ambulation off.
    #[schema(nullable = false)]
    pub ambulation: Option<AmbulationSchema>,
    pub provenance: Provenance,
}

/// The report's `input` (`rotometer_core::report::InputSummary`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = InputSummary)]
#[allow(dead_code)] // schema only
pub struct InputSchema {
    /// File name as given.
    pub source: String,
    /// `canonical_csv`, `mapped_csv` or `cwa`.
    #[schema(required = true)]
    pub format: Option<String>,
    pub samples: u64,
    pub duration_s: f64,
    /// Effective sampling rate, excluding gaps.
    pub rate_hz: f64,
    pub gaps: Vec<GapSchema>,
    pub warnings: Vec<WarningSchema>,
    /// Absent when the file names no device.
    #[schema(nullable = false)]
    pub device_id: Option<String>,
    /// Absent when the file has no start time.
    #[schema(nullable = false)]
    pub start_time: Option<String>,
}

/// A stretch without samples (`rotometer_core::report::Gap`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = Gap)]
#[allow(dead_code)] // schema only
pub struct GapSchema {
    pub start_s: f64,
    pub end_s: f64,
}

/// A non-fatal finding (`rotometer_core::error::Warning`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = Warning)]
#[allow(dead_code)] // schema only
pub struct WarningSchema {
    /// Stable tag, e.g. `gap`, `corrupt_sector`, `calibration`.
    pub kind: String,
    pub message: String,
    /// Recording time the warning refers to, s; absent when it has none.
    #[schema(nullable = false)]
    pub t_s: Option<f64>,
}

/// The report's `method` (`rotometer_core::report::MethodSummary`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = MethodSummary)]
#[allow(dead_code)] // schema only
pub struct MethodSchema {
    /// `marg`, `imu`, `raw` or `mag`.
    pub name: String,
    /// Madgwick gain, rad/s.
    pub beta: f64,
    /// The calibration profile applied, or `null`.
    #[schema(required = true)]
    pub calibration: Option<CalibrationUsedSchema>,
    /// Sensor → body mapping as signed axes (e.g. `-z,y,x`).
    pub mounting: String,
    pub mounting_source: String,
    pub algorithm_version: String,
    pub gyro_bias: GyroBiasSchema,
    pub counter: CounterParamsSchema,
    /// Largest time step integrated, s.
    pub max_gap_s: f64,
    /// Why the method was chosen when the user did not choose; absent otherwise.
    #[schema(nullable = false)]
    pub method_reason: Option<String>,
}

/// The calibration profile an analysis applied (`rotometer_core::report::CalibrationUsed`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = CalibrationUsed)]
#[allow(dead_code)] // schema only
pub struct CalibrationUsedSchema {
    #[schema(required = true)]
    pub device_id: Option<String>,
    #[schema(required = true)]
    pub calibrated_at: Option<String>,
    pub magnetometer_passed: bool,
}

/// The gyroscope offset removed (`rotometer_core::report::GyroBiasSummary`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = GyroBiasSummary)]
#[allow(dead_code)] // schema only
pub struct GyroBiasSchema {
    /// `auto`, `track` or `off`.
    pub mode: String,
    /// Offset removed at the start, °/s (x, y, z).
    pub initial_dps: [f64; 3],
    pub rest_windows: u64,
    /// Largest run-time offset removed, °/s.
    pub max_drift_dps: f64,
}

/// The turn counters' parameters (`rotometer_core::counter::CounterParams`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = CounterParams)]
#[allow(dead_code)] // schema only
pub struct CounterParamsSchema {
    pub levels: Vec<LevelParamsSchema>,
}

/// One counter level (`rotometer_core::counter::LevelParams`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = LevelParams)]
#[allow(dead_code)] // schema only
pub struct LevelParamsSchema {
    pub level_deg: u32,
    pub threshold_deg: f64,
    pub hysteresis_deg: f64,
}

/// A walking segment (`rotometer_core::report::Segment`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = Segment)]
#[allow(dead_code)] // schema only
pub struct SegmentSchema {
    pub start_s: f64,
    pub end_s: f64,
    /// Steps detected, where an ambulation detector ran; absent otherwise.
    #[schema(nullable = false)]
    pub steps: Option<u64>,
}

/// Turn direction (`rotometer_core::counter::Direction`).
#[derive(Debug, Serialize, utoipa::ToSchema)]
#[schema(as = Direction)]
#[serde(rename_all = "lowercase")]
#[allow(dead_code)] // schema only
pub enum DirectionSchema {
    Left,
    Right,
}

/// One counted turn (`rotometer_core::counter::TurnEvent`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = TurnEvent)]
#[allow(dead_code)] // schema only
pub struct TurnSchema {
    pub level_deg: u32,
    pub direction: DirectionSchema,
    /// The turn began, s.
    pub start_s: f64,
    /// The threshold was reached, s.
    pub end_s: f64,
    /// Heading change up to the threshold crossing, degrees (positive = left).
    pub angle_deg: f64,
}

/// Counts at one level (`rotometer_core::report::LevelCounts`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = LevelCounts)]
#[allow(dead_code)] // schema only
pub struct LevelCountsSchema {
    pub left: u64,
    pub right: u64,
    /// `(R − L) / (R + L)`; `null` when no turn was counted.
    #[schema(required = true)]
    pub laterality_index: Option<f64>,
}

/// The decimated heading series, positive = left (`rotometer_core::report::HeadingSeries`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = HeadingSeries)]
#[allow(dead_code)] // schema only
pub struct HeadingSeriesSchema {
    /// Time of the first value, s.
    pub t0_s: f64,
    pub rate_hz: f64,
    /// Unwrapped heading, degrees.
    pub deg: Vec<f64>,
}

/// The report's `ambulation` (`rotometer_core::ambulation::AmbulationSummary`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = AmbulationSummary)]
#[allow(dead_code)] // schema only
pub struct AmbulationSchema {
    /// Total duration of the walking segments, s.
    pub walking_s: f64,
    /// Time covered by data minus non-wear, s.
    pub wear_s: f64,
    pub nonwear_s: f64,
    pub nonwear: Vec<GapSchema>,
    pub steps: u64,
    /// Keys "90", "180", "270", "360": turns per hour of walking (`null` without walking).
    #[schema(schema_with = rates_per_level)]
    pub counts_per_walking_hour: BTreeMap<String, Option<LevelRatesSchema>>,
    /// Walking time below `min_walking_s_for_laterality`: the LIs rest on too few turns.
    pub walking_too_short: bool,
    pub min_walking_s_for_laterality: f64,
    pub max_decision_delay_s: f64,
    /// The ambulation detector's parameters (`rotometer_core::ambulation::AmbulationParams`).
    #[schema(value_type = Object)]
    pub params: serde_json::Value,
}

/// `{level: LevelRates | null}` (utoipa cannot derive a map of optional references).
fn rates_per_level() -> utoipa::openapi::Object {
    use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, OneOfBuilder, Schema, Type};
    use utoipa::openapi::{Ref, RefOr};
    let value = OneOfBuilder::new()
        .item(Ref::from_schema_name("LevelRates"))
        .item(ObjectBuilder::new().schema_type(Type::Null))
        .build();
    ObjectBuilder::new()
        .description(Some(
            "Keys \"90\", \"180\", \"270\", \"360\": turns per hour of walking (`null` without walking).",
        ))
        .additional_properties(Some(AdditionalProperties::RefOr(RefOr::T(Schema::OneOf(value)))))
        .build()
}

/// Turns per hour of walking at one level (`rotometer_core::ambulation::LevelRates`).
#[derive(Debug, utoipa::ToSchema)]
#[schema(as = LevelRates)]
#[allow(dead_code)] // schema only
pub struct LevelRatesSchema {
    pub left_per_h: f64,
    pub right_per_h: f64,
}

#[cfg(test)]
mod tests {
    /// Every `GET …/result` re-parses the stored report: with serde_json's default float parser
    /// a number could come back one unit in the last place off (found in review:
    /// 10.091666666666667 read as 10.091666666666669), so the server's document was not
    /// `rotometer analyze --json`'s. The workspace enables serde_json's `float_roundtrip`; this
    /// holds it to that, on the two values seen and on 200 000 random doubles.
    #[test]
    fn stored_numbers_read_back_bit_for_bit() {
        let read_back = |x: f64| -> f64 {
            let v: serde_json::Value = serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap();
            v.as_f64().unwrap()
        };
        for x in [10.091666666666667, -170.50680708830185] {
            assert_eq!(read_back(x).to_bits(), x.to_bits(), "{x}");
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut checked = 0;
        while checked < 200_000 {
            // xorshift64*: no dependency needed for random bit patterns.
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let x = f64::from_bits(state.wrapping_mul(0x2545_f491_4f6c_dd1d));
            if x.is_finite() {
                assert_eq!(read_back(x).to_bits(), x.to_bits(), "{x:e}");
                checked += 1;
            }
        }
    }
}
