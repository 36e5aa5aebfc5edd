//! The streaming generator: one sample at a time, constant memory, whatever the duration.
//!
//! Per sample instant t:
//! 1. the path gives the path yaw ψₚ, speed and gait demand; the gait adds pelvic sway;
//! 2. the true body orientation is `q = Rz(ψ)·Ry(θ)·Rx(φ)` with ψ = ψₚ + yaw sway + wander,
//!    θ = posture pitch + pitch sway, φ = roll sway (body x forward, y left, z up; body → earth);
//! 3. the gyroscope is the body angular velocity *derived from the orientation trajectory*:
//!    `ω = 2·log(q(t₋)⁻¹ ⊗ q(t)) / (t − t₋)`, the mean rate over the interval since the previous
//!    sample (what an ideal averaging gyroscope reports). Integrating it sample by sample
//!    reproduces the true orientation, hence the true heading, up to the integrator's own
//!    discretisation error. The first sample gets the rate of the first interval;
//! 4. the accelerometer is `Rᵀ (a_lin + ẑ)` in g: gait accelerations, the centripetal
//!    acceleration of walking turns (`v · ψ̇ₚ`, to the left in a left turn) and speed changes,
//!    plus the reaction to gravity (up);
//! 5. the magnetometer is `Rᵀ B(s)`: the Earth's field plus anomalies at the distance walked;
//! 6. everything is rotated into the sensor frame with the mounting (`v_s = Mᵀ v_b`) and passed
//!    through the sensor errors;
//! 7. the true heading is the paper's 12-vector heading ([`HeadingTracker`]) of the true
//!    orientation, and the true events are the counters run on it.

use super::gait::GaitState;
use super::magnetic::MagneticField;
use super::noise::{Stream, normal, rng};
use super::path::Timeline;
use super::scenario::{Mat3, Scenario, ScenarioError, transpose};
use super::sensor_errors::ErrorState;
use super::truth::{GroundTruth, TRUTH_SCHEMA_VERSION, TruthBuilder};
use crate::calibration::profile::mat_vec;
use crate::heading::HeadingTracker;
use crate::mounting::Mounting;
use crate::orientation::Quaternion;
use crate::recording::RecordingMeta;
use crate::sample::{STANDARD_GRAVITY_MS2, Sample, Vec3};
use rand_chacha::ChaCha8Rng;

/// Jitter is clipped to this fraction of a sample period, so timestamps stay strictly
/// increasing (the minimum step is half a period).
const MAX_JITTER_FRACTION: f64 = 0.25;

/// Options that do not change the recording, only what is kept for the ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimOptions {
    /// Rate of the heading series kept in the ground truth, Hz. `None` = every sample.
    /// (Events are always computed at the full rate.)
    pub truth_heading_rate_hz: Option<f64>,
}

/// What is true at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthSample {
    /// True heading, degrees, unwrapped, positive = left: the paper's 12-vector heading
    /// (ALGORITHM.md §4) of the true body orientation — what a perfect orientation filter would
    /// give the counters.
    pub heading_deg: f64,
    /// The model's yaw ψ (path yaw + sway + wander), degrees, unwrapped. Differs from
    /// `heading_deg` only by the second-order effect of pelvic tilt on the heading vectors
    /// (below 1° with the default sway and stair lean).
    pub yaw_deg: f64,
    /// True body orientation (body → earth).
    pub orientation: Quaternion,
    /// Gyroscope bias in effect (constant + drift), sensor frame, °/s.
    pub gyro_bias_dps: Vec3,
    /// Distance walked so far, m.
    pub distance_m: f64,
    /// Whether the subject is stepping (walk, turns, stairs).
    pub ambulatory: bool,
}

/// One generated sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSample {
    /// As the device records it: sensor frame, with all sensor errors.
    pub sample: Sample,
    /// The same instant without sensor errors (sensor frame, exact values).
    pub clean: Sample,
    pub truth: TruthSample,
}

