//! The walking detector on the simulated gaits and non-walking activities
//! (`core/src/sim/activities.rs`), through the whole pipeline (IMU, ambulation on, the belt
//! mounting given): every gait is found, every turn of at least 80° gets its quarter turn,
//! no quarter turn is counted that was not made, and nothing else is walking.
//!
//! Measured (`cargo run --release -p rotometer-core --example walking_eval`): sample-wise
//! recall 0.974–1.000 and F1 0.987–0.999 per gait (the slowest, severe MS, lowest; a slow walk
//! after a brisk one 0.987), 40 of 40 turns, 59 of 59 quarter turns true, 0.00 s/min of walking
//! in every activity.

use rotometer_core::ambulation::evaluation::report::{EvaluationOptions, evaluate_report};
use rotometer_core::ambulation::evaluation::{ReferenceTurn, WalkingReference};
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::recording::RecordingMeta;
use rotometer_core::source::VecSource;

#[test]
fn simulated_gaits_are_walking_with_their_turns_and_activities_are_not() {
    let config = AnalysisConfig {
        method: Some(Method::Imu),
        mounting: "x,y,z".parse().unwrap(),
        ..AnalysisConfig::default()
    };
    for case in rotometer_core::sim::activities::cases(1) {
        let meta = RecordingMeta {
            source: case.name.into(),
            has_gyroscope: true,
            ..RecordingMeta::default()
        };
        let mut src = VecSource::new(meta, case.samples);
        let report = analyze(&mut src, &config, &mut NoObserver).unwrap();
        let reference = WalkingReference {
            standard: None,
            walking_bouts: case.truth.walking.clone(),
            turns: case
                .truth
                .turns
                .iter()
                .map(|&(start_s, end_s, angle_deg)| ReferenceTurn {
                    start_s,
                    end_s,
                    angle_deg,
                })
                .collect(),
        };
        let e = evaluate_report(&report, &reference, EvaluationOptions::default());
        println!(
            "{}: P {:.3} R {:.3} F1 {:.3}, turns {:?}, non-walking {:.2} s/min",
            case.name,
            e.sample_wise.precision,
            e.sample_wise.recall,
            e.sample_wise.f1,
            e.turns,
            e.non_walking.detected_s_per_min
        );
        if case.group == "gait" {
            assert!(
                e.sample_wise.recall >= 0.97,
                "{}: recall {:.3}",
                case.name,
                e.sample_wise.recall
            );
            assert!(e.sample_wise.f1 >= 0.98, "{}: F1 {:.3}", case.name, e.sample_wise.f1);
            let t = e.turns.unwrap();
            assert_eq!(t.found, t.reference, "{}: {t:?}", case.name);
            assert_eq!(t.true_events, t.events, "{}: {t:?}", case.name);
        } else {
            assert_eq!(e.detected_walking_s, 0.0, "{}: {:?}", case.name, report.segments);
            assert!(report.turns.is_empty(), "{}: {:?}", case.name, report.turns);
        }
    }
}

/// The streaming gate on every simulated case (turns that keep walks open and move their
/// starts back included): every sample released once, in order, with flags matching the final
/// segments, never held longer than the detector's delay bound.
#[test]
fn the_gate_stays_exact_and_within_its_delay_bound_on_every_case() {
    use rotometer_core::ambulation::{Ambulation, AmbulationParams};
    for case in rotometer_core::sim::activities::cases(2) {
        let mut amb = Ambulation::new(AmbulationParams::default()).unwrap();
        let bound = amb.detector().max_delay_s();
        let (mut released, mut worst) = (Vec::with_capacity(case.samples.len()), 0.0f64);
        for s in &case.samples {
            amb.push(s.t_s, s.acc_g, s.gyr_dps, 0.0);
            while let Some(g) = amb.pop() {
                released.push(g);
            }
            worst = worst.max(amb.gate().pending_span_s());
        }
        amb.finish();
        while let Some(g) = amb.pop() {
            released.push(g);
        }
        assert!(worst <= bound, "{}: held {worst:.2} s > {bound:.2} s", case.name);
        assert_eq!(released.len(), case.samples.len(), "{}", case.name);
        let segs = amb.segments().to_vec();
        for (g, s) in released.iter().zip(&case.samples) {
            assert_eq!(g.t_s, s.t_s, "{}", case.name);
            let inside = segs.iter().any(|seg| g.t_s >= seg.start_s && g.t_s <= seg.end_s);
            assert_eq!(g.inside, inside, "{} at {} s: {segs:?}", case.name, g.t_s);
        }
        assert_eq!(
            released.iter().filter(|g| g.segment_start).count(),
            segs.len(),
            "{}",
            case.name
        );
    }
}
