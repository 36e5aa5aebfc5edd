//! Non-wear: long stretches in which the sensor does not move at all.
//!
//! After van Hees et al. (2011, PLoS ONE 6(7): e22922): a window is motionless when the
//! standard deviation of at least two accelerometer axes stays below ~13 mg (a worn sensor
//! always picks up breathing and postural sway above that); a long enough run of motionless
//! windows is non-wear. Runs end at a moving window or a gap. The sensor may lie in any
//! orientation, so no posture is assumed.

use super::params::AmbulationParams;
use crate::sample::Vec3;
use serde::{Deserialize, Serialize};

/// A stretch judged non-wear.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NonWear {
    pub start_s: f64,
    pub end_s: f64,
}

/// Streaming non-wear detector. Per sample: a few additions.
#[derive(Debug, Clone)]
pub struct WearTracker {
    window_s: f64,
    max_sd_g: f64,
    min_run_s: f64,
    /// Start of the current window.
    win_start_s: Option<f64>,
    win_last_s: f64,
    /// First sample of the window: sums are taken relative to it (no cancellation).
    origin: Vec3,
    sum: Vec3,
    sum2: Vec3,
    n: u64,
    /// Current run of motionless windows.
    run_start_s: Option<f64>,
    run_end_s: f64,
    /// Time covered by data (gaps excluded), s.
    covered_s: f64,
    nonwear_s: f64,
    periods: Vec<NonWear>,
}

impl WearTracker {
    pub fn new(p: &AmbulationParams) -> Self {
        Self {
            window_s: p.nonwear_window_s,
            max_sd_g: p.nonwear_max_sd_g,
            min_run_s: p.nonwear_min_s,
            win_start_s: None,
            win_last_s: 0.0,
            origin: [0.0; 3],
            sum: [0.0; 3],
            sum2: [0.0; 3],
            n: 0,
            run_start_s: None,
            run_end_s: 0.0,
            covered_s: 0.0,
            nonwear_s: 0.0,
            periods: Vec::new(),
        }
    }

    #[inline]
    pub fn push(&mut self, t_s: f64, acc_g: Vec3) {
        match self.win_start_s {
            None => self.open_window(t_s, acc_g),
            Some(ws) if t_s - ws >= self.window_s => {
                self.close_window(t_s);
                self.open_window(t_s, acc_g);
            }
            Some(_) => {}
        }
        let d = [
            acc_g[0] - self.origin[0],
            acc_g[1] - self.origin[1],
            acc_g[2] - self.origin[2],
        ];
        self.sum = [self.sum[0] + d[0], self.sum[1] + d[1], self.sum[2] + d[2]];
        self.sum2 = [
            self.sum2[0] + d[0] * d[0],
            self.sum2[1] + d[1] * d[1],
            self.sum2[2] + d[2] * d[2],
        ];
        self.n += 1;
        self.win_last_s = t_s;
    }

    fn open_window(&mut self, t_s: f64, acc_g: Vec3) {
        self.win_start_s = Some(t_s);
        self.origin = acc_g;
        self.sum = [0.0; 3];
        self.sum2 = [0.0; 3];
        self.n = 0;
    }

    /// Ends the current window at `end_s` (the next window's start, or the last sample).
    fn close_window(&mut self, end_s: f64) {
        let Some(ws) = self.win_start_s.take() else {
            return;
        };
        let dur = (end_s - ws).max(0.0);
        self.covered_s += dur;
        let still = self.n >= 2 && {
            let n = self.n as f64;
            let quiet = (0..3)
                .filter(|&i| {
                    let m = self.sum[i] / n;
                    let var = (self.sum2[i] / n - m * m).max(0.0);
                    var.sqrt() < self.max_sd_g
                })
                .count();
            quiet >= 2
        };
        if still {
            if self.run_start_s.is_none() {
                self.run_start_s = Some(ws);
            }
            self.run_end_s = ws + dur;
        } else {
            self.end_run();
        }
    }

    fn end_run(&mut self) {
        if let Some(rs) = self.run_start_s.take() {
            let len = self.run_end_s - rs;
            if len >= self.min_run_s {
                self.nonwear_s += len;
                self.periods.push(NonWear {
                    start_s: rs,
                    end_s: self.run_end_s,
                });
            }
        }
    }

    /// A gap (or the end of data) follows the last sample: close the window and the run.
    pub fn break_continuity(&mut self) {
        let last = self.win_last_s;
        self.close_window(last);
        self.end_run();
    }

    /// Time covered by data so far (closed windows), s.
    pub fn covered_s(&self) -> f64 {
        self.covered_s
    }

    /// Non-wear time found so far, s.
    pub fn nonwear_s(&self) -> f64 {
        self.nonwear_s
    }

    pub fn periods(&self) -> &[NonWear] {
        &self.periods
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(tr: &mut WearTracker, t0: f64, secs: f64, rate: f64, f: impl Fn(f64) -> Vec3) -> f64 {
        let n = (secs * rate) as usize;
        for k in 0..n {
            let t = t0 + k as f64 / rate;
            tr.push(t, f(t));
        }
        t0 + n as f64 / rate
    }

    #[test]
    fn a_long_motionless_stretch_is_non_wear_in_any_orientation_and_movement_is_wear() {
        let p = AmbulationParams::default();
        let mut tr = WearTracker::new(&p);
        // 10 min worn (breathing sway 0.03 g), 40 min lying on its side, 10 min worn.
        let worn = |t: f64| [0.05 * (t * 1.3).sin(), 0.0, 1.0 + 0.03 * (t * 1.7).sin()];
        let t = feed(&mut tr, 0.0, 600.0, 25.0, worn);
        let t = feed(&mut tr, t, 2400.0, 25.0, |_| [0.98, 0.0, 0.1]);
        let t = feed(&mut tr, t, 600.0, 25.0, worn);
        tr.break_continuity();
        assert!((tr.covered_s() - t).abs() < 0.1);
        assert_eq!(tr.periods().len(), 1);
        let nw = tr.periods()[0];
        assert!(
            (nw.start_s - 600.0).abs() <= 60.0 && (nw.end_s - 3000.0).abs() <= 60.0,
            "{nw:?}"
        );
        assert!(tr.nonwear_s() > 2300.0 && tr.nonwear_s() <= 2400.0);
    }

    #[test]
    fn a_short_rest_is_wear() {
        let p = AmbulationParams::default();
        let mut tr = WearTracker::new(&p);
        feed(&mut tr, 0.0, 1200.0, 25.0, |_| [0.0, 0.0, 1.0]);
        tr.break_continuity();
        assert_eq!(tr.nonwear_s(), 0.0, "20 min of stillness is below the 30 min minimum");
    }
}
