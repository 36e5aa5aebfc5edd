//! `rotometer evaluate-walking` and `rotometer analyze --ambulation-params` on the command line,
//! on a shared lower-back recording and its reference.

use std::path::PathBuf;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .args(args)
        .output()
        .unwrap()
}

fn shared(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data")
        .join(rel)
        .display()
        .to_string()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rotometer-evaluate-walking-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const RECORDING: &str = "mobilised-lab-ha001/HA_001_Test11_Trial1.csv";
const REFERENCE: &str = "mobilised-lab-ha001/HA_001_Test11_Trial1.ref.json";

#[test]
fn scores_a_recording_against_the_mobilise_d_and_the_plain_reference_layouts() {
    let rec = shared(RECORDING);
    let o = run(&[
        "evaluate-walking",
        "--reference",
        &shared(REFERENCE),
        &rec,
        "--method",
        "imu",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = &doc["evaluation"];
    assert_eq!(e["standard"], "INDIP");
    let recall = e["sample_wise"]["recall"].as_f64().unwrap();
    let f1 = e["sample_wise"]["f1"].as_f64().unwrap();
    assert!(recall > 0.8 && f1 > 0.7, "{e}");
    assert_eq!(e["bouts"]["matched"].as_array().unwrap().len(), 5, "{}", e["bouts"]);
    assert!(doc["ambulation_params"]["step_min_g"].is_number());
    // The Stereophoto standard has turns: the six of at least 80° are all found.
    let o = run(&[
        "evaluate-walking",
        "--reference",
        &shared(REFERENCE),
        "--standard",
        "Stereophoto",
        &rec,
        "--method",
        "imu",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let t = &doc["evaluation"]["turns"];
    assert_eq!(
        (t["found"].as_u64(), t["reference"].as_u64()),
        (Some(6), Some(6)),
        "{t}"
    );

    // The plain layout, anyone's own annotations: the INDIP bouts written out by hand give the
    // same figures; the table names them.
    let dir = temp_dir("plain");
    let plain = dir.join("ref.json");
    std::fs::write(
        &plain,
        r#"{"walking_bouts": [[6.32, 9.87], [28.64, 33.24], [38.53, 50.84], [76.41, 86.2], [94.51, 99.31], [119.89, 125.16]]}"#,
    )
    .unwrap();
    let o = run(&[
        "evaluate-walking",
        "--reference",
        plain.to_str().unwrap(),
        &rec,
        "--method",
        "imu",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains(&format!("recall {recall:.3}")), "{table}");
    assert!(table.contains("5 matched"), "{table}");
    assert!(table.contains("s/min"), "{table}");
}

#[test]
fn bad_references_and_bad_parameters_are_named_with_the_field() {
    let rec = shared(RECORDING);
    let dir = temp_dir("bad");
    let bad_ref = dir.join("ref.json");
    std::fs::write(&bad_ref, r#"{"walking_bouts": [[1, 2], [5, 3]]}"#).unwrap();
    let o = run(&["evaluate-walking", "--reference", bad_ref.to_str().unwrap(), &rec]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("ref.json") && err.contains("walking_bouts[1]"), "{err}");
    let o = run(&[
        "evaluate-walking",
        "--reference",
        &shared(REFERENCE),
        "--standard",
        "GPS",
        &rec,
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("INDIP") && err.contains("GPS"),
        "{err}"
    );

    let params = dir.join("params.json");
    std::fs::write(&params, r#"{"merge_gap_s": "three"}"#).unwrap();
    let o = run(&["analyze", &rec, "--ambulation-params", params.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("params.json") && err.contains("merge_gap_s"),
        "{err}"
    );
    std::fs::write(&params, r#"{"merge_gap": 4}"#).unwrap();
    let o = run(&["analyze", &rec, "--ambulation-params", params.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("unknown field") && err.contains("merge_gap"),
        "{err}"
    );
    std::fs::write(&params, r#"{"step_min_hz": 4}"#).unwrap();
    let o = run(&[
        "evaluate-walking",
        "--reference",
        &shared(REFERENCE),
        &rec,
        "--ambulation-params",
        params.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("step_min_hz"), "{err}");
}

#[test]
fn analyze_uses_and_records_the_ambulation_parameters_given() {
    let rec = shared(RECORDING);
    let dir = temp_dir("params");
    let params = dir.join("params.json");
    // A study of a population that walks with stronger steps and stops longer between walks.
    std::fs::write(&params, r#"{"weak_step_min_g": 0.08, "merge_gap_s": 8.0}"#).unwrap();
    let with = run(&[
        "analyze",
        &rec,
        "--json",
        "--method",
        "imu",
        "--ambulation-params",
        params.to_str().unwrap(),
    ]);
    assert!(with.status.success(), "{}", String::from_utf8_lossy(&with.stderr));
    let without = run(&["analyze", &rec, "--json", "--method", "imu"]);
    let doc = |o: &Output| -> serde_json::Value { serde_json::from_slice(&o.stdout).unwrap() };
    let (a, b) = (doc(&with), doc(&without));
    assert_eq!(a["ambulation"]["params"]["merge_gap_s"], 8.0);
    assert_eq!(a["ambulation"]["params"]["weak_step_min_g"], 0.08);
    assert_eq!(b["ambulation"]["params"]["merge_gap_s"], 3.0);
    assert_ne!(a["segments"], b["segments"], "the parameters changed the segments");
}
