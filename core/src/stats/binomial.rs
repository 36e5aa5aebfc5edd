//! Two-sided exact binomial test against p = 0.5 (R vs L turns of one participant).
//!
//! The fair-coin probabilities are computed here rather than through an incomplete beta
//! function: statrs' `Binomial::cdf` loses up to ~10⁻⁴ absolute near the centre of large
//! distributions (n ≳ 10⁵), and ~10⁻¹⁰ already at n ≈ 5·10⁴. A point probability comes from
//! Loader's saddle-point formula (as R's `dbinom` and Boost), a tail from summing point
//! probabilities with the exact ratio of neighbours, re-anchored on Loader's formula every
//! [`ANCHOR_EVERY`] steps so rounding cannot accumulate.

use super::StatsError;

/// SciPy's relative tolerance when it compares point probabilities (`rerr` in `binomtest`).
const SCIPY_RERR: f64 = 1.0 + 1e-7;

/// Steps of the neighbour-ratio recursion between two evaluations of Loader's formula.
const ANCHOR_EVERY: u64 = 64;

/// Two-sided exact binomial test of `k` successes in `n` trials against p = 0.5: the
/// probability, under a fair coin, of an outcome at least as unlikely as `k`.
///
/// Reproduces SciPy `binomtest(k, n, p=0.5, alternative='two-sided').pvalue`, including its
/// rule that an outcome counts as "no more likely than k" when its probability is at most
/// (1 + 10⁻⁷) times that of k. With p = 0.5 the distribution is symmetric: with
/// m = min(k, n − k) the p-value is `min(1, P(X ≤ m) + P(X ≤ m'))`, where m' ≥ m is the last
/// outcome up to the centre within that tolerance of m (m' = m unless n ≳ 2·10⁷), and exactly
/// 1 when |2k − n| ≤ 1.
///
/// Agrees with SciPy to ≤ 10⁻¹³ relative where the p-value is above 10⁻³⁰⁰ (see the tests and
/// docs/statistics.md). Takes O(√n) steps near the centre of the distribution.
///
/// Errors: `n = 0` (SciPy raises too) or `k > n`.
pub fn binomial_test_two_sided(k: u64, n: u64) -> Result<f64, StatsError> {
    if n == 0 || k > n {
        return Err(StatsError::InvalidCount { k, n });
    }
    let m = k.min(n - k);
    if 2 * m + 1 >= n {
        // k = n/2, or n odd and k = (n ± 1)/2: every outcome is as unlikely as k or more.
        return Ok(1.0);
    }
    // Outcomes between m and the centre whose probability SciPy's tolerance makes "equal" to
    // that of m. Probabilities increase towards the centre, so they are a run m+1 ..= m'.
    let half = n / 2;
    let mut within = m;
    let mut ratio = 1.0_f64;
    while within < half {
        let next = ratio * ((n - within) as f64 / (within + 1) as f64);
        if next > SCIPY_RERR {
            break;
        }
        ratio = next;
        within += 1;
    }
    let p = if within == m {
        2.0 * lower_tail(m, n)
    } else {
        lower_tail(m, n) + lower_tail(within, n)
    };
    Ok(p.min(1.0))
}

