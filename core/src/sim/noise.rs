//! Random streams and slowly varying random processes.
//!
//! Every random choice comes from a ChaCha8 generator seeded from the scenario seed, with one
//! *stream* per purpose. Streams are independent, so e.g. switching sensor noise off does not
//! change the walked path: the same seed gives the same motion whatever the device.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The purposes that get their own random stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stream {
    /// Compiling the path: corner cutting, door angles.
    Path = 1,
    /// Gait variability and heading wander.
    Gait = 2,
    /// Sensor white noise and bias drift.
    SensorNoise = 3,
    /// Sample-instant jitter.
    Jitter = 4,
    /// Placement and strength of magnetic anomalies.
    Magnetic = 5,
    /// The deviations of an estimated calibration profile from the truth.
    Calibration = 6,
    /// Building a preset's path (e.g. the day's activities).
    Preset = 7,
    /// Drawing a subject from a population.
    Subject = 8,
}

/// A deterministic generator for one purpose.
pub(crate) fn rng(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream as u64);
    r
}

/// One standard normal draw.
#[inline]
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// An Ornstein–Uhlenbeck (first-order Gauss–Markov) process: zero mean, stationary standard
/// deviation `sd`, correlation time `tau_s`. Updated with the exact discretisation
/// `x ← a·x + sd·√(1−a²)·N(0,1)`, `a = exp(−dt/τ)`, so its statistics do not depend on the
/// sample rate or on jitter.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GaussMarkov {
    pub x: f64,
    sd: f64,
    tau_s: f64,
}

impl GaussMarkov {
    /// Starts in the stationary distribution (one draw), so there is no start-up transient.
    pub fn new(sd: f64, tau_s: f64, rng: &mut ChaCha8Rng) -> Self {
        let x = if sd > 0.0 { sd * normal(rng) } else { 0.0 };
        Self { x, sd, tau_s }
    }

    #[inline]
    pub fn step(&mut self, dt_s: f64, rng: &mut ChaCha8Rng) -> f64 {
        if self.sd > 0.0 && self.tau_s > 0.0 && dt_s > 0.0 {
            let a = (-dt_s / self.tau_s).exp();
            self.x = a * self.x + self.sd * (1.0 - a * a).sqrt() * normal(rng);
        }
        self.x
    }
}

/// A *smooth* Gauss–Markov process for angles: an Ornstein–Uhlenbeck process passed through a
/// first-order lag with the same time constant. A plain OU process has no derivative (its
/// increments are white), so used as a body angle it would put white noise of several °/s on
/// the gyroscope; the lagged process has a continuous rate with RMS `sd / τ`.
/// The stage-1 SD is `sd·√2`, because the lag halves the variance (∫ of the output spectrum
/// `2σ²τ / (1 + ω²τ²)²`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SmoothGaussMarkov {
    inner: GaussMarkov,
    pub x: f64,
    tau_s: f64,
}

impl SmoothGaussMarkov {
    pub fn new(sd: f64, tau_s: f64, rng: &mut ChaCha8Rng) -> Self {
        let inner = GaussMarkov::new(sd * std::f64::consts::SQRT_2, tau_s, rng);
        // Start near the stationary distribution of the output.
        Self {
            x: inner.x / std::f64::consts::SQRT_2,
            inner,
            tau_s,
        }
    }

    #[inline]
    pub fn step(&mut self, dt_s: f64, rng: &mut ChaCha8Rng) -> f64 {
        if self.tau_s > 0.0 && dt_s > 0.0 {
            let y = self.inner.x;
            let a = (-dt_s / self.tau_s).exp();
            self.x = y + (self.x - y) * a;
            self.inner.step(dt_s, rng);
        }
        self.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_markov_has_the_stated_standard_deviation() {
        let mut r = rng(7, Stream::Gait);
        let mut p = GaussMarkov::new(2.0, 0.5, &mut r);
        let n = 200_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let x = p.step(0.02, &mut r);
            s1 += x;
            s2 += x * x;
        }
        let mean = s1 / n as f64;
        let sd = (s2 / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 0.1, "mean {mean}");
        assert!((sd - 2.0).abs() < 0.1, "sd {sd}");
    }

    #[test]
    fn smooth_gauss_markov_has_the_stated_sd_and_a_bounded_rate() {
        let mut r = rng(9, Stream::Gait);
        let (sd, tau, dt) = (1.5, 4.0, 0.02);
        let mut p = SmoothGaussMarkov::new(sd, tau, &mut r);
        let n = 2_000_000;
        let (mut s2, mut r2, mut prev) = (0.0, 0.0, p.x);
        for _ in 0..n {
            let x = p.step(dt, &mut r);
            s2 += x * x;
            r2 += ((x - prev) / dt).powi(2);
            prev = x;
        }
        let got_sd = (s2 / n as f64).sqrt();
        let rate_rms = (r2 / n as f64).sqrt();
        assert!((got_sd - sd).abs() < 0.1 * sd, "sd {got_sd}");
        assert!((rate_rms - sd / tau).abs() < 0.1 * sd / tau, "rate rms {rate_rms}");
    }

    #[test]
    fn streams_are_independent_and_deterministic() {
        let a: Vec<f64> = (0..5).map(|_| normal(&mut rng(1, Stream::Gait))).collect();
        let b: Vec<f64> = (0..5).map(|_| normal(&mut rng(1, Stream::Gait))).collect();
        assert_eq!(a, b);
        let mut g = rng(1, Stream::Gait);
        let mut s = rng(1, Stream::SensorNoise);
        assert_ne!(normal(&mut g), normal(&mut s));
    }
}
