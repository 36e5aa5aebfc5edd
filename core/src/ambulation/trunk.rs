//! What the gyroscope says about the trunk, per 50 ms bin: how much it rotates in the gait band
//! (the evidence that weak acceleration peaks are steps) and how fast it turns about the
//! vertical (the evidence that a pause in the steps is a turn).
//!
//! Walking rotates the pelvis and lower trunk at stride and step frequency in all three axes
//! (transverse rotation, obliquity, tilt: ±4–10° at 0.5–1 Hz, i.e. 10–40 °/s at the lower
//! back); a seated passenger, a sensor on a table or a person standing still show a few °/s
//! at most in that band. A walking turn is a sustained rotation about the earth vertical of
//! 20–120 °/s for 1–5 s, slower than the stride sway, which a low-pass removes.

use super::filter::Biquad;
use crate::sample::Vec3;
use std::f64::consts::{PI, SQRT_2};

/// One bin's trunk state. Only the vertical rate is needed at every bin; the rest is asked for
/// at step candidates, so it is kept raw and finished on demand (square roots cost per bin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrunkBin {
    /// Low-passed angular rate about the measured vertical, °/s, positive = left.
    pub yaw_dps: f64,
    grav: Vec3,
    grav_slow: Vec3,
    energy: f64,
}

impl TrunkBin {
    /// At rest, upright.
    pub(crate) const UPRIGHT: TrunkBin = TrunkBin {
        yaw_dps: 0.0,
        grav: [0.0, 0.0, 1.0],
        grav_slow: [0.0, 0.0, 1.0],
        energy: 0.0,
    };

    /// RMS of the gait-band angular rate over the last ~`rotation_tau_s`, °/s.
    pub(crate) fn rotation_rms_dps(&self) -> f64 {
        self.energy.max(0.0).sqrt()
    }

    /// Cosine between body z and the low-passed gravity direction.
    pub(crate) fn up_cos(&self) -> f64 {
        let n = crate::sample::norm(self.grav);
        if n > 0.0 { self.grav[2] / n } else { 0.0 }
    }

