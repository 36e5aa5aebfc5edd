//! `rotometer simulate` end to end: the real binary writes a recording, its ground truth and a
//! calibration profile; the outputs read back and agree with the library.

use rotometer_core::SampleSource;
use rotometer_core::calibration::CalibrationProfile;
use rotometer_core::formats::open_path;
use rotometer_core::sim::GroundTruth;
use rotometer_core::source::read_all;
use std::path::PathBuf;
use std::process::Command;

fn workdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rotometer-simulate-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn rotometer(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .arg("simulate")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn writes_recording_truth_and_profile_that_read_back() {
    let d = workdir("walk");
    let (csv, truth, prof) = (d.join("walk.csv"), d.join("truth.json"), d.join("profile.json"));
    let o = rotometer(&[
        "--preset",
        "walk",
        "--seed",
        "7",
        "--out",
        csv.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
        "--calibration-out",
        prof.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("true turns: 90°: L10 R10"), "{stderr}");
    let t: GroundTruth = serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    assert_eq!(t.scenario.seed, 7);
    let mut r = open_path(&csv, None).unwrap();
    let samples = read_all(&mut r).unwrap();
    assert_eq!(samples.len() as u64, t.samples);
    assert_eq!(t.heading.deg.len() as u64, t.samples);
    assert!(r.meta().has_magnetometer);
    assert_eq!(r.meta().device_id.as_deref(), Some("sim-walk-7"));
    assert_eq!(r.meta().nominal_rate_hz, Some(50.0));
    let p = CalibrationProfile::from_json(&std::fs::read_to_string(&prof).unwrap()).unwrap();
    assert_eq!(p.device_id.as_deref(), Some("sim-walk-7"));
    let e = &t.estimated_calibration_profile;
    for k in 0..3 {
        assert!((p.gyroscope.b[k] - e.gyroscope.b[k]).abs() < 1e-9);
    }
    assert!(p.gyroscope.b[0] > 1.0, "the device's realistic bias");
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
}

#[test]
fn printed_scenario_reproduces_the_preset_byte_for_byte() {
    let d = workdir("print");
    let o = rotometer(&["--preset", "paper-path", "--duration-s", "60", "--print-scenario"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json = d.join("scenario.json");
    std::fs::write(&json, &o.stdout).unwrap();
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    let o1 = rotometer(&[
        "--preset",
        "paper-path",
        "--duration-s",
        "60",
        "--out",
        a.to_str().unwrap(),
    ]);
    let o2 = rotometer(&["--scenario", json.to_str().unwrap(), "--out", b.to_str().unwrap()]);
    assert!(o1.status.success() && o2.status.success());
    let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(x.len() > 100_000);
    assert_eq!(x, y);
    // Seven columns without the magnetometer, 100 Hz.
    let c = d.join("c.csv");
    let o = rotometer(&[
        "--preset",
        "walk",
        "--no-mag",
        "--rate-hz",
        "100",
        "--duration-s",
        "10",
        "--out",
        c.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let mut r = open_path(&c, None).unwrap();
    let s = read_all(&mut r).unwrap();
    assert_eq!(s.len(), 1000);
    assert!(s.iter().all(|x| x.mag_ut.is_none()));
}

#[test]
fn a_bad_scenario_names_the_field_and_writes_nothing() {
    let d = workdir("bad");
    let json = d.join("bad.json");
    std::fs::write(
        &json,
        r#"{"name":"bad","seed":1,"path":[{"kind":"walk","duration_s":5},{"kind":"pause","duration_s":-2}]}"#,
    )
    .unwrap();
    let out = d.join("out.csv");
    let o = rotometer(&["--scenario", json.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("path[1].duration_s"), "{stderr}");
    assert!(!out.exists());
    std::fs::write(&json, r#"{"name":"bad","seed":1,"pathh":[]}"#).unwrap();
    let o = rotometer(&["--scenario", json.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("pathh") && stderr.contains("line 1"),
        "{stderr}"
    );
    let o = rotometer(&[
        "--preset",
        "walk",
        "--scenario",
        json.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(!out.exists());
}

/// `--calibration-session-out` writes a session that `rotometer calibrate` turns into a
/// passing profile for the named device.
#[test]
fn writes_a_calibration_session_that_calibrates() {
    let d = workdir("session");
    let (csv, session, prof) = (d.join("walk.csv"), d.join("session.csv"), d.join("profile.json"));
    let o = rotometer(&[
        "--out",
        csv.to_str().unwrap(),
        "--calibration-session-out",
        session.to_str().unwrap(),
        "--session-device-id",
        "BELT-9",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .args(["calibrate", session.to_str().unwrap(), "-o", prof.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = CalibrationProfile::from_json(&std::fs::read_to_string(&prof).unwrap()).unwrap();
    assert_eq!(p.device_id.as_deref(), Some("BELT-9"));
    assert_eq!(p.session_passed(), Some(true));
    assert!(!d.join("session.csv.partial").exists());
}
