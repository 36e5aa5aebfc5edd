//! The three real CWA files against OpenMovement's reference converter output beside them.
//!
//! Values: the converter prints `count / scale` with six decimals (`%f`, computed in f32), so a
//! correct decoder agrees to ~1e-6 g / 1e-5 °/s — far inside one quantum (1/4096 g for the
//! ±8 g AX6 file, 1/2048 g for the ±16 g one, 1/256 g for the AX3's packed data, and
//! 2000/32768 ≈ 0.061 °/s for both AX6 files); the test asserts both that and the quantum
//! actually used.
//!
//! Times: the converter truncates each sample time to whole milliseconds after f32 arithmetic
//! on the sub-second part, so its printed time p satisfies p ≤ t < p + 1 ms (± a few µs of f32
//! rounding). With the converter-compatible timing (the default) every sample must therefore lie
//! in [p − 0.1 ms, p + 1.1 ms]. With the fractional timing, samples may be up to one sample
//! period (10 ms at 100 Hz) later.

mod common;

use common::{civil_epoch_s, read_converter_csv, shared_data};
use rotometer_core::formats::{CwaOptions, CwaReader, CwaTiming};
use rotometer_core::recording::Format;
use rotometer_core::source::{SampleSource, read_all};
use std::fs::File;
use std::io::BufReader;

struct Expect {
    file: &'static str,
    samples: usize,
    acc_quantum_g: f64,
    gyro: bool,
    device_id: Option<&'static str>,
    start_prefix: &'static str,
}

/// Allowed difference to the converter's printed value: its 6-decimal `%f` (5e-7) of an f32
/// quotient (relative error 6e-8, i.e. 2.3e-5 °/s at 379 °/s).
const ACC_TOL_G: f64 = 1.0e-6;
const GYR_TOL_DPS: f64 = 1.0e-6;
const F32_REL: f64 = 1.2e-7;
/// Time window around the converter's truncated millisecond (see the module comment).
const T_LOW_S: f64 = -0.1e-3;
const T_HIGH_S: f64 = 1.1e-3;

fn check(e: &Expect, timing: CwaTiming) {
    let path = shared_data(&format!("axivity/{}", e.file));
    let conv = read_converter_csv(&shared_data(&format!("axivity/{}-convert.csv", e.file)));
    let f = File::open(&path).unwrap_or_else(|err| panic!("{}: {err}", path.display()));
    let mut r = CwaReader::new(BufReader::new(f), e.file, CwaOptions { timing }).unwrap();
    let meta = r.meta().clone();
    let samples = read_all(&mut r).unwrap();
    assert_eq!(meta.format, Some(Format::Cwa));
    assert_eq!(samples.len(), e.samples, "{}: sample count", e.file);
    assert_eq!(conv.len(), e.samples, "{}: converter rows", e.file);
    assert_eq!(meta.has_gyroscope, e.gyro);
    assert_eq!(meta.device_id.as_deref(), e.device_id);
    assert_eq!(meta.nominal_rate_hz, Some(100.0));
    let start = meta.start_time.clone().unwrap();
    assert!(start.starts_with(e.start_prefix), "{}: start {start}", e.file);
    assert!(
        r.warnings()
            .iter()
            .all(|w| w.kind != "corrupt_sector" && w.kind != "gap"),
        "{:?}",
        r.warnings()
    );
    let start_epoch = civil_epoch_s(&start);
    let period = 1.0 / 100.0;
    let high = match timing {
        CwaTiming::Converter => T_HIGH_S,
        CwaTiming::Fractional => T_HIGH_S + period,
    };
    let mut worst_t = (f64::MAX, f64::MIN);
    let mut quantum_ok = true;
    for (i, (s, c)) in samples.iter().zip(&conv).enumerate() {
        let dt = (start_epoch + s.t_s) - c.t_epoch_s;
        worst_t = (worst_t.0.min(dt), worst_t.1.max(dt));
        assert!(
            (T_LOW_S..=high).contains(&dt),
            "{} sample {i}: time {dt:+.6} s from the converter's",
            e.file
        );
        for k in 0..3 {
            assert!(
                (s.acc_g[k] - c.values[k]).abs() <= ACC_TOL_G,
                "{} sample {i} acc[{k}]",
                e.file
            );
            let q = s.acc_g[k] / e.acc_quantum_g;
            quantum_ok &= (q - q.round()).abs() < 1e-9;
            if e.gyro {
                assert!(
                    (s.gyr_dps[k] - c.values[3 + k]).abs() <= GYR_TOL_DPS + F32_REL * s.gyr_dps[k].abs(),
                    "{} sample {i} gyr[{k}]: {} vs {}",
                    e.file,
                    s.gyr_dps[k],
                    c.values[3 + k]
                );
                let q = s.gyr_dps[k] / (2000.0 / 32768.0);
                quantum_ok &= (q - q.round()).abs() < 1e-9;
            } else {
                assert_eq!(s.gyr_dps[k], 0.0);
            }
        }
        if i > 0 {
            assert!(s.t_s > samples[i - 1].t_s, "{} sample {i}: time not increasing", e.file);
        }
    }
    assert!(
        quantum_ok,
        "{}: values are not multiples of the expected quantum",
        e.file
    );
    eprintln!(
        "{} ({timing:?}): time offset to converter {:+.4}..{:+.4} ms",
        e.file,
        worst_t.0 * 1e3,
        worst_t.1 * 1e3
    );
    if timing == CwaTiming::Fractional {
        // The fraction moves samples later on average, never earlier.
        assert!(
            worst_t.1 > T_HIGH_S,
            "{}: fractional timing should differ from the converter",
            e.file
        );
    }
}