/// P(X ≤ j) for X ~ Binomial(n, ½) and 2j ≤ n, with relative error ≲ 10⁻¹⁴ (more only where
/// the value underflows towards 10⁻³⁰⁸).
pub(crate) fn lower_tail(j: u64, n: u64) -> f64 {
    debug_assert!(2 * j <= n);
    if 2 * j + 1 == n {
        return 0.5;
    }
    if 2 * j == n {
        return 0.5 * (1.0 + fair_pmf(j, n));
    }
    // By symmetry 2·P(X ≤ j) + P(j < X < n − j) = 1. Close to the centre the central sum is
    // short (≤ √n terms) and ≤ 0.69, so 1 minus it loses little; further out the tail itself
    // is summed, downwards from j, until the rest is provably negligible.
    let central = n - 2 * j - 1;
    if (central as f64) <= (n as f64).sqrt() {
        let mut term = fair_pmf(j + 1, n);
        let mut sum = term;
        for i in j + 1..n - j - 1 {
            term = if (i + 1 - j).is_multiple_of(ANCHOR_EVERY) {
                fair_pmf(i + 1, n)
            } else {
                term * ((n - i) as f64 / (i + 1) as f64)
            };
            sum += term;
        }
        return 0.5 * (1.0 - sum);
    }
    let mut term = fair_pmf(j, n);
    let mut sum = term;
    let mut i = j;
    while i > 0 && term > 0.0 {
        // pmf(i − 1) / pmf(i) = i / (n − i + 1), decreasing with i: the rest of the tail after
        // pmf(i − 1) is at most pmf(i − 1) · r / (1 − r) with r = (i − 1) / (n − i + 2).
        term = if (j - i + 1).is_multiple_of(ANCHOR_EVERY) {
            fair_pmf(i - 1, n)
        } else {
            term * (i as f64 / (n - i + 1) as f64)
        };
        i -= 1;
        sum += term;
        let r = i as f64 / (n - i + 1) as f64;
        if term * r / (1.0 - r) < sum * 1e-17 {
            break;
        }
    }
    sum
}

/// P(X = x) for X ~ Binomial(n, ½): Loader's saddle-point formula (C. Loader, "Fast and
/// accurate computation of binomial probabilities", 2000; R's `dbinom_raw`), relative error a
/// few ulp times the magnitude of the exponent.
pub(crate) fn fair_pmf(x: u64, n: u64) -> f64 {
    if x == 0 || x == n {
        return (-(n as f64)).exp2();
    }
    let (xf, nf) = (x as f64, n as f64);
    let yf = (n - x) as f64;
    let np = 0.5 * nf;
    let lc = stirlerr(n) - stirlerr(x) - stirlerr(n - x) - bd0(xf, np) - bd0(yf, np);
    lc.exp() * (nf / (2.0 * std::f64::consts::PI * xf * yf)).sqrt()
}

/// ln(n!) − [(n + ½)·ln n − n + ln √(2π)]: the error of Stirling's formula, for n ≥ 1.
fn stirlerr(n: u64) -> f64 {
    // ln Γ(n + 1) − (n + ½) ln n + n − ln √(2π) for n = 1..=15, by mpmath at 40 digits.
    const TABLE: [f64; 15] = [
        0.08106146679532726,
        0.0413406959554093,
        0.02767792568499834,
        0.020790672103765093,
        0.016644691189821193,
        0.013876128823070748,
        0.01189670994589177,
        0.010411265261972096,
        0.009255462182712733,
        0.00833056343336287,
        0.007573675487951841,
        0.00694284010720953,
        0.006408994188004207,
        0.0059513701127588475,
        0.005554733551962801,
    ];
    const S0: f64 = 1.0 / 12.0;
    const S1: f64 = 1.0 / 360.0;
    const S2: f64 = 1.0 / 1260.0;
    const S3: f64 = 1.0 / 1680.0;
    const S4: f64 = 1.0 / 1188.0;
    if n <= 15 {
        return TABLE[n as usize - 1];
    }
    let nf = n as f64;
    let nn = nf * nf;
    if n > 500 {
        (S0 - S1 / nn) / nf
    } else if n > 80 {
        (S0 - (S1 - S2 / nn) / nn) / nf
    } else if n > 35 {
        (S0 - (S1 - (S2 - S3 / nn) / nn) / nn) / nf
    } else {
        (S0 - (S1 - (S2 - (S3 - S4 / nn) / nn) / nn) / nn) / nf
    }
}

