//! From a full-rate measured heading to a time mapping onto the reference path.
//!
//! 1. [`HeadingDecimator`] (a pipeline [`Observer`]) averages the full-rate heading in bins of
//!    `1/rate_hz` s — a box filter before down-sampling, so the output is not aliased gait sway.
//! 2. [`align`] removes the heading offset (a measured heading starts wherever the sensor
//!    pointed; the reference at its `start_heading_deg`), runs banded DTW onto the reference
//!    profile, then refines the offset once by the median residual along the warping path and
//!    aligns again (so an odd first seconds do not bias the whole alignment).
//! 3. [`Alignment::to_reference_s`] maps any recording time to reference time by linear
//!    interpolation between decimated samples.

use super::dtw::{DEFAULT_ALIGN_RATE_HZ, DEFAULT_BAND_FRACTION, DtwError, band_radius, dtw};
use super::path::ReferenceProfile;
use crate::pipeline::Observer;
use serde::{Deserialize, Serialize};

/// Length of the start of the recording whose mean heading is matched to the reference's start
/// heading before the first alignment, s.
pub const DEFAULT_OFFSET_WINDOW_S: f64 = 2.0;

/// How the alignment is computed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlignParams {
    /// Rate both headings are decimated to, Hz (default [`DEFAULT_ALIGN_RATE_HZ`]).
    pub rate_hz: f64,
    /// Sakoe–Chiba band half-width, fraction of the longer series (default
    /// [`DEFAULT_BAND_FRACTION`]).
    pub band_fraction: f64,
    /// See [`DEFAULT_OFFSET_WINDOW_S`].
    pub offset_window_s: f64,
}

impl Default for AlignParams {
    fn default() -> Self {
        Self {
            rate_hz: DEFAULT_ALIGN_RATE_HZ,
            band_fraction: DEFAULT_BAND_FRACTION,
            offset_window_s: DEFAULT_OFFSET_WINDOW_S,
        }
    }
}

/// A heading series at a fixed rate: sample k is the mean over `[t0 + k/rate, t0 + (k+1)/rate)`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DecimatedHeading {
    pub t0_s: f64,
    pub rate_hz: f64,
    pub deg: Vec<f64>,
}

/// Bin-averages the full-rate heading the pipeline reports. Empty bins (a gap in the
/// recording) repeat the previous value, so the series stays on its time grid.
#[derive(Debug, Clone)]
pub struct HeadingDecimator {
    out: DecimatedHeading,
    started: bool,
    bin: usize,
    sum: f64,
    count: u32,
}

impl HeadingDecimator {
    pub fn new(rate_hz: f64) -> Self {
        let rate_hz = if rate_hz.is_finite() && rate_hz > 0.0 {
            rate_hz
        } else {
            DEFAULT_ALIGN_RATE_HZ
        };
        Self {
            out: DecimatedHeading {
                t0_s: 0.0,
                rate_hz,
                deg: Vec::new(),
            },
            started: false,
            bin: 0,
            sum: 0.0,
            count: 0,
        }
    }

    /// Adds one sample (times increasing).
    pub fn push(&mut self, t_s: f64, heading_deg: f64) {
        if !self.started {
            self.out.t0_s = t_s;
            self.started = true;
        }
        let bin = ((t_s - self.out.t0_s) * self.out.rate_hz).floor().max(0.0) as usize;
        while bin > self.bin {
            self.close_bin();
        }
        self.sum += heading_deg;
        self.count += 1;
    }

    fn close_bin(&mut self) {
        let v = if self.count > 0 {
            self.sum / self.count as f64
        } else {
            self.out.deg.last().copied().unwrap_or(0.0)
        };
        self.out.deg.push(v);
        self.bin += 1;
        self.sum = 0.0;
        self.count = 0;
    }

    /// The series, with the last (possibly partial) bin closed.
    pub fn finish(mut self) -> DecimatedHeading {
        if self.count > 0 {
            self.close_bin();
        }
        self.out
    }
}

impl Observer for HeadingDecimator {
    fn heading(&mut self, t_s: f64, heading_deg: f64) {
        self.push(t_s, heading_deg);
    }
}

/// The measured recording's time mapped onto the reference path's time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Alignment {
    /// Start and rate of the measured decimated series.
    pub measured_t0_s: f64,
    pub measured_rate_hz: f64,
    /// Rate of the reference profile.
    pub reference_rate_hz: f64,
    /// Offset subtracted from the measured heading before the final alignment, degrees.
    pub offset_deg: f64,
    /// Band radius used, reference samples.
    pub band_radius: usize,
    /// Mean |measured − reference| heading along the warping path, degrees: how well the walk
    /// matches the path (large values mean the wrong path or a broken heading).
    pub mean_abs_diff_deg: f64,
    /// For each measured decimated sample, the (fractional) reference sample it aligns to.
    #[serde(skip)]
    pub reference_index: Vec<f64>,
}

impl Alignment {
    /// Reference time (s) of recording time `t_s`.
    pub fn to_reference_s(&self, t_s: f64) -> f64 {
        let r = &self.reference_index;
        if r.is_empty() {
            return f64::NAN;
        }
        let x = ((t_s - self.measured_t0_s) * self.measured_rate_hz).clamp(0.0, (r.len() - 1) as f64);
        let k = x.floor() as usize;
        let idx = if k + 1 < r.len() {
            r[k] + (r[k + 1] - r[k]) * (x - k as f64)
        } else {
            r[k]
        };
        idx / self.reference_rate_hz
    }
}

