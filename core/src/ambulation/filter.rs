//! The step band-pass: a second-order Butterworth high-pass followed by a second-order
//! Butterworth low-pass, each one biquad (bilinear transform with pre-warping, Bristow-Johnson's
//! "Audio EQ Cookbook" formulas with Q = 1/√2).
//!
//! Written here rather than taken from a crate: two biquads are a dozen lines, run once per
//! 50 ms bin, and must be causal and streaming with state we can reset at a gap; the DSP crates
//! (e.g. `biquad`) add nothing but a dependency for this.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// One direct-form-II-transposed biquad section.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Biquad {
    fn from_cookbook(b: [f64; 3], a0: f64, a: [f64; 2]) -> Self {
        Self {
            b: [b[0] / a0, b[1] / a0, b[2] / a0],
            a: [a[0] / a0, a[1] / a0],
            z: [0.0; 2],
        }
    }

    /// Butterworth low-pass at `f_hz` for sampling rate `fs_hz`.
    pub(crate) fn lowpass(f_hz: f64, fs_hz: f64) -> Self {
        let w = 2.0 * PI * f_hz / fs_hz;
        let (s, c) = w.sin_cos();
        let alpha = s / (2.0 * FRAC_1_SQRT_2);
        Self::from_cookbook(
            [(1.0 - c) / 2.0, 1.0 - c, (1.0 - c) / 2.0],
            1.0 + alpha,
            [-2.0 * c, 1.0 - alpha],
        )
    }

    /// Butterworth high-pass at `f_hz` for sampling rate `fs_hz`.
    pub(crate) fn highpass(f_hz: f64, fs_hz: f64) -> Self {
        let w = 2.0 * PI * f_hz / fs_hz;
        let (s, c) = w.sin_cos();
        let alpha = s / (2.0 * FRAC_1_SQRT_2);
        Self::from_cookbook(
            [(1.0 + c) / 2.0, -(1.0 + c), (1.0 + c) / 2.0],
            1.0 + alpha,
            [-2.0 * c, 1.0 - alpha],
        )
    }

    #[inline]
    pub(crate) fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Sets the state as if `x` had been the input forever (no start-up transient for a
    /// constant input).
    pub(crate) fn settle(&mut self, x: f64) {
        let dc_gain = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]);
        let y = dc_gain * x;
        self.z[1] = self.b[2] * x - self.a[1] * y;
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
    }

    /// Gain |H(e^{jω})| at `f_hz` (tests and documentation).
    #[cfg(test)]
    pub(crate) fn gain(&self, f_hz: f64, fs_hz: f64) -> f64 {
        let w = 2.0 * PI * f_hz / fs_hz;
        let z1 = (w.cos(), -w.sin());
        let z2 = ((2.0 * w).cos(), -(2.0 * w).sin());
        let num = (
            self.b[0] + self.b[1] * z1.0 + self.b[2] * z2.0,
            self.b[1] * z1.1 + self.b[2] * z2.1,
        );
        let den = (
            1.0 + self.a[0] * z1.0 + self.a[1] * z2.0,
            self.a[0] * z1.1 + self.a[1] * z2.1,
        );
        (num.0.hypot(num.1)) / (den.0.hypot(den.1))
    }
}

/// High-pass then low-pass: the step band.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BandPass {
    hp: Biquad,
    lp: Biquad,
}

impl BandPass {
    pub(crate) fn new(low_hz: f64, high_hz: f64, fs_hz: f64) -> Self {
        Self {
            hp: Biquad::highpass(low_hz, fs_hz),
            lp: Biquad::lowpass(high_hz, fs_hz),
        }
    }

    #[inline]
    pub(crate) fn step(&mut self, x: f64) -> f64 {
        self.lp.step(self.hp.step(x))
    }

    /// Starts the filter in the steady state of a constant input `x` (the first bin after the
    /// start or a gap), so the first seconds do not ring.
    pub(crate) fn settle(&mut self, x: f64) {
        self.hp.settle(x);
        self.lp.settle(0.0);
    }

    #[cfg(test)]
    pub(crate) fn gain(&self, f_hz: f64, fs_hz: f64) -> f64 {
        self.hp.gain(f_hz, fs_hz) * self.lp.gain(f_hz, fs_hz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_are_at_minus_3_db_and_the_band_passes() {
        let fs = 20.0;
        let hp = Biquad::highpass(0.5, fs);
        let lp = Biquad::lowpass(3.0, fs);
        assert!((hp.gain(0.5, fs) - FRAC_1_SQRT_2).abs() < 1e-9);
        assert!((lp.gain(3.0, fs) - FRAC_1_SQRT_2).abs() < 1e-9);
        let bp = BandPass::new(0.5, 3.0, fs);
        assert!(bp.gain(1.5, fs) > 0.85, "step fundamental must pass");
        assert!(bp.gain(0.05, fs) < 0.02, "posture changes must be removed");
        assert!(bp.gain(8.0, fs) < 0.1, "vibration must be attenuated");
    }

    #[test]
    fn settled_filter_outputs_zero_for_a_constant_and_tracks_a_sine() {
        let fs = 20.0;
        let mut bp = BandPass::new(0.5, 3.0, fs);
        bp.settle(1.0);
        for _ in 0..50 {
            assert!(bp.step(1.0).abs() < 1e-12);
        }
        let mut peak: f64 = 0.0;
        for k in 0..400 {
            let y = bp.step(1.0 + 0.2 * (2.0 * PI * 1.5 * k as f64 / fs).sin());
            if k > 200 {
                peak = peak.max(y);
            }
        }
        assert!((peak - 0.2 * bp.gain(1.5, fs)).abs() < 0.01, "peak {peak}");
    }
}
