//! Dynamic Time Warping (Berndt & Clifford 1994) with a Sakoe–Chiba band (Sakoe & Chiba 1978).
//!
//! DTW finds the monotone, continuous alignment of two series that minimises the summed local
//! cost `|x_i − y_j|` (here: degrees of heading). The cumulative cost obeys
//! `γ(i, j) = |x_i − y_j| + min(γ(i−1, j−1), γ(i−1, j), γ(i, j−1))`, `γ(0, 0) = |x_0 − y_0|`,
//! and the warping path is read back from (n−1, m−1) to (0, 0). Both ends are fixed: the
//! measured recording and the reference path start and end together.
//!
//! **Band.** Only cells within `radius` of the *normalised* diagonal
//! (`j ≈ i·(m−1)/(n−1)`, so two series of different lengths still meet at both corners) are
//! evaluated. Time is O(n·radius) and memory n·(2·radius+1) bytes for the back-pointers plus two
//! rows of costs — a 15-minute walk decimated to 5 Hz (4 500 samples) with the default 10 %
//! band needs ≈ 4 MB and a few milliseconds, against 20 M cells (≥ 160 MB of f64) unbanded.
//! The radius is raised to the minimum that keeps the band connected when the lengths differ a
//! lot.
//!
//! **Ties** are broken diagonal, then vertical (i−1, j), then horizontal (i, j−1), so the
//! result is deterministic.
//!
//! Written here rather than taken from a crate: `dtw_rs` and `augurs-dtw` (crates.io) either
//! allocate the full n×m matrix even with a band or return the distance without the warping
//! path; the path in bounded memory is what validation needs, and the recurrence is 60 lines.

use serde::{Deserialize, Serialize};

/// Default half-width of the Sakoe–Chiba band, as a fraction of the longer series: Sakoe and
/// Chiba's 10 %. For a 15-min walk that allows the subject to be ±90 s ahead of or behind the
/// reference's proportional timing at any point.
pub const DEFAULT_BAND_FRACTION: f64 = 0.1;

/// Default rate the headings are decimated to before alignment, Hz. Turns last 1–4 s, so 5 Hz
/// resolves them; it makes DTW 100× cheaper than at 50 Hz (cells scale with the rate squared).
pub const DEFAULT_ALIGN_RATE_HZ: f64 = 5.0;

/// Most band cells evaluated (one byte each for the back-pointers): 256 Mi cells = 256 MB.
/// A longer alignment is refused with a clear error instead of exhausting memory.
pub const MAX_DTW_CELLS: usize = 256 << 20;

/// Why an alignment could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DtwError {
    #[error("cannot align an empty series (measured {n} samples, reference {m})")]
    Empty { n: usize, m: usize },
    #[error("series value {index} of the {which} series is not finite")]
    NotFinite { which: &'static str, index: usize },
    #[error(
        "alignment too large: {cells} band cells (measured {n} × reference {m}, radius {radius}) exceed the limit of {MAX_DTW_CELLS}; lower the alignment rate or the band"
    )]
    TooLarge {
        cells: usize,
        n: usize,
        m: usize,
        radius: usize,
    },
}

/// The result of an alignment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Warp {
    /// Length of the first (measured) series.
    pub n: usize,
    /// Length of the second (reference) series.
    pub m: usize,
    /// Band radius actually used, cells.
    pub radius: usize,
    /// Summed local cost along the path.
    pub cost: f64,
    /// The warping path, (i, j) from (0, 0) to (n−1, m−1).
    pub path: Vec<(u32, u32)>,
}

