//! CSV exports: every turn event, and every participant's summary, of a study.

use super::study_for;
use super::summaries::DayOptions;
use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db;
use crate::error::{ApiError, ApiResult};
use crate::extract::{Path, Query};
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use rotometer_core::stats::uncertainty::ParticipantUncertainty;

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
/// for the newest result of every recording, then the whole turn each counter event belongs
/// to (`turn_start_s,turn_end_s,turn_angle_deg,turn_duration_s,turn_peak_rate_dps,
/// turn_mean_rate_dps,turn_steps,turn_level_deg`; empty when the event is part of no listed
/// turn, e.g. a slow heading change that never made a turn of 45°).
#[utoipa::path(get, path = "/api/v1/studies/{study}/export/turns.csv", operation_id = "exports_turns", tag = "exports",
    params(("study" = String, Path, description = "study id")),
    responses((status = 200, description = "turn events as CSV", content_type = "text/csv", body = String)))]
pub async fn turns(State(st): State<AppState>, auth: Auth, Path(study): Path<String>) -> ApiResult<Response> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let rows = db::results::turns_for_study(&st.pool, &study).await?;
    let mut whole: std::collections::HashMap<String, Vec<db::results::WholeTurnExportRow>> = Default::default();
    for t in db::results::whole_turns_for_study(&st.pool, &study).await? {
        whole.entry(t.result_id.clone()).or_default().push(t);
    }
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
        "turn_start_s",
        "turn_end_s",
        "turn_angle_deg",
        "turn_duration_s",
        "turn_peak_rate_dps",
        "turn_mean_rate_dps",
        "turn_steps",
        "turn_level_deg",
    ])
    .map_err(csv_err)?;
    for r in rows {
        // The whole turn of the same direction that holds the event (as the turn list's level).
        let turn = whole.get(&r.result_id).and_then(|ts| {
            ts.iter().find(|t| {
                t.direction == r.direction
                    && r.end_s >= t.start_s - 1.0
                    && r.end_s <= t.end_s + 1.0
                    && r.start_s >= t.start_s - 1.0
            })
        });
        let turn_cells: [String; 8] = match turn {
            Some(t) => [
                t.start_s.to_string(),
                t.end_s.to_string(),
                t.angle_deg.to_string(),
                t.duration_s.to_string(),
                t.peak_rate_dps.to_string(),
                t.mean_rate_dps.to_string(),
                t.steps.map(|x| x.to_string()).unwrap_or_default(),
                t.level_deg.map(|x| x.to_string()).unwrap_or_default(),
            ],
            None => Default::default(),
        };
        w.write_record(
            [
                text_cell(r.participant_code),
                text_cell(r.cohort_name.unwrap_or_default()),
                r.recording_id,
                r.result_id,
                r.level_deg.to_string(),
                r.direction,
                r.start_s.to_string(),
                r.end_s.to_string(),
                r.angle_deg.to_string(),
            ]
            .into_iter()
            .chain(turn_cells),
        )
        .map_err(csv_err)?;
    }
    Ok(csv_response(w.into_inner().map_err(csv_err)?, "turns.csv"))
}

/// One row per whole turn (`turn_list` of the newest result of every recording):
/// `participant_code,cohort,recording_id,result_id,start_s,end_s,angle_deg,direction,duration_s,
/// peak_rate_dps,mean_rate_dps,steps,level_deg`.
#[utoipa::path(get, path = "/api/v1/studies/{study}/export/turn_list.csv", operation_id = "exports_turn_list", tag = "exports",
    params(("study" = String, Path, description = "study id")),
    responses((status = 200, description = "whole turns as CSV", content_type = "text/csv", body = String)))]
pub async fn turn_list(State(st): State<AppState>, auth: Auth, Path(study): Path<String>) -> ApiResult<Response> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "participant_code",
        "cohort",
        "recording_id",
        "result_id",
        "start_s",
        "end_s",
        "angle_deg",
        "direction",
        "duration_s",
        "peak_rate_dps",
        "mean_rate_dps",
        "steps",
        "level_deg",
    ])
    .map_err(csv_err)?;
    for t in db::results::whole_turns_for_study(&st.pool, &study).await? {
        w.write_record([
            text_cell(t.participant_code),
            text_cell(t.cohort_name.unwrap_or_default()),
            t.recording_id,
            t.result_id,
            t.start_s.to_string(),
            t.end_s.to_string(),
            t.angle_deg.to_string(),
            t.direction,
            t.duration_s.to_string(),
            t.peak_rate_dps.to_string(),
            t.mean_rate_dps.to_string(),
            t.steps.map(|x| x.to_string()).unwrap_or_default(),
            t.level_deg.map(|x| x.to_string()).unwrap_or_default(),
        ])
        .map_err(csv_err)?;
    }
    Ok(csv_response(w.into_inner().map_err(csv_err)?, "turn_list.csv"))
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
/// `participant_code,cohort,recordings,walking_hours,level_deg,left,right,laterality_index,binomial_p,left_per_hour,right_per_hour`,
/// then the participant's fields (`handedness,sex,age_band,diagnosis,affected_side,attributes`
/// — the attributes as one JSON object) and the clustered uncertainty
/// (`li_ci_bootstrap_lower,li_ci_bootstrap_upper,overdispersion_phi,quasi_binomial_p,days_included`).
#[utoipa::path(get, path = "/api/v1/studies/{study}/export/summary.csv", operation_id = "exports_summary", tag = "exports",
    params(("study" = String, Path, description = "study id"), DayOptions),
    responses((status = 200, description = "per-participant summary as CSV", content_type = "text/csv", body = String)))]
