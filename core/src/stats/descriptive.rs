//! Mean, median and their confidence intervals, and the share of negative values (a cohort's
//! left-biased participants, LI < 0).

use super::{CONFIDENCE_LEVEL, StatsError, check_finite, check_len};
use serde::{Deserialize, Serialize};
use statrs::distribution::{Binomial, ContinuousCDF, DiscreteCDF, StudentsT};

/// A two-sided confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct ConfidenceInterval {
    /// Nominal coverage, e.g. 0.95.
    pub level: f64,
    pub lower: f64,
    pub upper: f64,
}

/// Everything [`describe`] computes for one sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Descriptive {
    pub n: usize,
    pub mean: f64,
    pub median: f64,
    /// Sample standard deviation (n − 1 denominator); `None` for n = 1.
    pub sd: Option<f64>,
    /// t interval of the mean at [`CONFIDENCE_LEVEL`]; `None` for n = 1.
    pub mean_ci: Option<ConfidenceInterval>,
    /// Order-statistic interval of the median at [`CONFIDENCE_LEVEL`]; `None` for n < 6.
    pub median_ci: Option<ConfidenceInterval>,
    /// Fraction of values < 0.
    pub share_negative: f64,
}

/// Summary of a sample at the 95 % level. Errors: empty input, NaN or ±∞.
pub fn describe(x: &[f64]) -> Result<Descriptive, StatsError> {
    Ok(Descriptive {
        n: x.len(),
        mean: mean(x)?,
        median: median(x)?,
        sd: sample_sd(x)?,
        mean_ci: mean_ci(x, CONFIDENCE_LEVEL)?,
        median_ci: median_ci(x, CONFIDENCE_LEVEL)?,
        share_negative: share_negative(x)?,
    })
}

fn checked(x: &[f64]) -> Result<(), StatsError> {
    check_len(x, 1, "sample")?;
    check_finite(x, "sample")
}

fn check_level(level: f64) -> Result<(), StatsError> {
    if level > 0.0 && level < 1.0 {
        Ok(())
    } else {
        Err(StatsError::InvalidLevel { level })
    }
}

/// Arithmetic mean. Errors: empty input, NaN or ±∞.
pub fn mean(x: &[f64]) -> Result<f64, StatsError> {
    checked(x)?;
    Ok(x.iter().sum::<f64>() / x.len() as f64)
}

/// Median; the mean of the two middle values for even n (NumPy `median`).
pub fn median(x: &[f64]) -> Result<f64, StatsError> {
    checked(x)?;
    let s = sorted(x);
    let n = s.len();
    Ok(if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    })
}

/// Sample standard deviation (n − 1 denominator); `None` for n = 1.
pub fn sample_sd(x: &[f64]) -> Result<Option<f64>, StatsError> {
    let m = mean(x)?;
    if x.len() < 2 {
        return Ok(None);
    }
    let ss: f64 = x.iter().map(|v| (v - m).powi(2)).sum();
    Ok(Some((ss / (x.len() - 1) as f64).sqrt()))
}

/// Fraction of values strictly below zero.
pub fn share_negative(x: &[f64]) -> Result<f64, StatsError> {
    checked(x)?;
    Ok(x.iter().filter(|&&v| v < 0.0).count() as f64 / x.len() as f64)
}

/// Student-t confidence interval of the mean: mean ± t₍₁₋α/₂, n−1₎ · sd/√n, as SciPy
/// `ttest_1samp(x, 0).confidence_interval(level)`. `None` for n = 1 (no spread to estimate).
/// When all values are equal (sd = 0) the interval is [mean, mean], as in SciPy.
pub fn mean_ci(x: &[f64], level: f64) -> Result<Option<ConfidenceInterval>, StatsError> {
    check_level(level)?;
    let m = mean(x)?;
    let Some(sd) = sample_sd(x)? else {
        return Ok(None);
    };
    let df = (x.len() - 1) as f64;
    let t = StudentsT::new(0.0, 1.0, df)
        .expect("df ≥ 1 is valid")
        .inverse_cdf(1.0 - (1.0 - level) / 2.0);
    let half = t * sd / (x.len() as f64).sqrt();
    Ok(Some(ConfidenceInterval {
        level,
        lower: m - half,
        upper: m + half,
    }))
}

