//! Sessions as operators really make them (issue 25), at 50 and 100 Hz: every named case of
//! [`super::sim_session::cases`] gives its verdict — good ones pass with the true errors
//! recovered, broken ones are refused with the right reason — and the blocks' edges follow the
//! rests around them whatever the handling next to them.

use super::blocks::{BlockKind, Edge};
use super::check::{BlockVerdict, render, repeat_steps};
use super::quality::{QualityReport, ReasonCode};
use super::session::{Calibration, CalibrationOptions, calibrate};
use super::sim_session::cases::{Expect, cases, reported};
use super::sim_session::{SimulatedSession, simulate_session};
use super::{Axis, RotationDirection};

const RATES_HZ: [f64; 2] = [50.0, 100.0];
const SEEDS: std::ops::RangeInclusive<u64> = 1..=3;

fn run(cfg: &super::sim_session::SessionConfig) -> (SimulatedSession, Calibration) {
    let sim = simulate_session(cfg);
    let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    (sim, cal)
}

fn has_fatal(r: &QualityReport, code: ReasonCode) -> bool {
    r.verdict.reasons.iter().any(|x| x.fatal && x.code == code)
}

/// Worst errors against the truth: gyroscope scale (fraction) and bias (°/s), accelerometer
/// scale (fraction) and bias (g), hard iron (µT).
fn errors(sim: &SimulatedSession, cal: &Calibration) -> [f64; 5] {
    let (p, t) = (&cal.profile, &sim.truth);
    let mut e = [0.0f64; 5];
    for i in 0..3 {
        e[0] = e[0].max((p.gyroscope.k[i][i] / t.gyroscope.k[i][i] - 1.0).abs());
        e[1] = e[1].max((p.gyroscope.b[i] - t.gyroscope.b[i]).abs());
        e[2] = e[2].max((p.accelerometer.k[i][i] / t.accelerometer.k[i][i] - 1.0).abs());
        e[3] = e[3].max((p.accelerometer.b[i] - t.accelerometer.b[i]).abs());
        if let (Some(a), Some(b)) = (p.magnetometer, t.magnetometer) {
            e[4] = e[4].max((a.b_ut[i] - b.b_ut[i]).abs());
        }
    }
    e
}

#[test]
fn every_session_gives_its_verdict_at_50_and_100_hz() {
    for rate in RATES_HZ {
        for seed in SEEDS {
            for case in cases(seed, rate) {
                let (sim, cal) = run(&case.config);
                let r = &cal.report;
                let at = format!("{} (seed {seed}, {rate} Hz)", case.name);
                match case.expect {
                    Expect::Pass => {
                        assert!(r.verdict.passed, "{at} refused:\n{}", render(r, &at));
                        let [gs, gb, asc, ab, mb] = errors(&sim, &cal);
                        assert!(gs < 0.001, "{at}: gyroscope scale {:.4} %", gs * 100.0);
                        assert!(gb < 0.02, "{at}: gyroscope bias {gb:.4} °/s");
                        assert!(asc < 0.002, "{at}: accelerometer scale {:.4} %", asc * 100.0);
                        assert!(ab < 0.002, "{at}: accelerometer bias {:.3} mg", ab * 1000.0);
                        assert!(mb < 1.0, "{at}: hard iron {mb:.3} µT");
                        assert!(r.verdict.magnetometer_passed, "{at}:\n{}", render(r, &at));
                        assert!(r.repeat.iter().all(|s| !s.required), "{at}: {:?}", r.repeat);
                    }
                    Expect::Fail(code) => {
                        assert!(!r.verdict.passed, "{at} passed:\n{}", render(r, &at));
                        assert!(has_fatal(r, code), "{at}: no fatal {code:?}:\n{}", render(r, &at));
                        assert!(r.repeat.iter().any(|s| s.required), "{at}: nothing to repeat");
                    }
                }
            }
        }
    }
}

