//! The `analyze` job: one recording, one configuration → one stored result.

use super::{JobError, run_cpu};
use crate::analysis::{self, Progress};
use crate::app::AppState;
use crate::db::{self, calibrations::ProfileRow, jobs::Job};
use crate::timeutil::parse_instant;
use rotometer_core::calibration::CalibrationProfile;
use rotometer_core::error::Warning;
use rotometer_core::pipeline::AnalysisConfig;

/// Which profile applies to a recording: the latest version valid at its start. Returns the
/// profile (if any) and a warning when it is missing or older than `max_age_days`.
pub fn choose_profile<'a>(
    profiles: &'a [ProfileRow],
    start_time: Option<&str>,
    max_age_days: f64,
) -> (Option<&'a ProfileRow>, Option<String>) {
    if profiles.is_empty() {
        return (
            None,
            Some("no calibration profile for this device: analysed uncalibrated".into()),
        );
    }
    let Some(start) = start_time.and_then(parse_instant) else {
        let latest = profiles
            .iter()
            .max_by_key(|p| (parse_instant(&p.valid_from), p.version));
        return (
            latest,
            Some(match start_time {
                Some(text) => format!(
                    "the recording's start time \"{text}\" is not a date and time: the device's latest calibration profile was used"
                ),
                None => "the recording has no start time: the device's latest calibration profile was used".into(),
            }),
        );
    };
    let valid = profiles
        .iter()
        .filter(|p| {
            let from_ok = parse_instant(&p.valid_from).is_some_and(|f| f <= start);
            let to_ok = p.valid_to.as_deref().and_then(parse_instant).is_none_or(|t| start < t);
            from_ok && to_ok
        })
        .max_by_key(|p| (parse_instant(&p.valid_from), p.version));
    match valid {
        None => (
            None,
            Some(format!(
                "no calibration profile of this device is valid at the recording's start ({}): analysed uncalibrated",
                start_time.unwrap_or_default()
            )),
        ),
        Some(p) => {
            let from = parse_instant(&p.valid_from).expect("filtered on parse");
            let age_days = start.duration_since(from).as_secs_f64() / 86_400.0;
            let warning = (age_days > max_age_days).then(|| {
                format!(
                    "calibration profile {} (version {}) is {age_days:.0} days older than the recording (limit {max_age_days} days)",
                    p.id, p.version
                )
            });
            (Some(p), warning)
        }
    }
}