pub async fn summary(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(day): Query<DayOptions>,
) -> ApiResult<Response> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let min_walking_s = day.min_walking_s()?;
    let people: std::collections::HashMap<String, db::participants::Participant> =
        db::participants::all(&st.pool, &study)
            .await?
            .into_iter()
            .map(|p| (p.id.clone(), p))
            .collect();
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
        "handedness",
        "sex",
        "age_band",
        "diagnosis",
        "affected_side",
        "attributes",
        "li_ci_bootstrap_lower",
        "li_ci_bootstrap_upper",
        "overdispersion_phi",
        "quasi_binomial_p",
        "days_included",
    ])
    .map_err(csv_err)?;
    for p in parts {
        let person = people.get(&p.participant_id);
        let field =
            |f: fn(&db::participants::Participant) -> Option<String>| text_cell(person.and_then(f).unwrap_or_default());
        let fields = [
            field(|p| p.handedness.clone()),
            field(|p| p.sex.clone()),
            field(|p| p.age_band.clone()),
            field(|p| p.diagnosis.clone()),
            field(|p| p.affected_side.clone()),
            text_cell(
                person
                    .and_then(|p| p.attributes.as_ref())
                    .map(|a| a.to_string())
                    .unwrap_or_default(),
            ),
        ];
        let uncertainty = super::summaries::uncertainty_of(&st, &study, &p.participant_id, min_walking_s).await?;
        let cohort = text_cell(
            p.cohort_id
                .as_ref()
                .and_then(|c| cohorts.get(c))
                .cloned()
                .unwrap_or_default(),
        );
        let code = text_cell(p.code.clone());
        for l in &p.summary.levels {
            w.write_record(
                [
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
                ]
                .into_iter()
                .chain(fields.iter().cloned())
                .chain(uncertainty_cells(&uncertainty, l.level_deg)),
            )
            .map_err(csv_err)?;
        }
    }
    Ok(csv_response(w.into_inner().map_err(csv_err)?, "summary.csv"))
}

/// The uncertainty columns of one level.
fn uncertainty_cells(u: &ParticipantUncertainty, level_deg: u32) -> [String; 5] {
    let Some(l) = u.levels.iter().find(|l| l.level_deg == level_deg) else {
        return Default::default();
    };
    [
        opt(l.li_ci_bootstrap.as_ref().map(|c| c.lower)),
        opt(l.li_ci_bootstrap.as_ref().map(|c| c.upper)),
        opt(l.overdispersion.as_ref().and_then(|o| o.phi)),
        opt(l.p_value),
        l.days.iter().filter(|d| d.included).count().to_string(),
    ]
}

/// One row per participant, day and level: `participant_code,cohort,day,level_deg,walking_s,
/// left,right,laterality_index,included` (`included`: walked at least `min_walking_s_per_day`
/// and turned; the days the day-to-day statistics use). A recording without a start time is
/// one day of its own, `recording <id>`.
#[utoipa::path(get, path = "/api/v1/studies/{study}/export/days.csv", operation_id = "exports_days", tag = "exports",
    params(("study" = String, Path, description = "study id"), DayOptions),
    responses((status = 200, description = "per-participant, per-day laterality as CSV", content_type = "text/csv", body = String)))]
