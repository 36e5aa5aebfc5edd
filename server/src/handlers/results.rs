//! `/api/v1/recordings/{rec}/result(s)` and the heading series.

use super::PageQuery;
use super::recordings::recording_for;
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, results::ResultRow};
use crate::error::{ApiError, ApiResult};
use crate::extract::{Json, Path, Query};
use axum::extract::State;
use rotometer_core::report::{AnalysisReport, HeadingSeries};
use serde::{Deserialize, Serialize};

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
    responses((status = 200, description = "the decimated heading series", body = HeadingSeries)))]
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

// The schema of the stored report: `rotometer_core::report::AnalysisReport` (README "Output
// fields"), whose types derive their schemas with rotometer-core's `utoipa` feature; the e2e
// test `server_openapi` holds them to a real result, key by key at every depth.

/// `GET …/result`: the `rotometer analyze --json` document plus `provenance`.
#[derive(Debug, utoipa::ToSchema)]
#[allow(dead_code)] // schema only: `get` adds `provenance` to the stored JSON as is
pub struct ResultDocument {
    #[serde(flatten)]
    pub report: AnalysisReport,
    pub provenance: Provenance,
}

#[cfg(test)]
mod tests {
    /// Every `GET …/result` re-parses the stored report: with serde_json's default float parser
    /// a number could come back one unit in the last place off (e.g.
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