#[test]
fn the_reported_session_is_calibrated_with_its_true_z_scale() {
    for rate in RATES_HZ {
        for seed in SEEDS {
            let (sim, cal) = run(&reported(seed, rate));
            let r = &cal.report;
            assert!(r.verdict.passed, "{}", render(r, "reported"));
            // True +0.97 %; before issue 25 the fit gave +1.78 % and refused the session.
            let z = r.gyroscope.scale_error_pct[2];
            assert!((z - 0.97).abs() < 0.05, "seed {seed} {rate} Hz: z scale {z:.3} %");
            let zs: Vec<_> = r.gyroscope.turns.iter().filter(|t| t.axis == Axis::Z).collect();
            assert_eq!(zs.len(), 2);
            assert!(zs.iter().all(|t| t.used && t.error_deg.abs() < 2.0), "{zs:?}");
            // The −z block ends before the lift after it.
            let truth = &sim.rotations[1];
            let block = &r.blocks[zs[1].block];
            assert!(
                block.end_s <= truth.end_s + truth.still_after_s + 0.05,
                "{block:?} vs {truth:?}"
            );
            assert_eq!(block.end_edge, Some(Edge::Handling));
        }
    }
}

#[test]
fn rotation_block_edges_follow_the_rests_around_them() {
    for rate in RATES_HZ {
        // All good sessions but the one built to be undecidable (a lift with no stop before it,
        // so gentle the accelerometer misses it: that block is left out, see below).
        let good = cases(2, rate)
            .into_iter()
            .filter(|c| c.expect == Expect::Pass && c.name != "no_stop_lift");
        for case in good {
            let (sim, cal) = run(&case.config);
            let r = &cal.report;
            let rotations: Vec<_> = r.blocks.iter().filter(|b| b.kind == BlockKind::Rotation).collect();
            assert_eq!(rotations.len(), 6, "{} {rate} Hz:\n{}", case.name, render(r, case.name));
            for (b, t) in rotations.iter().zip(&sim.rotations) {
                let at = format!("{} {rate} Hz, {}{:?}", case.name, t.direction.name(), t.axis);
                assert_eq!((b.axis, b.direction), (Some(t.axis), Some(t.direction)), "{at}");
                // Starts in the stillness before the first stroke, at the latest with it …
                assert!(
                    b.start_s >= t.start_s - t.still_before_s - 0.3,
                    "{at}: starts {} (truth {t:?})",
                    b.start_s
                );
                assert!(b.start_s <= t.start_s + 0.3, "{at}: starts {} (truth {t:?})", b.start_s);
                // … and ends after the last stroke, before whatever follows the stillness after it.
                assert!(
                    b.end_s >= t.last_stroke_end_s - 0.3,
                    "{at}: ends {} (truth {t:?})",
                    b.end_s
                );
                assert!(
                    b.end_s <= t.end_s + t.still_after_s + 0.3,
                    "{at}: ends {} (truth {t:?})",
                    b.end_s
                );
                assert_eq!(b.pauses_s.len(), t.pauses_s.len(), "{at}: {b:?}");
            }
        }
    }
}

#[test]
fn a_pause_inside_every_block_is_joined_and_its_rest_still_counts() {
    let case = cases(1, 100.0).into_iter().find(|c| c.name == "pause").unwrap();
    let (_, cal) = run(&case.config);
    let r = &cal.report;
    let rotations: Vec<_> = r.blocks.iter().filter(|b| b.kind == BlockKind::Rotation).collect();
    assert_eq!(rotations.len(), 6);
    for b in rotations {
        assert_eq!(b.pauses_s.len(), 1, "{b:?}");
        let [p0, p1] = b.pauses_s[0];
        assert!(p1 - p0 >= 2.0 && p0 > b.start_s && p1 < b.end_s, "{b:?}");
        // The pause is a static block of its own too (bias, accelerometer).
        assert!(
            r.blocks
                .iter()
                .any(|s| s.kind == BlockKind::Static && s.start_s == p0 && s.end_s == p1),
            "{b:?}"
        );
    }
}

