//! The walking subject: gait parameters and the per-sample gait oscillations of the pelvis
//! (where a belt-worn sensor sits).
//!
//! Model. A stride phase `φ` advances at half the step frequency (one stride = two steps). The
//! pelvis oscillates about its path-following orientation:
//!
//! - yaw (transverse rotation) `A_yaw · sin φ` — at **stride** frequency (the pelvis rotates
//!   forward with each swing leg, once per stride);
//! - roll (obliquity) `A_roll · cos φ` — stride frequency;
//! - pitch (anterior/posterior tilt) `A_pitch · sin(2φ + π/3)` — **step** frequency;
//!
//! and the trunk's linear acceleration (in the heading frame: forward, left, up) is
//! vertical `A_v (sin 2φ + ⅓ sin(4φ + ½))` and forward `A_f cos 2φ` at step frequency,
//! lateral `−A_l sin φ` at stride frequency (the centre of mass sways once per stride).
//! All amplitudes scale with the current *gait level* (1 while walking, 0 at rest, blended
//! over a transition). Step frequency and sway amplitude vary slowly (Gauss–Markov), and a
//! slow heading wander models that nobody walks or stands perfectly straight.
//!
//! Figures and where they come from (defaults of [`Subject`]):
//!
//! | parameter | default | source |
//! |---|---|---|
//! | speed | 1.3 m/s | comfortable gait speed of adults 20–59 y: 1.3–1.5 m/s (Bohannon 1997, Age Ageing 26:15); the paper's subjects: ~1 km in 14.3 min incl. doors and stairs |
//! | step frequency | 1.9 Hz | comfortable cadence ~105–120 steps/min (≈1.75–2.0 Hz) in healthy adults |
//! | step-frequency CV | 2 % | stride-time variability of healthy adults 1–3 % (Hausdorff et al. 1996, J Appl Physiol 80:1448) |
//! | yaw sway | ±5° | pelvic transverse rotation ~8–10° range at comfortable speed (Perry & Burnfield 2010, *Gait Analysis*; Saunders et al. 1953: ±4°); trunk yaw sway during gait is ±5–10° (ALGORITHM.md §5 requires ±10° to count nothing) |
//! | roll sway | ±4° | pelvic obliquity ~8° range (Perry & Burnfield 2010) |
//! | pitch sway | ±1.5° | pelvic tilt 2–4° range (Perry & Burnfield 2010) |
//! | accelerations | 0.25 / 0.15 / 0.10 g | vertical / forward / lateral amplitudes at the lower back; RMS ≈ amplitude/√2 ≈ 0.18 / 0.11 / 0.07 g, the order reported for lower-trunk accelerometry at preferred speed (Moe-Nilssen & Helbostad 2004, J Biomech 37:121; Menz et al. 2003, Gait Posture 18:35) |
//! | walking turn rate | 60 °/s mean | model choice: a 90° corner in 1.5 s, peak rate 120 °/s (raised-cosine profile, peak = 2 × mean) |
//! | on-the-spot turn rate | 90 °/s mean | model choice: a 180° turn in 2 s, the order of a healthy adult's turn in the Timed-Up-and-Go |
//! | door rotation | 40° ± 15° | assumption; the paper reports that pulling a door open rotates the body "heavily" but gives no figure |
//! | corner cutting | 0 (presets set it) | assumption; the paper: corners are cut, so turns are "slightly less than 90°" |
//! | heading wander | 1.5° SD, 4 s | model choice (small, well inside the counters' 20° hysteresis) |
//! | sitting pelvic tilt | 20° backwards | model choice (posterior pelvic tilt when seated is of the order of 20°) |