const FILES: [Expect; 3] = [
    Expect {
        file: "example-610-steps.cwa",
        samples: 71_400,
        acc_quantum_g: 1.0 / 256.0,
        gyro: false,
        device_id: Some("1841"),
        start_prefix: "2012-03-27T11:14:57.5",
    },
    Expect {
        file: "skdh-ax6-sample.cwa",
        samples: 10_360,
        acc_quantum_g: 1.0 / 2048.0,
        gyro: true,
        device_id: Some("6011802"),
        start_prefix: "2019-10-29T09:03:06.3",
    },
    Expect {
        file: "HA_001_Test11_Trial1.ax6.cwa",
        samples: 13_759,
        acc_quantum_g: 1.0 / 4096.0,
        gyro: true,
        device_id: None,
        start_prefix: "2020-12-10T14:09:03.81",
    },
];

#[test]
fn ax3_610_steps_matches_converter() {
    check(&FILES[0], CwaTiming::Converter);
}

#[test]
fn skdh_ax6_matches_converter() {
    check(&FILES[1], CwaTiming::Converter);
}

#[test]
fn ha001_ax6_matches_converter() {
    check(&FILES[2], CwaTiming::Converter);
}

#[test]
fn fractional_timing_is_at_most_one_period_later() {
    check(&FILES[1], CwaTiming::Fractional);
    check(&FILES[2], CwaTiming::Fractional);
}

#[test]
fn ax6_ranges_and_header_metadata() {
    let path = shared_data("axivity/HA_001_Test11_Trial1.ax6.cwa");
    let r = CwaReader::new(File::open(path).unwrap(), "ha", CwaOptions::default()).unwrap();
    let m = r.meta();
    assert_eq!(m.accel_range_g, Some(8.0));
    assert_eq!(m.gyro_range_dps, Some(2000.0));
    assert!(!m.has_magnetometer);
    assert_eq!(m.annotations.get("cwa.hardware").map(String::as_str), Some("AX6"));
    let path = shared_data("axivity/example-610-steps.cwa");
    let r = CwaReader::new(File::open(path).unwrap(), "ax3", CwaOptions::default()).unwrap();
    let m = r.meta();
    assert_eq!(m.accel_range_g, Some(8.0));
    assert_eq!(m.gyro_range_dps, None);
    assert_eq!(m.annotations.get("Setup Operator").map(String::as_str), Some("Kim"));
    assert_eq!(m.annotations.get("Recovery Operator").map(String::as_str), Some("Kim"));
}
