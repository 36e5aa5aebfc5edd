//! End-to-end calibration tests on simulated sessions: parameters recovered within the issue's
//! tolerances, and every deliberately broken session rejected with the right reason.

use super::blocks::{Axis, BlockKind, BlockList, BlockSpec, Face, RotationDirection};
use super::quality::ReasonCode;
use super::session::{CalibrationOptions, calibrate};
use super::sim_session::{SessionConfig, Step, protocol, simulate_session};

fn codes(r: &super::QualityReport) -> Vec<ReasonCode> {
    r.verdict.reasons.iter().map(|r| r.code).collect()
}

#[test]
fn good_sessions_recover_the_true_parameters() {
    for seed in 1..=4 {
        let sim = simulate_session(&SessionConfig {
            seed,
            ..SessionConfig::default()
        });
        let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
        let rep = &cal.report;
        assert!(rep.verdict.passed, "seed {seed}:\n{}", rep.summary());
        assert!(rep.verdict.magnetometer_passed, "seed {seed}:\n{}", rep.summary());
        assert!(rep.verdict.reasons.iter().all(|r| !r.fatal));
        let (p, t) = (&cal.profile, &sim.truth);
        for i in 0..3 {
            let gs = p.gyroscope.k[i][i] / t.gyroscope.k[i][i] - 1.0;
            assert!(gs.abs() < 0.001, "seed {seed} gyro scale axis {i}: {:.4} %", gs * 100.0);
            let gb = p.gyroscope.b[i] - t.gyroscope.b[i];
            assert!(gb.abs() < 0.02, "seed {seed} gyro bias axis {i}: {gb} °/s");
            let ab = p.accelerometer.b[i] - t.accelerometer.b[i];
            assert!(ab.abs() < 0.002, "seed {seed} accel bias axis {i}: {} mg", ab * 1000.0);
            let as_ = p.accelerometer.k[i][i] / t.accelerometer.k[i][i] - 1.0;
            assert!(
                as_.abs() < 0.002,
                "seed {seed} accel scale axis {i}: {:.4} %",
                as_ * 100.0
            );
            let mb = p.magnetometer.unwrap().b_ut[i] - t.magnetometer.unwrap().b_ut[i];
            assert!(mb.abs() < 1.0, "seed {seed} mag hard iron axis {i}: {mb} µT");
        }
        assert!(p.magnetometer_passed());
        assert_eq!(p.session_passed(), Some(true));
        assert_eq!(p.device_id.as_deref(), Some("SIM-CUBE-1"));
        // The report is in the profile and reads back typed.
        let back = p.quality_report().unwrap();
        assert_eq!(back.gyroscope.rotation_blocks_used, 6);
        assert_eq!(back.blocks.iter().filter(|b| b.kind == BlockKind::Rotation).count(), 6);
    }
}

/// A gyroscope whose zero-rate offset is several °/s per axis (within common MEMS specs) still
/// finds its static faces and is calibrated: the rest test counts the mean rate from the
/// session's offset ([3.5, −3.5, 3.5] °/s, norm 6.1, found no static block).
#[test]
fn a_large_gyroscope_offset_still_finds_the_faces() {
    for b in [[3.5, -3.5, 3.5], [8.0, -6.0, 5.0]] {
        let mut cfg = SessionConfig::default();
        cfg.errors.gyr_b_dps = b;
        let sim = simulate_session(&cfg);
        let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
        assert!(cal.report.verdict.passed, "offset {b:?}:\n{}", cal.report.summary());
        for i in 0..3 {
            let gb = cal.profile.gyroscope.b[i] - sim.truth.gyroscope.b[i];
            assert!(gb.abs() < 0.02, "offset {b:?} axis {i}: {gb} °/s");
        }
    }
}

#[test]
fn a_missing_face_fails_with_missing_face() {
    let mut steps = protocol(10.0);
    steps.retain(|s| *s != Step::Place(Face::new(Axis::Y, false)));
    let sim = simulate_session(&SessionConfig {
        steps,
        ..SessionConfig::default()
    });
    let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    assert!(!cal.passed());
    let r: Vec<_> = cal
        .report
        .verdict
        .reasons
        .iter()
        .filter(|r| r.code == ReasonCode::MissingFace)
        .collect();
    assert_eq!(r.len(), 1, "{}", cal.report.summary());
    assert!(r[0].fatal && r[0].message.contains("-y up"), "{}", r[0].message);
}