use super::noise::{GaussMarkov, SmoothGaussMarkov, Stream, rng};
use super::scenario::{ScenarioError, non_negative, positive};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A simulated subject's gait and behaviour. Every field has a default (see the module docs
/// for the source of each figure).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Subject {
    /// Walking speed on straight legs, m/s (default 1.3).
    pub speed_m_s: f64,
    /// Step frequency while walking on the level, Hz (default 1.9; a stride is two steps).
    pub step_frequency_hz: f64,
    /// Coefficient of variation of the step frequency (default 0.02).
    pub step_frequency_cv: f64,
    /// Correlation time of the step-frequency and sway-amplitude variation, s (default 10).
    pub variability_time_s: f64,
    /// Amplitude (±) of pelvic yaw sway at stride frequency, degrees (default 5).
    pub yaw_sway_deg: f64,
    /// Amplitude (±) of pelvic roll (obliquity) at stride frequency, degrees (default 4).
    pub roll_sway_deg: f64,
    /// Amplitude (±) of pelvic pitch (tilt) at step frequency, degrees (default 1.5).
    pub pitch_sway_deg: f64,
    /// Coefficient of variation of the sway amplitudes (default 0.1).
    pub sway_amplitude_cv: f64,
    /// Static forward lean of the pelvis while upright, degrees (default 0).
    pub lean_deg: f64,
    /// Vertical acceleration amplitude at step frequency, g (default 0.25).
    pub acc_vertical_g: f64,
    /// Forward acceleration amplitude at step frequency, g (default 0.15).
    pub acc_forward_g: f64,
    /// Lateral acceleration amplitude at stride frequency, g (default 0.10).
    pub acc_lateral_g: f64,
    /// Mean yaw rate of walking turns (corners), °/s (default 60; peak = 2 × mean).
    pub walk_turn_rate_dps: f64,
    /// Mean yaw rate of turns on the spot, °/s (default 90).
    pub spot_turn_rate_dps: f64,
    /// Walking speed during a corner relative to straight walking (default 0.8).
    pub turn_speed_factor: f64,
    /// Gait level while turning on the spot (stepping round), 0..1 (default 0.5).
    pub spot_turn_gait_level: f64,
    /// Mean amount by which a walking corner is cut short, degrees (default 0).
    pub corner_cut_mean_deg: f64,
    /// Standard deviation of the corner cut, degrees (default 0).
    pub corner_cut_sd_deg: f64,
    /// A straight leg at least this long brings the heading back onto the map direction after a
    /// cut corner; shorter legs carry the offset into the next turn (a corridor zig-zag), s
    /// (default 6).
    pub corner_recover_s: f64,
    /// Stationary SD of the slow heading wander (walking and standing), degrees (default 1.5).
    pub heading_wander_deg: f64,
    /// Correlation time of the heading wander, s (default 4).
    pub heading_wander_time_s: f64,
    /// Mean trunk rotation when opening a door, degrees (default 40).
    pub door_rotation_deg: f64,
    /// SD of the door rotation, degrees (default 15).
    pub door_rotation_sd_deg: f64,
    /// Duration of a door opening (stop, rotate, rotate back), s (default 3).
    pub door_duration_s: f64,
    /// Backward pelvic tilt when sitting, degrees (default 20).
    pub sit_pelvic_tilt_deg: f64,
    /// Duration of a transition between activities (gait initiation/termination, sitting
    /// down), s (default 1).
    pub transition_s: f64,
    /// Cadence on stairs relative to level walking (default 0.85).
    pub stairs_cadence_factor: f64,
    /// Acceleration amplitudes on stairs relative to level walking (default 1.4).
    pub stairs_acc_factor: f64,
    /// Horizontal speed on stairs, m/s (default 0.5).
    pub stairs_speed_m_s: f64,
    /// Forward lean going up / down stairs, degrees (default 8 / 3).
    pub stairs_lean_up_deg: f64,
    pub stairs_lean_down_deg: f64,
}

impl Default for Subject {
    fn default() -> Self {
        Self {
            speed_m_s: 1.3,
            step_frequency_hz: 1.9,
            step_frequency_cv: 0.02,
            variability_time_s: 10.0,
            yaw_sway_deg: 5.0,
            roll_sway_deg: 4.0,
            pitch_sway_deg: 1.5,
            sway_amplitude_cv: 0.1,
            lean_deg: 0.0,
            acc_vertical_g: 0.25,
            acc_forward_g: 0.15,
            acc_lateral_g: 0.10,
            walk_turn_rate_dps: 60.0,
            spot_turn_rate_dps: 90.0,
            turn_speed_factor: 0.8,
            spot_turn_gait_level: 0.5,
            corner_cut_mean_deg: 0.0,
            corner_cut_sd_deg: 0.0,
            corner_recover_s: 6.0,
            heading_wander_deg: 1.5,
            heading_wander_time_s: 4.0,
            door_rotation_deg: 40.0,
            door_rotation_sd_deg: 15.0,
            door_duration_s: 3.0,
            sit_pelvic_tilt_deg: 20.0,
            transition_s: 1.0,
            stairs_cadence_factor: 0.85,
            stairs_acc_factor: 1.4,
            stairs_speed_m_s: 0.5,
            stairs_lean_up_deg: 8.0,
            stairs_lean_down_deg: 3.0,
        }
    }
}

