//! `rotometer validate` end to end: what the real binary says about a reference path it refuses.

use std::process::Command;

/// docs/validation.md §1: every error names the file, the JSON path of the value and the
/// reason — a misspelt field too (serde's "unknown field … at line 13
/// column 4" named no path).
#[test]
fn a_misspelt_reference_path_field_is_named_by_its_json_path() {
    let d = std::env::temp_dir().join(format!("rotometer-validate-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let path = d.join("loop.json");
    std::fs::write(
        &path,
        r#"{
  "name": "corridor loop",
  "elements": [
    {"kind": "leg", "duration_s": 10},
    {"kind": "turn", "angle_deg": -90},
    {"kind": "leg", "duraton_s": 5}
  ]
}
"#,
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .args(["validate", "--path", path.to_str().unwrap()])
        .arg(d.join("never-read.csv"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{stderr}");
    assert!(stderr.contains("loop.json"), "{stderr}");
    assert!(stderr.contains("elements[2].duraton_s"), "{stderr}");
    assert!(stderr.contains("unknown field `duraton_s`"), "{stderr}");
    for accepted in ["`duration_s`", "`distance_m`", "`label`"] {
        assert!(stderr.contains(accepted), "{stderr}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
