//! Mapped and canonical CSV: the documented example mappings, unit checks, and the errors a
//! user meets (missing column, bad value, time going backwards), each naming line and column.

mod common;

use common::shared_data;
use rotometer_core::ReadError;
use rotometer_core::formats::{BoxedSource, Mapping, open_reader};
use rotometer_core::recording::Format;
use rotometer_core::sample::Sample;
use rotometer_core::source::read_all;
use std::io::Cursor;

fn docs_mapping(name: &str) -> Mapping {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/mappings")
        .join(name);
    Mapping::from_path(&p).unwrap()
}

fn open(text: &str, mapping: Option<&Mapping>) -> Result<BoxedSource, ReadError> {
    open_reader(Cursor::new(text.as_bytes().to_vec()), "test.csv", mapping)
}

fn open_err(text: &str, mapping: Option<&Mapping>) -> String {
    match open(text, mapping) {
        Ok(mut s) => read_all(&mut s).expect_err("must be rejected").to_string(),
        Err(e) => e.to_string(),
    }
}

fn canonical_ha001() -> (String, Vec<Sample>) {
    let text = std::fs::read_to_string(shared_data("mobilised-lab-ha001/HA_001_Test11_Trial1.csv")).unwrap();
    let mut src = open(&text, None).unwrap();
    assert_eq!(src.meta().format, Some(Format::CanonicalCsv));
    assert!(src.meta().has_magnetometer);
    let samples = read_all(&mut src).unwrap();
    (text, samples)
}

#[test]
fn canonical_csv_needs_no_mapping() {
    let (_, samples) = canonical_ha001();
    assert_eq!(samples.len(), 13_759);
    assert_eq!(samples[1].t_s, 0.01);
    assert_eq!(samples[0].acc_g, [0.988154, -0.050836, -0.013813]);
    assert_eq!(samples[0].mag_ut, Some([-1.756, -15.076, -17.513]));
}

#[test]
fn mobilise_d_csv_through_the_documented_mapping() {
    let (text, canonical) = canonical_ha001();
    // The same recording in mobgap's CSV layout: sample index, g, deg/s, no magnetometer.
    let mut csv = String::from("samples,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n");
    for (i, line) in text.lines().skip(1).enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        csv.push_str(&format!("{i},{}\n", f[1..7].join(",")));
    }
    let m = docs_mapping("mobilise-d.json");
    let mut src = open(&csv, Some(&m)).unwrap();
    assert_eq!(src.meta().format, Some(Format::MappedCsv));
    assert_eq!(src.meta().nominal_rate_hz, Some(100.0));
    assert!(!src.meta().has_magnetometer);
    let s = read_all(&mut src).unwrap();
    assert_eq!(s.len(), canonical.len());
    for (a, b) in s.iter().zip(&canonical) {
        assert!((a.t_s - b.t_s).abs() < 1e-9);
        assert_eq!(a.acc_g, b.acc_g);
        assert_eq!(a.gyr_dps, b.gyr_dps);
        assert_eq!(a.mag_ut, None);
    }
}

const SHIMMER: &str = "\"sep=\t\"\n\
Shimmer_D0BA_Timestamp_Unix_CAL\tShimmer_D0BA_Accel_LN_X_CAL\tShimmer_D0BA_Accel_LN_Y_CAL\tShimmer_D0BA_Accel_LN_Z_CAL\tShimmer_D0BA_Gyro_X_CAL\tShimmer_D0BA_Gyro_Y_CAL\tShimmer_D0BA_Gyro_Z_CAL\tShimmer_D0BA_Mag_X_CAL\tShimmer_D0BA_Mag_Y_CAL\tShimmer_D0BA_Mag_Z_CAL\t\n\
ms\tm/(s^2)\tm/(s^2)\tm/(s^2)\tdeg/s\tdeg/s\tdeg/s\tlocal_flux\tlocal_flux\tlocal_flux\t\n";

fn shimmer_rows(n: usize, acc_z: f64) -> String {
    let mut s = SHIMMER.to_string();
    for i in 0..n {
        let t = 1_622_541_600_000.0 + i as f64 * 1000.0 / 102.4;
        s.push_str(&format!(
            "{t:.3}\t0.0\t0.0\t{acc_z}\t1.5\t-2.0\t0.25\t0.2\t-0.1\t0.4\t\n"
        ));
    }
    s
}

#[test]
fn shimmer_consensys_export_through_the_documented_mapping() {
    let m = docs_mapping("shimmer-consensys.json");
    let mut src = open(&shimmer_rows(50, 9.80665), Some(&m)).unwrap();
    assert_eq!(src.meta().start_time.as_deref(), Some("2021-06-01T10:00:00.000000Z"));
    let s = read_all(&mut src).unwrap();
    assert_eq!(s.len(), 50);
    assert!((s[0].acc_g[2] - 1.0).abs() < 1e-12);
    assert_eq!(s[0].gyr_dps, [1.5, -2.0, 0.25]);
    let mag = s[0].mag_ut.unwrap();
    assert!((mag[2] - 40.0).abs() < 1e-9);
    assert!((s[1].t_s - 1.0 / 102.4).abs() < 1e-6);
    // Shimmer's "local_flux" is no unit the reader can verify: said so, mapping trusted.
    assert!(
        src.warnings()
            .iter()
            .any(|w| w.kind == "units_row" && w.message.contains("local_flux"))
    );
}