/// Distribution-free confidence interval of the median from order statistics, as SciPy
/// `quantile_test(x, p=0.5).confidence_interval(level)`: with X ~ Binomial(n, ½) and
/// α/2 = (1 − level)/2, the bounds are the sorted values at 0-based indices
/// `ppf(α/2) − 1` and `isf(α/2)`. Coverage is at least `level`. `None` when n is too small for
/// the level (n < 6 at 95 %: even [min, max] covers only 1 − 2⁻⁽ⁿ⁻¹⁾), where SciPy gives NaN.
pub fn median_ci(x: &[f64], level: f64) -> Result<Option<ConfidenceInterval>, StatsError> {
    check_level(level)?;
    checked(x)?;
    let s = sorted(x);
    let n = s.len() as u64;
    let tail = (1.0 - level) / 2.0;
    let fair = Binomial::new(0.5, n).expect("p = 0.5 is a valid probability");
    // ppf(q): smallest k with P(X ≤ k) ≥ q; isf(q): smallest k with P(X > k) ≤ q.
    let ppf = (0..=n).find(|&k| fair.cdf(k) >= tail).unwrap_or(n);
    let isf = (0..=n).find(|&k| fair.sf(k) <= tail).unwrap_or(n);
    if ppf == 0 || isf >= n {
        return Ok(None);
    }
    Ok(Some(ConfidenceInterval {
        level,
        lower: s[ppf as usize - 1],
        upper: s[isf as usize],
    }))
}