impl Subject {
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let f = |name: &str| format!("subject.{name}");
        positive(f("speed_m_s"), self.speed_m_s)?;
        positive(f("step_frequency_hz"), self.step_frequency_hz)?;
        positive(f("variability_time_s"), self.variability_time_s)?;
        positive(f("walk_turn_rate_dps"), self.walk_turn_rate_dps)?;
        positive(f("spot_turn_rate_dps"), self.spot_turn_rate_dps)?;
        positive(f("turn_speed_factor"), self.turn_speed_factor)?;
        positive(f("door_duration_s"), self.door_duration_s)?;
        positive(f("transition_s"), self.transition_s)?;
        positive(f("stairs_cadence_factor"), self.stairs_cadence_factor)?;
        positive(f("stairs_acc_factor"), self.stairs_acc_factor)?;
        positive(f("stairs_speed_m_s"), self.stairs_speed_m_s)?;
        positive(f("heading_wander_time_s"), self.heading_wander_time_s)?;
        for (name, v) in [
            ("step_frequency_cv", self.step_frequency_cv),
            ("yaw_sway_deg", self.yaw_sway_deg),
            ("roll_sway_deg", self.roll_sway_deg),
            ("pitch_sway_deg", self.pitch_sway_deg),
            ("sway_amplitude_cv", self.sway_amplitude_cv),
            ("acc_vertical_g", self.acc_vertical_g),
            ("acc_forward_g", self.acc_forward_g),
            ("acc_lateral_g", self.acc_lateral_g),
            ("spot_turn_gait_level", self.spot_turn_gait_level),
            ("corner_cut_sd_deg", self.corner_cut_sd_deg),
            ("corner_recover_s", self.corner_recover_s),
            ("heading_wander_deg", self.heading_wander_deg),
            ("door_rotation_sd_deg", self.door_rotation_sd_deg),
        ] {
            non_negative(f(name), v)?;
        }
        for (name, v) in [
            ("lean_deg", self.lean_deg),
            ("corner_cut_mean_deg", self.corner_cut_mean_deg),
            ("door_rotation_deg", self.door_rotation_deg),
            ("sit_pelvic_tilt_deg", self.sit_pelvic_tilt_deg),
            ("stairs_lean_up_deg", self.stairs_lean_up_deg),
            ("stairs_lean_down_deg", self.stairs_lean_down_deg),
        ] {
            if !v.is_finite() || v.abs() > 90.0 {
                return Err(ScenarioError::new(
                    f(name),
                    format!("must be a finite angle within ±90°, got {v}"),
                ));
            }
        }
        if self.step_frequency_cv > 0.3 || self.sway_amplitude_cv > 1.0 {
            return Err(ScenarioError::new(
                f("step_frequency_cv"),
                "variability too large (step_frequency_cv ≤ 0.3, sway_amplitude_cv ≤ 1)",
            ));
        }
        Ok(())
    }
}

/// Ranges from which [`Subject::draw`] picks a subject (uniform within each range). The
/// defaults span healthy adults (same sources as the [`Subject`] defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SubjectPopulation {
    pub speed_m_s: [f64; 2],
    pub step_frequency_hz: [f64; 2],
    pub yaw_sway_deg: [f64; 2],
    pub roll_sway_deg: [f64; 2],
    pub walk_turn_rate_dps: [f64; 2],
    pub spot_turn_rate_dps: [f64; 2],
    pub corner_cut_mean_deg: [f64; 2],
    pub corner_cut_sd_deg: [f64; 2],
    pub door_rotation_deg: [f64; 2],
    pub lean_deg: [f64; 2],
}

impl Default for SubjectPopulation {
    fn default() -> Self {
        Self {
            speed_m_s: [1.1, 1.5],
            step_frequency_hz: [1.75, 2.05],
            yaw_sway_deg: [3.0, 8.0],
            roll_sway_deg: [3.0, 5.0],
            walk_turn_rate_dps: [45.0, 80.0],
            spot_turn_rate_dps: [70.0, 120.0],
            corner_cut_mean_deg: [0.0, 6.0],
            corner_cut_sd_deg: [2.0, 5.0],
            door_rotation_deg: [25.0, 55.0],
            lean_deg: [-3.0, 6.0],
        }
    }
}

