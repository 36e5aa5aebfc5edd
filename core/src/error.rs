//! Errors and warnings that name the file, line, field and reason.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Where in an input a finding was made. Every field that is known is filled in, so the user
/// can go straight to the offending byte.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Location {
    /// File name (as given by the user).
    pub file: String,
    /// 1-based line number for text formats.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<u64>,
    /// Column / field name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// Byte offset for binary formats (e.g. a CWA sector's offset).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub byte_offset: Option<u64>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(off) = self.byte_offset {
            write!(f, " @byte {off}")?;
        }
        if let Some(field) = &self.field {
            write!(f, " [{field}]")?;
        }
        Ok(())
    }
}

/// One problem found in an input: where, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Issue {
    #[serde(flatten)]
    pub at: Location,
    pub reason: String,
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.at, self.reason)
    }
}

/// A non-fatal finding (a gap, a skipped corrupt sector): the data stays usable and the user is
/// told. `kind` is a stable machine-readable tag (e.g. `"gap"`, `"corrupt_sector"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct Warning {
    /// Stable tag, e.g. `gap`, `corrupt_sector`, `calibration`.
    pub kind: String,
    pub message: String,
    /// Recording time the warning refers to, seconds from start; absent when it has none.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "utoipa", schema(nullable = false))]
    pub t_s: Option<f64>,
}

/// How many issues a rejected input lists at most; the count of the rest is still reported.
pub const MAX_LISTED_ISSUES: usize = 20;

/// Why a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The message carries the I/O error's text; it is not also exposed as `source()`, which
    /// made `{:#}` print it twice ("…: Is a directory (os error 21): Is a directory (os error 21)").
    #[error("{file}: {error}")]
    Io { file: String, error: std::io::Error },
    /// The input is not usable; every reason found (up to [`MAX_LISTED_ISSUES`]) is listed.
    #[error("{file}: recording rejected, {total} problem(s):\n{}", list_issues(.issues, *.total))]
    Invalid {
        file: String,
        issues: Vec<Issue>,
        /// Total number of problems found (may exceed `issues.len()`).
        total: usize,
    },
    /// Format not recognised / unsupported.
    #[error("{file}: {reason}")]
    Unsupported { file: String, reason: String },
}

fn list_issues(issues: &[Issue], total: usize) -> String {
    let mut s = issues.iter().map(|i| format!("  - {i}")).collect::<Vec<_>>().join("\n");
    if total > issues.len() {
        s.push_str(&format!("\n  … and {} more", total - issues.len()));
    }
    s
}

/// Collects issues up to a limit while counting all of them.
#[derive(Debug, Default, Clone)]
pub struct IssueList {
    pub issues: Vec<Issue>,
    pub total: usize,
}

impl IssueList {
    pub fn push(&mut self, issue: Issue) {
        self.total += 1;
        if self.issues.len() < MAX_LISTED_ISSUES {
            self.issues.push(issue);
        }
    }
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }
    /// Turns the collected issues into an error, or `Ok(())` when there are none.
    pub fn into_result(self, file: &str) -> Result<(), ReadError> {
        if self.total == 0 {
            Ok(())
        } else {
            Err(ReadError::Invalid {
                file: file.to_string(),
                issues: self.issues,
                total: self.total,
            })
        }
    }
}
