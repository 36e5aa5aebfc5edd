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
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "utoipa", schema(description = "Mann–Whitney U test."))]
pub struct MannWhitneyResult {
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n_x: usize,
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n_y: usize,
    /// U of the first sample: the number of pairs (x, y) with x > y, ties counting ½
    /// (SciPy's `statistic`).
    pub u_x: f64,
    /// U of the second sample, n_x·n_y − u_x.
    pub u_y: f64,
    /// Standardised max(u_x, u_y) with continuity correction, when the normal approximation
    /// was used.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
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
    use crate::stats::testdata::{assert_rel, li_like, signed_hundredths};

    fn check(x: &[f64], y: &[f64], u_x: f64, p_value: f64, method: PValueMethod, what: &str) {
        let r = mann_whitney_u(x, y).unwrap();
        assert_eq!(r.u_x, u_x, "{what}: U");
        assert_eq!(r.u_x + r.u_y, (x.len() * y.len()) as f64, "{what}: U sum");
        assert_rel(r.p_value, p_value, 1e-12, what);
        assert_eq!(r.method, method, "{what}: method");
        // Swapping the samples swaps the U's and keeps p.
        let s = mann_whitney_u(y, x).unwrap();
        assert_eq!((s.u_x, s.u_y), (r.u_y, r.u_x), "{what}: swapped");
        assert_rel(s.p_value, r.p_value, 1e-14, what);
    }

    // Expected values: `scipy.stats.mannwhitneyu(x, y)` (SciPy 1.17.1, all defaults), printed
    // as `statistic`, `pvalue` by `python3 scripts/stats_reference.py`.

    #[test]
    fn exact_without_ties_matches_scipy() {
        use PValueMethod::Exact;
        // stats.mannwhitneyu([0.2], [0.4]) -> 0.0, 1.0
        check(&[0.2], &[0.4], 0.0, 1.0, Exact, "1 vs 1");
        // SciPy's docstring example:
        // stats.mannwhitneyu([19, 22, 16, 29, 24], [20, 11, 17, 12]) -> 17.0, 0.1111111111111111
        check(
            &[19., 22., 16., 29., 24.],
            &[20., 11., 17., 12.],
            17.0,
            0.1111111111111111,
            Exact,
            "5 vs 4",
        );
        // Complete separation (one-sided data):
        // stats.mannwhitneyu([0.5, 0.6, 0.7], [-0.1, -0.2, -0.3, -0.4, 0.0, 0.1, 0.2, 0.3])
        //   -> 24.0, 0.012121212121212121
        let below = [-0.1, -0.2, -0.3, -0.4, 0.0, 0.1, 0.2, 0.3];
        check(&[0.5, 0.6, 0.7], &below, 24.0, 0.012121212121212121, Exact, "3 vs 8");
        // x = signed_hundredths(16): stats.mannwhitneyu(x[:8], x[8:]) -> 16.0, 0.10489510489510488
        let x = signed_hundredths(16);
        check(&x[..8], &x[8..], 16.0, 0.10489510489510488, Exact, "8 vs 8");
        // x = signed_hundredths(108); a = x[::13][:8];
        // b = [v for i, v in enumerate(x) if i % 13 != 0 or i >= 104]
        // stats.mannwhitneyu(a, b) -> 345.0, 0.5295347958075594
        let x = signed_hundredths(108);
        let a: Vec<f64> = x.iter().step_by(13).take(8).copied().collect();
        let b: Vec<f64> = (0..108).filter(|i| i % 13 != 0 || *i >= 104).map(|i| x[i]).collect();
        assert_eq!((a.len(), b.len()), (8, 100));
        check(&a, &b, 345.0, 0.5295347958075594, Exact, "8 vs 100");
    }

    #[test]
    fn asymptotic_matches_scipy() {
        use PValueMethod::Asymptotic;
        // Both > 8: x = signed_hundredths(18); stats.mannwhitneyu(x[:9], x[9:])
        //   -> 18.0, 0.052058768750600205
        let x = signed_hundredths(18);
        check(&x[..9], &x[9..], 18.0, 0.052058768750600205, Asymptotic, "9 vs 9");
        // Ties in small samples:
        // stats.mannwhitneyu([0.1, 0.2, 0.2, 0.4, 0.5, 0.5], [0.0, 0.2, -0.1, 0.3, 0.1])
        //   -> 24.5, 0.09570475117488142
        let (a, b) = ([0.1, 0.2, 0.2, 0.4, 0.5, 0.5], [0.0, 0.2, -0.1, 0.3, 0.1]);
        check(&a, &b, 24.5, 0.09570475117488142, Asymptotic, "6 vs 5 ties");
        // stats.mannwhitneyu(li_like(20, 13, 7), li_like(25, 5, 11)) -> 236.5, 0.7663247049796091
        let (a, b) = (li_like(20, 13, 7), li_like(25, 5, 11));
        check(&a, &b, 236.5, 0.7663247049796091, Asymptotic, "20 vs 25 LI-like");
        // All equal: stats.mannwhitneyu([0.2], [0.2]) -> 0.5, 1.0;
        // stats.mannwhitneyu([0.25] * 10, [0.25] * 10) -> 50.0, 1.0
        check(&[0.2], &[0.2], 0.5, 1.0, Asymptotic, "1 vs 1 equal");
        check(&[0.25; 10], &[0.25; 10], 50.0, 1.0, Asymptotic, "10 vs 10 equal");
    }

    #[test]
    fn refuses_empty_and_non_finite() {
        assert!(matches!(mann_whitney_u(&[], &[1.0]), Err(StatsError::TooFew { .. })));
        assert!(matches!(mann_whitney_u(&[1.0], &[]), Err(StatsError::TooFew { .. })));
        let err = mann_whitney_u(&[0.1], &[0.2, 0.3, f64::NAN]).unwrap_err();
        assert!(matches!(err, StatsError::NotFinite { index: 2, .. }), "{err}");
        assert!(err.to_string().contains("second sample"), "{err}");
    }

    #[test]
    fn u_counts_small_case_by_hand() {
        // m = 2, n = 2: the 6 orderings give U = 0, 1, 2, 2, 3, 4.
        assert_eq!(u_counts(2, 2), [1.0, 1.0, 2.0, 1.0, 1.0]);
        // Totals are binomial coefficients C(m+n, m).
        assert_eq!(u_counts(3, 7).iter().sum::<f64>(), 120.0);
        assert_eq!(u_counts(8, 40).iter().sum::<f64>(), 377_348_994.0);
    }
}
