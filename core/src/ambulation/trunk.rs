//! What the gyroscope says about the trunk, per 50 ms bin: how much it rotates in the gait band
//! (the evidence that weak acceleration peaks are steps) and how fast it turns about the
//! vertical (the evidence that a pause in the steps is a turn).
//!
//! Walking rotates the pelvis and lower trunk at stride and step frequency in all three axes
//! (transverse rotation, obliquity, tilt: ±4–10° at 0.5–1 Hz, i.e. 10–40 °/s at the lower
//! back); a seated passenger, a sensor on a table or a person standing still show a few °/s
//! at most in that band. A walking turn is a sustained rotation about the earth vertical of
//! 20–120 °/s for 1–5 s, slower than the stride sway, which a low-pass removes.

use super::filter::{BandPass, Biquad};
use crate::sample::Vec3;
use std::f64::consts::{PI, SQRT_2};

/// One bin's trunk figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrunkBin {
    /// RMS of the gait-band (step band) angular rate over the last ~`rotation_tau_s`, °/s.
    pub rotation_rms_dps: f64,
    /// Low-passed angular rate about the measured vertical, °/s, positive = left.
    pub yaw_dps: f64,
    /// Cosine between body z and the low-passed gravity direction.
    pub up_cos: f64,
    /// Cosine of the angle between the gravity direction now (`upright_tau_s`) and over the
    /// last several seconds (`posture_tau_s`): well below 1 while the posture changes (sitting
    /// down, standing up, bending).
    pub posture_cos: f64,
}

#[derive(Debug, Clone)]
pub(crate) struct Trunk {
    /// Low-passed mean acceleration (the gravity direction, not normalised).
    grav: Vec3,
    grav_alpha: f64,
    /// Slower low-pass of the same (the posture before the last seconds).
    grav_slow: Vec3,
    slow_alpha: f64,
    band: [BandPass; 3],
    energy: f64,
    energy_alpha: f64,
    yaw_lp: Biquad,
    settled: bool,
}

impl Trunk {
    /// `bin_s`: bin width; `upright_tau_s`, `posture_tau_s`: gravity low-passes;
    /// `rotation_tau_s`: averaging of the gait-band rotation, whose band corners follow;
    /// `turn_lp_hz`: low-pass of the vertical rate.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        bin_s: f64,
        upright_tau_s: f64,
        posture_tau_s: f64,
        rotation_tau_s: f64,
        band_low_hz: f64,
        band_high_hz: f64,
        turn_lp_hz: f64,
    ) -> Self {
        let fs = 1.0 / bin_s;
        Self {
            grav: [0.0, 0.0, 1.0],
            grav_alpha: 1.0 - (-bin_s / upright_tau_s).exp(),
            grav_slow: [0.0, 0.0, 1.0],
            slow_alpha: 1.0 - (-bin_s / posture_tau_s).exp(),
            band: [BandPass::new(band_low_hz, band_high_hz, fs); 3],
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
            for (b, &g) in self.band.iter_mut().zip(&gyr_dps) {
                b.settle(g);
            }
            self.energy = 0.0;
            self.yaw_lp.settle(0.0);
            self.settled = true;
        }
        let (a, b) = (self.grav_alpha, self.slow_alpha);
        for k in 0..3 {
            self.grav[k] += a * (acc_g[k] - self.grav[k]);
            self.grav_slow[k] += b * (acc_g[k] - self.grav_slow[k]);
        }
        let n = crate::sample::norm(self.grav);
        let ns = crate::sample::norm(self.grav_slow);
        let posture_cos = if n > 0.0 && ns > 0.0 {
            (self.grav[0] * self.grav_slow[0] + self.grav[1] * self.grav_slow[1] + self.grav[2] * self.grav_slow[2])
                / (n * ns)
        } else {
            1.0
        };
        let (up_cos, yaw_raw) = if n > 0.0 {
            let g = [self.grav[0] / n, self.grav[1] / n, self.grav[2] / n];
            (g[2], gyr_dps[0] * g[0] + gyr_dps[1] * g[1] + gyr_dps[2] * g[2])
        } else {
            (0.0, 0.0)
        };
        let mut e = 0.0;
        for (b, &g) in self.band.iter_mut().zip(&gyr_dps) {
            let y = b.step(g);
            e += y * y;
        }
        self.energy += self.energy_alpha * (e - self.energy);
        TrunkBin {
            rotation_rms_dps: self.energy.max(0.0).sqrt(),
            yaw_dps: self.yaw_lp.step(yaw_raw),
            up_cos,
            posture_cos,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(f: impl Fn(f64) -> (Vec3, Vec3), secs: f64) -> Vec<TrunkBin> {
        let mut t = Trunk::new(0.05, 1.0, 4.0, 1.0, 0.5, 3.0, 0.4);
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
        assert!(last.rotation_rms_dps > 12.0, "{last:?}");
        assert!(sway[100..].iter().all(|b| b.yaw_dps.abs() < 12.0), "sway is not a turn");
        // A 90° right turn in 3 s while leaning 20° forward: vertical rate −30 °/s on the
        // gravity axis, seen as such.
        let (s, c) = (20f64.to_radians().sin(), 20f64.to_radians().cos());
        let turn = run(|_| ([s, 0.0, c], [-30.0 * s, 0.0, -30.0 * c]), 3.0);
        let end = turn.last().unwrap();
        assert!((end.yaw_dps + 30.0).abs() < 1.5, "{end:?}");
        assert!((end.up_cos - c).abs() < 1e-9);
        assert!(end.rotation_rms_dps < 1.0, "a steady rate is not gait-band rotation");
    }
}
