//! Uncertainty of one participant's laterality that respects how turns happen.
//!
//! The binomial test treats every turn as an independent coin flip. Turns of one person are
//! not: they come in walking bouts, along routes walked again and again (the same corridor
//! twice a day), so the bouts' right-turn shares scatter more than coin flips would. Two
//! answers to that, both computed per participant and level from the turns of each bout:
//!
//! - [`cluster_bootstrap_li`]: a percentile bootstrap CI of the laterality index that resamples
//!   whole walking bouts, with replacement, within each day (days are strata: a day's mix of
//!   routes stays that day's), seeded so that the same data give the same interval;
//! - [`quasi_binomial`]: the overdispersion φ (Pearson χ² of the bouts' right-shares against
//!   the pooled share, over k − 1 degrees of freedom; 1 for coin flips) and the quasi-binomial
//!   test of "no bias" that widens the binomial standard error by √φ.
//!
//! Checked against statsmodels (GLM Binomial with the bouts' sizes as variance weights,
//! `scale='X2'`) and NumPy's quantiles: `scripts/stats_reference_clustered.py`.

use super::normal_sf;
use super::{CONFIDENCE_LEVEL, binomial_test_two_sided};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// Resamples of [`cluster_bootstrap_li`] unless told otherwise: enough for the 2.5 % and
/// 97.5 % quantiles to be stable to about ±0.01 in LI.
pub const DEFAULT_RESAMPLES: u32 = 2000;
/// Seed of [`cluster_bootstrap_li`] unless told otherwise (the paper's year and issue).
pub const DEFAULT_SEED: u64 = 20_154_704;

/// The turns of one walking bout at one level, and the day the bout started on (any integer
/// that is equal for bouts of the same day: a day number, a session number).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bout {
    pub day: i64,
    pub left: u64,
    pub right: u64,
}

/// A bootstrap confidence interval of the laterality index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct BootstrapCi {
    /// Nominal coverage (0.95).
    pub level: f64,
    pub lower: f64,
    pub upper: f64,
    /// Resamples drawn, and of them those with no turn at all (no LI; left out).
    pub n_resamples: u32,
    pub n_without_turns: u32,
    pub seed: u64,
    /// Bouts and days (strata) resampled.
    pub n_bouts: usize,
    pub n_days: usize,
    /// How it was computed, for the reader of an export.
    pub method: String,
}

/// Percentile bootstrap CI of LI = (R − L)/(R + L), resampling bouts with replacement within
/// each day. `None` when no bout has a turn. Bouts without turns take part (they are walking
/// in which nothing was turned, and they make resampled days sparser).
pub fn cluster_bootstrap_li(bouts: &[Bout], n_resamples: u32, seed: u64) -> Option<BootstrapCi> {
    if n_resamples == 0 || bouts.iter().all(|b| b.left + b.right == 0) {
        return None;
    }
    let mut days: Vec<Vec<(u64, u64)>> = Vec::new();
    let mut sorted: Vec<&Bout> = bouts.iter().collect();
    sorted.sort_by_key(|b| b.day);
    for (i, b) in sorted.iter().enumerate() {
        if i == 0 || sorted[i - 1].day != b.day {
            days.push(Vec::new());
        }
        days.last_mut().expect("pushed above").push((b.left, b.right));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut lis = Vec::with_capacity(n_resamples as usize);
    let mut without = 0u32;
    for _ in 0..n_resamples {
        let (mut l, mut r) = (0u64, 0u64);
        for day in &days {
            for _ in 0..day.len() {
                let (bl, br) = day[rng.random_range(0..day.len())];
                l += bl;
                r += br;
            }
        }
        if l + r == 0 {
            without += 1;
        } else {
            lis.push((r as f64 - l as f64) / (r + l) as f64);
        }
    }
    if lis.is_empty() {
        return None;
    }
    lis.sort_by(f64::total_cmp);
    let alpha = 1.0 - CONFIDENCE_LEVEL;
    Some(BootstrapCi {
        level: CONFIDENCE_LEVEL,
        lower: quantile_sorted(&lis, alpha / 2.0),
        upper: quantile_sorted(&lis, 1.0 - alpha / 2.0),
        n_resamples,
        n_without_turns: without,
        seed,
        n_bouts: bouts.len(),
        n_days: days.len(),
        method: "percentile bootstrap, walking bouts resampled with replacement within each day".into(),
    })
}

/// The `q` quantile of sorted values, linear between order statistics (NumPy's default,
/// Hyndman & Fan type 7).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Overdispersion of the bouts' right-turn shares and the quasi-binomial test of no bias.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub struct Overdispersion {
    /// Pearson χ² of the bouts' right-shares against the pooled share over k − 1: 1 for
    /// independent turns, above 1 when bouts differ more than coin flips (routes, habits).
    /// `None` with fewer than two bouts with turns, or when every turn went one way.
    #[cfg_attr(feature = "utoipa", schema(required = true))]
    pub phi: Option<f64>,
    /// Bouts with at least one turn (k).
    pub n_bouts: usize,
    /// The dispersion the test used: φ, but never below 1 (a bout-to-bout agreement closer than
    /// coin flips is not taken as extra evidence).
    pub phi_used: f64,
    /// Two-sided p of "no bias" (right-share ½).
    pub p_value: f64,
    /// Which test `p_value` is.
    pub test: String,
}