#[test]
fn nine_turns_instead_of_ten_fails_with_turn_count() {
    let mut steps = protocol(10.0);
    // The second rotation block (−z) gets nine turns.
    let idx = steps
        .iter()
        .position(|s| {
            matches!(
                s,
                Step::Rotate {
                    direction: RotationDirection::Negative,
                    ..
                }
            )
        })
        .unwrap();
    steps[idx] = Step::Rotate {
        direction: RotationDirection::Negative,
        turns: 9.0,
    };
    let sim = simulate_session(&SessionConfig {
        steps,
        seed: 7,
        ..SessionConfig::default()
    });
    let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    assert!(!cal.passed());
    let r: Vec<_> = cal
        .report
        .verdict
        .reasons
        .iter()
        .filter(|r| r.code == ReasonCode::TurnCount)
        .collect();
    assert_eq!(r.len(), 1, "{}", cal.report.summary());
    assert!(
        r[0].message.contains("-z") && r[0].message.contains("9.0"),
        "{}",
        r[0].message
    );
    // The block is left out, so −z has no usable block.
    assert!(codes(&cal.report).contains(&ReasonCode::MissingRotation));
    // Nothing else is blamed.
    assert!(
        codes(&cal.report)
            .iter()
            .all(|c| matches!(c, ReasonCode::TurnCount | ReasonCode::MissingRotation)),
        "{}",
        cal.report.summary()
    );
}

#[test]
fn no_free_rotation_marks_the_magnetometer_not_passed() {
    let mut steps = protocol(10.0);
    steps.retain(|s| !matches!(s, Step::FreeRotation { .. }));
    let sim = simulate_session(&SessionConfig {
        steps,
        seed: 3,
        ..SessionConfig::default()
    });
    let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    assert_eq!(
        codes(&cal.report),
        vec![ReasonCode::NoFreeRotation],
        "{}",
        cal.report.summary()
    );
    // Accelerometer and gyroscope still stand; the magnetometer is not calibrated.
    assert!(cal.passed());
    assert!(!cal.report.verdict.magnetometer_passed);
    assert!(cal.profile.magnetometer.is_none() && !cal.profile.magnetometer_passed());
    // Where the study needs MARG, the same session fails.
    let strict = CalibrationOptions {
        require_magnetometer: true,
        ..CalibrationOptions::default()
    };
    let cal = calibrate(&sim.samples, &sim.meta, None, &strict).unwrap();
    assert!(!cal.passed());
    assert!(cal.report.verdict.reasons[0].fatal);
}

