//! The `validate` job: recordings of a study + a stored reference path → the
//! `ValidationReport` (`rotometer validate --json`), stored on the validation row.
//!
//! Each recording is analysed with its device's calibration profile, chosen as the `analyze`
//! job chooses it ([`super::analyze::choose_profile`]: the latest version valid at the
//! recording's start), and its device's mounting; the rest is
//! [`crate::validation::validate_recordings`], the code of `rotometer validate`.

use super::{JobError, run_cpu};
use crate::analysis::{self, Progress};
use crate::app::AppState;
use crate::db::{self, jobs::Job};
use crate::validation::{ValidationInput, ValidationOptions, validate_recordings};
use rotometer_core::calibration::CalibrationProfile;
use rotometer_core::counter::CounterParams;
use rotometer_core::mounting::MountingSpec;
use rotometer_core::orientation::Method;
use rotometer_core::validation::align::AlignFeature;
use rotometer_core::validation::{self, AlignParams, ClassifyParams, ReferencePath, ValidationParams};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Parameters of a validation (stored as the job's and the validation's `params_json`), with
/// the defaults of `rotometer validate` filled in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ValidateParams {
    /// Methods compared; empty = marg,imu,mag,raw when every recording has a magnetometer,
    /// else imu,raw (`--method`).
    #[schema(value_type = Vec<String>)]
    pub methods: Vec<Method>,
    /// Method whose heading is aligned; `null` = each recording's `analyze` default
    /// (`--align-method`).
    #[schema(value_type = Option<String>)]
    pub align_method: Option<Method>,
    /// Largest difference between a measured event's aligned time and its reference event, s
    /// (default 3, `--tolerance-s`).
    pub tolerance_s: f64,
    /// Sakoe–Chiba band half-width, fraction of the longer series (default 0.1,
    /// `--band-fraction`).
    pub band_fraction: f64,
    /// Rate the headings are decimated to for alignment, Hz (default 5, `--align-rate-hz`).
    pub align_rate_hz: f64,
    /// What DTW compares: `turn_rate` (default, derivative DTW) or `heading` (`--align-on`).
    #[serde(default)]
    #[schema(value_type = String)]
    pub align_on: AlignFeature,
}

impl Default for ValidateParams {
    fn default() -> Self {
        Self {
            methods: Vec::new(),
            align_method: None,
            tolerance_s: validation::classify::DEFAULT_TOLERANCE_S,
            band_fraction: validation::dtw::DEFAULT_BAND_FRACTION,
            align_rate_hz: validation::dtw::DEFAULT_ALIGN_RATE_HZ,
            align_on: AlignFeature::default(),
        }
    }
}

impl ValidateParams {
    /// The same checks as `rotometer validate`; `Err` names the field.
    pub fn check(&self) -> Result<(), String> {
        if !(self.tolerance_s.is_finite() && self.tolerance_s > 0.0) {
            return Err("tolerance_s must be a positive number of seconds".into());
        }
        if !(self.band_fraction.is_finite() && self.band_fraction > 0.0 && self.band_fraction <= 1.0) {
            return Err("band_fraction must be in (0, 1]".into());
        }
        if !(self.align_rate_hz.is_finite() && self.align_rate_hz > 0.0) {
            return Err("align_rate_hz must be a positive number".into());
        }
        Ok(())
    }

    /// The core's parameters (what `rotometer validate` builds from the same flags).
    pub fn validation_params(&self) -> ValidationParams {
        ValidationParams {
            counter: CounterParams::default(),
            align: AlignParams {
                rate_hz: self.align_rate_hz,
                band_fraction: self.band_fraction,
                feature: self.align_on,
                ..AlignParams::default()
            },
            classify: ClassifyParams {
                tolerance_s: self.tolerance_s,
            },
        }
    }
}

/// A recording ready for the blocking pool: where its file is and how to analyse it.
struct Prepared {
    path: PathBuf,
    name: String,
    calibration: Option<CalibrationProfile>,
    mounting: MountingSpec,
}