/// φ and the quasi-binomial Wald test of logit(p) = 0 with the standard error widened by
/// √max(φ, 1) — statsmodels' GLM Binomial (bout sizes as variance weights, `scale='X2'`) when
/// φ ≥ 1. When every turn went one way the logit is infinite and the exact binomial test is
/// used (stated in `test`). `None` without any turn.
pub fn quasi_binomial(bouts: &[Bout]) -> Option<Overdispersion> {
    let with_turns: Vec<(f64, f64)> = bouts
        .iter()
        .filter(|b| b.left + b.right > 0)
        .map(|b| (b.right as f64, (b.left + b.right) as f64))
        .collect();
    let right: u64 = bouts.iter().map(|b| b.right).sum();
    let total: u64 = bouts.iter().map(|b| b.left + b.right).sum();
    if total == 0 {
        return None;
    }
    let p = right as f64 / total as f64;
    let k = with_turns.len();
    let phi = if k >= 2 && p > 0.0 && p < 1.0 {
        let chi2: f64 = with_turns
            .iter()
            .map(|&(r, n)| (r - n * p).powi(2) / (n * p * (1.0 - p)))
            .sum();
        Some(chi2 / (k - 1) as f64)
    } else {
        None
    };
    let phi_used = phi.unwrap_or(1.0).max(1.0);
    let (p_value, test) = if p > 0.0 && p < 1.0 {
        let z = (p / (1.0 - p)).ln() / (phi_used / (total as f64 * p * (1.0 - p))).sqrt();
        (
            (2.0 * normal_sf(z.abs())).min(1.0),
            "quasi-binomial Wald test of logit(right share) = 0, standard error × √max(φ, 1)".to_string(),
        )
    } else {
        (
            binomial_test_two_sided(right, total).unwrap_or(1.0),
            "exact binomial test (every turn went one way: no logit, no dispersion estimate)".to_string(),
        )
    };
    Some(Overdispersion {
        phi,
        n_bouts: k,
        phi_used,
        p_value,
        test,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::testdata::assert_rel;

    fn bouts(pairs: &[(u64, u64)]) -> Vec<Bout> {
        pairs
            .iter()
            .map(|&(left, right)| Bout { day: 0, left, right })
            .collect()
    }

    /// statsmodels 0.15.0, `scripts/stats_reference_clustered.py`.
    #[test]
    fn quasi_binomial_matches_statsmodels() {
        let over = [
            (8, 1),
            (1, 7),
            (9, 2),
            (0, 6),
            (7, 1),
            (2, 9),
            (6, 3),
            (1, 8),
            (5, 5),
            (0, 4),
        ];
        let q = quasi_binomial(&bouts(&over)).unwrap();
        assert_rel(q.phi.unwrap(), 4.387702899176329, 1e-12, "phi over");
        assert_rel(q.p_value, 0.7173094327414874, 1e-10, "p over");
        let biased = [
            (2, 9),
            (1, 7),
            (6, 3),
            (0, 6),
            (1, 8),
            (2, 9),
            (7, 2),
            (1, 8),
            (0, 5),
            (3, 3),
            (0, 0),
        ];
        let q = quasi_binomial(&bouts(&biased)).unwrap();
        assert_eq!(q.n_bouts, 10, "the bout without turns is no observation");
        assert_rel(q.phi.unwrap(), 3.1313585736592984, 1e-12, "phi biased");
        assert_rel(q.p_value, 0.027143092228338408, 1e-10, "p biased");
        // φ < 1: the test keeps the binomial standard error (statsmodels with scale = 1).
        let under = [(3, 4), (4, 4), (3, 5), (4, 3), (5, 4), (4, 5), (3, 4), (4, 4)];
        let q = quasi_binomial(&bouts(&under)).unwrap();
        assert_rel(q.phi.unwrap(), 0.14431818181818182, 1e-12, "phi under");
        assert_eq!(q.phi_used, 1.0);
        // statsmodels' IRLS stops at its tolerance: its logit differs in the 8th digit here.
        assert_rel(q.p_value, 0.7055630856084167, 1e-6, "p under");
        let right: Vec<(u64, u64)> = (0..20u64).map(|i| ((i * 3) % 6, (i * 11 + 3) % 8)).collect();
        let q = quasi_binomial(&bouts(&right)).unwrap();
        assert_rel(q.phi.unwrap(), 1.8689581095596135, 1e-12, "phi right");
        assert_rel(q.p_value, 0.004508798401189346, 1e-9, "p right");
    }

    #[test]
    fn one_way_turns_fall_back_to_the_exact_test() {
        let q = quasi_binomial(&bouts(&[(0, 3), (0, 4), (0, 2)])).unwrap();
        assert_eq!(q.phi, None);
        assert_rel(q.p_value, 2.0 * 0.5f64.powi(9), 1e-12, "exact");
        assert!(q.test.contains("exact"));
        assert!(quasi_binomial(&bouts(&[(0, 0)])).is_none());
    }

    #[test]
    fn quantiles_match_numpy() {
        let mut q: Vec<f64> = (0..41).map(|i| ((i * 37) % 101) as f64 / 50.0 - 1.0).collect();
        q.sort_by(f64::total_cmp);
        assert_rel(quantile_sorted(&q, 0.025), -0.94, 1e-12, "q025");
        assert_rel(quantile_sorted(&q, 0.975), 0.94, 1e-12, "q975");
    }

    #[test]
    fn the_bootstrap_is_reproducible_and_wider_for_clustered_bouts() {
        // Independent-looking bouts and bouts that are each all-left or all-right, with the
        // same totals (30 L, 50 R): the clustered ones must give the wider interval.
        let mixed: Vec<Bout> = (0..10)
            .map(|i| Bout {
                day: i / 5,
                left: 3,
                right: 5,
            })
            .collect();
        let mut clustered = Vec::new();
        for i in 0..10 {
            let (left, right) = if i % 8 < 3 { (10, 0) } else { (0, 10) };
            clustered.push(Bout {
                day: i / 5,
                left,
                right,
            });
        }
        let a = cluster_bootstrap_li(&mixed, DEFAULT_RESAMPLES, 7).unwrap();
        let b = cluster_bootstrap_li(&clustered, DEFAULT_RESAMPLES, 7).unwrap();
        assert_eq!(
            a,
            cluster_bootstrap_li(&mixed, DEFAULT_RESAMPLES, 7).unwrap(),
            "same seed, same CI"
        );
        assert_eq!(a.lower, a.upper, "identical bouts: no spread");
        assert_rel(a.lower, 0.25, 1e-12, "LI of identical bouts");
        assert!(b.upper - b.lower > 0.5, "{b:?}");
        assert!(b.lower < 0.25 && b.upper > 0.25, "{b:?}");
        assert_eq!((b.n_bouts, b.n_days), (10, 2));
        assert!(
            cluster_bootstrap_li(
                &[Bout {
                    day: 0,
                    left: 0,
                    right: 0
                }],
                100,
                1
            )
            .is_none()
        );
    }

    /// Participants whose bouts each have their own right-share (beta-distributed around the
    /// participant's true share, as routes make them): the bootstrap CI covers the true LI
    /// about 95 % of the time, where the plain binomial CI would cover far less.
    #[test]
    fn the_bootstrap_covers_the_true_li_of_clustered_turns() {
        use rand_distr::{Beta, Binomial, Distribution};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
        let true_share: f64 = 0.6;
        let concentration = 4.0; // bout shares spread: SD ≈ 0.22 around 0.6
        let beta = Beta::new(true_share * concentration, (1.0 - true_share) * concentration).unwrap();
        let true_li = 2.0 * true_share - 1.0;
        let (mut covered, reps) = (0, 200);
        for rep in 0..reps {
            let mut bouts = Vec::new();
            for i in 0..60 {
                let n = 2 + (i * 7 + rep) % 9;
                let r = Binomial::new(n as u64, beta.sample(&mut rng)).unwrap().sample(&mut rng);
                bouts.push(Bout {
                    day: (i / 20) as i64,
                    left: n as u64 - r,
                    right: r,
                });
            }
            let ci = cluster_bootstrap_li(&bouts, 1000, rep as u64).unwrap();
            if ci.lower <= true_li && true_li <= ci.upper {
                covered += 1;
            }
        }
        let coverage = covered as f64 / reps as f64;
        assert!((0.89..=0.99).contains(&coverage), "coverage {coverage}");
    }
}
