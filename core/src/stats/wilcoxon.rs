//! Wilcoxon signed-rank test of one sample against 0 (a cohort's laterality indices).
//!
//! Reproduces SciPy 1.17.1 `scipy.stats.wilcoxon(x)` with its defaults — `zero_method='wilcox'`,
//! `correction=False`, `alternative='two-sided'`, `method='auto'` — which decides as follows
//! (n counts every value given, zeros included):
//!
//! 1. n > 50: normal approximation with tie correction, no continuity correction.
//! 2. n ≤ 50, no zeros and no ties among |x|: exact null distribution of R+.
//! 3. n ≤ 13 with zeros or ties: SciPy runs `permutation_test` over all 2ⁿ sign flips, which is
//!    deterministic for n ≤ 13 (2¹³ < its 9999 resamples) and equals the exact distribution of
//!    R+ *conditional on the observed tied ranks*; that is what is computed here.
//! 4. otherwise (14 ≤ n ≤ 50 with zeros or ties): normal approximation as in 1.
//!
//! Zeros are dropped before ranking (Wilcoxon's method). When nothing but zeros is left SciPy
//! answers p = 1 for n ≤ 13 and NaN (0/0) above; here p = 1 with method `degenerate` for any n.

use super::{PValueMethod, StatsError, average_ranks, check_finite, check_len, normal_sf, sum_from_zero, tie_term};
use serde::{Deserialize, Serialize};

/// Largest n (zeros included) for SciPy's exact test without ties or zeros.
pub const EXACT_MAX_N: usize = 50;
/// Largest n (zeros included) for which SciPy's permutation test enumerates every sign flip.
pub const CONDITIONAL_MAX_N: usize = 13;

/// Result of [`wilcoxon_signed_rank`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "utoipa", schema(description = "Wilcoxon signed-rank test against 0."))]
pub struct WilcoxonResult {
    /// Values given.
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n: usize,
    /// Values that are not zero (the ones ranked).
    #[cfg_attr(feature = "utoipa", schema(value_type = u64))]
    pub n_nonzero: usize,
    /// min(R+, R−): SciPy's two-sided `statistic`.
    pub statistic: f64,
    /// Sum of the ranks of |x| over positive values.
    pub r_plus: f64,
    /// Sum of the ranks of |x| over negative values.
    pub r_minus: f64,
    /// (R+ − E[R+]) / sd(R+) with tie correction, when the normal approximation was used;
    /// positive when positive values dominate (SciPy reports −|z|).
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub z: Option<f64>,
    /// Two-sided p-value.
    pub p_value: f64,
    pub method: PValueMethod,
}

/// Two-sided Wilcoxon signed-rank test of `x` against a median of 0 (see module doc for the
/// exact SciPy behaviour reproduced). Errors: empty input, NaN or ±∞.
pub fn wilcoxon_signed_rank(x: &[f64]) -> Result<WilcoxonResult, StatsError> {
    const WHAT: &str = "wilcoxon sample";
    check_len(x, 1, WHAT)?;
    check_finite(x, WHAT)?;
    let n = x.len();
    let nonzero: Vec<f64> = x.iter().copied().filter(|&v| v != 0.0).collect();
    let m = nonzero.len();
    let (ranks, groups) = average_ranks(&nonzero.iter().map(|v| v.abs()).collect::<Vec<_>>());
    // From +0.0: with no positive value R+ (and so the statistic) is 0, not −0.0.
    let r_plus = sum_from_zero(nonzero.iter().zip(&ranks).filter(|(v, _)| **v > 0.0).map(|(_, r)| r));
    let r_minus = (m * (m + 1)) as f64 / 2.0 - r_plus;
    let mut result = WilcoxonResult {
        n,
        n_nonzero: m,
        statistic: r_plus.min(r_minus),
        r_plus,
        r_minus,
        z: None,
        p_value: 1.0,
        method: PValueMethod::Degenerate,
    };
    if m == 0 {
        return Ok(result);
    }
    let ties = groups.iter().any(|&g| g > 1);
    result.method = if n > EXACT_MAX_N {
        PValueMethod::Asymptotic
    } else if !ties && m == n {
        PValueMethod::Exact
    } else if n <= CONDITIONAL_MAX_N {
        PValueMethod::ExactConditional
    } else {
        PValueMethod::Asymptotic
    };
    if result.method == PValueMethod::Asymptotic {
        let mf = m as f64;
        let mean = mf * (mf + 1.0) / 4.0;
        let var = (mf * (mf + 1.0) * (2.0 * mf + 1.0) - tie_term(&groups) / 2.0) / 24.0;
        let z = (r_plus - mean) / var.sqrt();
        result.z = Some(z);
        result.p_value = (2.0 * normal_sf(z.abs())).min(1.0);
    } else {
        // Average ranks are multiples of ½, so doubled ranks are exact integers.
        let doubled: Vec<u64> = ranks.iter().map(|r| (2.0 * r) as u64).collect();
        let observed: u64 = nonzero
            .iter()
            .zip(&doubled)
            .filter(|(v, _)| **v > 0.0)
            .map(|(_, d)| d)
            .sum();
        result.p_value = sign_flip_p_two_sided(&doubled, observed);
    }
    Ok(result)
}