#[test]
fn an_explicit_block_list_gives_the_same_profile_as_detection() {
    let sim = simulate_session(&SessionConfig {
        seed: 5,
        ..SessionConfig::default()
    });
    let opts = CalibrationOptions::default();
    let detected = calibrate(&sim.samples, &sim.meta, None, &opts).unwrap();
    // The block list a user would write from the protocol: the performed parts, rests shrunk
    // by 0.3 s at each end; rotations from rest to rest.
    let mut specs = Vec::new();
    let mut rotations = [
        (Axis::Z, RotationDirection::Positive),
        (Axis::Z, RotationDirection::Negative),
        (Axis::X, RotationDirection::Positive),
        (Axis::X, RotationDirection::Negative),
        (Axis::Y, RotationDirection::Positive),
        (Axis::Y, RotationDirection::Negative),
    ]
    .into_iter();
    for &(kind, t0, t1) in &sim.parts {
        match kind {
            BlockKind::Static => specs.push(BlockSpec {
                start_s: t0 + 0.3,
                end_s: t1 - 0.3,
                kind,
                up: None,
                axis: None,
                direction: None,
                turns: None,
            }),
            BlockKind::Rotation => {
                let (axis, dir) = rotations.next().unwrap();
                specs.push(BlockSpec {
                    start_s: t0,
                    end_s: t1,
                    kind,
                    up: None,
                    axis: Some(axis),
                    direction: Some(dir),
                    turns: Some(10),
                })
            }
            BlockKind::FreeRotation => specs.push(BlockSpec {
                start_s: t0,
                end_s: t1,
                kind,
                up: None,
                axis: None,
                direction: None,
                turns: None,
            }),
            BlockKind::Transition => {}
        }
    }
    let json = serde_json::to_string(&BlockList { blocks: specs }).unwrap();
    let blocks = BlockList::from_json(&json, "blocks.json")
        .unwrap()
        .resolve(&sim.samples, "blocks.json")
        .unwrap();
    let explicit = calibrate(&sim.samples, &sim.meta, Some(blocks), &opts).unwrap();
    assert!(explicit.passed(), "{}", explicit.report.summary());
    let (a, b) = (&detected.profile, &explicit.profile);
    for i in 0..3 {
        assert!((a.gyroscope.k[i][i] - b.gyroscope.k[i][i]).abs() < 2e-4);
        assert!((a.gyroscope.b[i] - b.gyroscope.b[i]).abs() < 0.01);
        assert!((a.accelerometer.b[i] - b.accelerometer.b[i]).abs() < 0.001);
    }
    // A block declared about the wrong axis is caught.
    let mut wrong = BlockList::from_json(&json, "b.json").unwrap();
    let k = wrong.blocks.iter().position(|b| b.kind == BlockKind::Rotation).unwrap();
    wrong.blocks[k].axis = Some(Axis::X);
    let blocks = wrong.resolve(&sim.samples, "b.json").unwrap();
    let cal = calibrate(&sim.samples, &sim.meta, Some(blocks), &opts).unwrap();
    assert!(!cal.passed());
    assert!(
        codes(&cal.report).contains(&ReasonCode::BlockMismatch),
        "{}",
        cal.report.summary()
    );
}

#[test]
fn soft_iron_is_fitted_on_request_and_flagged_otherwise() {
    let mut cfg = SessionConfig {
        seed: 11,
        ..SessionConfig::default()
    };
    cfg.errors.mag_s = [[1.18, 0.06, 0.0], [0.06, 0.88, 0.03], [0.0, 0.03, 0.97]];
    let sim = simulate_session(&cfg);
    let plain = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    assert!(
        codes(&plain.report).contains(&ReasonCode::MagFitResidual),
        "{}",
        plain.report.summary()
    );
    assert!(!plain.report.verdict.magnetometer_passed);
    let soft = calibrate(
        &sim.samples,
        &sim.meta,
        None,
        &CalibrationOptions {
            soft_iron: true,
            ..CalibrationOptions::default()
        },
    )
    .unwrap();
    assert!(soft.report.verdict.magnetometer_passed, "{}", soft.report.summary());
    let m = soft.profile.magnetometer.unwrap();
    for i in 0..3 {
        assert!((m.b_ut[i] - cfg.errors.mag_b_ut[i]).abs() < 1.0, "{:?}", m.b_ut);
    }
    assert!(m.soft_iron.is_some());
    let q = soft.report.magnetometer.as_ref().unwrap();
    assert_eq!(q.applied, "ellipsoid");
    assert!(q.sphere.is_some() && q.ellipsoid.is_some());
}

#[test]
fn a_device_without_magnetometer_needs_no_free_rotation() {
    let mut steps = protocol(10.0);
    steps.retain(|s| !matches!(s, Step::FreeRotation { .. }));
    let sim = simulate_session(&SessionConfig {
        steps,
        magnetometer: false,
        seed: 9,
        ..SessionConfig::default()
    });
    let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    assert!(
        cal.passed() && cal.report.verdict.reasons.is_empty(),
        "{}",
        cal.report.summary()
    );
    assert!(cal.report.magnetometer.is_none());
}

