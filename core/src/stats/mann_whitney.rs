//! Mann–Whitney U (Wilcoxon rank-sum) test between two independent samples (the laterality
//! indices of two cohorts) — the paper's test of choice.
//!
//! Reproduces SciPy 1.17.1 `scipy.stats.mannwhitneyu(x, y)` with its defaults —
//! `use_continuity=True`, `alternative='two-sided'`, `method='auto'`:
//!
//! - exact null distribution of U when the smaller sample has ≤ 8 values and no value occurs
//!   twice in the pooled sample;
//! - otherwise the normal approximation with tie correction and continuity correction ½.
//!
//! `statrs::stats_tests::mannwhitneyu` follows the same rule but enumerates all C(n₁+n₂, n₁)
//! rank subsets for the exact p-value (C(108, 8) ≈ 4·10¹¹ for 8 vs 100 participants), and its
//! O(n²) input check; the counting recursion below costs O((n₁·n₂)²/4) additions instead.

use super::{PValueMethod, StatsError, average_ranks, check_finite, check_len, normal_sf, tie_term};
use serde::{Deserialize, Serialize};

/// Largest size of the smaller sample for which SciPy's 'auto' uses the exact distribution.
pub const EXACT_MAX_SMALLER_N: usize = 8;

/// Result of [`mann_whitney_u`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MannWhitneyResult {
    pub n_x: usize,
    pub n_y: usize,
    /// U of the first sample: the number of pairs (x, y) with x > y, ties counting ½
    /// (SciPy's `statistic`).
    pub u_x: f64,
    /// U of the second sample, n_x·n_y − u_x.
    pub u_y: f64,
    /// Standardised max(u_x, u_y) with continuity correction, when the normal approximation
    /// was used.
    pub z: Option<f64>,
    /// Two-sided p-value.
    pub p_value: f64,
    pub method: PValueMethod,
}

/// Two-sided Mann–Whitney U test of `x` against `y` (see module doc for the SciPy behaviour
/// reproduced). Errors: either sample empty, NaN or ±∞.
pub fn mann_whitney_u(x: &[f64], y: &[f64]) -> Result<MannWhitneyResult, StatsError> {
    check_len(x, 1, "mann-whitney first sample")?;
    check_len(y, 1, "mann-whitney second sample")?;
    check_finite(x, "mann-whitney first sample")?;
    check_finite(y, "mann-whitney second sample")?;
    let (n1, n2) = (x.len(), y.len());
    let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
    let (ranks, groups) = average_ranks(&pooled);
    let r1: f64 = ranks[..n1].iter().sum();
    let u_x = r1 - (n1 * (n1 + 1)) as f64 / 2.0;
    let u_y = (n1 * n2) as f64 - u_x;
    let u = u_x.max(u_y);
    let ties = groups.iter().any(|&g| g > 1);
    let mut result = MannWhitneyResult {
        n_x: n1,
        n_y: n2,
        u_x,
        u_y,
        z: None,
        p_value: 1.0,
        method: PValueMethod::Exact,
    };
    if n1.min(n2) <= EXACT_MAX_SMALLER_N && !ties {
        // Without ties U is an integer; P(U ≥ u) = P(U ≤ n1·n2 − u) by symmetry.
        let counts = u_counts(n1.min(n2), n1.max(n2));
        let total: f64 = counts.iter().sum();
        let lower = (n1 * n2) as f64 - u;
        let tail: f64 = counts[..=lower as usize].iter().sum();
        result.p_value = (2.0 * tail / total).min(1.0);
    } else {
        let (a, b) = (n1 as f64, n2 as f64);
        let n = a + b;
        let sd = (a * b / 12.0 * ((n + 1.0) - tie_term(&groups) / (n * (n - 1.0)))).sqrt();
        // All values equal: sd = 0 and z = −∞ (u − mean = 0, minus ½), so p = 1 as in SciPy.
        let z = (u - a * b / 2.0 - 0.5) / sd;
        result.method = PValueMethod::Asymptotic;
        result.z = Some(z);
        result.p_value = (2.0 * normal_sf(z)).clamp(0.0, 1.0);
    }
    Ok(result)
}

/// Number of orderings of m x-values among n y-values giving each U = 0..=m·n (U = pairs with
/// x > y). The largest pooled value is either an x above all n y's (adds n to U) or a y:
/// `f(j, k)[u] = f(j−1, k)[u − k] + f(j, k−1)[u]`, with f(0, k) = f(j, 0) = [1].
/// Counts are kept in f64: only additions of positive numbers, so no cancellation.
fn u_counts(m: usize, n: usize) -> Vec<f64> {
    // f[j] holds f(j, k) for the current k.
    let mut f: Vec<Vec<f64>> = vec![vec![1.0]; m + 1];
    for k in 1..=n {
        for j in 1..=m {
            let mut next = vec![0.0; j * k + 1];
            for (u, c) in f[j].iter().enumerate() {
                next[u] += c;
            }
            for (u, c) in f[j - 1].iter().enumerate() {
                next[u + k] += c;
            }
            f[j] = next;
        }
    }
    f.swap_remove(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u_counts_small_case_by_hand() {
        // m = 2, n = 2: the 6 orderings give U = 0, 1, 2, 2, 3, 4.
        assert_eq!(u_counts(2, 2), [1.0, 1.0, 2.0, 1.0, 1.0]);
        // Totals are binomial coefficients C(m+n, m).
        assert_eq!(u_counts(3, 7).iter().sum::<f64>(), 120.0);
        assert_eq!(u_counts(8, 40).iter().sum::<f64>(), 377_348_994.0);
    }
}