/// Two-sided p-value of `observed` = Σ of the ranks given a plus sign, when each rank's sign is
/// plus or minus with probability ½ independently: `min(1, 2·min(P(S ≤ obs), P(S ≥ obs)))`.
/// Counts subset sums by dynamic programming (≤ 50 ranks, so counts ≤ 2⁵⁰ are exact in f64).
fn sign_flip_p_two_sided(doubled_ranks: &[u64], observed: u64) -> f64 {
    let total: u64 = doubled_ranks.iter().sum();
    let mut counts = vec![0.0_f64; total as usize + 1];
    counts[0] = 1.0;
    let mut reach = 0usize;
    for &r in doubled_ranks {
        let r = r as usize;
        for s in (0..=reach).rev() {
            counts[s + r] += counts[s];
        }
        reach += r;
    }
    let all = 2f64.powi(doubled_ranks.len() as i32);
    let obs = observed as usize;
    let le: f64 = counts[..=obs].iter().sum::<f64>() / all;
    let ge: f64 = counts[obs..].iter().sum::<f64>() / all;
    (2.0 * le.min(ge)).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::testdata::{assert_rel, li_like, signed_hundredths};

    fn check(x: &[f64], statistic: f64, p_value: f64, method: PValueMethod, what: &str) {
        let r = wilcoxon_signed_rank(x).unwrap();
        assert_eq!(r.statistic, statistic, "{what}: statistic");
        assert_rel(r.p_value, p_value, 1e-12, what);
        assert_eq!(r.method, method, "{what}: method");
        assert_eq!(r.r_plus + r.r_minus, (r.n_nonzero * (r.n_nonzero + 1)) as f64 / 2.0);
    }

    // Expected values: `scipy.stats.wilcoxon(x)` (SciPy 1.17.1, all defaults), printed as
    // `statistic`, `pvalue` by `python3 scripts/stats_reference.py` (which builds x the same way).

    #[test]
    fn exact_without_ties_or_zeros_matches_scipy() {
        use PValueMethod::Exact;
        // stats.wilcoxon([0.5]) -> 0.0, 1.0
        check(&[0.5], 0.0, 1.0, Exact, "n=1");
        // stats.wilcoxon([0.1, -0.2, 0.3, 0.4, 0.5]) -> 2.0, 0.1875
        check(&[0.1, -0.2, 0.3, 0.4, 0.5], 2.0, 0.1875, Exact, "n=5");
        // One-sided data: stats.wilcoxon([0.05, 0.1, ..., 0.5]) -> 0.0, 0.001953125
        let positive: Vec<f64> = (1..=10).map(|i| i as f64 * 0.05).collect();
        check(&positive, 0.0, 0.001953125, Exact, "n=10 all positive");
        // stats.wilcoxon(signed_hundredths(30)) -> 137.0, 0.049710121005773544
        check(&signed_hundredths(30), 137.0, 0.049710121005773544, Exact, "n=30");
        // stats.wilcoxon(signed_hundredths(50)) -> 386.0, 0.014479791748943427
        check(&signed_hundredths(50), 386.0, 0.014479791748943427, Exact, "n=50");
    }

    #[test]
    fn ties_or_zeros_up_to_13_match_scipy_permutation_test() {
        use PValueMethod::ExactConditional;
        // stats.wilcoxon([0.2, -0.2, 0.5, 0.5, -0.1, 0.3, 0.3, 0.7]) -> 3.5, 0.046875
        check(
            &[0.2, -0.2, 0.5, 0.5, -0.1, 0.3, 0.3, 0.7],
            3.5,
            0.046875,
            ExactConditional,
            "n=8 ties",
        );
        // stats.wilcoxon([0.0, 0.0, 0.1, -0.3, 0.4, 0.2, 0.5, 0.6, -0.05, 0.25]) -> 6.0, 0.109375
        let zeros = [0.0, 0.0, 0.1, -0.3, 0.4, 0.2, 0.5, 0.6, -0.05, 0.25];
        check(&zeros, 6.0, 0.109375, ExactConditional, "n=10 zeros");
        // stats.wilcoxon([0.1, 0.1, -0.2, 0.3, 0.3, 0.3, -0.4, 0.5, 0.6, 0.7, 0.8, -0.9, 1.0])
        //   -> 22.0, 0.10498046875
        check(&N13_TIES, 22.0, 0.10498046875, ExactConditional, "n=13 ties");
        // LIs from 1:2 and 2:4 turns are the same f64, so they tie:
        // stats.wilcoxon([1/3, 2/6, 0.5]) -> 0.0, 0.25
        let li = |l: u64, r: u64| crate::report::laterality_index(l, r).unwrap();
        check(&[li(1, 2), li(2, 4), 0.5], 0.0, 0.25, ExactConditional, "LI ties");
        // All equal: stats.wilcoxon([0.3] * 7) -> 0.0, 0.015625
        check(&[0.3; 7], 0.0, 0.015625, ExactConditional, "n=7 all equal");
    }

    const N13_TIES: [f64; 13] = [0.1, 0.1, -0.2, 0.3, 0.3, 0.3, -0.4, 0.5, 0.6, 0.7, 0.8, -0.9, 1.0];

    #[test]
    fn asymptotic_matches_scipy() {
        use PValueMethod::Asymptotic;
        // stats.wilcoxon(N13_TIES + [0.2]) -> 24.5, 0.07834934258935584
        let mut n14 = N13_TIES.to_vec();
        n14.push(0.2);
        check(&n14, 24.5, 0.07834934258935584, Asymptotic, "n=14 ties");
        // stats.wilcoxon([0.3] * 20) -> 0.0, 7.74421643104407e-06
        check(&[0.3; 20], 0.0, 7.74421643104407e-06, Asymptotic, "n=20 all equal");
        // stats.wilcoxon(signed_hundredths(51)) -> 386.0, 0.009419252524496598
        check(&signed_hundredths(51), 386.0, 0.009419252524496598, Asymptotic, "n=51");
        // stats.wilcoxon(li_like(60, 13, 7)) -> 780.5, 0.4302239813265547 (ties and zeros)
        let li = li_like(60, 13, 7);
        assert!(li.contains(&0.0));
        check(&li, 780.5, 0.4302239813265547, Asymptotic, "n=60 LI-like");
        let z = wilcoxon_signed_rank(&li).unwrap().z.unwrap();
        // Two-sided p from z by hand: 2·P(Z > |z|).
        assert_rel(2.0 * normal_sf(z.abs()), 0.4302239813265547, 1e-12, "z");
    }

    #[test]
    fn all_zero_is_degenerate_with_p_one() {
        // stats.wilcoxon([0.0] * 5) -> 0.0, 1.0; stats.wilcoxon([0.0] * 20) -> 0.0, nan
        for n in [5, 20] {
            let r = wilcoxon_signed_rank(&vec![0.0; n]).unwrap();
            assert_eq!((r.n, r.n_nonzero, r.statistic), (n, 0, 0.0));
            assert_eq!(r.p_value, 1.0);
            assert_eq!(r.method, PValueMethod::Degenerate);
        }
    }

    #[test]
    fn no_positive_value_gives_positive_zero_statistic() {
        // An empty f64 `sum()` is −0.0; R+ and min(R+, R−) must be +0.0 as in SciPy (whose
        // statistic has sign bit 0): stats.wilcoxon([-0.1, -0.2, -0.3]) -> 0.0, 0.25;
        // stats.wilcoxon([0.0, -0.1, -0.1, -0.3]) -> 0.0, 0.25; stats.wilcoxon([0.0] * 5) -> 0.0, 1.0
        let cases: [(&[f64], f64); 3] = [
            (&[-0.1, -0.2, -0.3], 0.25),
            (&[0.0, -0.1, -0.1, -0.3], 0.25),
            (&[0.0; 5], 1.0),
        ];
        for (x, p) in cases {
            let r = wilcoxon_signed_rank(x).unwrap();
            assert_eq!(
                r.statistic.to_bits(),
                0.0_f64.to_bits(),
                "{x:?}: statistic {:?}",
                r.statistic
            );
            assert_eq!(r.r_plus.to_bits(), 0.0_f64.to_bits(), "{x:?}: R+ {:?}", r.r_plus);
            assert_eq!(r.p_value, p, "{x:?}");
            let json = serde_json::to_value(&r).unwrap();
            assert_eq!(json["statistic"].to_string(), "0.0", "{x:?}");
        }
    }

    #[test]
    fn refuses_empty_and_non_finite() {
        assert!(matches!(wilcoxon_signed_rank(&[]), Err(StatsError::TooFew { .. })));
        let err = wilcoxon_signed_rank(&[0.1, f64::NAN]).unwrap_err();
        assert!(matches!(err, StatsError::NotFinite { index: 1, .. }), "{err}");
        assert!(wilcoxon_signed_rank(&[f64::NEG_INFINITY]).is_err());
    }

    #[test]
    fn mirror_image_gives_same_p() {
        let x = li_like(40, 5, 11);
        let neg: Vec<f64> = x.iter().map(|v| -v).collect();
        let (a, b) = (wilcoxon_signed_rank(&x).unwrap(), wilcoxon_signed_rank(&neg).unwrap());
        assert_eq!(a.p_value, b.p_value);
        assert_eq!((a.r_plus, a.r_minus), (b.r_minus, b.r_plus));
    }

    #[test]
    fn sign_flip_distribution_of_ranks_one_to_three() {
        // Sums of subsets of {1,2,3}: 0,1,2,3,3,4,5,6 → P(S ≤ 0) = 1/8.
        assert_eq!(sign_flip_p_two_sided(&[2, 4, 6], 0), 0.25);
        assert_eq!(sign_flip_p_two_sided(&[2, 4, 6], 6), 1.0);
    }
}
