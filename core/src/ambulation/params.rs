//! Every threshold of the walking detector, with its unit and default.
//!
//! The defaults were chosen from physiology first (step rates of human walking, the Mobilise-D
//! walking-bout definition) and checked against the INDIP reference of the shared lower-back
//! recordings (docs/ambulation.md gives the figures and the command that measures them).

use serde::{Deserialize, Serialize};

/// Parameters of [`WalkingDetector`](super::WalkingDetector). All times in seconds, all
/// accelerations in g, frequencies in Hz.
///
/// In JSON (`--ambulation-params FILE.json`, the analysis configuration's `ambulation_params`)
/// every field is optional and takes its default; an unknown field is refused, so a misspelt
/// parameter cannot silently leave its default in place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AmbulationParams {
    // --- signal conditioning -------------------------------------------------------------
    /// Width of the fixed-rate bins the raw samples are averaged into, s (default 0.05 s =
    /// an internal rate of 20 Hz). Every later stage runs per bin, not per sample, which keeps
    /// the cost per raw sample at a few additions whatever the device's rate; 20 Hz is still
    /// more than six times the highest step rate.
    pub bin_s: f64,
    /// High-pass corner of the step band, Hz (default 0.5 Hz): removes gravity, posture
    /// changes and slow vehicle accelerations from the acceleration norm.
    pub band_low_hz: f64,
    /// Low-pass corner of the step band, Hz (default 3.0 Hz): keeps the step fundamental
    /// (0.5–3 Hz) and removes impact ringing and engine/road vibration.
    pub band_high_hz: f64,

    // --- steps ---------------------------------------------------------------------------
    /// Smallest peak of the band-passed acceleration norm that is a step on its own (a
    /// **strong** step, the only kind an accelerometer-only logger has), g (default 0.08 g).
    /// Lower-back peaks of comfortable walking are 0.1–0.4 g; a seated passenger's road
    /// vibration in the step band stays well below (typically < 0.03 g RMS).
    pub step_min_g: f64,
    /// Smallest peak that is a step while the trunk rotates in the gait band by at least
    /// `gait_rotation_min_dps` (a **weak** step), g (default 0.025 g): slow (0.4 m/s),
    /// shuffling, rollator-supported and severely impaired gait has lower-back step peaks of
    /// 0.02–0.06 g.
    pub weak_step_min_g: f64,
    /// A peak must reach this share of the recent peak level to be a step (default 0.25):
    /// removes the secondary bumps between the steps of vigorous gait, and lets the threshold
    /// follow the person's own step amplitude (after Paraschiv-Ionescu et al. 2019). The
    /// leading candidates of a run below this share of its highest one are weight shifts of
    /// gait initiation, not its first steps.
    pub step_rel: f64,
    /// Decay time constant of the recent peak level, s (default 1.5 s: about three steps).
    pub level_tau_s: f64,
    /// Gait-band (above `rotation_band_low_hz`) trunk angular rate, RMS, that corroborates weak
    /// steps, °/s (default 6 °/s). Walking rotates the lower trunk by ±4–10° at stride and step
    /// frequency (10–40 °/s RMS); a seated passenger or a sensor on a table shows a few °/s at
    /// most. Without a gyroscope (zeros) only strong steps count.
    pub gait_rotation_min_dps: f64,
    /// The weak step height is at least this share of the person's own step level (default
    /// 0.2; see `person_steps`), but at most half of `step_min_g` (a brisk walker also strolls).
    /// The mean covers both legs, and after a stroke the paretic side's lower-back step peaks
    /// can be a fifth of the other side's.
    pub person_rel: f64,
    /// Steps over which the person's step level is averaged (default 100, about a minute of
    /// walking): the mean height of the steps of their accepted walks.
    pub person_steps: f64,
    /// High-pass corner of the trunk rotation that corroborates weak steps, Hz (default
    /// 0.25 Hz): pelvic yaw and roll sway run at the stride frequency, half the cadence — 0.4 Hz
    /// at 48 steps/min; turns and the gyroscope offset are slower.
    pub rotation_band_low_hz: f64,
    /// Averaging time constant of the gait-band rotation, s (default 1.0 s).
    pub rotation_tau_s: f64,
    /// Inside an accepted run the absolute step heights are multiplied by this (default 0.75):
    /// hysteresis, so one weaker step does not break a walk.
    pub continue_factor: f64,
    /// Highest step rate, Hz (default 3.0 Hz): candidates closer than 1/3 s to the previous
    /// step are ignored (a double peak of one heel strike).
    pub step_max_hz: f64,
    /// Lowest step rate, Hz (default 0.5 Hz = 30 steps/min, below the slowest cadences of
    /// impaired gait, ~40–60 steps/min): a pause longer than 2 s ends a run of steps.
    pub step_min_hz: f64,
    /// Steps a run needs before it is accepted as walking (default 4 = two strides, the
    /// Mobilise-D walking-bout minimum).
    pub min_steps: u32,
    /// Largest coefficient of variation (SD / mean) of the step intervals over the first
    /// `min_steps` steps of a run (default 0.4). Walking is rhythmic (CV ≈ 0.05–0.25 in the
    /// shared data, higher while turning); random vibration peaks are not.
    pub max_interval_cv: f64,
    /// Delay of a step peak behind the heel strike caused by binning and the causal band-pass,
    /// s (default 0.075 s: half a bin plus the filter's group delay at the step rate).
    /// Subtracted from every peak time.
    pub peak_delay_s: f64,
    /// A segment starts this many mean step intervals before its first step peak and ends as
    /// many after its last (default 0.25).
    pub pad_steps: f64,

    // --- turns ---------------------------------------------------------------------------
    /// Rate about the vertical above which the trunk is turning, °/s (default 20 °/s, a 90°
    /// turn in 4.5 s; stride sway is removed by the low-pass below first).
    pub turn_min_dps: f64,
    /// A turn (rotation above `turn_min_dps` in one direction) keeps a walk alive once it has
    /// turned this far, degrees (default 45°): shifting weight and looking around while
    /// standing rock the trunk back and forth without turning it.
    pub turn_min_deg: f64,
    /// Low-pass corner of the vertical rate, Hz (default 0.4 Hz): removes the stride-frequency
    /// yaw sway of gait (0.5–1 Hz), keeps turns (1–5 s long).
    pub turn_lp_hz: f64,
    /// Turning keeps an accepted run of steps alive up to this long after its last step, s
    /// (default 6 s: a 180° turn on the spot at 30 °/s): a turn with few clear step peaks
    /// belongs to the walk around it. 0 disables.
    pub turn_max_s: f64,

    // --- posture ---------------------------------------------------------------------------
    /// Smallest cosine between the body vertical (body z after mounting) and the measured
    /// gravity direction for a step to count (default 0.5, i.e. at most 60° of tilt). Rejects
    /// rhythmic shaking of a sensor that lies on its side; lower-back walking stays within
    /// ~20° (~45° while bending to pick something up). Set −1 to disable.
    pub upright_min_cos: f64,
    /// Time constant of the low-pass that estimates the gravity direction for the upright
    /// check, s (default 1.0 s).
    pub upright_tau_s: f64,
    /// Largest change of the trunk's tilt for a step to count, degrees (default 20°): the
    /// gravity direction of the last second against that of the last `posture_tau_s`. Sitting
    /// down, standing up and bending tilt the lower trunk by 30–90° within a second or two
    /// and shake it in the step band; walking, also on slopes and stairs, keeps its tilt.
    /// 180 disables.
    pub posture_change_max_deg: f64,
    /// Time constant of the slow gravity low-pass of the posture-change test, s (default 4 s).
    pub posture_tau_s: f64,

    // --- segments --------------------------------------------------------------------------
    /// Walking runs separated by at most this are merged into one segment, s (default 3.0 s,
    /// as in the Mobilise-D walking-bout definition): a turn on the spot or a short stop
    /// between two runs stays inside the segment and is counted.
    pub merge_gap_s: f64,
    /// Segments shorter than this (after merging) are dropped, s (default 1.5 s).
    pub min_segment_s: f64,
    /// A time step longer than this is a recording gap: runs and segments end at the last
    /// sample before it and nothing is merged across it, s (default 0.5 s; the pipeline passes
    /// its own gap limit).
    pub max_gap_s: f64,

    // --- wear ------------------------------------------------------------------------------
    /// Window of the non-wear test, s (default 60 s).
    pub nonwear_window_s: f64,
    /// A window is motionless when the standard deviation of at least two accelerometer axes
    /// is below this, g (default 0.013 g, van Hees et al. 2011).
    pub nonwear_max_sd_g: f64,
    /// Motionless windows in a row amounting to at least this are non-wear, s (default
    /// 1800 s = 30 min). Shorter rests (sitting still, a nap in a chair) count as wear.
    pub nonwear_min_s: f64,

    // --- quality ---------------------------------------------------------------------------
    /// Walking time below which a recording's laterality estimate is flagged as unreliable, s
    /// (default 900 s = 15 min; at a few 90° turns per minute of walking that is ≈ 50 turns,
    /// a laterality-index standard error of ≈ 0.14).
    pub min_walking_s_for_laterality: f64,
}

