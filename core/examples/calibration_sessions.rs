//! The figures of docs/calibration.md's table "sessions as operators make them": every named
//! simulated session of `calibration::sim_session::cases` at 50 and 100 Hz over a few seeds,
//! calibrated with the defaults, against its true sensor errors.
//!
//! `cargo run -p rotometer-core --release --example calibration_sessions [SEEDS]` (default 3);
//! `… calibration_sessions -- --check NAME [SEED [HZ]]` prints one session's `--check` listing
//! (its blocks on a time line) and the blocks as performed; `… -- --csv NAME SEED HZ OUT.csv`
//! writes that session as canonical CSV (for `rotometer calibrate OUT.csv --check`).

use rotometer_core::calibration::sim_session::cases::{Expect, cases};
use rotometer_core::calibration::sim_session::simulate_session;
use rotometer_core::calibration::{CalibrationOptions, ReasonCode, calibrate, check};

fn code(c: ReasonCode) -> String {
    serde_json::to_value(c)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// One session's `--check` listing and its truth.
fn show(name: &str, seed: u64, rate: f64) {
    let Some(case) = cases(seed, rate).into_iter().find(|c| c.name == name) else {
        eprintln!("no session named {name}");
        std::process::exit(2);
    };
    let sim = simulate_session(&case.config);
    let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).expect("readable");
    print!(
        "{}",
        check::render(&cal.report, &format!("{name} (seed {seed}, {rate} Hz)"))
    );
    println!("as performed:");
    for r in &sim.rotations {
        let sign = if r.direction.sign() > 0.0 { '+' } else { '-' };
        println!(
            "  {sign}{}: {:.1}° from {:.2} to {:.2} s, still {:.1} s before and {:.1} s after, pauses {:?}",
            r.axis, r.angle_deg, r.start_s, r.end_s, r.still_before_s, r.still_after_s, r.pauses_s
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--csv") {
        let (Some(name), Some(out)) = (args.get(2), args.get(5)) else {
            eprintln!("usage: --csv NAME SEED HZ OUT.csv");
            std::process::exit(2);
        };
        let seed = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
        let rate = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(100.0);
        let Some(case) = cases(seed, rate).into_iter().find(|c| c.name == name.as_str()) else {
            eprintln!("no session named {name}");
            std::process::exit(2);
        };
        let sim = simulate_session(&case.config);
        let file = std::fs::File::create(out).expect("output file");
        let mut w = rotometer_core::formats::canonical_writer::CanonicalCsvWriter::new(
            std::io::BufWriter::new(file),
            &sim.meta,
            true,
        )
        .expect("writer");
        w.write(&sim.samples).expect("write");
        w.finish().expect("finish");
        return;
    }
    if args.get(1).map(String::as_str) == Some("--check") {
        let name = args.get(2).map(String::as_str).unwrap_or("reported");
        let seed = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
        let rate = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(100.0);
        show(name, seed, rate);
        return;
    }
    let seeds: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(3);
    println!(
        "| session | Hz | as expected | verdicts | gyro scale err, worst % | gyro z scale fitted / true % | accel scale err, worst % | face residual rms, worst mg |"
    );
    println!("|---|---:|---|---|---:|---:|---:|---:|");
    let names: Vec<&str> = cases(1, 100.0).iter().map(|c| c.name).collect();
    for name in names {
        for rate in [50.0, 100.0] {
            let (mut ok, mut gs, mut asc, mut res) = (0, 0.0f64, 0.0f64, 0.0f64);
            let (mut zfit, mut ztrue) = (Vec::new(), 0.0);
            let mut verdicts = std::collections::BTreeMap::<String, usize>::new();
            let mut expect = Expect::Pass;
            for seed in 1..=seeds {
                let case = cases(seed, rate).into_iter().find(|c| c.name == name).expect("case");
                expect = case.expect;
                let sim = simulate_session(&case.config);
                let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).expect("readable");
                let fatal: Vec<String> = cal
                    .report
                    .verdict
                    .reasons
                    .iter()
                    .filter(|r| r.fatal)
                    .map(|r| code(r.code))
                    .collect::<std::collections::BTreeSet<_>>()
                    .into_iter()
                    .collect();
                let v = if fatal.is_empty() {
                    "pass".to_string()
                } else {
                    format!("FAIL {}", fatal.join("+"))
                };
                *verdicts.entry(v).or_default() += 1;
                let matched = match expect {
                    Expect::Pass => cal.passed(),
                    Expect::Fail(c) => cal.report.verdict.reasons.iter().any(|r| r.fatal && r.code == c),
                };
                ok += matched as usize;
                let (p, t) = (&cal.profile, &sim.truth);
                for i in 0..3 {
                    gs = gs.max((p.gyroscope.k[i][i] / t.gyroscope.k[i][i] - 1.0).abs() * 100.0);
                    asc = asc.max((p.accelerometer.k[i][i] / t.accelerometer.k[i][i] - 1.0).abs() * 100.0);
                }
                zfit.push((p.gyroscope.k[2][2] - 1.0) * 100.0);
                ztrue = (t.gyroscope.k[2][2] - 1.0) * 100.0;
                res = res.max(cal.report.accelerometer.g_residual_rms_g * 1000.0);
            }
            let verdicts: Vec<String> = verdicts.iter().map(|(v, n)| format!("{n}× {v}")).collect();
            let zs: Vec<String> = zfit.iter().map(|z| format!("{z:+.2}")).collect();
            println!(
                "| {name} | {rate:.0} | {ok}/{seeds} ({}) | {} | {gs:.3} | {} / {ztrue:+.2} | {asc:.3} | {res:.2} |",
                match expect {
                    Expect::Pass => "pass".to_string(),
                    Expect::Fail(c) => code(c),
                },
                verdicts.join(", "),
                zs.join(" "),
            );
        }
    }
}
