//! Laterality statistics (ALGORITHM.md §7): the pure functions the server calls to build
//! participant and cohort summaries.
//!
//! - [`binomial`]: two-sided exact binomial test of R vs L against p = 0.5.
//! - [`wilcoxon`]: Wilcoxon signed-rank test of a sample against 0.
//! - [`mann_whitney`]: Mann–Whitney U (Wilcoxon rank-sum) test between two samples.
//! - [`descriptive`]: mean, median, their 95 % confidence intervals, share below zero.
//! - [`laterality`]: pooling a participant's recordings, cohort summaries and comparisons.
//!
//! The tests reproduce **SciPy 1.17.1** (`binomtest`, `wilcoxon`, `mannwhitneyu` with their
//! defaults, `ttest_1samp(...).confidence_interval()`, `quantile_test(...).confidence_interval()`):
//! the expected values in the tests are SciPy's outputs, each with the Python call that produced
//! it. Where a function departs from SciPy (inputs SciPy answers with NaN) its doc says so.
//!
//! Crates: `statrs` (0.19, without its nalgebra/rand features) supplies the Student t quantile
//! and, for the median's confidence interval, the binomial CDF (regularised incomplete beta),
//! which are easy to get subtly wrong by hand. The binomial *test* does not use that CDF: near
//! the centre of a large distribution it is off by up to ~10⁻⁴ (see [`binomial`]); the normal tail comes from `libm::erfc` (musl's, ≲ 1 ulp), because statrs' erfc is off by
//! ~4·10⁻¹¹ relative. statrs' `stats_tests::mannwhitneyu` is *not* used: its exact p-value
//! enumerates all C(n1+n2, n1) rank subsets (≈ 4·10¹¹ for 8 vs 100 participants, a case SciPy's
//! 'auto' answers exactly), so [`mann_whitney`] counts the null distribution by recursion.
//! statrs has no Wilcoxon signed-rank test and no binomial test; those are written here.

pub mod binomial;
pub mod bouts;
pub mod clustered;
pub mod descriptive;
pub mod laterality;
pub mod mann_whitney;
pub mod random_effects;
pub mod reliability;
pub mod uncertainty;
pub mod wilcoxon;

pub use binomial::binomial_test_two_sided;
pub use descriptive::{
    ConfidenceInterval, Descriptive, describe, mean, mean_ci, median, median_ci, sample_sd, share_negative,
};
pub use laterality::{
    CohortComparison, CohortLevelSummary, CohortSummary, LeftRight, LevelComparison, ParticipantLevel,
    ParticipantSummary, RecordingCounts, cohort_summary, compare_cohorts, laterality_index, participant_summary,
    pooled_participant_summary,
};
pub use mann_whitney::{MannWhitneyResult, mann_whitney_u};
pub use wilcoxon::{WilcoxonResult, wilcoxon_signed_rank};

use serde::{Deserialize, Serialize};

/// Confidence level of every interval in the summaries: 95 %.
pub const CONFIDENCE_LEVEL: f64 = 0.95;

/// Bad input to a statistics function. Nothing is computed from partly invalid data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    #[error("{what}: no values (at least {min} needed)")]
    TooFew { what: String, min: usize },
    #[error("{what}[{index}] = {value}: not a finite number")]
    NotFinite { what: String, index: usize, value: f64 },
    #[error("binomial test: k = {k} successes out of n = {n} trials (need n ≥ 1 and k ≤ n)")]
    InvalidCount { k: u64, n: u64 },
    #[error("confidence level {level}: must lie strictly between 0 and 1")]
    InvalidLevel { level: f64 },
    #[error("recording {recording:?}: walking_s = {value}: must be finite and ≥ 0")]
    InvalidWalkingTime { recording: String, value: f64 },
    #[error("recording {recording:?}: counts key {key:?} is not a level in whole degrees")]
    InvalidLevelKey { recording: String, key: String },
}

/// How a p-value was obtained, so a reader can tell an exact from an approximate one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum PValueMethod {
    /// Exact null distribution (no ties, no zeros).
    Exact,
    /// Exact null distribution conditional on the observed tied ranks: every sign pattern
    /// enumerated (SciPy's deterministic permutation test for n ≤ 13 with ties or zeros).
    ExactConditional,
    /// Normal approximation with tie correction.
    Asymptotic,
    /// Nothing to test (every difference is zero): p = 1 by definition.
    Degenerate,
}

/// Refuses NaN and ±∞ with the index of the first offending value.
pub(crate) fn check_finite(values: &[f64], what: &str) -> Result<(), StatsError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(StatsError::NotFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Refuses fewer than `min` values.
pub(crate) fn check_len(values: &[f64], min: usize, what: &str) -> Result<(), StatsError> {
    if values.len() < min {
        return Err(StatsError::TooFew {
            what: what.to_string(),
            min,
        });
    }
    Ok(())
}

/// 1-based ranks with ties given their average rank (SciPy `rankdata(method='average')`), and
/// the size of every group of tied values (1 for an untied value). Values must be finite.
pub(crate) fn average_ranks(values: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut groups = Vec::new();
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        // Positions start..end (0-based) hold ranks start+1 ..= end; their average:
        let rank = (start + 1 + end) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        groups.push(end - start);
        start = end;
    }
    (ranks, groups)
}