    /// Cosine of the angle between the gravity direction now (`upright_tau_s`) and over the
    /// last several seconds (`posture_tau_s`): well below 1 while the posture changes (sitting
    /// down, standing up, bending).
    pub(crate) fn posture_cos(&self) -> f64 {
        let (a, b) = (self.grav, self.grav_slow);
        let n = crate::sample::norm(a) * crate::sample::norm(b);
        if n > 0.0 {
            (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / n
        } else {
            1.0
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Trunk {
    /// Low-passed mean acceleration (the gravity direction, not normalised).
    grav: Vec3,
    grav_alpha: f64,
    /// Slower low-pass of the same (the posture before the last seconds).
    grav_slow: Vec3,
    slow_alpha: f64,
    /// First-order high-pass of each rate axis: removes the offset and turns, keeps the gait
    /// band (the 20 Hz bins already average what lies above it). State: previous input and
    /// output per axis, and the coefficient.
    hp_prev_in: Vec3,
    hp_prev_out: Vec3,
    hp_a: f64,
    energy: f64,
    energy_alpha: f64,
    yaw_lp: Biquad,
    settled: bool,
}

impl Trunk {
    /// `bin_s`: bin width; `upright_tau_s`, `posture_tau_s`: gravity low-passes;
    /// `rotation_tau_s`: averaging of the gait-band rotation; `band_low_hz`: its high-pass
    /// corner; `turn_lp_hz`: low-pass of the vertical rate.
    pub(crate) fn new(
        bin_s: f64,
        upright_tau_s: f64,
        posture_tau_s: f64,
        rotation_tau_s: f64,
        band_low_hz: f64,
        turn_lp_hz: f64,
    ) -> Self {
        let fs = 1.0 / bin_s;
        Self {
            grav: [0.0, 0.0, 1.0],
            grav_alpha: 1.0 - (-bin_s / upright_tau_s).exp(),
            grav_slow: [0.0, 0.0, 1.0],
            slow_alpha: 1.0 - (-bin_s / posture_tau_s).exp(),
            hp_prev_in: [0.0; 3],
            hp_prev_out: [0.0; 3],
            // y[n] = a (y[n−1] + x[n] − x[n−1]), a = RC / (RC + dt).
            hp_a: {
                let rc = 1.0 / (2.0 * PI * band_low_hz);
                rc / (rc + bin_s)
            },
            energy: 0.0,
            energy_alpha: 1.0 - (-bin_s / rotation_tau_s).exp(),
            yaw_lp: Biquad::lowpass(turn_lp_hz, fs),
            settled: false,
        }
    }

    /// Group delay of the vertical-rate low-pass at low frequencies, s (√2 / (2π f) for a
    /// second-order Butterworth): subtracted from the times at which turning is seen.
    pub(crate) fn yaw_delay_s(turn_lp_hz: f64) -> f64 {
        SQRT_2 / (2.0 * PI * turn_lp_hz)
    }

    /// Restarts at a recording start or after a gap.
    pub(crate) fn reset(&mut self) {
        self.settled = false;
    }

    /// One bin: its mean acceleration (g) and mean angular rate (°/s, body frame).
    #[inline]
    pub(crate) fn step(&mut self, acc_g: Vec3, gyr_dps: Vec3) -> TrunkBin {
        if !self.settled {
            self.grav = acc_g;
            self.grav_slow = acc_g;
            self.hp_prev_in = gyr_dps;
            self.hp_prev_out = [0.0; 3];
            self.energy = 0.0;
            self.yaw_lp.settle(0.0);
            self.settled = true;
        }
        let (a, b) = (self.grav_alpha, self.slow_alpha);
        for k in 0..3 {
            self.grav[k] += a * (acc_g[k] - self.grav[k]);
            self.grav_slow[k] += b * (acc_g[k] - self.grav_slow[k]);
        }
        // The rate about the gravity vector, not normalised: the low-passed specific force is
        // 1 g within a few per cent whenever the trunk is upright enough to count a turn, and a
        // square root per bin is a sizeable share of the detector's cost at 50 Hz.
        let yaw_raw = gyr_dps[0] * self.grav[0] + gyr_dps[1] * self.grav[1] + gyr_dps[2] * self.grav[2];
        let mut e = 0.0;
        for k in 0..3 {
            let y = self.hp_a * (self.hp_prev_out[k] + gyr_dps[k] - self.hp_prev_in[k]);
            self.hp_prev_in[k] = gyr_dps[k];
            self.hp_prev_out[k] = y;
            e += y * y;
        }
        self.energy += self.energy_alpha * (e - self.energy);
        TrunkBin {
            yaw_dps: self.yaw_lp.step(yaw_raw),
            grav: self.grav,
            grav_slow: self.grav_slow,
            energy: self.energy,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(f: impl Fn(f64) -> (Vec3, Vec3), secs: f64) -> Vec<TrunkBin> {
        let mut t = Trunk::new(0.05, 1.0, 4.0, 1.0, 0.25, 0.4);
        (0..(secs / 0.05) as usize)
            .map(|k| {
                let (a, g) = f(k as f64 * 0.05);
                t.step(a, g)
            })
            .collect()
    }

    #[test]
    fn stride_sway_is_rotation_but_not_turning_and_a_turn_is_turning() {
        // ±5° pelvic yaw at a 0.9 Hz stride: 28 °/s peak rate, RMS 20 °/s.
        let w = 2.0 * PI * 0.9;
        let sway = run(|t| ([0.0, 0.0, 1.0], [0.0, 0.0, 5.0 * w * (w * t).cos()]), 20.0);
        let last = sway.last().unwrap();
        assert!(last.rotation_rms_dps() > 12.0, "{last:?}");
        assert!(sway[100..].iter().all(|b| b.yaw_dps.abs() < 12.0), "sway is not a turn");
        // A 90° right turn in 3 s while leaning 20° forward: vertical rate −30 °/s on the
        // gravity axis, seen as such.
        let (s, c) = (20f64.to_radians().sin(), 20f64.to_radians().cos());
        let turn = run(|_| ([s, 0.0, c], [-30.0 * s, 0.0, -30.0 * c]), 3.0);
        let end = turn.last().unwrap();
        assert!((end.yaw_dps + 30.0).abs() < 1.5, "{end:?}");
        assert!((end.up_cos() - c).abs() < 1e-9);
        assert!(end.rotation_rms_dps() < 1.0, "a steady rate is not gait-band rotation");
    }
}
