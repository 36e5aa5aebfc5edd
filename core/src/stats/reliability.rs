//! Is a turning bias a trait? Test–retest reliability of the laterality index.
//!
//! - [`icc`]: the intraclass correlations of LI across days (or sessions) for a cohort, from a
//!   complete participants × days table — ICC(2,1) (two-way random effects, absolute agreement:
//!   days are a sample of days) and ICC(3,1) (two-way mixed, consistency), Shrout & Fleiss
//!   (1979) / McGraw & Wong (1996), with their F-based 95 % CIs;
//! - [`split_half`]: the correlation of the participants' LI from odd and from even walking bouts
//!   (Pearson), stepped up to the whole by Spearman–Brown, 2r/(1 + r).
//!
//! Checked against pingouin's `intraclass_corr` (types `ICC(A,1)`, `ICC(C,1)`) and SciPy's
//! `pearsonr` (`scripts/stats_reference_clustered.py`).

use super::{CONFIDENCE_LEVEL, StatsError, check_finite};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

/// One intraclass correlation with its CI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct Icc {
    pub icc: f64,
    pub lower: f64,
    pub upper: f64,
}

/// ICC(2,1) and ICC(3,1) of one participants × days table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct IccResult {
    /// Participants (rows) and days or sessions (columns).
    pub n: usize,
    pub k: usize,
    /// Two-way random, absolute agreement, single measure.
    pub icc2_1: Icc,
    /// Two-way mixed, consistency, single measure.
    pub icc3_1: Icc,
    /// F = MS(participants) / MS(error), its degrees of freedom and p.
    pub f: f64,
    pub df1: usize,
    pub df2: usize,
    pub p_value: f64,
}

/// ICCs of `rows` (one row per participant, one value per day, all rows of equal length ≥ 2,
/// at least 2 rows). `None` when there is no variance at all to compare.
pub fn icc(rows: &[Vec<f64>]) -> Result<Option<IccResult>, StatsError> {
    let n = rows.len();
    let k = rows.first().map_or(0, Vec::len);
    if n < 2 || k < 2 || rows.iter().any(|r| r.len() != k) {
        return Err(StatsError::TooFew {
            what: "ICC table (participants × days, complete)".into(),
            min: 2,
        });
    }
    for r in rows {
        check_finite(r, "ICC table")?;
    }
    let (nf, kf) = (n as f64, k as f64);
    let grand = rows.iter().flatten().sum::<f64>() / (nf * kf);
    let row_means: Vec<f64> = rows.iter().map(|r| r.iter().sum::<f64>() / kf).collect();
    let col_means: Vec<f64> = (0..k).map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / nf).collect();
    let ss_rows = kf * row_means.iter().map(|m| (m - grand).powi(2)).sum::<f64>();
    let ss_cols = nf * col_means.iter().map(|m| (m - grand).powi(2)).sum::<f64>();
    let ss_total: f64 = rows.iter().flatten().map(|v| (v - grand).powi(2)).sum();
    let ss_err = ss_total - ss_rows - ss_cols;
    let (df1, dfc, dfe) = (nf - 1.0, kf - 1.0, (nf - 1.0) * (kf - 1.0));
    let (msr, msc, mse) = (ss_rows / df1, ss_cols / dfc, ss_err / dfe);
    if mse.is_nan() || mse <= 0.0 {
        return Ok(None);
    }
    let icc2 = (msr - mse) / (msr + (kf - 1.0) * mse + kf * (msc - mse) / nf);
    let icc3 = (msr - mse) / (msr + (kf - 1.0) * mse);
    let f = msr / mse;
    let q = 0.5 + CONFIDENCE_LEVEL / 2.0;
    let fq = |d1: f64, d2: f64| FisherSnedecor::new(d1, d2).map(|d| d.inverse_cdf(q));
    let bad = |_| StatsError::TooFew {
        what: "ICC degrees of freedom".into(),
        min: 2,
    };
    // ICC(3,1): F-based bounds (Shrout & Fleiss).
    let f3l = f / fq(df1, dfe).map_err(bad)?;
    let f3u = f * fq(dfe, df1).map_err(bad)?;
    let icc3_ci = ((f3l - 1.0) / (f3l + kf - 1.0), (f3u - 1.0) / (f3u + kf - 1.0));
    // ICC(2,1): Satterthwaite degrees of freedom for the mixed mean square (McGraw & Wong).
    let fj = msc / mse;
    let vn = dfe * (kf * icc2 * fj + nf * (1.0 + (kf - 1.0) * icc2) - kf * icc2).powi(2);
    let vd = df1 * kf * kf * icc2 * icc2 * fj * fj + (nf * (1.0 + (kf - 1.0) * icc2) - kf * icc2).powi(2);
    let v = vn / vd;
    let f2u = fq(df1, v).map_err(bad)?;
    let f2l = fq(v, df1).map_err(bad)?;
    let mixed = kf * msc + (kf * nf - kf - nf) * mse;
    let icc2_ci = (
        nf * (msr - f2u * mse) / (f2u * mixed + nf * msr),
        nf * (f2l * msr - mse) / (mixed + nf * f2l * msr),
    );
    let p_value = FisherSnedecor::new(df1, dfe).map(|d| d.sf(f)).map_err(bad)?;
    Ok(Some(IccResult {
        n,
        k,
        icc2_1: Icc {
            icc: icc2,
            lower: icc2_ci.0,
            upper: icc2_ci.1,
        },
        icc3_1: Icc {
            icc: icc3,
            lower: icc3_ci.0,
            upper: icc3_ci.1,
        },
        f,
        df1: n - 1,
        df2: (n - 1) * (k - 1),
        p_value,
    }))
}