pub async fn days(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(day): Query<DayOptions>,
) -> ApiResult<Response> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let min_walking_s = day.min_walking_s()?;
    let cohorts = cohort_names(&st, &study).await?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "participant_code",
        "cohort",
        "day",
        "level_deg",
        "walking_s",
        "left",
        "right",
        "laterality_index",
        "included",
    ])
    .map_err(csv_err)?;
    for p in super::summaries::all_participants(&st, &study).await? {
        let u = super::summaries::uncertainty_of(&st, &study, &p.participant_id, min_walking_s).await?;
        let cohort = text_cell(
            p.cohort_id
                .as_ref()
                .and_then(|c| cohorts.get(c))
                .cloned()
                .unwrap_or_default(),
        );
        for l in &u.levels {
            for d in &l.days {
                w.write_record([
                    text_cell(p.code.clone()),
                    cohort.clone(),
                    d.day.clone(),
                    l.level_deg.to_string(),
                    d.walking_s.to_string(),
                    d.left.to_string(),
                    d.right.to_string(),
                    opt(d.laterality_index),
                    d.included.to_string(),
                ])
                .map_err(csv_err)?;
            }
        }
    }
    Ok(csv_response(w.into_inner().map_err(csv_err)?, "days.csv"))
}

/// One row per cohort and level: test–retest and split-half reliability and the random-effects
/// share: `cohort,level_deg,icc_participants,icc_days,icc2_1,icc2_1_lower,icc2_1_upper,icc3_1,
/// icc3_1_lower,icc3_1_upper,split_half_n,split_half_r,spearman_brown,re_participants,
/// re_right_share,re_lower,re_upper,re_laterality_index,re_tau2,min_walking_s_per_day`.
#[utoipa::path(get, path = "/api/v1/studies/{study}/export/reliability.csv", operation_id = "exports_reliability", tag = "exports",
    params(("study" = String, Path, description = "study id"), DayOptions),
    responses((status = 200, description = "per-cohort reliability as CSV", content_type = "text/csv", body = String)))]
pub async fn reliability(
    State(st): State<AppState>,
    auth: Auth,
    Path(study): Path<String>,
    Query(day): Query<DayOptions>,
) -> ApiResult<Response> {
    study_for(&st, &auth, &study, Role::Viewer).await?;
    let min_walking_s = day.min_walking_s()?;
    let cohorts = cohort_names(&st, &study).await?;
    let all = super::summaries::all_participants(&st, &study).await?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "cohort",
        "level_deg",
        "icc_participants",
        "icc_days",
        "icc2_1",
        "icc2_1_lower",
        "icc2_1_upper",
        "icc3_1",
        "icc3_1_lower",
        "icc3_1_upper",
        "split_half_n",
        "split_half_r",
        "spearman_brown",
        "re_participants",
        "re_right_share",
        "re_lower",
        "re_upper",
        "re_laterality_index",
        "re_tau2",
        "min_walking_s_per_day",
    ])
    .map_err(csv_err)?;
    let mut ids: Vec<(&String, &String)> = cohorts.iter().collect();
    ids.sort_by(|a, b| a.1.cmp(b.1));
    for (id, name) in ids {
        let parts: Vec<_> = all
            .iter()
            .filter(|p| p.cohort_id.as_ref() == Some(id))
            .cloned()
            .collect();
        let r = super::summaries::reliability_of(&st, &study, id, &parts, min_walking_s).await?;
        for l in &r.levels {
            let icc = l.icc_days.as_ref();
            let sh = l.split_half.as_ref();
            let re = l.random_effects.as_ref();
            w.write_record([
                text_cell(name.clone()),
                l.level_deg.to_string(),
                icc.map(|i| i.n.to_string()).unwrap_or_default(),
                icc.map(|i| i.k.to_string()).unwrap_or_default(),
                opt(icc.map(|i| i.icc2_1.icc)),
                opt(icc.map(|i| i.icc2_1.lower)),
                opt(icc.map(|i| i.icc2_1.upper)),
                opt(icc.map(|i| i.icc3_1.icc)),
                opt(icc.map(|i| i.icc3_1.lower)),
                opt(icc.map(|i| i.icc3_1.upper)),
                sh.map(|s| s.n.to_string()).unwrap_or_default(),
                opt(sh.map(|s| s.r)),
                opt(sh.map(|s| s.spearman_brown)),
                re.map(|r| r.n.to_string()).unwrap_or_default(),
                opt(re.map(|r| r.right_share)),
                opt(re.map(|r| r.lower)),
                opt(re.map(|r| r.upper)),
                opt(re.map(|r| r.laterality_index)),
                opt(re.map(|r| r.tau2)),
                r.min_walking_s_per_day.to_string(),
            ])
            .map_err(csv_err)?;
        }
    }
    Ok(csv_response(w.into_inner().map_err(csv_err)?, "reliability.csv"))
}

/// Cohort names by id.
async fn cohort_names(st: &AppState, study: &str) -> ApiResult<std::collections::HashMap<String, String>> {
    Ok(db::cohorts::list(
        &st.pool,
        study,
        db::Page {
            limit: i64::MAX,
            offset: 0,
        },
    )
    .await?
    .into_iter()
    .map(|c| (c.id, c.name))
    .collect())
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