/// Aligns `x` (measured) onto `y` (reference) within a band of `radius` cells around the
/// normalised diagonal.
pub fn dtw(x: &[f64], y: &[f64], radius: usize) -> Result<Warp, DtwError> {
    let (n, m) = (x.len(), y.len());
    if n == 0 || m == 0 {
        return Err(DtwError::Empty { n, m });
    }
    for (which, s) in [("measured", x), ("reference", y)] {
        if let Some(index) = s.iter().position(|v| !v.is_finite()) {
            return Err(DtwError::NotFinite { which, index });
        }
    }
    // Centre of row i's window: round(i·(m−1)/(n−1)), in integers.
    let centre = |i: usize| -> usize {
        if n == 1 {
            0
        } else {
            ((i as u128 * (m as u128 - 1) + (n as u128 - 1) / 2) / (n as u128 - 1)) as usize
        }
    };
    // Successive centres differ by at most ceil(slope); windows of half-width r stay connected
    // (lo_i ≤ hi_{i−1} + 1) when 2r + 1 ≥ ceil(slope).
    let radius = if n == 1 {
        // One measured sample is matched to every reference sample.
        radius.max(m - 1)
    } else {
        let slope_ceil = (m - 1).div_ceil(n - 1);
        radius.max(slope_ceil.saturating_sub(1).div_ceil(2))
    };
    let window = |i: usize| -> (usize, usize) {
        let c = centre(i);
        (c.saturating_sub(radius), (c + radius).min(m - 1))
    };
    let cells: usize = (0..n)
        .map(|i| {
            let (lo, hi) = window(i);
            hi - lo + 1
        })
        .sum();
    if cells > MAX_DTW_CELLS {
        return Err(DtwError::TooLarge { cells, n, m, radius });
    }

    const DIAG: u8 = 0;
    const UP: u8 = 1;
    const LEFT: u8 = 2;
    let mut back = Vec::with_capacity(cells);
    let mut row_start = Vec::with_capacity(n + 1);
    let mut prev: Vec<f64> = Vec::new();
    let mut cur: Vec<f64> = Vec::new();
    let mut prev_lo = 0usize;
    for i in 0..n {
        let (lo, hi) = window(i);
        row_start.push(back.len());
        cur.clear();
        for j in lo..=hi {
            let d = (x[i] - y[j]).abs();
            let prev_at = |jj: usize| -> f64 {
                if i == 0 || jj < prev_lo || jj >= prev_lo + prev.len() {
                    f64::INFINITY
                } else {
                    prev[jj - prev_lo]
                }
            };
            if i == 0 && j == 0 {
                cur.push(d);
                back.push(DIAG);
                continue;
            }
            let diag = if j > 0 { prev_at(j - 1) } else { f64::INFINITY };
            let up = prev_at(j);
            let left = if j > lo { cur[j - 1 - lo] } else { f64::INFINITY };
            let (best, dir) = if diag <= up && diag <= left {
                (diag, DIAG)
            } else if up <= left {
                (up, UP)
            } else {
                (left, LEFT)
            };
            cur.push(d + best);
            back.push(dir);
        }
        std::mem::swap(&mut prev, &mut cur);
        prev_lo = lo;
    }
    row_start.push(back.len());
    let cost = prev[m - 1 - prev_lo];

    // Read the path back.
    let mut path = Vec::with_capacity(n + m);
    let (mut i, mut j) = (n - 1, m - 1);
    loop {
        path.push((i as u32, j as u32));
        if i == 0 && j == 0 {
            break;
        }
        let (lo, _) = window(i);
        match back[row_start[i] + (j - lo)] {
            DIAG => {
                i -= 1;
                j -= 1;
            }
            UP => i -= 1,
            _ => j -= 1,
        }
    }
    path.reverse();
    Ok(Warp {
        n,
        m,
        radius,
        cost,
        path,
    })
}

/// Band radius in cells for a band given as a fraction of the longer series (at least 1).
pub fn band_radius(n: usize, m: usize, fraction: f64) -> usize {
    let f = if fraction.is_finite() && fraction > 0.0 {
        fraction
    } else {
        DEFAULT_BAND_FRACTION
    };
    ((n.max(m) as f64 * f).ceil() as usize).max(1)
}

