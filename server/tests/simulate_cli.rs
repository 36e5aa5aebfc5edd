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

/// `rotometer calibrate SESSION -o PROFILE`, which must succeed; the profile it wrote.
fn calibrate(session: &std::path::Path, profile: &std::path::Path) -> CalibrationProfile {
    let o = Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .args(["calibrate", session.to_str().unwrap(), "-o", profile.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    CalibrationProfile::from_json(&std::fs::read_to_string(profile).unwrap()).unwrap()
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
/// passing profile for the named device — the recording's own device: the profile recovers the
/// true errors of the truth JSON (the session simulated the default cube
/// device, gyroscope bias (2.38, −0.99, −0.09) °/s and hard iron (−18, 32, −7) µT, not the
/// walk's (2.28, −0.64, −0.13) and (12.5, −24, 8.3)), and the recording analysed with it has
/// no `magnetometer_unreliable` warning.
#[test]
fn writes_a_calibration_session_that_calibrates() {
    let d = workdir("session");
    let (csv, session, prof) = (d.join("walk.csv"), d.join("session.csv"), d.join("profile.json"));
    let truth_path = d.join("truth.json");
    let o = rotometer(&[
        "--out",
        csv.to_str().unwrap(),
        "--truth",
        truth_path.to_str().unwrap(),
        "--calibration-session-out",
        session.to_str().unwrap(),
        "--session-device-id",
        "BELT-9",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = calibrate(&session, &prof);
    assert_eq!(p.device_id.as_deref(), Some("BELT-9"));
    assert_eq!(p.session_passed(), Some(true));
    assert!(p.magnetometer_passed());
    assert!(!d.join("session.csv.partial").exists());

    // The tolerances of calibration::tests::good_sessions_recover_the_true_parameters.
    let truth: GroundTruth = serde_json::from_str(&std::fs::read_to_string(&truth_path).unwrap()).unwrap();
    let t = &truth.sensor_errors;
    let m = p.magnetometer.unwrap();
    for i in 0..3 {
        let gb = p.gyroscope.b[i] - t.gyroscope.b[i];
        assert!(
            gb.abs() < 0.02,
            "gyro bias axis {i}: {:?} vs {:?}",
            p.gyroscope.b,
            t.gyroscope.b
        );
        let gs = p.gyroscope.k[i][i] / t.gyroscope.k[i][i] - 1.0;
        assert!(gs.abs() < 0.001, "gyro scale axis {i}: {:.4} %", gs * 100.0);
        let ab = p.accelerometer.b[i] - t.accelerometer.b[i];
        assert!(ab.abs() < 0.002, "accel bias axis {i}: {} mg", ab * 1000.0);
        let mb = m.b_ut[i] - t.magnetometer.b[i];
        assert!(
            mb.abs() < 1.0,
            "hard iron axis {i}: {:?} vs {:?}",
            m.b_ut,
            t.magnetometer.b
        );
    }

    let o = Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .args([
            "analyze",
            csv.to_str().unwrap(),
            "--calibration",
            prof.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let warnings = report["input"]["warnings"].as_array().unwrap();
    assert!(
        warnings.iter().all(|w| w["kind"] != "magnetometer_unreliable"),
        "{warnings:?}"
    );
    assert_eq!(report["method"]["name"], "marg", "{}", report["method"]);
}

/// A scenario without magnetometer (`--no-mag`) gets a seven-column session that calibrates
/// (before, the session had the magnetometer columns, empty, and `calibrate` refused it).
#[test]
fn a_session_of_a_device_without_magnetometer_calibrates() {
    let d = workdir("session-nomag");
    let (csv, session, prof) = (d.join("walk.csv"), d.join("session.csv"), d.join("profile.json"));
    let o = rotometer(&[
        "--no-mag",
        "--out",
        csv.to_str().unwrap(),
        "--calibration-session-out",
        session.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = calibrate(&session, &prof);
    assert_eq!(p.device_id.as_deref(), Some("sim-walk-1"));
    assert_eq!(p.session_passed(), Some(true));
    assert!(p.magnetometer.is_none());
}