#[test]
fn a_block_that_took_in_handling_is_cut_at_its_stop_or_left_out_with_a_warning() {
    for rate in RATES_HZ {
        // A stop before the gentle lift: the block is cut there.
        let case = cases(1, rate).into_iter().find(|c| c.name == "gentle_lift").unwrap();
        let (sim, cal) = run(&case.config);
        let r = &cal.report;
        let cut = r.verdict.reasons.iter().find(|x| x.code == ReasonCode::BlockCut);
        let cut = cut.unwrap_or_else(|| panic!("{rate} Hz:\n{}", render(r, "gentle_lift")));
        assert!(!cut.fatal && cut.axis == Some(Axis::Z), "{cut:?}");
        let b = &r.blocks[cut.block.unwrap()];
        assert_eq!(
            (b.direction, b.end_edge),
            (Some(RotationDirection::Negative), Some(Edge::Stop))
        );
        let truth = &sim.rotations[1];
        assert!(b.end_s <= truth.end_s + truth.still_after_s, "{b:?} {truth:?}");
        assert!(r.gyroscope.turns.iter().all(|t| t.used), "{:?}", r.gyroscope.turns);
        // No stop at all: the block is left out, the other direction gives the z scale.
        let case = cases(1, rate).into_iter().find(|c| c.name == "no_stop_lift").unwrap();
        let (sim, cal) = run(&case.config);
        let r = &cal.report;
        assert!(r.verdict.passed, "{}", render(r, "no_stop_lift"));
        let doubt = r.verdict.reasons.iter().find(|x| x.code == ReasonCode::DoubtfulBlock);
        let doubt = doubt.unwrap_or_else(|| panic!("{rate} Hz:\n{}", render(r, "no_stop_lift")));
        assert!(!doubt.fatal && doubt.axis == Some(Axis::Z), "{doubt:?}");
        assert!(
            doubt.message.contains("not at a rest") && doubt.message.contains("alone"),
            "{}",
            doubt.message
        );
        let left_out = r
            .gyroscope
            .turns
            .iter()
            .find(|t| t.block == doubt.block.unwrap())
            .unwrap();
        assert!(!left_out.used && left_out.direction == RotationDirection::Negative);
        let z = cal.profile.gyroscope.k[2][2] / sim.truth.gyroscope.k[2][2] - 1.0;
        assert!(z.abs() < 0.0005, "z scale {:.4} %", z * 100.0);
        // The time line marks it, and the check advises (not requires) redoing z.
        let e = &r.timeline[doubt.block.unwrap()];
        assert_eq!(e.verdict, BlockVerdict::Warning);
        let steps = repeat_steps(r);
        assert!(
            steps
                .iter()
                .any(|s| s.step == 2 && s.axis == Some(Axis::Z) && !s.required),
            "{steps:?}"
        );
    }
}

#[test]
fn a_tilted_table_fails_the_accelerometer_naming_the_number_its_limit_and_the_cause() {
    for rate in RATES_HZ {
        let case = cases(1, rate).into_iter().find(|c| c.name == "tilted_table").unwrap();
        let (_, cal) = run(&case.config);
        let r = &cal.report;
        let a = &r.accelerometer;
        assert!(a.g_residual_rms_g > 0.004 && a.g_residual_rms_limit_g == 0.001, "{a:?}");
        assert!((a.off_axis_rms_deg - 5.0).abs() < 0.6, "{}", a.off_axis_rms_deg);
        let f = r
            .verdict
            .reasons
            .iter()
            .find(|x| x.code == ReasonCode::FaceResidual)
            .unwrap();
        assert!(f.fatal, "{f:?}");
        assert!(
            f.message.contains("limit 1.00 mg") && f.message.contains("table is not level"),
            "{}",
            f.message
        );
        assert!(!r.verdict.accelerometer_passed && r.verdict.gyroscope_passed);
        let steps = repeat_steps(r);
        assert!(
            steps
                .iter()
                .any(|s| s.step == 1 && s.required && s.message.contains("level")),
            "{steps:?}"
        );
        // One face not flat: that face is named.
        let case = cases(1, rate).into_iter().find(|c| c.name == "uneven_face").unwrap();
        let (_, cal) = run(&case.config);
        let f = cal
            .report
            .verdict
            .reasons
            .iter()
            .find(|x| x.code == ReasonCode::FaceResidual)
            .unwrap();
        assert!(
            f.message.contains("-y-up blocks") && f.message.contains("+y face"),
            "{}",
            f.message
        );
    }
}