impl Warp {
    /// For every measured index, the middle of the reference indices it is matched to.
    pub fn reference_index_per_row(&self) -> Vec<f64> {
        let mut lo = vec![u32::MAX; self.n];
        let mut hi = vec![0u32; self.n];
        for &(i, j) in &self.path {
            let i = i as usize;
            lo[i] = lo[i].min(j);
            hi[i] = hi[i].max(j);
        }
        lo.iter().zip(&hi).map(|(&a, &b)| (a as f64 + b as f64) / 2.0).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unbanded DTW over the full matrix, the textbook way: the oracle for the banded one.
    fn full_dtw_cost(x: &[f64], y: &[f64]) -> f64 {
        let (n, m) = (x.len(), y.len());
        let mut g = vec![vec![f64::INFINITY; m]; n];
        for i in 0..n {
            for j in 0..m {
                let d = (x[i] - y[j]).abs();
                g[i][j] = if i == 0 && j == 0 {
                    d
                } else {
                    let a = if i > 0 && j > 0 { g[i - 1][j - 1] } else { f64::INFINITY };
                    let b = if i > 0 { g[i - 1][j] } else { f64::INFINITY };
                    let c = if j > 0 { g[i][j - 1] } else { f64::INFINITY };
                    d + a.min(b).min(c)
                };
            }
        }
        g[n - 1][m - 1]
    }

    fn check_path(w: &Warp, x: &[f64], y: &[f64]) {
        assert_eq!(w.path.first(), Some(&(0, 0)));
        assert_eq!(w.path.last(), Some(&((w.n - 1) as u32, (w.m - 1) as u32)));
        for p in w.path.windows(2) {
            let (di, dj) = (p[1].0 - p[0].0, p[1].1 - p[0].1);
            assert!(matches!((di, dj), (1, 1) | (1, 0) | (0, 1)), "step {p:?}");
        }
        let along: f64 = w.path.iter().map(|&(i, j)| (x[i as usize] - y[j as usize]).abs()).sum();
        assert!((along - w.cost).abs() < 1e-9, "path cost {along} vs {}", w.cost);
    }

    #[test]
    fn hand_computed_three_by_two() {
        // d = |x−y|:      y=0  y=2
        //        x=0       0    2
        //        x=1       1    1
        //        x=2       2    0
        // γ: row0 0, 2; row1 1, 1 (=1+min(0,2,1)); row2 3, 1 (=0+min(diag 1, up 1, left 3)).
        // The tie at (2,1) goes to the diagonal: path (0,0) (1,0) (2,1), cost 1.
        let (x, y) = ([0.0, 1.0, 2.0], [0.0, 2.0]);
        let w = dtw(&x, &y, 5).unwrap();
        assert_eq!(w.cost, 1.0);
        assert_eq!(w.path, vec![(0, 0), (1, 0), (2, 1)]);
    }

    #[test]
    fn hand_computed_repeated_end() {
        // x = 1 2 3 3, y = 1 3. γ rows: [0,2] [1,1] [3,1] [5,1]; (3,1) comes from above (γ=1)
        // rather than the diagonal (γ(2,0)=3): path (0,0) (1,0) (2,1) (3,1), cost 1.
        let (x, y) = ([1.0, 2.0, 3.0, 3.0], [1.0, 3.0]);
        let w = dtw(&x, &y, 5).unwrap();
        assert_eq!(w.cost, 1.0);
        assert_eq!(w.path, vec![(0, 0), (1, 0), (2, 1), (3, 1)]);
        assert_eq!(w.reference_index_per_row(), vec![0.0, 0.0, 1.0, 1.0]);
    }

    #[test]
    fn a_stretched_copy_aligns_at_zero_cost() {
        let x = [0.0, 10.0, 20.0, 30.0, 30.0, 5.0];
        // Every value twice: a subject walking at half speed.
        let y: Vec<f64> = x.iter().flat_map(|&v| [v, v]).collect();
        let w = dtw(&x, &y, 3).unwrap();
        assert_eq!(w.cost, 0.0);
        check_path(&w, &x, &y);
        // Measured sample k matches reference samples 2k and 2k+1.
        let mid = w.reference_index_per_row();
        for (k, &r) in mid.iter().enumerate() {
            if k != 3 && k != 4 {
                assert_eq!(r, 2.0 * k as f64 + 0.5, "row {k}");
            }
        }
    }

    #[test]
    fn zero_radius_on_equal_lengths_is_the_diagonal() {
        let x = [0.0, 5.0, 1.0, 7.0];
        let y = [1.0, 1.0, 6.0, 7.0];
        let w = dtw(&x, &y, 0).unwrap();
        assert_eq!(w.path, vec![(0, 0), (1, 1), (2, 2), (3, 3)]);
        assert_eq!(w.cost, 1.0 + 4.0 + 5.0 + 0.0);
        // Unbanded, DTW finds a cheaper path (by hand: γ(3,3) = 6).
        assert_eq!(full_dtw_cost(&x, &y), 6.0);
        assert_eq!(dtw(&x, &y, 4).unwrap().cost, 6.0);
    }

    #[test]
    fn a_narrow_band_can_only_cost_more_and_stays_in_the_band() {
        // A feature early in x and late in y: the optimum needs a long shift.
        let mut x = vec![0.0; 40];
        let mut y = vec![0.0; 40];
        for v in &mut x[5..10] {
            *v = 90.0;
        }
        for v in &mut y[28..33] {
            *v = 90.0;
        }
        let wide = dtw(&x, &y, 40).unwrap();
        let narrow = dtw(&x, &y, 3).unwrap();
        assert_eq!(wide.cost, 0.0);
        assert_eq!(wide.cost, full_dtw_cost(&x, &y));
        assert!(narrow.cost > 0.0);
        for &(i, j) in &narrow.path {
            assert!((i as i64 - j as i64).abs() <= 3);
        }
        check_path(&narrow, &x, &y);
    }

    #[test]
    fn very_different_lengths_keep_the_band_connected() {
        let x: Vec<f64> = (0..7).map(|i| i as f64).collect();
        let y: Vec<f64> = (0..70).map(|j| j as f64 / 10.0).collect();
        let w = dtw(&x, &y, 0).unwrap();
        assert!(w.cost.is_finite());
        assert!(w.radius >= 5);
        check_path(&w, &x, &y);
        let w = dtw(&y, &x, 0).unwrap();
        assert!(w.cost.is_finite());
        check_path(&w, &y, &x);
    }

    #[test]
    fn single_samples_and_bad_input() {
        let w = dtw(&[3.0], &[1.0, 2.0, 5.0], 0).unwrap();
        assert_eq!(w.cost, 2.0 + 1.0 + 2.0);
        assert_eq!(w.path, vec![(0, 0), (0, 1), (0, 2)]);
        assert!(matches!(dtw(&[], &[1.0], 1), Err(DtwError::Empty { .. })));
        assert_eq!(
            dtw(&[1.0, f64::NAN], &[1.0], 1),
            Err(DtwError::NotFinite {
                which: "measured",
                index: 1
            })
        );
    }

    #[test]
    fn band_radius_from_fraction() {
        assert_eq!(band_radius(4500, 4300, 0.1), 450);
        assert_eq!(band_radius(3, 3, 0.1), 1);
        assert_eq!(band_radius(100, 100, f64::NAN), 10);
    }

    proptest::proptest! {
        #[test]
        fn a_full_width_band_equals_unbanded_dtw(
            x in proptest::collection::vec(-200.0f64..200.0, 1..25),
            y in proptest::collection::vec(-200.0f64..200.0, 1..25),
        ) {
            let w = dtw(&x, &y, 30).unwrap();
            let full = full_dtw_cost(&x, &y);
            proptest::prop_assert!((w.cost - full).abs() < 1e-9, "{} vs {}", w.cost, full);
            check_path(&w, &x, &y);
        }

        #[test]
        fn any_band_gives_a_valid_path_no_cheaper_than_the_optimum(
            x in proptest::collection::vec(-200.0f64..200.0, 1..40),
            y in proptest::collection::vec(-200.0f64..200.0, 1..40),
            r in 0usize..6,
        ) {
            let w = dtw(&x, &y, r).unwrap();
            proptest::prop_assert!(w.cost >= full_dtw_cost(&x, &y) - 1e-9);
            check_path(&w, &x, &y);
        }
    }
}