#[test]
fn bias_drifting_during_the_session_does_not_spoil_the_scale() {
    let mut cfg = SessionConfig {
        seed: 13,
        ..SessionConfig::default()
    };
    // ~0.4 °/s over the ~4.5-minute session.
    cfg.errors.gyr_b_drift_dps_per_s = [0.0015, -0.0005, 0.0015];
    let sim = simulate_session(&cfg);
    let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    assert!(
        codes(&cal.report).contains(&ReasonCode::BiasUnstable),
        "{}",
        cal.report.summary()
    );
    assert!(cal.passed(), "{}", cal.report.summary());
    for i in 0..3 {
        let gs = cal.profile.gyroscope.k[i][i] / sim.truth.gyroscope.k[i][i] - 1.0;
        assert!(gs.abs() < 0.001, "axis {i}: {:.4} %", gs * 100.0);
    }
}

/// A 30-minute recording of a sensor lying flat whose z bias ramps 0 → 0.5 °/s, turned back
/// and forth about z (net zero) for 20 s of every minute: the true heading ends where it began.
fn drifting_recording() -> crate::source::VecSource {
    let rate_hz = 50.0;
    let n = (1800.0 * rate_hz) as usize;
    let samples = (0..n)
        .map(|k| {
            let t = k as f64 / rate_hz;
            let bias = 0.5 * t / 1800.0;
            let in_minute = t % 60.0;
            let w = if in_minute >= 40.0 {
                60.0 * (2.0 * std::f64::consts::PI * (in_minute - 40.0) / 10.0).sin()
            } else {
                0.0
            };
            crate::sample::Sample {
                t_s: t,
                acc_g: [0.0, 0.0, 1.0],
                gyr_dps: [0.0, 0.0, w + bias],
                mag_ut: None,
            }
        })
        .collect();
    crate::source::VecSource::new(
        crate::recording::RecordingMeta {
            source: "drifting".into(),
            has_gyroscope: true,
            ..Default::default()
        },
        samples,
    )
}

#[test]
fn the_pipeline_tracks_a_drifting_bias_and_reports_the_drift() {
    use crate::pipeline::{AnalysisConfig, GyroBiasMode, NoObserver, analyze};
    let run = |mode| {
        let cfg = AnalysisConfig {
            method: Some(crate::orientation::Method::Imu),
            gyro_bias: Some(mode),
            ..AnalysisConfig::default()
        };
        analyze(&mut drifting_recording(), &cfg, &mut NoObserver).unwrap()
    };
    let off = run(GyroBiasMode::Off);
    let track = run(GyroBiasMode::Track);
    let auto = run(GyroBiasMode::Auto);
    let end = |r: &crate::report::AnalysisReport| *r.heading.deg.last().unwrap();
    // Uncorrected, the ramp integrates to 0.25 °/s × 1800 s = 450°.
    assert!((end(&off).abs() - 450.0).abs() < 10.0, "off: {}", end(&off));
    assert!(end(&track).abs() < 5.0, "track: {}", end(&track));
    assert_eq!(track.method.gyro_bias.mode, "track");
    assert_eq!(track.method.gyro_bias.rest_windows, 30);
    // The last rest estimate is the ramp at the last rest's middle (1760 s): 0.489 °/s.
    assert!(
        (track.method.gyro_bias.max_drift_dps - 0.489).abs() < 0.01,
        "{:?}",
        track.method.gyro_bias
    );
    // The running mean of mode "auto" follows too, lagging by its memory.
    assert!(
        (0.3..0.51).contains(&auto.method.gyro_bias.max_drift_dps),
        "{:?}",
        auto.method.gyro_bias
    );
    assert_eq!(off.method.gyro_bias.max_drift_dps, 0.0);
    // Every sample still comes out once, delay or not.
    assert_eq!(track.input.samples, off.input.samples);
}

