//! Streaming writer for the canonical CSV
//! (`t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps[,mag_x_ut,mag_y_ut,mag_z_ut]`).
//!
//! Numbers are written in fixed-point with a per-channel number of decimals chosen finer than
//! the sensors' resolution (acc 0.1 mg vs 3.9 mg LSB, gyro 0.001 °/s vs 0.061 °/s, mag 0.01 µT vs
//! 0.1 µT), so rounding adds nothing measurable. Formatting goes through an integer (`round(v ·
//! 10^d)`) and a small digit loop instead of `format!("{:.d$}")`: a 24-hour, 50 Hz recording has
//! 43 million numbers, and the fixed-point path is several times faster than float formatting.
//! (`ryu` prints the shortest round-trip form, not a fixed number of decimals; `itoa` would only
//! replace the ten-line digit loop.) Rows are assembled in a reused buffer and written in large
//! blocks, so the output needs no `BufWriter` and memory stays constant.

use crate::sample::Sample;
use std::io::{self, Write};

/// The canonical header without / with magnetometer columns.
pub const HEADER_IMU: &str = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps";
pub const HEADER_MARG: &str = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut";

/// Bytes collected before a write to the underlying output.
const BLOCK_BYTES: usize = 1 << 16;

/// Decimals per column group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CsvFormat {
    pub time_decimals: u8,
    pub acc_decimals: u8,
    pub gyr_decimals: u8,
    pub mag_decimals: u8,
}

impl Default for CsvFormat {
    fn default() -> Self {
        Self {
            time_decimals: 6,
            acc_decimals: 4,
            gyr_decimals: 3,
            mag_decimals: 2,
        }
    }
}

impl CsvFormat {
    /// Millisecond timestamps (like the paper's RTC) when the sample period is a whole number
    /// of milliseconds and there is no jitter; microseconds otherwise, so that no timestamp is
    /// moved by more than 0.5 µs.
    pub fn for_rate(rate_hz: f64, jitter_s: f64) -> Self {
        let period_ms = 1000.0 / rate_hz;
        let whole_ms = (period_ms - period_ms.round()).abs() < 1e-9;
        Self {
            time_decimals: if whole_ms && jitter_s == 0.0 { 3 } else { 6 },
            ..Self::default()
        }
    }
}

/// Writes samples as canonical CSV rows.
#[derive(Debug)]
pub struct CanonicalCsvWriter<W: Write> {
    out: W,
    format: CsvFormat,
    with_mag: bool,
    buf: Vec<u8>,
    rows: u64,
    bytes: u64,
}

impl<W: Write> CanonicalCsvWriter<W> {
    /// Starts a file: writes the header.
    pub fn new(out: W, with_mag: bool, format: CsvFormat) -> io::Result<Self> {
        let mut w = Self {
            out,
            format,
            with_mag,
            buf: Vec::with_capacity(BLOCK_BYTES + 256),
            rows: 0,
            bytes: 0,
        };
        w.buf
            .extend_from_slice(if with_mag { HEADER_MARG } else { HEADER_IMU }.as_bytes());
        w.buf.push(b'\n');
        Ok(w)
    }

    /// Appends one row. A sample without magnetometer values in a file with magnetometer
    /// columns (or a non-finite value) is refused rather than written as a broken row.
    pub fn write(&mut self, s: &Sample) -> io::Result<()> {
        let f = self.format;
        let mut vals = [0.0f64; 10];
        vals[0] = s.t_s;
        vals[1..4].copy_from_slice(&s.acc_g);
        vals[4..7].copy_from_slice(&s.gyr_dps);
        let n = if self.with_mag {
            let m = s.mag_ut.ok_or_else(|| {
                io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("sample at t = {} s has no magnetometer values", s.t_s),
                )
            })?;
            vals[7..10].copy_from_slice(&m);
            10
        } else {
            7
        };
        if let Some(bad) = vals[..n].iter().find(|v| !v.is_finite()) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("sample at t = {} s has a non-finite value ({bad})", s.t_s),
            ));
        }
        for (i, &v) in vals[..n].iter().enumerate() {
            if i > 0 {
                self.buf.push(b',');
            }
            let d = match i {
                0 => f.time_decimals,
                1..=3 => f.acc_decimals,
                4..=6 => f.gyr_decimals,
                _ => f.mag_decimals,
            };
            push_fixed(&mut self.buf, v, d);
        }
        self.buf.push(b'\n');
        self.rows += 1;
        if self.buf.len() >= BLOCK_BYTES {
            self.flush_block()?;
        }
        Ok(())
    }

    fn flush_block(&mut self) -> io::Result<()> {
        self.out.write_all(&self.buf)?;
        self.bytes += self.buf.len() as u64;
        self.buf.clear();
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Writes what is buffered, flushes, and returns the output and the bytes written.
    pub fn finish(mut self) -> io::Result<(W, u64)> {
        self.flush_block()?;
        self.out.flush()?;
        Ok((self.out, self.bytes))
    }
}