/// Sum that is +0.0 when empty. `Iterator::sum` of f64 starts from −0.0 (the identity of IEEE
/// addition), so an empty sum would be serialised as `-0.0` where SciPy and readers expect 0.
pub(crate) fn sum_from_zero<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    values.into_iter().fold(0.0, |acc, v| acc + v)
}

/// Σ (t³ − t) over tie groups: the tie correction term of both rank tests.
pub(crate) fn tie_term(groups: &[usize]) -> f64 {
    groups.iter().map(|&t| (t as f64).powi(3) - t as f64).sum()
}

/// Upper tail of the standard normal, P(Z > z) = erfc(z/√2)/2, accurate far into the tail
/// (±∞ allowed). Uses `libm::erfc` (the musl/FreeBSD implementation, ≲ 1 ulp) rather than
/// statrs' `Normal::sf`, whose erfc is off by ~4·10⁻¹¹ relative (e.g. at z = 1.76).
pub(crate) fn normal_sf(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

/// Samples shared by the SciPy reference tests; `scripts/stats_reference.py` builds the same
/// ones with the same integer arithmetic (IEEE division gives identical f64 in both).
#[cfg(test)]
pub(crate) mod testdata {
    /// Distinct |x| = (i+1)/100 with a fixed sign pattern: no ties, no zeros.
    pub fn signed_hundredths(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let sign = if (i * i + 3 * i) % 7 < 3 { -1.0 } else { 1.0 };
                (i + 1) as f64 / 100.0 * sign
            })
            .collect()
    }

    /// Laterality indices from left/right counts: many ties, some zeros.
    pub fn li_like(n: usize, a: usize, b: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let left = ((i * a) % 17 + 1) as f64;
                let right = ((i * b) % 19 + 1) as f64;
                (right - left) / (right + left)
            })
            .collect()
    }

    /// |got − want| ≤ rel·|want| (or both exactly 0).
    pub fn assert_rel(got: f64, want: f64, rel: f64, what: &str) {
        let ok = got == want || (got - want).abs() <= rel * want.abs();
        assert!(ok, "{what}: got {got:e}, want {want:e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn average_ranks_match_scipy_rankdata() {
        // scipy.stats.rankdata([3, 1, 4, 1, 5, 9, 2, 6, 5, 3, 5])
        let (r, g) = average_ranks(&[3., 1., 4., 1., 5., 9., 2., 6., 5., 3., 5.]);
        assert_eq!(r, [4.5, 1.5, 6., 1.5, 8., 11., 3., 10., 8., 4.5, 8.]);
        let mut g = g;
        g.sort();
        assert_eq!(g, [1, 1, 1, 1, 2, 2, 3]);
        assert_eq!(tie_term(&g), 6.0 + 6.0 + 24.0);
    }

    #[test]
    fn empty_sums_are_positive_zero() {
        // The bug this guards against: `[].iter().sum::<f64>()` is −0.0 (Rust ≥ 1.81).
        assert_eq!(sum_from_zero(&[]).to_bits(), 0.0_f64.to_bits());
        assert_eq!(sum_from_zero(&[-0.0]).to_bits(), 0.0_f64.to_bits());
        assert_eq!(sum_from_zero(&[0.5, 1.5]), 2.0);
    }

    #[test]
    fn check_finite_names_the_first_bad_index() {
        let err = check_finite(&[0.0, 1.0, f64::NAN, f64::INFINITY], "li").unwrap_err();
        assert!(matches!(err, StatsError::NotFinite { index: 2, .. }), "{err}");
        assert!(err.to_string().starts_with("li[2] = NaN"), "{err}");
    }

    #[test]
    fn normal_sf_tails() {
        // scipy.stats.norm.sf(z) for z = 0, 1.959963984540054, 1.760344917693408, 10, -3, -inf
        assert_eq!(normal_sf(0.0), 0.5);
        testdata::assert_rel(normal_sf(1.959963984540054), 0.025, 1e-15, "z=1.96");
        testdata::assert_rel(normal_sf(1.760344917693408), 0.03917467129467792, 1e-15, "z=1.76");
        testdata::assert_rel(normal_sf(10.0), 7.61985302416047e-24, 1e-13, "z=10");
        testdata::assert_rel(normal_sf(-3.0), 0.9986501019683699, 1e-15, "z=-3");
        assert_eq!(normal_sf(f64::NEG_INFINITY), 1.0);
    }
}