impl Default for AmbulationParams {
    fn default() -> Self {
        Self {
            bin_s: 0.05,
            band_low_hz: 0.5,
            band_high_hz: 3.0,
            step_min_g: 0.08,
            weak_step_min_g: 0.025,
            step_rel: 0.25,
            level_tau_s: 1.5,
            gait_rotation_min_dps: 6.0,
            person_rel: 0.2,
            person_steps: 100.0,
            rotation_band_low_hz: 0.25,
            rotation_tau_s: 1.0,
            continue_factor: 0.75,
            step_max_hz: 3.0,
            step_min_hz: 0.5,
            min_steps: 4,
            max_interval_cv: 0.4,
            peak_delay_s: 0.075,
            pad_steps: 0.25,
            turn_min_dps: 20.0,
            turn_min_deg: 45.0,
            turn_lp_hz: 0.4,
            turn_max_s: 6.0,
            upright_min_cos: 0.5,
            upright_tau_s: 1.0,
            posture_change_max_deg: 20.0,
            posture_tau_s: 4.0,
            merge_gap_s: 3.0,
            min_segment_s: 1.5,
            max_gap_s: 0.5,
            nonwear_window_s: 60.0,
            nonwear_max_sd_g: 0.013,
            nonwear_min_s: 1800.0,
            min_walking_s_for_laterality: 900.0,
        }
    }
}

