//! CSV exports: every turn event, and every participant's summary, of a study.

use super::study_for;
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db;
use crate::error::{ApiError, ApiResult};
use crate::extract::Path;
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};

fn csv_response(body: Vec<u8>, name: &str) -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8".to_string()),
            (header::CONTENT_DISPOSITION, format!("attachment; filename=\"{name}\"")),
        ],
        body,
    )
        .into_response()
}

fn csv_err(e: impl std::fmt::Display) -> ApiError {
    ApiError::Internal(anyhow::anyhow!("writing CSV: {e}"))
}

/// `participant_code,cohort,recording_id,result_id,level_deg,direction,start_s,end_s,angle_deg`
/// for the newest result of every recording.
#[utoipa::path(get, path = "/api/v1/studies/{study}/export/turns.csv", operation_id = "exports_turns", tag = "exports",
    params(("study" = String, Path, description = "study id")),
    responses((status = 200, description = "turn events as CSV", content_type = "text/csv", body = String)))]
pub async fn turns(State(st): State<AppState>, auth: Auth, Path(study): Path<String>) -> ApiResult<Response> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let rows = db::results::turns_for_study(&st.pool, &study).await?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "participant_code",
        "cohort",
        "recording_id",
        "result_id",
        "level_deg",
        "direction",
        "start_s",
        "end_s",
        "angle_deg",
    ])
    .map_err(csv_err)?;
    for r in rows {
        w.write_record([
            text_cell(r.participant_code),
            text_cell(r.cohort_name.unwrap_or_default()),
            r.recording_id,
            r.result_id,
            r.level_deg.to_string(),
            r.direction,
            r.start_s.to_string(),
            r.end_s.to_string(),
            r.angle_deg.to_string(),
        ])
        .map_err(csv_err)?;
    }
    Ok(csv_response(w.into_inner().map_err(csv_err)?, "turns.csv"))
}

/// A text cell that a spreadsheet will not run as a formula.
///
/// Why: Excel, LibreOffice and Google Sheets take a cell that begins with `=`, `+`, `-`, `@`, a
/// tab or a carriage return as a formula, so a participant code or cohort name such as
/// `=HYPERLINK(…)`, typed in by one user of a study, would run in the spreadsheet of another
/// (OWASP "CSV injection"). Such a cell is exported with a leading `'`, which the spreadsheets
/// show as plain text; the stored value is unchanged, and every other cell is exported as
/// stored. Numbers and ids are written by the server and do not pass through here.
fn text_cell(s: String) -> String {
    match s.as_bytes().first() {
        Some(b'=' | b'+' | b'-' | b'@' | b'\t' | b'\r') => format!("'{s}"),
        _ => s,
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// One row per participant and level:
/// `participant_code,cohort,recordings,walking_hours,level_deg,left,right,laterality_index,binomial_p,left_per_hour,right_per_hour`.
#[utoipa::path(get, path = "/api/v1/studies/{study}/export/summary.csv", operation_id = "exports_summary", tag = "exports",
    params(("study" = String, Path, description = "study id")),
    responses((status = 200, description = "per-participant summary as CSV", content_type = "text/csv", body = String)))]
pub async fn summary(State(st): State<AppState>, auth: Auth, Path(study): Path<String>) -> ApiResult<Response> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let cohorts: std::collections::HashMap<String, String> = db::cohorts::list(
        &st.pool,
        &study,
        db::Page {
            limit: i64::MAX,
            offset: 0,
        },
    )
    .await?
    .into_iter()
    .map(|c| (c.id, c.name))
    .collect();
    let parts = super::summaries::all_participants(&st, &study).await?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "participant_code",
        "cohort",
        "recordings",
        "walking_hours",
        "level_deg",
        "left",
        "right",
        "laterality_index",
        "binomial_p",
        "left_per_hour",
        "right_per_hour",
    ])
    .map_err(csv_err)?;
    for p in parts {
        let cohort = text_cell(
            p.cohort_id
                .as_ref()
                .and_then(|c| cohorts.get(c))
                .cloned()
                .unwrap_or_default(),
        );
        let code = text_cell(p.code.clone());
        for l in &p.summary.levels {
            w.write_record([
                code.clone(),
                cohort.clone(),
                p.summary.recordings.to_string(),
                p.summary.walking_hours.to_string(),
                l.level_deg.to_string(),
                l.left.to_string(),
                l.right.to_string(),
                opt(l.laterality_index),
                opt(l.binomial_p),
                opt(l.left_per_hour),
                opt(l.right_per_hour),
            ])
            .map_err(csv_err)?;
        }
    }
    Ok(csv_response(w.into_inner().map_err(csv_err)?, "summary.csv"))
}

#[cfg(test)]
mod tests {
    use super::text_cell;

    #[test]
    fn cells_a_spreadsheet_would_run_get_a_quote_and_others_stay_as_stored() {
        for risky in ["=HYPERLINK(\"http://x\")", "+1", "-2+3", "@SUM(A1)", "\tx", "\rx"] {
            assert_eq!(text_cell(risky.to_string()), format!("'{risky}"));
        }
        for plain in ["PD-001", "controls", "Parkinson, left-dominant", "", "a=b", "'quoted"] {
            assert_eq!(text_cell(plain.to_string()), plain);
        }
    }
}