fn sorted(x: &[f64]) -> Vec<f64> {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::testdata::{assert_rel, li_like, signed_hundredths};

    fn assert_abs(got: f64, want: f64, tol: f64, what: &str) {
        assert!((got - want).abs() <= tol, "{what}: got {got:e}, want {want:e}");
    }

    struct Want {
        mean: f64,
        median: f64,
        sd: f64,
        share_negative: f64,
        mean_ci: (f64, f64),
        median_ci: Option<(f64, f64)>,
    }

    fn check(x: &[f64], w: Want, what: &str) {
        let d = describe(x).unwrap();
        assert_eq!(d.n, x.len());
        assert_rel(d.mean, w.mean, 1e-14, what);
        assert_eq!(d.median, w.median, "{what}: median");
        assert_rel(d.sd.unwrap(), w.sd, 1e-13, what);
        assert_eq!(d.share_negative, w.share_negative, "{what}: share negative");
        let ci = d.mean_ci.unwrap();
        assert_eq!(ci.level, 0.95);
        // Absolute: a bound near 0 is a difference of two O(0.1) numbers.
        assert_abs(ci.lower, w.mean_ci.0, 1e-13, what);
        assert_abs(ci.upper, w.mean_ci.1, 1e-13, what);
        let m = d.median_ci.map(|c| (c.lower, c.upper));
        assert_eq!(m, w.median_ci, "{what}: median CI");
    }

    // Expected values (SciPy 1.17.1 / NumPy, printed by `python3 scripts/stats_reference.py`):
    //   mean = np.mean(x), median = np.median(x), sd = np.std(x, ddof=1), share = np.mean(x < 0),
    //   mean_ci = stats.ttest_1samp(x, 0).confidence_interval(0.95),
    //   median_ci = stats.quantile_test(x, p=0.5).confidence_interval(0.95) (nan, nan → None).

    #[test]
    fn small_samples_match_scipy() {
        #[rustfmt::skip]
        let cases = [
            ("n=2", vec![0.1, 0.3], Want {
                mean: 0.2, median: 0.2, sd: 0.1414213562373095, share_negative: 0.0,
                mean_ci: (-1.0706204736174694, 1.4706204736174693), median_ci: None }),
            ("n=5", vec![0.1, -0.2, 0.3, 0.4, 0.5], Want {
                mean: 0.22000000000000003, median: 0.3, sd: 0.27748873851023215, share_negative: 0.2,
                mean_ci: (-0.12454777651513366, 0.5645477765151337), median_ci: None }),
            ("n=6", vec![0.3, -0.1, 0.2, 0.25, -0.4, 0.6], Want {
                mean: 0.14166666666666666, median: 0.225, sd: 0.3470110468942836,
                share_negative: 0.3333333333333333,
                mean_ci: (-0.22249909338181129, 0.5058324267151446), median_ci: Some((-0.4, 0.6)) }),
            ("n=7", vec![0.3, -0.1, 0.2, 0.25, -0.4, 0.6, 0.0], Want {
                mean: 0.12142857142857143, median: 0.2, sd: 0.3212698020578431,
                share_negative: 0.2857142857142857,
                mean_ci: (-0.17569643906760452, 0.4185535819247474), median_ci: Some((-0.4, 0.6)) }),
            ("n=10 ties", vec![0.2, -0.2, 0.5, 0.5, -0.1, 0.3, 0.3, 0.7, 0.0, 0.0], Want {
                mean: 0.22000000000000003, median: 0.25, sd: 0.2936362072739365, share_negative: 0.2,
                mean_ci: (0.009945311283556024, 0.43005468871644403), median_ci: Some((-0.1, 0.5)) }),
        ];
        for (what, x, want) in cases {
            check(&x, want, what);
        }
    }

    #[test]
    fn larger_samples_match_scipy() {
        #[rustfmt::skip]
        let cases = [
            ("signed_hundredths(30)", signed_hundredths(30), Want {
                mean: 0.06366666666666668, median: 0.095, sd: 0.1685533443306821, share_negative: 0.3,
                mean_ci: (0.0007278135224888932, 0.12660551981084445), median_ci: Some((0.02, 0.17)) }),
            ("li_like(60, 13, 7)", li_like(60, 13, 7), Want {
                mean: 0.04462535812725078, median: 0.05505952380952381, sd: 0.44706701765329837,
                share_negative: 0.43333333333333335,
                mean_ci: (-0.07086429881846834, 0.1601150150729699),
                median_ci: Some((-0.07142857142857142, 0.2)) }),
            ("li_like(100, 5, 11)", li_like(100, 5, 11), Want {
                mean: 0.036573431363256505, median: 0.0, sd: 0.4432666520935044, share_negative: 0.38,
                mean_ci: (-0.05138028915243253, 0.12452715187894553),
                median_ci: Some((0.0, 0.14285714285714285)) }),
        ];
        for (what, x, want) in cases {
            check(&x, want, what);
        }
    }

    #[test]
    fn one_value_and_all_equal() {
        let d = describe(&[0.4]).unwrap();
        assert_eq!((d.mean, d.median, d.share_negative), (0.4, 0.4, 0.0));
        assert_eq!((d.sd, d.mean_ci, d.median_ci), (None, None, None));
        // Zero spread: the mean CI collapses to the mean, as stats.ttest_1samp([-0.25] * 8, 0)
        // .confidence_interval() -> (-0.25, -0.25); the median CI is
        // stats.quantile_test([-0.25] * 8, p=0.5).confidence_interval(0.95) -> (-0.25, -0.25)
        let d = describe(&[-0.25; 8]).unwrap();
        let ci = d.mean_ci.unwrap();
        assert_eq!((ci.lower, ci.upper, d.sd), (-0.25, -0.25, Some(0.0)));
        assert_eq!(d.median_ci.map(|c| (c.lower, c.upper)), Some((-0.25, -0.25)));
        assert_eq!(d.share_negative, 1.0);
    }

    #[test]
    fn other_levels_and_bad_input() {
        // stats.ttest_1samp([0.1, -0.2, 0.3, 0.4, 0.5], 0).confidence_interval(0.9)
        //   -> (-0.04455522881568136, 0.48455522881568125)
        let ci = mean_ci(&[0.1, -0.2, 0.3, 0.4, 0.5], 0.9).unwrap().unwrap();
        assert_abs(ci.lower, -0.04455522881568136, 1e-13, "90 % lower");
        assert_abs(ci.upper, 0.48455522881568125, 1e-13, "90 % upper");
        // stats.quantile_test(x, p=0.5).confidence_interval(0.5) for x = 0..9 -> (3.0, 6.0)
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let ci = median_ci(&x, 0.5).unwrap().unwrap();
        assert_eq!((ci.lower, ci.upper), (3.0, 6.0));
        for level in [0.0, 1.0, f64::NAN, 95.0] {
            assert!(
                matches!(mean_ci(&x, level), Err(StatsError::InvalidLevel { .. })),
                "{level}"
            );
        }
        assert!(matches!(describe(&[]), Err(StatsError::TooFew { .. })));
        assert!(matches!(
            median(&[1.0, f64::NAN]),
            Err(StatsError::NotFinite { index: 1, .. })
        ));
    }

    #[test]
    fn median_ci_covers_the_median_and_grows_inward() {
        // Index check against SciPy's rule for n = 6..200: bounds are order statistics placed
        // symmetrically, and the interval always contains the median.
        for n in 6..200 {
            let x: Vec<f64> = (0..n).map(f64::from).collect();
            let ci = median_ci(&x, 0.95).unwrap().unwrap();
            assert_eq!(ci.lower + ci.upper, (n - 1) as f64, "n={n} symmetric");
            let med = median(&x).unwrap();
            assert!(ci.lower <= med && med <= ci.upper, "n={n}");
        }
        assert_eq!(median_ci(&[1., 2., 3., 4., 5.], 0.95).unwrap(), None);
    }
}