/// Split-half reliability across participants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct SplitHalf {
    /// Participants with turns in both halves.
    pub n: usize,
    /// Pearson correlation of the halves' LI.
    pub r: f64,
    /// Spearman–Brown, 2r/(1 + r): the reliability of the whole.
    pub spearman_brown: f64,
}

/// Split-half reliability from `(LI of odd bouts, LI of even bouts)` per participant. `None`
/// with fewer than 3 pairs or without variance in a half.
pub fn split_half(pairs: &[(f64, f64)]) -> Option<SplitHalf> {
    let n = pairs.len();
    if n < 3 || pairs.iter().any(|&(a, b)| !(a.is_finite() && b.is_finite())) {
        return None;
    }
    let ma = pairs.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let mb = pairs.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let sab: f64 = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let saa: f64 = pairs.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let sbb: f64 = pairs.iter().map(|p| (p.1 - mb).powi(2)).sum();
    if !(saa > 0.0 && sbb > 0.0) {
        return None;
    }
    let r = (sab / (saa * sbb).sqrt()).clamp(-1.0, 1.0);
    Some(SplitHalf {
        n,
        r,
        spearman_brown: 2.0 * r / (1.0 + r),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::testdata::assert_rel;

    /// pingouin 0.7.0 `intraclass_corr`, scripts/stats_reference_clustered.py: its `icc`
    /// dataset (8 wines × 4 judges) and an LI-like table.
    #[test]
    fn icc_matches_pingouin() {
        let wine = vec![
            vec![1.0, 2.0, 0.0, 1.0],
            vec![1.0, 3.0, 3.0, 2.0],
            vec![3.0, 8.0, 1.0, 4.0],
            vec![6.0, 4.0, 3.0, 3.0],
            vec![6.0, 5.0, 5.0, 6.0],
            vec![7.0, 5.0, 6.0, 2.0],
            vec![8.0, 7.0, 7.0, 9.0],
            vec![9.0, 9.0, 9.0, 8.0],
        ];
        let r = icc(&wine).unwrap().unwrap();
        assert_rel(r.icc2_1.icc, 0.7276887871853546, 1e-12, "ICC(A,1)");
        assert_rel(r.icc2_1.lower, 0.4344896578911301, 1e-7, "ICC(A,1) lower");
        assert_rel(r.icc2_1.upper, 0.9267086063159158, 1e-7, "ICC(A,1) upper");
        assert_rel(r.icc3_1.icc, 0.7294865007940708, 1e-12, "ICC(C,1)");
        assert_rel(r.icc3_1.lower, 0.42614603012923313, 1e-7, "ICC(C,1) lower");
        assert_rel(r.icc3_1.upper, 0.9278952614727314, 1e-7, "ICC(C,1) upper");
        assert_rel(r.f, 11.7866927592955, 1e-12, "F");
        assert_rel(r.p_value, 5.0257154640603615e-06, 1e-6, "p");
        assert_eq!((r.n, r.k, r.df1, r.df2), (8, 4, 7, 21));

        let li: Vec<Vec<f64>> = (1..=12)
            .map(|i| [3, 4, 7].iter().map(|a| ((i * a) % 11 - 5) as f64 / 10.0).collect())
            .collect();
        let r = icc(&li).unwrap().unwrap();
        assert_rel(r.icc2_1.icc, -0.011799410029498504, 1e-10, "ICC(A,1)");
        assert_rel(r.icc2_1.lower, -0.2986185161190244, 1e-7, "lower");
        assert_rel(r.icc2_1.upper, 0.43154069727338173, 1e-7, "upper");
        assert_rel(r.icc3_1.icc, -0.01084010840108399, 1e-10, "ICC(C,1)");
        assert_rel(r.icc3_1.lower, -0.2681489986720069, 1e-7, "lower");
        assert_rel(r.icc3_1.upper, 0.41109409101532024, 1e-7, "upper");
        assert_rel(r.p_value, 0.5011847542500407, 1e-8, "p");
    }

    #[test]
    fn icc_refuses_incomplete_tables() {
        assert!(icc(&[vec![0.1, 0.2]]).is_err());
        assert!(icc(&[vec![0.1, 0.2], vec![0.3]]).is_err());
        assert!(icc(&[vec![0.1, f64::NAN], vec![0.3, 0.1]]).is_err());
        assert_eq!(icc(&[vec![0.1, 0.1], vec![0.1, 0.1]]).unwrap(), None);
    }

    /// SciPy 1.17.1 `pearsonr`.
    #[test]
    fn split_half_matches_scipy() {
        let pairs: Vec<(f64, f64)> = (0..20)
            .map(|i| {
                let x = ((i * 7) % 13 - 6) as f64 / 10.0;
                (x, x + ((i * 3) % 5 - 2) as f64 / 10.0)
            })
            .collect();
        let s = split_half(&pairs).unwrap();
        assert_rel(s.r, 0.9457646227799263, 1e-12, "r");
        assert_rel(s.spearman_brown, 0.9721264450051583, 1e-12, "SB");
        assert!(split_half(&pairs[..2]).is_none());
    }
}