pub async fn execute(state: &AppState, owner: &str, job: &Job, progress: Progress) -> Result<(), JobError> {
    let pool = &state.pool;
    let rec_id = job
        .recording_id
        .as_deref()
        .ok_or_else(|| JobError::Permanent("analyze job without a recording".into()))?;
    let rec = db::recordings::get_any(pool, rec_id)
        .await?
        .ok_or_else(|| JobError::Permanent(format!("recording {rec_id} no longer exists")))?;
    let mut config: AnalysisConfig =
        serde_json::from_str(&job.params_json).map_err(|e| JobError::Permanent(format!("job parameters: {e}")))?;

    let profiles = match &rec.device_id {
        Some(dev) => db::calibrations::all_for_device(pool, dev).await?,
        None => Vec::new(),
    };
    let (profile, mut warning) = choose_profile(
        &profiles,
        rec.start_time.as_deref(),
        state.config.calibration_max_age_days,
    );
    if rec.device_id.is_none() {
        warning = Some("the recording has no device: analysed uncalibrated".into());
    }
    let profile_id = profile.map(|p| p.id.clone());
    if let Some(p) = profile {
        let parsed = CalibrationProfile::from_json(&p.profile_json)
            .map_err(|e| JobError::Permanent(format!("calibration profile {}: {e}", p.id)))?;
        config.calibration = Some(parsed);
    }

    let path = state.store.local_path(&rec.storage_key).await?;
    let name = rec.file_name.clone().unwrap_or_else(|| rec.id.clone());
    let report = run_cpu(state, move || analysis::analyze_file(&path, &name, &config, progress))
        .await?
        .map_err(|e| JobError::Permanent(e.to_string()))?;
    let mut report = report;
    if let Some(w) = &warning {
        report.input.warnings.push(Warning {
            kind: "calibration".into(),
            message: w.clone(),
            t_s: None,
        });
    }

    let heading = serde_json::to_vec(&report.heading).map_err(|e| JobError::Transient(e.into()))?;
    // From the store commit until the result row is written, no delete may count the heading
    // object's references (another recording's identical heading series shares the file).
    let refs = state.objects.adding().await;
    let stored = state.store.put_bytes(heading).await?;
    let outcome = async {
        let mut tx = db::begin_write(pool).await?;
        // Fenced first: a job deleted with its recording while it ran (or taken over) stores
        // nothing, and its result row would only fail the recording's foreign key and be retried.
        if !db::jobs::holds_lease(&mut *tx, &job.id, owner).await? {
            return Err(JobError::LeaseLost);
        }
        let result_id = db::results::insert(
            &mut tx,
            &db::results::NewResult {
                job_id: &job.id,
                recording_id: &rec.id,
                study_id: &rec.study_id,
                participant_id: &rec.participant_id,
                params_json: &job.params_json,
                calibration_profile_id: profile_id.as_deref(),
                calibration_warning: warning.as_deref(),
                heading_key: &stored.key,
                report: &report,
                start_utc: rec.start_utc.as_deref(),
            },
        )
        .await
        .map_err(JobError::Transient)?;
        if !db::jobs::complete(
            &mut *tx,
            &job.id,
            owner,
            Some(&result_id),
            profile_id.as_deref(),
            Some(&report.method.name),
        )
        .await?
        {
            drop(tx); // rolls back: another worker owns the job now
            return Err(JobError::LeaseLost);
        }
        tx.commit().await?;
        Ok(())
    }
    .await;
    if outcome.is_err() && stored.created {
        refs.drop_if_orphan(pool, &*state.store, &stored.key).await;
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(id: &str, version: i64, from: &str, to: Option<&str>) -> ProfileRow {
        ProfileRow {
            id: id.into(),
            device_id: "de".into(),
            version,
            valid_from: from.into(),
            valid_to: to.map(Into::into),
            source: "json".into(),
            session_sha256: None,
            profile_json: "{}".into(),
            quality_json: None,
            magnetometer_passed: false,
            created_at: from.into(),
        }
    }

    #[test]
    fn latest_valid_profile_is_chosen_and_old_ones_warn() {
        let ps = vec![
            row("a", 1, "2024-01-01T00:00:00Z", None),
            row("b", 2, "2024-03-01T00:00:00Z", Some("2024-04-01T00:00:00Z")),
            row("c", 3, "2024-06-01T00:00:00Z", None),
        ];
        let (p, w) = choose_profile(&ps, Some("2024-03-10T00:00:00Z"), 30.0);
        assert_eq!(p.unwrap().id, "b");
        assert!(w.is_none());
        // After b's validity: a is the latest valid, and 100+ days old.
        let (p, w) = choose_profile(&ps, Some("2024-05-01T00:00:00Z"), 30.0);
        assert_eq!(p.unwrap().id, "a");
        assert!(w.unwrap().contains("days older"));
        // Before any profile: none, with a warning.
        let (p, w) = choose_profile(&ps, Some("2023-05-01T00:00:00Z"), 30.0);
        assert!(p.is_none());
        assert!(w.unwrap().contains("no calibration profile"));
        // No start time: the latest profile.
        let (p, w) = choose_profile(&ps, None, 30.0);
        assert_eq!(p.unwrap().id, "c");
        assert!(w.unwrap().contains("has no start time"));
        // A start time that is no date: the latest profile, and the text it had.
        let (p, w) = choose_profile(&ps, Some("last tuesday"), 30.0);
        assert_eq!(p.unwrap().id, "c");
        assert!(
            w.unwrap()
                .contains("start time \"last tuesday\" is not a date and time")
        );
        let (p, w) = choose_profile(&[], Some("2024-05-01T00:00:00Z"), 30.0);
        assert!(p.is_none() && w.is_some());
    }
}
