//! A cohort's right-turn share with participants as random effects.
//!
//! The cohort's mean LI (`CohortLevelSummary::mean_ci`) weighs every participant alike, however
//! few turns they made. Pooling all turns weighs them by turns but pretends everyone shares one
//! bias. The random-effects estimate sits between: each participant's log-odds of turning right,
//! `ln((R + ½)/(L + ½))` with its binomial variance `1/(R + ½) + 1/(L + ½)` (the ½ keeps
//! participants who turned one way only), combined with DerSimonian–Laird's estimate τ² of the
//! spread of true biases between participants. The result is back-transformed to a share.
//!
//! Checked against statsmodels' `combine_effects(method_re="dl")`
//! (`scripts/stats_reference_clustered.py`).

use super::laterality::LeftRight;
use super::{CONFIDENCE_LEVEL, normal_sf};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

/// The random-effects estimate of a cohort's right-turn share at one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct RandomEffectsShare {
    /// Participants with at least one turn.
    pub n: usize,
    /// The cohort's right-turn share (back-transformed pooled log-odds).
    pub right_share: f64,
    /// Its 95 % CI.
    pub lower: f64,
    pub upper: f64,
    /// The same as a laterality index, 2·share − 1 (and its CI).
    pub laterality_index: f64,
    pub li_lower: f64,
    pub li_upper: f64,
    /// Pooled log-odds of a right turn and its standard error.
    pub log_odds: f64,
    pub log_odds_se: f64,
    /// Between-participant variance of the true log-odds (DerSimonian–Laird, truncated at 0).
    pub tau2: f64,
    /// Two-sided p of "no bias in the cohort" (pooled log-odds 0), normal.
    pub p_value: f64,
    pub method: String,
}

/// DerSimonian–Laird random-effects pooling of the participants' log-odds of a right turn.
/// `None` with fewer than two participants with turns.
pub fn random_effects_share(participants: &[LeftRight]) -> Option<RandomEffectsShare> {
    let effects: Vec<(f64, f64)> = participants
        .iter()
        .filter(|c| c.left + c.right > 0)
        .map(|c| {
            let (l, r) = (c.left as f64 + 0.5, c.right as f64 + 0.5);
            ((r / l).ln(), 1.0 / r + 1.0 / l)
        })
        .collect();
    let k = effects.len();
    if k < 2 {
        return None;
    }
    let w: Vec<f64> = effects.iter().map(|&(_, v)| 1.0 / v).collect();
    let sw: f64 = w.iter().sum();
    let fixed: f64 = effects.iter().zip(&w).map(|(&(y, _), wi)| wi * y).sum::<f64>() / sw;
    let q: f64 = effects
        .iter()
        .zip(&w)
        .map(|(&(y, _), wi)| wi * (y - fixed).powi(2))
        .sum();
    let c = sw - w.iter().map(|wi| wi * wi).sum::<f64>() / sw;
    let tau2 = ((q - (k - 1) as f64) / c).max(0.0);
    let w_re: Vec<f64> = effects.iter().map(|&(_, v)| 1.0 / (v + tau2)).collect();
    let sw_re: f64 = w_re.iter().sum();
    let mu = effects.iter().zip(&w_re).map(|(&(y, _), wi)| wi * y).sum::<f64>() / sw_re;
    let se = (1.0 / sw_re).sqrt();
    let zq = Normal::standard().inverse_cdf(0.5 + CONFIDENCE_LEVEL / 2.0);
    let expit = |x: f64| 1.0 / (1.0 + (-x).exp());
    let (share, lower, upper) = (expit(mu), expit(mu - zq * se), expit(mu + zq * se));
    Some(RandomEffectsShare {
        n: k,
        right_share: share,
        lower,
        upper,
        laterality_index: 2.0 * share - 1.0,
        li_lower: 2.0 * lower - 1.0,
        li_upper: 2.0 * upper - 1.0,
        log_odds: mu,
        log_odds_se: se,
        tau2,
        p_value: (2.0 * normal_sf((mu / se).abs())).min(1.0),
        method: "DerSimonian–Laird random effects on ln((R+½)/(L+½)), normal 95 % CI".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::testdata::assert_rel;

    fn counts(pairs: impl IntoIterator<Item = (u64, u64)>) -> Vec<LeftRight> {
        pairs
            .into_iter()
            .map(|(left, right)| LeftRight { left, right })
            .collect()
    }

    /// statsmodels 0.15.0 `combine_effects(method_re="dl")`, scripts/stats_reference_clustered.py.
    #[test]
    fn matches_statsmodels() {
        let spread = counts((0..15u64).map(|i| ((i * 7) % 23 + 1, (i * 5) % 29 + 2)));
        let re = random_effects_share(&spread).unwrap();
        assert_rel(re.log_odds, 0.15622604746721735, 1e-12, "mean");
        assert_rel(re.log_odds_se, 0.22953979990598417, 1e-12, "se");
        assert_rel(re.tau2, 0.5623668093313413, 1e-12, "tau2");
        let expit = |x: f64| 1.0 / (1.0 + (-x).exp());
        assert_rel(re.lower, expit(-0.2936636933670422), 1e-10, "lower");
        assert_rel(re.upper, expit(0.6061157883014769), 1e-10, "upper");
        // A negative DerSimonian–Laird τ² (−0.157 here) is truncated at 0, where the random
        // effects estimate is the fixed-effect one. (statsmodels reports the raw τ² and weighs
        // with it; its fixed-effect values are what DerSimonian–Laird give.)
        let homogeneous = counts((0..10u64).map(|i| (10 + i % 3, 12 + i % 2)));
        let re = random_effects_share(&homogeneous).unwrap();
        assert_eq!(re.tau2, 0.0);
        assert_rel(re.log_odds, 0.13111539765274066, 1e-12, "mean");
        assert_rel(re.log_odds_se, 0.12843171809559084, 1e-12, "se");
        assert_rel(re.lower, expit(-0.12060614428721861), 1e-10, "lower");
        assert_rel(re.upper, expit(0.38283693959269993), 1e-10, "upper");
    }

    #[test]
    fn too_few_participants_give_none() {
        assert!(random_effects_share(&counts([(3, 4)])).is_none());
        assert!(random_effects_share(&counts([(3, 4), (0, 0)])).is_none());
    }
}