#[derive(Debug, Clone, Copy)]
struct BodyState {
    t_s: f64,
    dt_s: f64,
    q: Quaternion,
    heading_deg: f64,
    yaw_deg: f64,
    acc_earth_g: Vec3,
    mag_earth_ut: Vec3,
    distance_m: f64,
    ambulatory: bool,
}

/// The streaming simulator. Iterate it for samples; call [`Simulator::finish`] for the truth.
#[derive(Debug)]
pub struct Simulator {
    scenario: Scenario,
    timeline: Timeline,
    gait: GaitState,
    errors: ErrorState,
    field: MagneticField,
    mounting: Mounting,
    /// Mᵀ: body → sensor.
    body_to_sensor: Mat3,
    jitter: ChaCha8Rng,
    rate_hz: f64,
    samples: u64,
    /// Index of the next body state to compute.
    next_state: u64,
    /// Index of the next sample to emit.
    emitted: u64,
    prev: Option<BodyState>,
    lookahead: Option<BodyState>,
    distance_m: f64,
    last_speed: f64,
    last_t: f64,
    truth: TruthBuilder,
    /// The 12-vector heading of the true orientation.
    heading: HeadingTracker,
}

/// Quaternion of yaw ψ about z, then pitch θ about y, then roll φ about x (radians):
/// `q = q_z(ψ) ⊗ q_y(θ) ⊗ q_x(φ)`.
pub fn quaternion_from_ypr(yaw: f64, pitch: f64, roll: f64) -> Quaternion {
    let (sy, cy) = (0.5 * yaw).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sr, cr) = (0.5 * roll).sin_cos();
    Quaternion::new(
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )
}