#[test]
fn analysis_warns_about_a_forced_profile_from_a_failed_session() {
    use crate::pipeline::{AnalysisConfig, NoObserver, analyze};
    let mut steps = protocol(10.0);
    steps.retain(|s| *s != Step::Place(Face::new(Axis::X, false)));
    let sim = simulate_session(&SessionConfig {
        steps,
        magnetometer: false,
        ..SessionConfig::default()
    });
    let failed = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
    assert!(!failed.passed());
    let warned = |profile| {
        let cfg = AnalysisConfig {
            method: Some(crate::orientation::Method::Imu),
            calibration: Some(profile),
            ..AnalysisConfig::default()
        };
        let r = analyze(&mut drifting_recording(), &cfg, &mut NoObserver).unwrap();
        r.input.warnings.iter().any(|w| w.kind == "calibration_failed_checks")
    };
    assert!(warned(failed.profile));
    let good = simulate_session(&SessionConfig {
        magnetometer: false,
        ..SessionConfig::default()
    });
    let ok = calibrate(&good.samples, &good.meta, None, &CalibrationOptions::default()).unwrap();
    assert!(ok.passed());
    assert!(!warned(ok.profile));
}

/// `rotometer simulate --calibration-session-out` (docs/simulator.md): the session of a
/// scenario's device ([`crate::sim::Scenario::calibration_session`]) has that device's errors,
/// so `calibrate` recovers the scenario's true errors within the tolerances above, and the
/// recording analysed with the profile has a magnetometer that reads the Earth's field (the
/// session once simulated the default cube device, gyroscope bias (2.38, −0.99,
/// −0.09) °/s and hard iron (−18, 32, −7) µT, against the walk's (2.28, −0.64, −0.13) and
/// (12.5, −24, 8.3), and the analysis warned `magnetometer_unreliable`).
#[test]
fn a_scenarios_calibration_session_recovers_its_own_device() {
    use crate::pipeline::{AnalysisConfig, NoObserver, analyze};
    use crate::sim::{SimOptions, SimSource, preset};
    let walk = preset("walk").unwrap();
    let mut other = walk.clone();
    other.seed = 9;
    other.sensor.gyroscope.b = [-3.1, 1.7, 0.4];
    other.sensor.gyroscope.k[1][1] = 0.992;
    other.sensor.accelerometer.b = [-0.03, 0.012, -0.02];
    other.sensor.magnetometer.b = [30.0, 5.0, -20.0];
    for sc in [walk, other] {
        let sim = simulate_session(&sc.calibration_session());
        let cal = calibrate(&sim.samples, &sim.meta, None, &CalibrationOptions::default()).unwrap();
        let rep = &cal.report;
        assert!(rep.verdict.passed, "seed {}:\n{}", sc.seed, rep.summary());
        assert!(rep.verdict.magnetometer_passed, "seed {}:\n{}", sc.seed, rep.summary());
        let (p, t) = (&cal.profile, &sc.sensor.to_profile());
        for i in 0..3 {
            let gs = p.gyroscope.k[i][i] / t.gyroscope.k[i][i] - 1.0;
            assert!(gs.abs() < 0.001, "gyro scale axis {i}: {:.4} %", gs * 100.0);
            let gb = p.gyroscope.b[i] - t.gyroscope.b[i];
            assert!(gb.abs() < 0.02, "gyro bias axis {i}: {gb} °/s ({:?})", p.gyroscope.b);
            let ab = p.accelerometer.b[i] - t.accelerometer.b[i];
            assert!(ab.abs() < 0.002, "accel bias axis {i}: {} mg", ab * 1000.0);
            let as_ = p.accelerometer.k[i][i] / t.accelerometer.k[i][i] - 1.0;
            assert!(as_.abs() < 0.002, "accel scale axis {i}: {:.4} %", as_ * 100.0);
            let mb = p.magnetometer.unwrap().b_ut[i] - t.magnetometer.unwrap().b_ut[i];
            assert!(mb.abs() < 1.0, "mag hard iron axis {i}: {mb} µT ({:?})", p.magnetometer);
        }
        let mut src = SimSource::new(&sc, SimOptions::default()).unwrap();
        let cfg = AnalysisConfig {
            calibration: Some(cal.profile.clone()),
            ..AnalysisConfig::default()
        };
        let report = analyze(&mut src, &cfg, &mut NoObserver).unwrap();
        assert!(
            report
                .input
                .warnings
                .iter()
                .all(|w| w.kind != "magnetometer_unreliable"),
            "{:?}",
            report.input.warnings
        );
    }
}