pub async fn execute(state: &AppState, owner: &str, job: &Job, progress: Progress) -> Result<(), JobError> {
    let pool = &state.pool;
    let v = db::validations::get_by_job(pool, &job.id)
        .await?
        .ok_or_else(|| JobError::Permanent("validate job without a validation".into()))?;
    let params: ValidateParams =
        serde_json::from_str(&v.params_json).map_err(|e| JobError::Permanent(format!("validation parameters: {e}")))?;
    let rec_ids: Vec<String> = serde_json::from_str(&v.recording_ids_json)
        .map_err(|e| JobError::Permanent(format!("validation recordings: {e}")))?;
    let path_row = db::reference_paths::get_any(pool, &v.reference_path_id)
        .await?
        .ok_or_else(|| JobError::Permanent(format!("reference path {} no longer exists", v.reference_path_id)))?;
    let label = format!("reference path {}", path_row.id);
    let reference = ReferencePath::from_json(&path_row.json, &label).map_err(|e| JobError::Permanent(e.to_string()))?;

    let mut prepared = Vec::with_capacity(rec_ids.len());
    for id in &rec_ids {
        let rec = db::recordings::get_any(pool, id)
            .await?
            .filter(|r| r.study_id == v.study_id)
            .ok_or_else(|| JobError::Permanent(format!("recording {id} no longer exists")))?;
        let (profiles, mounting) = match &rec.device_id {
            Some(dev) => (
                db::calibrations::all_for_device(pool, dev).await?,
                db::devices::get_any(pool, dev).await?.map(|d| d.mounting),
            ),
            None => (Vec::new(), None),
        };
        let (profile, _warning) = super::analyze::choose_profile(
            &profiles,
            rec.start_time.as_deref(),
            state.config.calibration_max_age_days,
        );
        let calibration = match profile {
            Some(p) => Some(
                CalibrationProfile::from_json(&p.profile_json)
                    .map_err(|e| JobError::Permanent(format!("calibration profile {}: {e}", p.id)))?,
            ),
            None => None,
        };
        let mounting: MountingSpec = mounting
            .as_deref()
            .unwrap_or("auto")
            .parse()
            .map_err(|e| JobError::Permanent(format!("device mounting of recording {id}: {e}")))?;
        prepared.push(Prepared {
            path: state.store.local_path(&rec.storage_key).await?,
            name: rec.file_name.clone().unwrap_or_else(|| rec.id.clone()),
            calibration,
            mounting,
        });
    }

    let options = ValidationOptions {
        methods: params.methods.clone(),
        align_method: params.align_method,
        params: params.validation_params(),
    };
    let report = run_cpu(state, move || {
        let inputs: Vec<ValidationInput<'_>> = prepared
            .iter()
            .map(|p| ValidationInput {
                source: p.name.clone(),
                open: Box::new(move || Ok(analysis::open_source(&p.path, &p.name)?)),
                calibration: p.calibration.clone(),
                mounting: p.mounting.clone(),
            })
            .collect();
        validate_recordings(&reference, &label, &inputs, &options, &mut |f| progress.set(f))
    })
    .await?
    .map_err(|e| JobError::Permanent(format!("{e:#}")))?;
    let report_json = serde_json::to_string(&report).map_err(|e| JobError::Transient(e.into()))?;

    let mut tx = db::begin_write(pool).await?;
    db::validations::set_report(&mut *tx, &v.id, &report_json).await?;
    if !db::jobs::complete(&mut *tx, &job.id, owner, None, None, None).await? {
        drop(tx); // rolls back: another worker owns the job now
        return Err(JobError::LeaseLost);
    }
    tx.commit().await?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_commands_and_bad_values_name_the_field() {
        let p = ValidateParams::default();
        assert!(p.check().is_ok());
        let vp = p.validation_params();
        assert_eq!(vp, ValidationParams::default());
        for (bad, field) in [
            (
                ValidateParams {
                    tolerance_s: 0.0,
                    ..ValidateParams::default()
                },
                "tolerance_s",
            ),
            (
                ValidateParams {
                    band_fraction: 1.5,
                    ..ValidateParams::default()
                },
                "band_fraction",
            ),
            (
                ValidateParams {
                    align_rate_hz: f64::NAN,
                    ..ValidateParams::default()
                },
                "align_rate_hz",
            ),
        ] {
            assert!(bad.check().unwrap_err().contains(field));
        }
    }
}