/// Body angular velocity (rad/s, body frame) that takes `a` to `b` in `dt_s`: the rotation
/// vector of `a⁻¹ ⊗ b` divided by the time.
pub fn body_rate(a: &Quaternion, b: &Quaternion, dt_s: f64) -> Vec3 {
    let mut d = a.conjugate().mul(b);
    if d.w < 0.0 {
        d = Quaternion::new(-d.w, -d.x, -d.y, -d.z);
    }
    let s = (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
    let k = if s < 1e-12 {
        2.0 / dt_s
    } else {
        2.0 * s.atan2(d.w) / s / dt_s
    };
    [d.x * k, d.y * k, d.z * k]
}

impl Simulator {
    /// Checks and compiles the scenario.
    pub fn new(scenario: &Scenario, options: SimOptions) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        let timeline = Timeline::compile(scenario)?;
        let mounting = scenario.mounting.mounting()?;
        let field = MagneticField::new(&scenario.magnetic, &timeline.distance_ranges(), scenario.seed);
        let rate_hz = scenario.rate_hz;
        let samples = (timeline.duration_s * rate_hz).round().max(1.0) as u64;
        Ok(Self {
            gait: GaitState::new(&scenario.subject, scenario.seed),
            errors: ErrorState::new(&scenario.sensor, scenario.seed),
            field,
            body_to_sensor: transpose(&mounting.matrix),
            mounting,
            jitter: rng(scenario.seed, Stream::Jitter),
            rate_hz,
            samples,
            next_state: 0,
            emitted: 0,
            prev: None,
            lookahead: None,
            distance_m: 0.0,
            last_speed: 0.0,
            last_t: 0.0,
            truth: TruthBuilder::new(rate_hz, options.truth_heading_rate_hz),
            heading: HeadingTracker::new(),
            timeline,
            scenario: scenario.clone(),
        })
    }

    /// Number of samples the recording will have.
    pub fn len(&self) -> u64 {
        self.samples
    }

    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Length of the recording as the path defines it, s.
    pub fn duration_s(&self) -> f64 {
        self.timeline.duration_s
    }

    /// The metadata a reader would report for this recording.
    pub fn meta(&self) -> RecordingMeta {
        let e = &self.scenario.sensor;
        let range = |r: f64| (r > 0.0).then_some(r);
        RecordingMeta {
            source: format!("simulated:{}", self.scenario.name),
            format: None,
            nominal_rate_hz: Some(self.rate_hz),
            start_time: None,
            device_id: Some(format!("sim-{}-{}", self.scenario.name, self.scenario.seed)),
            session_id: None,
            has_magnetometer: self.scenario.magnetometer,
            has_gyroscope: true,
            accel_range_g: range(e.accelerometer.range),
            gyro_range_dps: range(e.gyroscope.range),
            annotations: Default::default(),
        }
    }

    fn state(&mut self) -> BodyState {
        let k = self.next_state;
        self.next_state += 1;
        let period = 1.0 / self.rate_hz;
        let mut t = k as f64 * period;
        if k > 0 && self.scenario.timestamp_jitter_s > 0.0 {
            let lim = MAX_JITTER_FRACTION * period;
            t += (self.scenario.timestamp_jitter_s * normal(&mut self.jitter)).clamp(-lim, lim);
        }
        let dt = if k == 0 { 0.0 } else { t - self.last_t };
        let ps = self.timeline.eval(t);
        let go = self.gait.step(dt, ps.demand);
        self.distance_m += 0.5 * (self.last_speed + ps.speed_m_s) * dt;
        self.last_speed = ps.speed_m_s;
        self.last_t = t;
        let yaw_deg = ps.yaw_deg + go.yaw_deg;
        let q = quaternion_from_ypr(
            yaw_deg.to_radians(),
            (ps.pitch_offset_deg + go.pitch_deg).to_radians(),
            go.roll_deg.to_radians(),
        );
        // Linear acceleration in the heading frame (forward, left, up), g, rotated to earth by
        // the path yaw (the sway's own accelerations are part of the gait terms).
        let fwd = go.acc_hf_g[0] + ps.accel_m_s2 / STANDARD_GRAVITY_MS2;
        let left = go.acc_hf_g[1] + ps.speed_m_s * ps.yaw_rate_dps.to_radians() / STANDARD_GRAVITY_MS2;
        let (s, c) = ps.yaw_deg.to_radians().sin_cos();
        let acc_earth_g = [c * fwd - s * left, s * fwd + c * left, go.acc_hf_g[2] + 1.0];
        let ambulatory = self.timeline.segments[ps.segment].kind.ambulatory();
        BodyState {
            t_s: t,
            dt_s: dt,
            q,
            heading_deg: self.heading.update(&q),
            yaw_deg,
            acc_earth_g,
            mag_earth_ut: self.field.at(self.distance_m),
            distance_m: self.distance_m,
            ambulatory,
        }
    }

    fn emit(&mut self, cur: BodyState, omega_rad_s: Vec3) -> SimSample {
        let r = cur.q.rotation_matrix();
        let rt = transpose(&r);
        let to_sensor = |v: Vec3| mat_vec(&self.body_to_sensor, v);
        let acc = to_sensor(mat_vec(&rt, cur.acc_earth_g));
        let gyr = to_sensor(omega_rad_s.map(f64::to_degrees));
        let mag = self
            .scenario
            .magnetometer
            .then(|| to_sensor(mat_vec(&rt, cur.mag_earth_ut)));
        let clean = Sample {
            t_s: cur.t_s,
            acc_g: acc,
            gyr_dps: gyr,
            mag_ut: mag,
        };
        let (a, g, m) = self.errors.apply(acc, gyr, mag, cur.dt_s);
        self.truth.push(cur.t_s, cur.heading_deg);
        self.emitted += 1;
        SimSample {
            sample: Sample {
                t_s: cur.t_s,
                acc_g: a,
                gyr_dps: g,
                mag_ut: m,
            },
            clean,
            truth: TruthSample {
                heading_deg: cur.heading_deg,
                yaw_deg: cur.yaw_deg,
                orientation: cur.q,
                gyro_bias_dps: self.errors.gyro_bias_dps(),
                distance_m: cur.distance_m,
                ambulatory: cur.ambulatory,
            },
        }
    }

    /// The next sample, or `None` at the end.
    pub fn next_sample(&mut self) -> Option<SimSample> {
        if self.emitted >= self.samples {
            return None;
        }
        let (cur, omega) = match self.prev {
            None => {
                let cur = self.state();
                let omega = if self.samples > 1 {
                    let next = self.state();
                    let w = body_rate(&cur.q, &next.q, next.dt_s);
                    self.lookahead = Some(next);
                    w
                } else {
                    [0.0; 3]
                };
                (cur, omega)
            }
            Some(prev) => {
                let cur = match self.lookahead.take() {
                    Some(c) => c,
                    None => self.state(),
                };
                (cur, body_rate(&prev.q, &cur.q, cur.dt_s))
            }
        };
        self.prev = Some(cur);
        Some(self.emit(cur, omega))
    }

    /// Runs to the end (generating any samples not yet taken) and returns the ground truth.
    pub fn finish(mut self) -> GroundTruth {
        self.take_truth()
    }

    /// Like [`finish`](Self::finish) without consuming the simulator (which is then exhausted:
    /// a second call returns a truth with no events).
    pub fn take_truth(&mut self) -> GroundTruth {
        while self.next_sample().is_some() {}
        let sc = &self.scenario;
        let activities = self.timeline.activities();
        GroundTruth {
            schema_version: TRUTH_SCHEMA_VERSION,
            generator: concat!("rotometer-core ", env!("CARGO_PKG_VERSION"), " simulator").into(),
            samples: self.truth.samples,
            duration_s: self.truth.last_t_s,
            rate_hz: self.rate_hz,
            mounting: self.mounting.describe(),
            mounting_matrix: self.mounting.matrix,
            sensor_errors: sc.sensor,
            calibration_profile: sc.sensor.to_profile(),
            estimated_calibration_profile: sc.sensor.estimated_profile(&sc.calibration_residuals, sc.seed),
            counter: self.truth.params.clone(),
            counts: self.truth.counts(),
            events: std::mem::take(&mut self.truth.events),
            heading: std::mem::take(&mut self.truth.heading),
            path_turns: self.timeline.turns.clone(),
            ambulatory_s: activities
                .iter()
                .filter(|a| a.ambulatory)
                .map(|a| a.end_s - a.start_s)
                .sum(),
            activities,
            distance_m: self.distance_m,
            magnetic_anomalies: self.field.anomalies.len(),
            scenario: self.scenario.clone(),
        }
    }
}

