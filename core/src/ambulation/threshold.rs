//! Which acceleration peaks are steps: a threshold that adapts to the person and the bout.
//!
//! A fixed height cannot serve both a brisk walker (lower-back step peaks of 0.2–0.4 g, with
//! secondary bumps of 0.05–0.1 g between steps) and a slow, shuffling or rollator-supported
//! walker (0.02–0.06 g). After the adaptive threshold of Paraschiv-Ionescu et al. (2019,
//! 2020), which takes the step threshold from the amplitude of the recording's own active
//! periods, but streaming: a peak is a step when
//!
//! 1. it reaches `step_rel` of the **recent peak level** (a maximum of the recent peak
//!    heights decaying with `level_tau_s`): the secondary bumps of vigorous gait stay out,
//!    and the threshold falls with the person's own step amplitude; and
//! 2. it is either **strong** (`step_min_g`, enough on its own, as on an accelerometer-only
//!    logger) or **weak but corroborated** (`weak_step_min_g`, while the trunk rotates in the
//!    gait band by at least `gait_rotation_min_dps`): vibration of a vehicle seat or a table
//!    shakes the sensor without rotating a walking trunk.
//!
//! The weak height also follows the **person**: it is at least `person_rel` of the person's
//! own step level (an average of the step heights of their accepted walks, over about
//! `person_steps` steps), up to half the strong height. A person whose walking steps are 0.04 g walks with 0.03 g steps; a
//! person who walks with 0.25 g steps and makes a few 0.03 g peaks while standing and shifting
//! weight is not walking then. Before the first walk the weak height alone applies.
//!
//! Inside an accepted run the absolute heights are multiplied by `continue_factor`
//! (hysteresis: a walk that started is not broken by one weaker step).

use super::params::AmbulationParams;

#[derive(Debug, Clone)]
pub(crate) struct StepThreshold {
    strong_g: f64,
    weak_g: f64,
    rel: f64,
    rotation_min_dps: f64,
    continue_factor: f64,
    level_tau_s: f64,
    level_g: f64,
    level_t_s: f64,
    person_rel: f64,
    person_steps: f64,
    /// Steps averaged into `person_g` so far (a running mean until `person_steps`, then an
    /// exponential average over that many).
    person_n: f64,
    /// The person's step level, g (0 before the first accepted step).
    person_g: f64,
}

impl StepThreshold {
    pub(crate) fn new(p: &AmbulationParams) -> Self {
        Self {
            strong_g: p.step_min_g,
            weak_g: p.weak_step_min_g,
            rel: p.step_rel,
            rotation_min_dps: p.gait_rotation_min_dps,
            continue_factor: p.continue_factor,
            level_tau_s: p.level_tau_s,
            level_g: 0.0,
            level_t_s: f64::NEG_INFINITY,
            person_rel: p.person_rel,
            person_steps: p.person_steps.max(1.0),
            person_n: 0.0,
            person_g: 0.0,
        }
    }

    /// The lowest peak that could ever be a step (what the peak finder must report), g.
    pub(crate) fn floor_g(&self) -> f64 {
        self.weak_g.min(self.strong_g) * self.continue_factor
    }

    /// Restarts after a gap (the person's level is kept: it is the same person).
    pub(crate) fn reset(&mut self) {
        self.level_g = 0.0;
        self.level_t_s = f64::NEG_INFINITY;
    }

    /// One peak of height `h_g` at `t_s`, with the trunk's gait-band rotation then; `in_run`:
    /// an accepted run is in progress. Returns whether it is a step; every peak feeds the level.
    #[inline]
    pub(crate) fn judge(&mut self, t_s: f64, h_g: f64, rotation_dps: f64, in_run: bool) -> bool {
        let level = self.level_g * (-(t_s - self.level_t_s).max(0.0) / self.level_tau_s).exp();
        self.level_g = level.max(h_g);
        self.level_t_s = t_s;
        if h_g < self.rel * level {
            return false;
        }
        let f = if in_run { self.continue_factor } else { 1.0 };
        // At most half the strong height: the same person strolls slowly after a brisk walk,
        // and their brisk steps must not hide the slow ones (simulated: recall 0.60 without
        // the cap, 0.99 with it).
        let weak = self
            .weak_g
            .max((self.person_rel * self.person_g).min(0.5 * self.strong_g))
            * f;
        let step = h_g >= self.strong_g * f || (h_g >= weak && rotation_dps >= self.rotation_min_dps);
        if step && in_run {
            self.person_n = (self.person_n + 1.0).min(self.person_steps);
            self.person_g += (h_g - self.person_g) / self.person_n;
        }
        step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weak_peaks_need_rotation_and_bumps_after_a_big_step_are_not_steps() {
        let p = AmbulationParams::default();
        let mut th = StepThreshold::new(&p);
        let weak = 0.5 * (p.weak_step_min_g + p.step_min_g);
        assert!(!th.judge(0.0, weak, 0.0, false), "weak and no rotation");
        assert!(
            th.judge(0.6, weak, 2.0 * p.gait_rotation_min_dps, false),
            "weak with rotation"
        );
        assert!(th.judge(1.2, 1.5 * p.step_min_g, 0.0, false), "strong alone");
        // A 0.6 g step and, 0.25 s later, a bump a little below the relative threshold (still
        // a strong height): not a step...
        let bump = 0.9 * p.step_rel * 0.6 * (-0.25 / p.level_tau_s).exp();
        assert!(bump > p.step_min_g);
        assert!(th.judge(2.0, 0.6, 20.0, false));
        assert!(!th.judge(2.25, bump, 20.0, false));
        // ...but the same height a few seconds later, when the level has decayed, is.
        assert!(th.judge(2.25 + 6.0 * p.level_tau_s, bump, 20.0, false));
        assert!(th.floor_g() <= p.weak_step_min_g);
    }

    #[test]
    fn the_weak_height_follows_the_persons_own_steps() {
        let p = AmbulationParams::default();
        let mut th = StepThreshold::new(&p);
        let weak = 1.2 * p.weak_step_min_g;
        assert!(weak < p.person_rel * 0.25 && weak < 0.5 * p.step_min_g);
        // A vigorous walker: 0.25 g steps for a minute.
        for k in 0..120 {
            assert!(th.judge(k as f64 * 0.5, 0.25, 20.0, true));
        }
        assert!((th.person_g - 0.25).abs() < 0.01);
        // Standing later, a weak peak with rotation is no step for this person...
        assert!(!th.judge(200.0, weak, 20.0, false));
        // ...but is one for a person whose steps are that weak.
        let mut th = StepThreshold::new(&p);
        for k in 0..120 {
            assert!(th.judge(k as f64 * 0.9, weak, 20.0, k > 3));
        }
        assert!(th.judge(200.0, weak, 20.0, false));
    }
}