#[test]
fn units_row_contradicting_the_mapping_is_refused() {
    let mut m = docs_mapping("shimmer-consensys.json");
    m.acc.unit = rotometer_core::formats::mapped_csv::AccUnit::G;
    let e = open_err(&shimmer_rows(50, 9.80665), Some(&m));
    assert!(e.contains("test.csv:3"), "{e}");
    assert!(e.contains("[Shimmer_D0BA_Accel_LN_X_CAL]"), "{e}");
    assert!(
        e.contains("units row says 'm/(s^2)'") && e.contains("declares 'g'"),
        "{e}"
    );
}

fn simple_mapping(unit: &str) -> Mapping {
    Mapping::from_json(
        &format!(
            r#"{{"time": {{"column": "time_ms", "form": "milliseconds"}},
                "acc": {{"columns": ["ax", "ay", "az"], "unit": "{unit}"}},
                "gyr": {{"columns": ["gx", "gy", "gz"], "unit": "rad/s"}}}}"#
        ),
        "inline",
    )
    .unwrap()
}

fn simple_csv(rows: usize, az: f64) -> String {
    let mut s = String::from("time_ms,ax,ay,az,gx,gy,gz\n");
    for i in 0..rows {
        s.push_str(&format!("{},0.1,-0.2,{az},0.5,0,0\n", i * 20));
    }
    s
}

#[test]
fn accelerometer_unit_mismatch_is_refused_with_the_fix() {
    // Values in m/s² declared as g.
    let e = open_err(&simple_csv(100, 9.81), Some(&simple_mapping("g")));
    assert!(e.contains("unit mismatch: accelerometer declared in g"), "{e}");
    assert!(e.contains("\"unit\": \"m/s^2\""), "{e}");
    assert!(e.contains("[acc columns ax, ay, az]"), "{e}");
    // Values in g declared as m/s².
    let e = open_err(&simple_csv(100, 1.0), Some(&simple_mapping("m/s^2")));
    assert!(e.contains("declared in m/s^2") && e.contains("\"unit\": \"g\""), "{e}");
    // Correct declaration: converted (rad/s → deg/s too).
    let mut src = open(&simple_csv(100, 9.81), Some(&simple_mapping("m/s^2"))).unwrap();
    let s = read_all(&mut src).unwrap();
    assert!((s[0].acc_g[2] - 9.81 / 9.80665).abs() < 1e-12);
    assert!((s[0].gyr_dps[0] - 0.5_f64.to_degrees()).abs() < 1e-12);
    assert_eq!(s[1].t_s, 0.02);
}

#[test]
fn missing_column_lists_the_header() {
    let mut m = simple_mapping("g");
    m.acc.columns[1] = rotometer_core::formats::mapped_csv::ColumnRef::Name("acc_y".into());
    let e = open_err(&simple_csv(20, 1.0), Some(&m));
    assert!(e.contains("test.csv:1 [acc_y]"), "{e}");
    assert!(
        e.contains("'acc_y' is not in the header; the header has: time_ms, ax, ay, az, gx, gy, gz"),
        "{e}"
    );
}

#[test]
fn bad_values_and_backward_time_name_line_and_column() {
    let mut csv = simple_csv(30, 1.0);
    csv.push_str("620,0.1,oops,1.0,0,0,0\n");
    csv.push_str("500,0.1,0.1,1.0,0,0,0\n");
    csv.push_str("640,0.1,0.1,,0,0,0\n");
    let e = open_err(&csv, Some(&simple_mapping("g")));
    assert!(e.contains("3 problem(s)"), "{e}");
    assert!(e.contains("test.csv:32 [ay]: \"oops\" is not a finite number"), "{e}");
    assert!(e.contains("test.csv:33 [time_ms]: time does not increase"), "{e}");
    assert!(e.contains("test.csv:34 [az]: empty value"), "{e}");
}

#[test]
fn foreign_csv_without_mapping_asks_for_one() {
    let e = open_err(&simple_csv(20, 1.0), None);
    assert!(e.contains("not the canonical one") && e.contains("--mapping"), "{e}");
    assert!(e.contains("time_ms,ax,ay"), "{e}");
}

#[test]
fn header_only_csv_is_an_error() {
    let e = open_err("time_ms,ax,ay,az,gx,gy,gz\n", Some(&simple_mapping("g")));
    assert!(e.contains("no data rows"), "{e}");
}

/// A huge field is quoted by its first 40 characters (a 300 MB field without a line
/// end made a 300 MB error message), in the time column and in a sensor column.
#[test]
fn huge_bad_fields_are_quoted_short() {
    let m = simple_mapping("g");
    let junk = "x".repeat(1_000_000);
    for row in [
        format!("{junk},0.1,-0.2,1,0,0,0\n"),
        format!("20,{junk},-0.2,1,0,0,0\n"),
    ] {
        let text = format!("{}{row}", simple_csv(3, 1.0));
        let e = open_err(&text, Some(&m));
        assert!(e.len() < 2_000, "{} bytes", e.len());
        assert!(e.contains(&format!("{}…", "x".repeat(40))), "{e}");
    }
}