impl Iterator for Simulator {
    type Item = SimSample;
    fn next(&mut self) -> Option<SimSample> {
        self.next_sample()
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = (self.samples - self.emitted) as usize;
        (n, Some(n))
    }
}

/// Simulates a whole scenario in memory: measured samples and ground truth. For tests and short
/// scenarios; stream with [`Simulator`] for long ones.
pub fn simulate(scenario: &Scenario) -> Result<(Vec<SimSample>, GroundTruth), ScenarioError> {
    let mut sim = Simulator::new(scenario, SimOptions::default())?;
    let mut out = Vec::with_capacity(sim.len() as usize);
    while let Some(s) = sim.next_sample() {
        out.push(s);
    }
    Ok((out, sim.finish()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ypr_quaternion_matches_axis_angle_products() {
        let (y, p, r) = (0.7, -0.3, 0.2);
        let q = quaternion_from_ypr(y, p, r);
        let e = Quaternion::from_axis_angle([0.0, 0.0, 1.0], y)
            .mul(&Quaternion::from_axis_angle([0.0, 1.0, 0.0], p))
            .mul(&Quaternion::from_axis_angle([1.0, 0.0, 0.0], r));
        for (a, b) in [(q.w, e.w), (q.x, e.x), (q.y, e.y), (q.z, e.z)] {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn body_rate_inverts_the_exponential_map() {
        let a = quaternion_from_ypr(0.3, 0.1, -0.2);
        let w: [f64; 3] = [0.4, -1.1, 2.5];
        let dt = 0.02;
        let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let dq = Quaternion::from_axis_angle(w, n * dt);
        let b = a.mul(&dq);
        let got = body_rate(&a, &b, dt);
        for i in 0..3 {
            assert!((got[i] - w[i]).abs() < 1e-9, "{got:?}");
        }
        assert_eq!(body_rate(&a, &a, dt), [0.0; 3]);
    }
}
