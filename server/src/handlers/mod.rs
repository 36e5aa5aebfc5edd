//! HTTP handlers, one file per resource. Handlers check access ([`crate::auth::Auth`]), call
//! `db::` functions and shape responses; they never contain SQL.

pub mod calibrations;
pub mod cohorts;
pub mod devices;
pub mod exports;
pub mod groups;
pub mod health;
pub mod jobs;
pub mod participants;
pub mod recordings;
pub mod results;
pub mod studies;
pub mod summaries;
pub mod tokens;
pub mod validations;

use crate::app::AppState;
use crate::auth::{Auth, Role};
use crate::db::{self, Page};
use crate::error::{ApiError, ApiResult};
use serde::{Deserialize, Serialize};

/// Default and largest page size of every list.
pub const DEFAULT_LIMIT: i64 = 100;
pub const MAX_LIMIT: i64 = 1000;

/// `?limit=&offset=` of every list.
#[derive(Debug, Clone, Copy, Default, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct PageQuery {
    /// Items per page (default 100, at most 1000: [`MAX_LIMIT`]).
    #[param(minimum = 1, maximum = 1000)]
    pub limit: Option<i64>,
    /// Items to skip (default 0).
    #[param(minimum = 0)]
    pub offset: Option<i64>,
}

impl PageQuery {
    pub fn page(self) -> ApiResult<Page> {
        let limit = self.limit.unwrap_or(DEFAULT_LIMIT);
        let offset = self.offset.unwrap_or(0);
        if !(1..=MAX_LIMIT).contains(&limit) {
            return Err(ApiError::bad_request(format!(
                "limit must be 1..={MAX_LIMIT}, got {limit}"
            )));
        }
        if offset < 0 {
            return Err(ApiError::bad_request("offset must be ≥ 0"));
        }
        Ok(Page { limit, offset })
    }
}

/// One page of a list.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Paged<T> {
    pub items: Vec<T>,
    pub limit: i64,
    pub offset: i64,
    /// Offset of the next page, `null` on the last page.
    pub next_offset: Option<i64>,
}

impl<T> Paged<T> {
    pub fn new(items: Vec<T>, page: Page) -> Self {
        let next_offset = (items.len() as i64 == page.limit).then_some(page.offset + page.limit);
        Self {
            items,
            limit: page.limit,
            offset: page.offset,
            next_offset,
        }
    }
}

/// Checks the caller's role in a study and loads it (404 if absent or invisible).
pub async fn study_for(state: &AppState, auth: &Auth, study_id: &str, min: Role) -> ApiResult<db::studies::Study> {
    auth.require(study_id, min)?;
    db::studies::get(&state.pool, study_id)
        .await?
        .ok_or_else(|| ApiError::not_found(format_args!("study '{study_id}'")))
}

/// Maps a uniqueness violation to 409 with `msg`, anything else to 500.
pub fn conflict(e: sqlx::Error, msg: impl FnOnce() -> String) -> ApiError {
    if db::is_unique_violation(&e) {
        ApiError::Conflict(msg())
    } else {
        e.into()
    }
}

/// A required, non-blank text field.
pub fn required<'a>(v: &'a Option<String>, field: &str) -> ApiResult<&'a str> {
    match v.as_deref().map(str::trim) {
        Some(s) if !s.is_empty() => Ok(s),
        _ => Err(ApiError::bad_request(format!(
            "field '{field}' is required and must not be blank"
        ))),
    }
}
