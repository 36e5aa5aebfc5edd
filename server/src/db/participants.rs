//! Participants (pseudonymous codes) of a study.

use super::{Page, new_id, now_text};
use serde::{Deserialize, Serialize};
use sqlx::SqliteExecutor;

#[derive(Debug, Clone, Serialize, sqlx::FromRow, utoipa::ToSchema)]
pub struct Participant {
    pub id: String,
    pub study_id: String,
    /// Pseudonymous code, unique in the study. Never a name.
    pub code: String,
    pub cohort_id: Option<String>,
    pub handedness: Option<String>,
    pub sex: Option<String>,
    pub age_band: Option<String>,
    pub notes: Option<String>,
    pub created_at: String,
    /// Diagnosis as the study names it (`PD`, `schizophrenia`, `control` …).
    pub diagnosis: Option<String>,
    /// Side of onset or of the lesion: `left`, `right` or `none`.
    pub affected_side: Option<String>,
    /// Free attributes the study groups by: a JSON object of strings, numbers and booleans.
    #[sqlx(json(nullable))]
    #[schema(value_type = Option<Object>)]
    pub attributes: Option<serde_json::Value>,
}

/// The writable fields of a participant (create and update).
#[derive(Debug, Clone, Default, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ParticipantFields {
    pub code: Option<String>,
    pub cohort_id: Option<String>,
    pub handedness: Option<String>,
    pub sex: Option<String>,
    pub age_band: Option<String>,
    pub notes: Option<String>,
    pub diagnosis: Option<String>,
    /// `left`, `right` or `none`.
    pub affected_side: Option<String>,
    /// A JSON object of strings, numbers and booleans (`{"onset_years": 3, "medicated": true}`);
    /// on update it replaces the whole object (`{}` clears it).
    #[schema(value_type = Option<Object>)]
    pub attributes: Option<serde_json::Value>,
}

pub async fn insert(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    code: &str,
    f: &ParticipantFields,
) -> sqlx::Result<Participant> {
    sqlx::query_as(
        "INSERT INTO participants (id, study_id, code, cohort_id, handedness, sex, age_band, notes, created_at, \
         diagnosis, affected_side, attributes) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING *",
    )
    .bind(new_id("pa"))
    .bind(study_id)
    .bind(code)
    .bind(&f.cohort_id)
    .bind(&f.handedness)
    .bind(&f.sex)
    .bind(&f.age_band)
    .bind(&f.notes)
    .bind(now_text())
    .bind(&f.diagnosis)
    .bind(&f.affected_side)
    .bind(f.attributes.as_ref().map(|a| a.to_string()))
    .fetch_one(ex)
    .await
}

pub async fn get(ex: impl SqliteExecutor<'_>, study_id: &str, id: &str) -> sqlx::Result<Option<Participant>> {
    sqlx::query_as("SELECT * FROM participants WHERE id = ? AND study_id = ?")
        .bind(id)
        .bind(study_id)
        .fetch_optional(ex)
        .await
}

/// Participants of a study, optionally of one cohort.
pub async fn list(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    cohort_id: Option<&str>,
    page: Page,
) -> sqlx::Result<Vec<Participant>> {
    sqlx::query_as(
        "SELECT * FROM participants WHERE study_id = ? AND (? IS NULL OR cohort_id = ?) \
         ORDER BY code, id LIMIT ? OFFSET ?",
    )
    .bind(study_id)
    .bind(cohort_id)
    .bind(cohort_id)
    .bind(page.limit)
    .bind(page.offset)
    .fetch_all(ex)
    .await
}

/// Updates the given fields (absent = unchanged). `clear_cohort` removes the cohort.
pub async fn update(
    ex: impl SqliteExecutor<'_>,
    study_id: &str,
    id: &str,
    f: &ParticipantFields,
    clear_cohort: bool,
) -> sqlx::Result<Option<Participant>> {
    sqlx::query_as(
        "UPDATE participants SET code = COALESCE(?, code), \
         cohort_id = CASE WHEN ? THEN NULL ELSE COALESCE(?, cohort_id) END, \
         handedness = COALESCE(?, handedness), sex = COALESCE(?, sex), \
         age_band = COALESCE(?, age_band), notes = COALESCE(?, notes), \
         diagnosis = COALESCE(?, diagnosis), affected_side = COALESCE(?, affected_side), \
         attributes = COALESCE(?, attributes) \
         WHERE id = ? AND study_id = ? RETURNING *",
    )
    .bind(&f.code)
    .bind(clear_cohort)
    .bind(&f.cohort_id)
    .bind(&f.handedness)
    .bind(&f.sex)
    .bind(&f.age_band)
    .bind(&f.notes)
    .bind(&f.diagnosis)
    .bind(&f.affected_side)
    .bind(f.attributes.as_ref().map(|a| a.to_string()))
    .bind(id)
    .bind(study_id)
    .fetch_optional(ex)
    .await
}

/// Deletes a participant that has no recordings (the foreign key refuses otherwise).
pub async fn delete(ex: impl SqliteExecutor<'_>, study_id: &str, id: &str) -> sqlx::Result<bool> {
    let r = sqlx::query("DELETE FROM participants WHERE id = ? AND study_id = ?")
        .bind(id)
        .bind(study_id)
        .execute(ex)
        .await?;
    Ok(r.rows_affected() > 0)
}

/// `(id, code)` of every participant of a study (the confusable-code check on create/update).
pub async fn codes(ex: impl SqliteExecutor<'_>, study_id: &str) -> sqlx::Result<Vec<(String, String)>> {
    sqlx::query_as("SELECT id, code FROM participants WHERE study_id = ?")
        .bind(study_id)
        .fetch_all(ex)
        .await
}

/// Every participant of a study (group filters of the summaries).
pub async fn all(ex: impl SqliteExecutor<'_>, study_id: &str) -> sqlx::Result<Vec<Participant>> {
    sqlx::query_as("SELECT * FROM participants WHERE study_id = ?")
        .bind(study_id)
        .fetch_all(ex)
        .await
}