#[test]
fn the_check_lists_every_block_and_the_step_to_repeat() {
    let case = cases(7, 100.0).into_iter().find(|c| c.name == "nine_turns").unwrap();
    let (_, cal) = run(&case.config);
    let r = &cal.report;
    assert_eq!(r.timeline.len(), r.blocks.len());
    let failed: Vec<_> = r
        .timeline
        .iter()
        .filter(|e| e.verdict == BlockVerdict::Failed)
        .collect();
    assert_eq!(failed.len(), 1, "{:?}", r.timeline);
    assert_eq!(failed[0].reasons, vec![ReasonCode::TurnCount]);
    assert!(
        (failed[0].turns.unwrap() - 9.0 * 1.0089).abs() < 0.05,
        "{:?}",
        failed[0]
    );
    let step = r.repeat.iter().find(|s| s.step == 2).unwrap();
    assert!(step.required && step.axis == Some(Axis::Z), "{step:?}");
    assert!(
        step.message.contains("about z") && step.message.contains("ten whole turns"),
        "{}",
        step.message
    );
    let text = render(r, "session.csv");
    assert!(
        text.contains("session.csv") && text.contains("FAILED") && text.contains("repeat step 2"),
        "{text}"
    );
    let rows = text.lines().filter(|l| {
        let mut w = l.split_whitespace();
        w.next().is_some_and(|b| b.parse::<usize>().is_ok()) && w.nth(2) == Some("rotation")
    });
    assert_eq!(rows.count(), 6, "{text}");
}

/// A report written before these fields existed still reads back typed.
#[test]
fn an_older_report_without_the_new_fields_still_reads() {
    let (_, cal) = run(&cases(1, 50.0)[0].config);
    let mut q = cal.profile.quality.clone().unwrap();
    let o = q.as_object_mut().unwrap();
    o.remove("timeline");
    o.remove("repeat");
    for k in ["accelerometer_passed", "gyroscope_passed"] {
        o["verdict"].as_object_mut().unwrap().remove(k);
    }
    for k in ["g_residual_rms_limit_g", "g_residual_noise_g", "off_axis_rms_deg"] {
        o["accelerometer"].as_object_mut().unwrap().remove(k);
    }
    o["options"].as_object_mut().unwrap().remove("max_face_residual_rms_g");
    for k in ["face_window_s", "on_face_tol_g", "expected_turns", "stop_min_s"] {
        o["options"]["detection"].as_object_mut().unwrap().remove(k);
    }
    for b in o["blocks"].as_array_mut().unwrap() {
        let b = b.as_object_mut().unwrap();
        b.remove("start_edge");
        b.remove("end_edge");
    }
    let back: QualityReport = serde_json::from_value(q).unwrap();
    assert!(back.verdict.passed && back.timeline.is_empty());
    // The check builds the time line from the blocks alone.
    let text = render(&back, "old");
    assert!(
        text.contains(" rotation ") && text.contains("nothing to repeat"),
        "{text}"
    );
}

/// Odd recordings are refused with reasons, never a panic: constant, pure noise, NaN samples,
/// repeated and backward timestamps, three samples.
#[test]
fn odd_recordings_give_reasons_not_panics() {
    use crate::sample::Sample;
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let meta = crate::recording::RecordingMeta::default();
    let at = |k: usize, acc: [f64; 3], gyr: [f64; 3]| Sample {
        t_s: k as f64 * 0.02,
        acc_g: acc,
        gyr_dps: gyr,
        mag_ut: None,
    };
    let constant: Vec<Sample> = (0..3000).map(|k| at(k, [0.0, 0.0, 1.0], [0.1, 0.0, 0.0])).collect();
    let noise: Vec<Sample> = (0..3000)
        .map(|k| {
            let mut r = || rng.random_range(-2.0..2.0);
            at(k, [r(), r(), r()], [r() * 200.0, r() * 200.0, r() * 200.0])
        })
        .collect();
    let mut nans = constant.clone();
    for s in nans.iter_mut().step_by(7) {
        s.gyr_dps[2] = f64::NAN;
        s.acc_g[0] = f64::NAN;
    }
    let mut times = reported(1, 50.0);
    times.jitter_s = 0.0;
    let mut jumbled = simulate_session(&times).samples;
    for k in (10..jumbled.len()).step_by(50) {
        jumbled[k].t_s = jumbled[k - 1].t_s;
        jumbled[k + 1].t_s = jumbled[k - 1].t_s - 0.5;
    }
    let three = constant[..3].to_vec();
    for (name, samples) in [
        ("constant", constant),
        ("noise", noise),
        ("nans", nans),
        ("jumbled", jumbled),
        ("three", three),
    ] {
        let cal = calibrate(&samples, &meta, None, &CalibrationOptions::default()).unwrap();
        assert!(
            name == "jumbled" || !cal.passed(),
            "{name} passed:\n{}",
            render(&cal.report, name)
        );
        assert!(!render(&cal.report, name).is_empty());
    }
}
