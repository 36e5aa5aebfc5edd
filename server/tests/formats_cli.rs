//! `rotometer convert` and `rotometer info` end to end on the real CWA files: the real binary,
//! its output files, exit codes and messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn shared(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data")
        .join(rel)
}

fn workdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rotometer-formats-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn convert_cwa_to_canonical_csv_and_back() {
    let d = workdir("convert");
    let out = d.join("ha.csv");
    let cwa = shared("axivity/HA_001_Test11_Trial1.ax6.cwa");
    let o = run(&[
        "convert".as_ref(),
        cwa.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--sidecar".as_ref(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("13759 samples written"));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("# start_time: 2020-12-10T14:09:03.810000\n"),
        "{}",
        &text[..400]
    );
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(header, "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps");
    assert_eq!(text.lines().filter(|l| !l.starts_with('#')).count(), 13_760);
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("ha.csv.meta.json")).unwrap()).unwrap();
    assert_eq!(side["samples"], 13_759);
    assert_eq!(side["meta"]["gyro_range_dps"], 2000.0);
    // Refuses to overwrite without --force.
    let o = run(&["convert".as_ref(), cwa.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));

    // info on the converted CSV keeps the CWA's start time and rate from the comments.
    let o = run(&["info".as_ref(), out.as_os_str(), "--json".as_ref()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(info["samples"], 13_759);
    assert_eq!(info["meta"]["format"], "canonical_csv");
    assert_eq!(info["meta"]["start_time"], "2020-12-10T14:09:03.810000");
    assert_eq!(info["meta"]["nominal_rate_hz"], 100.0);
    assert_eq!(info["gaps"]["count"], 0);
}

#[test]
fn info_reports_metadata_gaps_and_warnings() {
    let d = workdir("info");
    let o = run(&["info".as_ref(), shared("axivity/skdh-ax6-sample.cwa").as_os_str()]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for want in [
        "device id:         6011802",
        "start time:        2019-10-29T09:03:06.3",
        "ranges:            accelerometer ±16 g, gyroscope ±2000 °/s",
        "samples:           10360",
        "gaps:              none",
    ] {
        assert!(text.contains(want), "missing {want:?} in\n{text}");
    }
    // A damaged copy: one corrupt sector, cut mid-sector. Still exit 0, both reported.
    let mut bytes = std::fs::read(shared("axivity/skdh-ax6-sample.cwa")).unwrap();
    bytes[1024 + 20 * 512 + 100] ^= 0x01;
    bytes.truncate(bytes.len() - 100);
    let damaged = d.join("damaged.cwa");
    std::fs::write(&damaged, bytes).unwrap();
    let o = run(&["info".as_ref(), damaged.as_os_str(), "--json".as_ref()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(info["samples"], 10_360 - 80);
    assert_eq!(info["gaps"]["count"], 1);
    let kinds: Vec<&str> = info["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["kind"].as_str().unwrap())
        .collect();
    assert!(
        kinds.contains(&"corrupt_sector") && kinds.contains(&"truncated"),
        "{kinds:?}"
    );
}

#[test]
fn rejected_input_fails_and_leaves_no_output() {
    let d = workdir("reject");
    let empty = d.join("empty.cwa");
    std::fs::write(&empty, b"").unwrap();
    let out = d.join("out.csv");
    let o = run(&["convert".as_ref(), empty.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("empty file (0 bytes)"));
    assert!(!out.exists());
    assert!(!d.join("out.csv.partial").exists());
    // A CSV whose rows turn bad at the end: rejected at the end of input, nothing left behind.
    let csv = d.join("bad.csv");
    std::fs::write(
        &csv,
        "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n0,0,0,1,0,0,0\n0.01,0,0,1,0,0,0\n0.02,x,0,1,0,0,0\n",
    )
    .unwrap();
    let o = run(&["convert".as_ref(), csv.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("bad.csv:4"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!out.exists() && !d.join("out.csv.partial").exists());
}
