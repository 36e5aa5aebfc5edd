//! `rotometer calibrate` end to end: a simulated session written as canonical CSV, the real
//! binary run on it, the profile read back.

use rotometer_core::calibration::sim_session::{SessionConfig, Step, protocol, simulate_session};
use rotometer_core::calibration::{CalibrationProfile, RotationDirection};
use std::path::{Path, PathBuf};
use std::process::Command;

fn workdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rotometer-calibrate-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Canonical CSV with a `# device_id:` header line.
fn write_session(path: &Path, cfg: &SessionConfig) {
    let sim = simulate_session(cfg);
    let mut text = String::from(
        "# device_id: CUBE-42\nt_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut\n",
    );
    for s in &sim.samples {
        let m = s.mag_ut.unwrap();
        text.push_str(&format!(
            "{:.6},{:.6},{:.6},{:.6},{:.5},{:.5},{:.5},{:.4},{:.4},{:.4}\n",
            s.t_s, s.acc_g[0], s.acc_g[1], s.acc_g[2], s.gyr_dps[0], s.gyr_dps[1], s.gyr_dps[2], m[0], m[1], m[2]
        ));
    }
    std::fs::write(path, text).unwrap();
}

fn rotometer(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .arg("calibrate")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_good_session_writes_a_profile_that_reads_back() {
    let d = workdir("good");
    let csv = d.join("session.csv");
    write_session(&csv, &SessionConfig::default());
    let out = d.join("profile.json");
    let report = d.join("report.json");
    let o = rotometer(&[
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("verdict: PASSED"), "{stderr}");
    let p = CalibrationProfile::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(p.device_id.as_deref(), Some("CUBE-42"));
    assert_eq!(p.session_passed(), Some(true));
    assert!(p.magnetometer_passed());
    assert!(p.created_at.as_deref().is_some_and(|t| t.ends_with('Z')));
    assert!(p.tool_version.as_deref().is_some_and(|v| v.starts_with("rotometer ")));
    let truth = SessionConfig::default().errors;
    assert!((p.gyroscope.k[2][2] / truth.gyr_k[2][2] - 1.0).abs() < 0.001);
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["verdict"]["passed"], true);
    // Without --out, the profile goes to standard output.
    let o = rotometer(&[csv.to_str().unwrap()]);
    assert!(o.status.success());
    let p2 = CalibrationProfile::from_json(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert_eq!(p2.gyroscope, p.gyroscope);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_failing_session_writes_nothing_unless_forced() {
    let d = workdir("nine");
    let csv = d.join("session.csv");
    let mut steps = protocol(10.0);
    steps[1] = Step::Rotate {
        direction: RotationDirection::Positive,
        turns: 9.0,
    };
    write_session(
        &csv,
        &SessionConfig {
            steps,
            ..SessionConfig::default()
        },
    );
    let out = d.join("profile.json");
    let report = d.join("report.json");
    let o = rotometer(&[
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("9.0") && stderr.contains("turns where 10 were expected"),
        "{stderr}"
    );
    assert!(stderr.contains("no profile written"), "{stderr}");
    assert!(!out.exists());
    // The report is written for failing sessions too, with the reason's code.
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["verdict"]["passed"], false);
    assert!(
        r["verdict"]["reasons"]
            .as_array()
            .unwrap()
            .iter()
            .any(|x| x["code"] == "turn_count")
    );
    let o = rotometer(&[csv.to_str().unwrap(), "--out", out.to_str().unwrap(), "--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = CalibrationProfile::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(p.session_passed(), Some(false));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_block_list_is_refused_naming_file_and_field() {
    let d = workdir("blocks");
    let csv = d.join("session.csv");
    write_session(&csv, &SessionConfig::default());
    let blocks = d.join("blocks.json");
    std::fs::write(
        &blocks,
        r#"{"blocks": [{"start_s": 1, "end_s": 4, "kind": "rotation", "axis": "z"}]}"#,
    )
    .unwrap();
    let o = rotometer(&[csv.to_str().unwrap(), "--blocks", blocks.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("blocks.json") && stderr.contains("blocks[0].direction"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// `--check`: every block on a time line with its verdict, and the step to repeat; `--json` the
/// same as JSON; no profile in either case.
#[test]
fn check_lists_the_blocks_and_the_step_to_repeat() {
    let d = workdir("check");
    let csv = d.join("session.csv");
    let mut steps = protocol(10.0);
    steps[2] = Step::Rotate {
        direction: RotationDirection::Negative,
        turns: 9.0,
    };
    write_session(
        &csv,
        &SessionConfig {
            steps,
            ..SessionConfig::default()
        },
    );
    let o = rotometer(&[csv.to_str().unwrap(), "--check"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{stdout}");
    assert!(stderr.contains("failed") && stderr.contains("repeat"), "{stderr}");
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.split_whitespace().next().is_some_and(|b| b.parse::<usize>().is_ok()))
        .collect();
    assert!(rows.len() >= 20, "{stdout}");
    let failed: Vec<&&str> = rows.iter().filter(|l| l.ends_with("FAILED")).collect();
    assert_eq!(failed.len(), 1, "{stdout}");
    assert!(failed[0].contains("rotation") && failed[0].contains("-z"), "{stdout}");
    assert!(
        stdout.contains("repeat step 2") && stdout.contains("about z"),
        "{stdout}"
    );
    // JSON: the same time line, machine-readable.
    let o = rotometer(&[csv.to_str().unwrap(), "--check", "--json"]);
    assert!(!o.status.success());
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["passed"], false);
    assert_eq!(j["gyroscope_passed"], false);
    assert_eq!(j["accelerometer_passed"], true);
    let timeline = j["timeline"].as_array().unwrap();
    assert_eq!(timeline.len(), rows.len());
    let bad: Vec<_> = timeline.iter().filter(|e| e["verdict"] == "failed").collect();
    assert_eq!(bad.len(), 1);
    assert_eq!(bad[0]["kind"], "rotation");
    assert_eq!(bad[0]["axis"], "z");
    assert_eq!(bad[0]["direction"], "negative");
    assert_eq!(bad[0]["reasons"][0], "turn_count");
    assert!(bad[0]["start_s"].as_f64().unwrap() < bad[0]["end_s"].as_f64().unwrap());
    let repeat = j["repeat"].as_array().unwrap();
    assert!(
        repeat
            .iter()
            .any(|s| s["step"] == 2 && s["axis"] == "z" && s["required"] == true),
        "{repeat:?}"
    );
    // A good session: exit 0, nothing to repeat; --check writes no profile and refuses --out.
    write_session(&csv, &SessionConfig::default());
    let o = rotometer(&[csv.to_str().unwrap(), "--check"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("PASSED") && stdout.contains("nothing to repeat"),
        "{stdout}"
    );
    let out = d.join("p.json");
    let o = rotometer(&[csv.to_str().unwrap(), "--check", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && !out.exists());
    let _ = std::fs::remove_dir_all(&d);
}
