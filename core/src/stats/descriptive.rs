//! Mean, median and their confidence intervals, and the share of negative values (a cohort's
//! left-biased participants, LI < 0).

use super::{CONFIDENCE_LEVEL, StatsError, check_finite, check_len};
use serde::{Deserialize, Serialize};
use statrs::distribution::{Binomial, ContinuousCDF, DiscreteCDF, StudentsT};

/// A two-sided confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
/// When all values are equal (sd = 0) the interval is [mean, mean]; SciPy gives NaN there.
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