impl Subject {
    /// A subject drawn from `population` (deterministic for a seed), other fields default.
    pub fn draw(population: &SubjectPopulation, seed: u64) -> Subject {
        use rand::RngExt;
        let mut r = rng(seed, Stream::Subject);
        let mut u = |range: [f64; 2]| {
            if range[1] > range[0] {
                r.random_range(range[0]..range[1])
            } else {
                range[0]
            }
        };
        Subject {
            speed_m_s: u(population.speed_m_s),
            step_frequency_hz: u(population.step_frequency_hz),
            yaw_sway_deg: u(population.yaw_sway_deg),
            roll_sway_deg: u(population.roll_sway_deg),
            walk_turn_rate_dps: u(population.walk_turn_rate_dps),
            spot_turn_rate_dps: u(population.spot_turn_rate_dps),
            corner_cut_mean_deg: u(population.corner_cut_mean_deg),
            corner_cut_sd_deg: u(population.corner_cut_sd_deg),
            door_rotation_deg: u(population.door_rotation_deg),
            lean_deg: u(population.lean_deg),
            ..Subject::default()
        }
    }
}

/// What the path asks of the gait at one instant (blended across transitions).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct GaitDemand {
    /// 0 = still, 1 = full walking gait.
    pub level: f64,
    /// Cadence relative to level walking.
    pub cadence_factor: f64,
    /// Acceleration amplitude relative to level walking.
    pub acc_factor: f64,
    /// Heading-wander scale (0 lying, 1 otherwise).
    pub wander_factor: f64,
}

/// Gait oscillations at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct GaitOutput {
    /// Pelvic yaw about the path direction (sway + wander), degrees.
    pub yaw_deg: f64,
    /// Pelvic pitch oscillation, degrees (posture offsets are added by the caller).
    pub pitch_deg: f64,
    /// Pelvic roll oscillation, degrees.
    pub roll_deg: f64,
    /// Linear acceleration in the heading frame (forward, left, up), g.
    pub acc_hf_g: [f64; 3],
}

/// The running gait state: phase and slow variability processes.
#[derive(Debug, Clone)]
pub(crate) struct GaitState {
    subject: Subject,
    rng: ChaCha8Rng,
    phase_rad: f64,
    freq_var: GaussMarkov,
    amp_var: SmoothGaussMarkov,
    wander: SmoothGaussMarkov,
}

impl GaitState {
    pub fn new(subject: &Subject, seed: u64) -> Self {
        let mut rng = rng(seed, Stream::Gait);
        let freq_var = GaussMarkov::new(subject.step_frequency_cv, subject.variability_time_s, &mut rng);
        // Frequency variation is integrated into the phase (smooth anyway); amplitude and wander
        // act on angles directly and must be smooth, or the gyroscope would see white noise.
        let amp_var = SmoothGaussMarkov::new(subject.sway_amplitude_cv, subject.variability_time_s, &mut rng);
        let wander = SmoothGaussMarkov::new(subject.heading_wander_deg, subject.heading_wander_time_s, &mut rng);
        let phase_rad = 2.0 * PI * rand::RngExt::random::<f64>(&mut rng);
        Self {
            subject: subject.clone(),
            rng,
            phase_rad,
            freq_var,
            amp_var,
            wander,
        }
    }

    /// Advances by `dt_s` (0 for the first sample) and returns the oscillations.
    pub fn step(&mut self, dt_s: f64, d: GaitDemand) -> GaitOutput {
        let s = &self.subject;
        let fv = self.freq_var.step(dt_s, &mut self.rng);
        let av = self.amp_var.step(dt_s, &mut self.rng);
        let wander = self.wander.step(dt_s, &mut self.rng) * d.wander_factor;
        let stride_hz = 0.5 * s.step_frequency_hz * d.cadence_factor * (1.0 + fv).max(0.5);
        self.phase_rad = (self.phase_rad + 2.0 * PI * stride_hz * dt_s) % (2.0 * PI);
        let p = self.phase_rad;
        let g = d.level * (1.0 + av).max(0.0);
        let ga = g * d.acc_factor;
        GaitOutput {
            yaw_deg: g * s.yaw_sway_deg * p.sin() + wander,
            pitch_deg: g * s.pitch_sway_deg * (2.0 * p + PI / 3.0).sin(),
            roll_deg: g * s.roll_sway_deg * p.cos(),
            acc_hf_g: [
                ga * s.acc_forward_g * (2.0 * p).cos(),
                -ga * s.acc_lateral_g * p.sin(),
                ga * s.acc_vertical_g * ((2.0 * p).sin() + (4.0 * p + 0.5).sin() / 3.0),
            ],
        }
    }
}