/// Aligns a measured heading onto the reference profile (both at `params.rate_hz`; a measured
/// series at another rate is aligned as it is, its own rate is used for time conversion).
pub fn align(
    measured: &DecimatedHeading,
    reference: &ReferenceProfile,
    params: &AlignParams,
) -> Result<Alignment, DtwError> {
    let x = &measured.deg;
    let y = &reference.heading_deg;
    if x.is_empty() || y.is_empty() {
        return Err(DtwError::Empty { n: x.len(), m: y.len() });
    }
    let start_n = ((params.offset_window_s * measured.rate_hz).round() as usize).clamp(1, x.len());
    let start_mean = x[..start_n].iter().sum::<f64>() / start_n as f64;
    let mut offset = start_mean - y[0];
    let radius = band_radius(x.len(), y.len(), params.band_fraction);
    let shifted = |off: f64| -> Vec<f64> { x.iter().map(|v| v - off).collect() };
    let first = dtw(&shifted(offset), y, radius)?;
    let mut residuals: Vec<f64> = first
        .path
        .iter()
        .map(|&(i, j)| x[i as usize] - offset - y[j as usize])
        .collect();
    residuals.sort_by(f64::total_cmp);
    offset += residuals[residuals.len() / 2];
    let warp = dtw(&shifted(offset), y, radius)?;
    Ok(Alignment {
        measured_t0_s: measured.t0_s,
        measured_rate_hz: measured.rate_hz,
        reference_rate_hz: reference.rate_hz,
        offset_deg: offset,
        band_radius: warp.radius,
        mean_abs_diff_deg: warp.cost / warp.path.len() as f64,
        reference_index: warp.reference_index_per_row(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counter::CounterParams;
    use crate::validation::path::{PathElement, ReferencePath};

    #[test]
    fn decimator_averages_bins_and_holds_over_gaps() {
        let mut d = HeadingDecimator::new(2.0);
        // 10 Hz for 1 s: bins [0, 0.5) and [0.5, 1.0).
        for k in 0..10 {
            d.push(10.0 + k as f64 * 0.1, k as f64);
        }
        // Gap, then one sample at t = 11.6 (bin 3): bin 2 is empty and holds bin 1's value.
        d.push(11.6, 50.0);
        let out = d.finish();
        assert_eq!(out.t0_s, 10.0);
        assert_eq!(out.deg.len(), 4);
        assert!((out.deg[0] - 2.0).abs() < 1e-12);
        assert!((out.deg[1] - 7.0).abs() < 1e-12);
        assert!((out.deg[2] - 7.0).abs() < 1e-12);
        assert_eq!(out.deg[3], 50.0);
    }

    /// A walk of the reference path at another pace, with an offset: the alignment recovers the
    /// time mapping.
    #[test]
    fn alignment_recovers_a_slower_walk() {
        let el = |d: f64, a: Option<f64>| match a {
            None => PathElement::Leg {
                duration_s: Some(d),
                distance_m: None,
                label: None,
            },
            Some(a) => PathElement::Turn {
                angle_deg: a,
                duration_s: Some(d),
                label: None,
            },
        };
        let reference = ReferencePath {
            schema_version: 1,
            name: "r".into(),
            description: String::new(),
            walking_speed_m_s: 1.2,
            turn_rate_dps: 60.0,
            start_heading_deg: 0.0,
            elements: vec![
                el(10.0, None),
                el(2.0, Some(90.0)),
                el(20.0, None),
                el(2.0, Some(-90.0)),
                el(15.0, None),
                el(3.0, Some(180.0)),
                el(10.0, None),
            ],
        };
        // The subject: legs take 1.5× as long (turns as long as the map says), heading offset 37°.
        let mut walked = reference.clone();
        for e in &mut walked.elements {
            if let PathElement::Leg {
                duration_s: Some(d), ..
            } = e
            {
                *d *= 1.5;
            }
        }
        walked.start_heading_deg = 37.0;
        let params = AlignParams::default();
        let rp = reference.profile(params.rate_hz, &CounterParams::default());
        let wp = walked.profile(50.0, &CounterParams::default());
        let mut dec = HeadingDecimator::new(params.rate_hz);
        for (k, h) in wp.heading_deg.iter().enumerate() {
            dec.push(k as f64 / 50.0, *h);
        }
        let a = align(&dec.finish(), &rp, &params).unwrap();
        assert!((a.offset_deg - 37.0).abs() < 2.0, "offset {}", a.offset_deg);
        // Middle of the 180° turn: walked at 15 + 2 + 30 + 2 + 22.5 + 1.5 = 73 s, reference at
        // 10 + 2 + 20 + 2 + 15 + 1.5 = 50.5 s.
        let r = a.to_reference_s(73.0);
        assert!((r - 50.5).abs() < 0.5, "{r}");
        // Middle of the first turn: 16 s walked, 11 s reference.
        assert!((a.to_reference_s(16.0) - 11.0).abs() < 0.5);
        assert!(a.mean_abs_diff_deg < 2.0, "{}", a.mean_abs_diff_deg);
    }
}