/// Why a parameter set cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("ambulation parameter '{name}' = {value}: {reason}")]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub reason: &'static str,
}

/// Why a JSON parameter set cannot be used: the field (its JSON path) and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamsJsonError {
    #[error("field '{path}': {reason}")]
    Json { path: String, reason: String },
    #[error(transparent)]
    Invalid(#[from] ParamError),
}

impl AmbulationParams {
    /// Reads and checks a parameter set from JSON (missing fields take their defaults).
    pub fn from_json(text: &str) -> Result<Self, ParamsJsonError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let p: Self = serde_path_to_error::deserialize(de).map_err(|e| ParamsJsonError::Json {
            path: e.path().to_string(),
            reason: e.inner().to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Shortest step interval, s.
    pub fn min_interval_s(&self) -> f64 {
        1.0 / self.step_max_hz
    }

    /// Longest step interval, s.
    pub fn max_interval_s(&self) -> f64 {
        1.0 / self.step_min_hz
    }

    /// Checks every parameter; the detector relies on these relations.
    pub fn validate(&self) -> Result<(), ParamError> {
        let err = |name, value, reason| Err(ParamError { name, value, reason });
        let positive = [
            ("bin_s", self.bin_s),
            ("band_low_hz", self.band_low_hz),
            ("band_high_hz", self.band_high_hz),
            ("step_min_g", self.step_min_g),
            ("weak_step_min_g", self.weak_step_min_g),
            ("level_tau_s", self.level_tau_s),
            ("gait_rotation_min_dps", self.gait_rotation_min_dps),
            ("rotation_tau_s", self.rotation_tau_s),
            ("rotation_band_low_hz", self.rotation_band_low_hz),
            ("person_steps", self.person_steps),
            ("turn_min_dps", self.turn_min_dps),
            ("turn_lp_hz", self.turn_lp_hz),
            ("step_max_hz", self.step_max_hz),
            ("step_min_hz", self.step_min_hz),
            ("max_interval_cv", self.max_interval_cv),
            ("upright_tau_s", self.upright_tau_s),
            ("posture_tau_s", self.posture_tau_s),
            ("posture_change_max_deg", self.posture_change_max_deg),
            ("max_gap_s", self.max_gap_s),
            ("nonwear_window_s", self.nonwear_window_s),
            ("nonwear_max_sd_g", self.nonwear_max_sd_g),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return err(name, v, "must be a positive number");
            }
        }
        let non_negative = [
            ("peak_delay_s", self.peak_delay_s),
            ("step_rel", self.step_rel),
            ("person_rel", self.person_rel),
            ("turn_min_deg", self.turn_min_deg),
            ("turn_max_s", self.turn_max_s),
            ("pad_steps", self.pad_steps),
            ("merge_gap_s", self.merge_gap_s),
            ("min_segment_s", self.min_segment_s),
            ("nonwear_min_s", self.nonwear_min_s),
            ("min_walking_s_for_laterality", self.min_walking_s_for_laterality),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return err(name, v, "must be a non-negative number");
            }
        }
        let nyquist = 0.5 / self.bin_s;
        if self.band_high_hz >= nyquist {
            return err(
                "band_high_hz",
                self.band_high_hz,
                "must be below half the bin rate (1 / (2 bin_s))",
            );
        }
        if self.rotation_band_low_hz >= self.band_high_hz {
            return err(
                "rotation_band_low_hz",
                self.rotation_band_low_hz,
                "must be below band_high_hz",
            );
        }
        if self.turn_lp_hz >= nyquist {
            return err(
                "turn_lp_hz",
                self.turn_lp_hz,
                "must be below half the bin rate (1 / (2 bin_s))",
            );
        }
        if !(self.continue_factor.is_finite() && self.continue_factor > 0.0 && self.continue_factor <= 1.0) {
            return err("continue_factor", self.continue_factor, "must be in (0, 1]");
        }
        if self.band_low_hz >= self.band_high_hz {
            return err("band_low_hz", self.band_low_hz, "must be below band_high_hz");
        }
        if self.step_min_hz >= self.step_max_hz {
            return err("step_min_hz", self.step_min_hz, "must be below step_max_hz");
        }
        if self.min_steps < 2 || self.min_steps as usize > super::steps::MAX_CANDIDATES {
            return err("min_steps", self.min_steps as f64, "must be 2 to 16");
        }
        if !(-1.0..=1.0).contains(&self.upright_min_cos) {
            return err("upright_min_cos", self.upright_min_cos, "must be a cosine in −1..=1");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        AmbulationParams::default().validate().unwrap();
        let p = AmbulationParams {
            band_high_hz: 12.0,
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "band_high_hz");
        let p = AmbulationParams {
            step_min_g: f64::NAN,
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "step_min_g");
        let p = AmbulationParams {
            min_steps: 1,
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "min_steps");
    }

    #[test]
    fn json_errors_name_the_field() {
        let e = AmbulationParams::from_json(r#"{"merge_gap_s": "long"}"#).unwrap_err();
        assert!(
            matches!(&e, ParamsJsonError::Json { path, .. } if path == "merge_gap_s"),
            "{e}"
        );
        let e = AmbulationParams::from_json(r#"{"merge_gap": 4}"#).unwrap_err();
        assert!(e.to_string().contains("merge_gap"), "an unknown field is refused: {e}");
        let e = AmbulationParams::from_json(r#"{"step_min_hz": 5}"#).unwrap_err();
        assert!(
            matches!(&e, ParamsJsonError::Invalid(p) if p.name == "step_min_hz"),
            "{e}"
        );
        assert_eq!(AmbulationParams::from_json("{}").unwrap(), AmbulationParams::default());
    }

    #[test]
    fn partial_json_takes_defaults_for_the_rest() {
        let p: AmbulationParams = serde_json::from_str(r#"{"merge_gap_s": 5.0}"#).unwrap();
        assert_eq!(p.merge_gap_s, 5.0);
        assert_eq!(p.min_steps, AmbulationParams::default().min_steps);
    }
}
