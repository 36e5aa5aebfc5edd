//! The `calibrate` job: a calibration session file → a new immutable profile version.

use super::{JobError, run_cpu};
use crate::analysis::{self, Progress, SessionOptions};
use crate::app::AppState;
use crate::db::{self, jobs::Job};
use serde::{Deserialize, Serialize};

/// Parameters of a calibrate job (stored as the job's `params_json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CalibrateParams {
    /// Validity start; default = the session's start time, else the upload time.
    pub valid_from: Option<String>,
    pub valid_to: Option<String>,
    pub file_name: Option<String>,
    /// The `rotometer calibrate` options (turns per block, soft iron, magnetometer required).
    #[serde(default)]
    pub options: SessionOptions,
}

pub async fn execute(state: &AppState, owner: &str, job: &Job, progress: Progress) -> Result<(), JobError> {
    let pool = &state.pool;
    let device_id = job
        .device_id
        .clone()
        .ok_or_else(|| JobError::Permanent("calibrate job without a device".into()))?;
    let key = job
        .input_key
        .clone()
        .ok_or_else(|| JobError::Permanent("calibrate job without a session file".into()))?;
    let params: CalibrateParams =
        serde_json::from_str(&job.params_json).map_err(|e| JobError::Permanent(format!("job parameters: {e}")))?;
    let device = db::devices::get_any(pool, &device_id)
        .await?
        .ok_or_else(|| JobError::Permanent(format!("device {device_id} no longer exists")))?;
    let path = state.store.local_path(&key).await?;
    let name = params.file_name.clone().unwrap_or_else(|| "session".to_string());
    let options = params.options;
    let out = run_cpu(state, move || {
        analysis::calibrate_session(&path, &name, &device.serial, &options)
    })
    .await?
    .map_err(JobError::Permanent)?;
    progress.set(1.0);
    let valid_from = params
        .valid_from
        .clone()
        .or_else(|| out.session_start.as_deref().and_then(crate::timeutil::normalize))
        .unwrap_or_else(|| job.created_at.clone());
    if let Some(to) = &params.valid_to
        && *to <= valid_from
    {
        return Err(JobError::Permanent(format!(
            "valid_to ({to}) is not after the profile's valid_from ({valid_from}, the session's start)"
        )));
    }
    let profile_json = serde_json::to_string(&out.profile).map_err(|e| JobError::Transient(e.into()))?;
    let quality_json = out.quality.to_string();

    let mut tx = db::begin_write(pool).await?;
    let row = db::calibrations::insert(
        &mut tx,
        &db::calibrations::NewProfile {
            device_id: &device_id,
            valid_from: &valid_from,
            valid_to: params.valid_to.as_deref(),
            source: "session",
            session_sha256: Some(&key),
            profile_json: &profile_json,
            quality_json: Some(&quality_json),
            magnetometer_passed: out.profile.magnetometer_passed(),
        },
    )
    .await?;
    if !db::jobs::complete(&mut *tx, &job.id, owner, None, Some(&row.id), None).await? {
        drop(tx);
        return Err(JobError::LeaseLost);
    }
    tx.commit().await?;
    Ok(())
}