/// Appends `v` with exactly `decimals` decimals (round half away from zero); no "-0".
pub fn push_fixed(buf: &mut Vec<u8>, v: f64, decimals: u8) {
    let scale = 10f64.powi(decimals as i32);
    let r = (v * scale).round();
    if !r.is_finite() || r.abs() >= 9.0e15 {
        // Out of the exact-integer range of f64: fall back to the formatter.
        buf.extend_from_slice(format!("{v:.prec$}", prec = decimals as usize).as_bytes());
        return;
    }
    let mut n = r as i64;
    if n < 0 {
        buf.push(b'-');
        n = -n;
    }
    let p = 10i64.pow(decimals as u32);
    push_u64(buf, (n / p) as u64);
    if decimals > 0 {
        buf.push(b'.');
        let frac = (n % p) as u64;
        let mut digits = [b'0'; 20];
        let mut x = frac;
        for k in (0..decimals as usize).rev() {
            digits[k] = b'0' + (x % 10) as u8;
            x /= 10;
        }
        buf.extend_from_slice(&digits[..decimals as usize]);
    }
}

fn push_u64(buf: &mut Vec<u8>, mut x: u64) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (x % 10) as u8;
        x /= 10;
        if x == 0 {
            break;
        }
    }
    buf.extend_from_slice(&digits[i..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(v: f64, d: u8) -> String {
        let mut b = Vec::new();
        push_fixed(&mut b, v, d);
        String::from_utf8(b).unwrap()
    }

    #[test]
    fn fixed_point_matches_the_standard_formatter() {
        for &v in &[
            0.0,
            1.0,
            -1.0,
            0.98765,
            -0.00049,
            -0.0005,
            12.3456,
            86399.98,
            1e6 + 0.125,
            -2000.0,
        ] {
            for d in [0u8, 2, 3, 4, 6] {
                let want = format!("{v:.prec$}", prec = d as usize);
                let want = if want.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
                    want.trim_start_matches('-').to_string()
                } else {
                    want
                };
                let got = fixed(v, d);
                // Both round correctly up to ties; compare numerically within half an ulp of the
                // last decimal.
                let a: f64 = got.parse().unwrap();
                let b: f64 = want.parse().unwrap();
                assert!(
                    (a - b).abs() <= 10f64.powi(-(d as i32)) * 1.0001,
                    "{v} {d}: {got} vs {want}"
                );
                assert_eq!(got.split('.').nth(1).map(str::len).unwrap_or(0), d as usize);
            }
        }
        assert_eq!(fixed(-0.00001, 3), "0.000");
        assert_eq!(fixed(-1.5, 0), "-2");
        assert_eq!(fixed(0.02 * 3.0, 3), "0.060");
    }

    #[test]
    fn writes_header_rows_and_refuses_incomplete_samples() {
        let mut w = CanonicalCsvWriter::new(Vec::new(), true, CsvFormat::for_rate(50.0, 0.0)).unwrap();
        let s = Sample {
            t_s: 0.02,
            acc_g: [0.01, -0.02, 0.99],
            gyr_dps: [1.0, -2.5, 100.0],
            mag_ut: Some([20.0, -5.0, -42.5]),
        };
        w.write(&s).unwrap();
        assert!(w.write(&Sample { mag_ut: None, ..s }).is_err());
        assert!(
            w.write(&Sample {
                acc_g: [f64::NAN, 0.0, 1.0],
                ..s
            })
            .is_err()
        );
        let (bytes, n) = w.finish().unwrap();
        let text = String::from_utf8(bytes).unwrap();
        assert_eq!(n as usize, text.len());
        assert_eq!(
            text,
            format!("{HEADER_MARG}\n0.020,0.0100,-0.0200,0.9900,1.000,-2.500,100.000,20.00,-5.00,-42.50\n")
        );
    }
}
