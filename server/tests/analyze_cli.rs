//! `rotometer analyze` on the command line: options as the README writes them.

use std::path::PathBuf;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rotometer"))
        .args(args)
        .output()
        .unwrap()
}

fn simulated_walk(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rotometer-analyze-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join("walk.csv");
    let o = run(&[
        "simulate",
        "--preset",
        "walk",
        "--duration-s",
        "30",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// A mounting whose first axis is negative, passed as a separate value (`--mounting -z,y,x`, as
/// the README and `--help` write it): clap took `-z,y,x` for an unknown flag until the argument
/// allowed values starting with `-`. Both spellings give the same analysis.
#[test]
fn a_negative_first_mounting_axis_is_a_value_not_a_flag() {
    let walk = simulated_walk("mounting");
    let file = walk.to_str().unwrap();
    let spaced = run(&["analyze", file, "--json", "--mounting", "-z,y,x"]);
    assert!(spaced.status.success(), "{}", String::from_utf8_lossy(&spaced.stderr));
    let joined = run(&["analyze", file, "--json", "--mounting=-z,y,x"]);
    assert!(joined.status.success(), "{}", String::from_utf8_lossy(&joined.stderr));
    let doc = |o: &Output| -> serde_json::Value { serde_json::from_slice(&o.stdout).unwrap() };
    let (a, b) = (doc(&spaced), doc(&joined));
    assert_eq!(a["method"]["mounting"], "-z,y,x", "{}", a["method"]);
    assert_eq!(a["method"]["mounting_source"], "given");
    assert_eq!(a["counts"], b["counts"]);
    assert_eq!(a["turns"], b["turns"]);
    // `validate` takes the same option: it gets past argument parsing (and fails on the
    // missing reference path, not on the mounting).
    let v = run(&["validate", "--path", "no-such-path.json", file, "--mounting", "-z,y,x"]);
    let err = String::from_utf8_lossy(&v.stderr);
    assert!(!err.contains("unexpected argument"), "{err}");
    assert!(err.contains("no-such-path.json"), "{err}");
    // A real flag after it is still a flag.
    let bad = run(&["analyze", file, "--mounting", "-z,y,x", "--method", "sideways"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sideways"));
}

/// The readable table lists the levels in numeric order (90° first), not in the text order of
/// their keys (180, 270, 360, 90).
#[test]
fn the_table_lists_levels_in_numeric_order() {
    let walk = simulated_walk("table");
    let o = run(&["analyze", walk.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let levels: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim_start().split_once("° ").map(|(level, _)| level))
        .collect();
    assert_eq!(levels, ["90", "180", "270", "360"], "{text}");
}

/// An output path that is one of the inputs is refused and the input stays as it was
/// (`--heading-out rec.csv` replaced the recording with its heading, `convert --force`
/// the raw file with CSV); parameters no analysis can use are refused by name.
#[test]
fn outputs_never_overwrite_inputs_and_bad_parameters_are_named() {
    let walk = simulated_walk("overwrite");
    let before = std::fs::read(&walk).unwrap();
    let same = walk.parent().unwrap().join(".").join("walk.csv");
    let o = run(&[
        "analyze",
        walk.to_str().unwrap(),
        "--heading-out",
        same.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("is the input file"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = run(&[
        "convert",
        walk.to_str().unwrap(),
        "--out",
        walk.to_str().unwrap(),
        "--force",
    ]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(&walk).unwrap(), before, "the recording is unchanged");

    for (flag, value, says) in [
        ("--beta", "NaN", "beta must be above 0 and at most 10"),
        ("--beta", "-1", "beta must be above 0 and at most 10"),
        ("--beta", "1e308", "beta must be above 0 and at most 10"),
        ("--heading-rate-hz", "inf", "heading rate"),
        ("--heading-rate-hz", "0", "heading rate"),
    ] {
        let o = run(&["analyze", walk.to_str().unwrap(), &format!("{flag}={value}")]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{flag} {value}: {err}");
    }
}

/// An I/O error is said once (was "…: Is a directory (os error 21): Is a directory (os error
/// 21)"), and a bad mapping's file is named once.
#[test]
fn io_errors_are_said_once() {
    let dir = std::env::temp_dir().join(format!("rotometer-analyze-cli-dir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let o = run(&["analyze", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(err.matches("os error").count(), 1, "{err}");
    let missing = dir.join("missing-mapping.json");
    let o = run(&["analyze", dir.to_str().unwrap(), "--mapping", missing.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("missing-mapping.json").count(), 1, "{err}");
    assert_eq!(err.matches("os error").count(), 1, "{err}");
}
