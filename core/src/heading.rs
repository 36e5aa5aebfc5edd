//! Tilt-robust heading from the paper's twelve heading vectors (ALGORITHM.md §4).

use crate::orientation::Quaternion;

/// Spacing of the twelve body-frame heading vectors, 30°.
const PHI_RAD: f64 = std::f64::consts::PI / 6.0;

/// `(cos nφ, sin nφ)` for n = 0..11.
fn vector_table() -> [(f64, f64); 12] {
    let mut t = [(0.0, 0.0); 12];
    for (n, e) in t.iter_mut().enumerate() {
        let a = n as f64 * PHI_RAD;
        *e = (a.cos(), a.sin());
    }
    t
}

/// Accumulates a continuous (unwrapped) heading in degrees, positive = left (counter-clockwise
/// seen from above).
///
/// Each body-frame vector `h_n = [cos nφ, sin nφ, 0]` is rotated into the earth frame; the one
/// closest to horizontal (smallest |z|) is the most trustworthy. The heading *increment* from
/// t−1 to t is the change of that one vector's earth-frame azimuth, so switching to another
/// vector never injects the `nφ` offset as a jump.
///
/// Sign when upside down: because the increment is measured on earth-frame vectors, a
/// counter-clockwise rotation about earth z is positive however the body is tilted — even with
/// the body's vertical axis pointing down. (A yaw read off body axes would reverse there, which
/// is why ALGORITHM.md asks for the body-z sign correction; measuring in the earth frame
/// satisfies that requirement by construction, and the tests check it at tilts beyond ±90°.)
#[derive(Debug, Clone)]
pub struct HeadingTracker {
    table: [(f64, f64); 12],
    /// Earth-frame x, y, z of the body x and y axes at the previous sample (R columns 0 and 1).
    prev: Option<[[f64; 3]; 2]>,
    /// Index of the heading vector chosen at the previous sample.
    chosen: usize,
    heading_deg: f64,
}

impl Default for HeadingTracker {
    fn default() -> Self {
        Self::new()
    }
}

impl HeadingTracker {
    pub fn new() -> Self {
        Self {
            table: vector_table(),
            prev: None,
            chosen: 0,
            heading_deg: 0.0,
        }
    }

    /// Current unwrapped heading, degrees.
    pub fn heading_deg(&self) -> f64 {
        self.heading_deg
    }

    /// Forget the previous orientation (after a gap) but keep the accumulated heading, so the
    /// next sample adds no increment.
    pub fn break_continuity(&mut self) {
        self.prev = None;
    }

    /// Index 0..11 of the vector whose earth-frame z is smallest in magnitude.
    #[inline]
    fn most_horizontal(&self, cols: &[[f64; 3]; 2]) -> usize {
        let mut best = 0;
        let mut best_z = f64::INFINITY;
        for (n, &(c, s)) in self.table.iter().enumerate() {
            let z = (c * cols[0][2] + s * cols[1][2]).abs();
            if z < best_z {
                best_z = z;
                best = n;
            }
        }
        best
    }

    /// Advances to orientation `q` and returns the unwrapped heading in degrees.
    #[inline]
    pub fn update(&mut self, q: &Quaternion) -> f64 {
        let Quaternion { w, x, y, z } = *q;
        // Columns 0 and 1 of the rotation matrix: body x and body y in earth coordinates.
        let cols = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y + w * z),
                2.0 * (x * z - w * y),
            ],
            [
                2.0 * (x * y - w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z + w * x),
            ],
        ];
        if let Some(prev) = self.prev {
            let (c, s) = self.table[self.chosen];
            let a = [c * prev[0][0] + s * prev[1][0], c * prev[0][1] + s * prev[1][1]];
            let b = [c * cols[0][0] + s * cols[1][0], c * cols[0][1] + s * cols[1][1]];
            // Signed angle from a to b in the earth horizontal plane: positive counter-clockwise.
            let cross = a[0] * b[1] - a[1] * b[0];
            let dot = a[0] * b[0] + a[1] * b[1];
            if cross.is_finite() && dot.is_finite() && (cross != 0.0 || dot != 0.0) {
                self.heading_deg += cross.atan2(dot).to_degrees();
            }
        } else {
            // First sample: absolute heading of the chosen vector, so MARG output is anchored
            // to magnetic north (IMU output is relative anyway).
            let n = self.most_horizontal(&cols);
            let (c, s) = self.table[n];
            let hx = c * cols[0][0] + s * cols[1][0];
            let hy = c * cols[0][1] + s * cols[1][1];
            if self.heading_deg == 0.0 && (hx != 0.0 || hy != 0.0) {
                let mut h = hy.atan2(hx) - n as f64 * PHI_RAD;
                h = (h + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
                self.heading_deg = h.to_degrees();
            }
        }
        self.chosen = self.most_horizontal(&cols);
        self.prev = Some(cols);
        self.heading_deg
    }
}

/// Heading of every orientation in `qs`, degrees, unwrapped.
pub fn heading_series(qs: &[Quaternion]) -> Vec<f64> {
    let mut t = HeadingTracker::new();
    qs.iter().map(|q| t.update(q)).collect()
}