/// x·ln(x/μ) + μ − x, the deviance term of Loader's formula, without cancellation: for
/// |v| ≤ ⅓ with v = (x − μ)/(x + μ) the series (x − μ)·v + 2x·Σ v^(2j+1)/(2j + 1) (from
/// ln(x/μ) = 2·atanh v), whose terms beyond the first are at most a third of it; otherwise
/// (x ≤ μ/2 or x ≥ 2μ) the direct formula, whose two terms then cancel by a factor ≲ 6.
fn bd0(x: f64, mu: f64) -> f64 {
    let v = (x - mu) / (x + mu);
    if v.abs() > 1.0 / 3.0 {
        return x * (x / mu).ln() + mu - x;
    }
    let v2 = v * v;
    let mut s = (x - mu) * v;
    let mut ej = 2.0 * x * v;
    for j in 1..200 {
        ej *= v2;
        let next = s + ej / (2 * j + 1) as f64;
        if next == s {
            break;
        }
        s = next;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative agreement with SciPy, or absolute below 1e-300 (both underflow alike).
    fn assert_close(got: f64, want: f64, rel: f64) {
        let ok = if want.abs() < 1e-300 {
            got.abs() < 1e-300
        } else {
            ((got - want) / want).abs() <= rel
        };
        assert!(ok, "got {got:e}, want {want:e}");
    }

    #[test]
    fn matches_scipy_binomtest() {
        // (k, n, scipy.stats.binomtest(k, n, p=0.5).pvalue) — generated by
        // `python3 -c "from scipy.stats import binomtest; print(repr(binomtest(k, n).pvalue))"`
        // with SciPy 1.17.1.
        let cases: [(u64, u64, f64); 14] = [
            (0, 1, 1.0),
            (1, 1, 1.0),
            (3, 10, 0.34375),
            (7, 10, 0.34375),
            (5, 10, 1.0),
            (0, 10, 0.001953125),
            (34, 79, 0.2604255258972435),
            (45, 79, 0.2604255258972435),
            (13, 30, 0.5846647117286922),
            (4, 11, 0.548828125),
            (480, 1000, 0.2174482932041415),
            (400, 1000, 2.728464156065947e-10),
            (10, 1000, 4.9666775829792705e-278),
            (12345, 25000, 0.050665044426432645),
        ];
        for (k, n, want) in cases {
            let got = binomial_test_two_sided(k, n).unwrap();
            assert_close(got, want, 1e-12);
        }
    }

    #[test]
    fn point_probabilities_sum_to_one() {
        for n in [1_u64, 2, 15, 16, 36, 81, 501, 1000, 12345] {
            let total: f64 = (0..=n).map(|x| fair_pmf(x, n)).sum();
            assert!((total - 1.0).abs() < 1e-13, "n={n}: {total}");
        }
        // C(10, 3) / 2¹⁰, exactly representable.
        assert_close(fair_pmf(3, 10), 120.0 / 1024.0, 1e-15);
    }

    #[test]
    fn both_tail_methods_agree_where_they_meet() {
        // lower_tail switches from 1 − central sum to the tail sum where n − 2j − 1 > √n;
        // P(X ≤ j) + pmf(j + 1) must equal P(X ≤ j + 1) on either side of the switch.
        for n in [10_000_u64, 1_000_001, 40_000_000] {
            let switch = (n - (n as f64).sqrt() as u64) / 2;
            for j in switch - 3..switch + 3 {
                let (a, b) = (lower_tail(j, n) + fair_pmf(j + 1, n), lower_tail(j + 1, n));
                assert_close(a, b, 5e-14);
            }
        }
    }

    #[test]
    fn symmetric_in_left_and_right() {
        for n in 1..40 {
            for k in 0..=n {
                let a = binomial_test_two_sided(k, n).unwrap();
                let b = binomial_test_two_sided(n - k, n).unwrap();
                assert_eq!(a, b, "k={k} n={n}");
                assert!((0.0..=1.0).contains(&a));
            }
        }
    }

    #[test]
    fn refuses_no_trials_and_k_above_n() {
        assert_eq!(
            binomial_test_two_sided(0, 0),
            Err(StatsError::InvalidCount { k: 0, n: 0 })
        );
        assert!(binomial_test_two_sided(11, 10).is_err());
    }
}
