//! Walking detection and turn counting with ambulation on, on everything annotated: the shared
//! lower-back recordings (HA_001, HA_002, the AX6 copy of HA_001 Test 11 and its converter CSV)
//! against INDIP and Stereophoto, the AX3 walk of 610 steps, the synthetic day and the
//! simulated gaits and activities. Per recording and pooled per group; docs/ambulation.md
//! quotes its output.
//!
//! `cargo run --release -p rotometer-core --example walking_eval [-- PARAMS.json]`
//! (the optional file holds `AmbulationParams`; missing fields take their defaults).

#[path = "../tests/support/corpus.rs"]
mod corpus;
#[path = "../tests/support/mobilised.rs"]
mod mobilised;

use rotometer_core::ambulation::evaluation::report::{EvaluationOptions, evaluate_report, evaluate_segments};
use rotometer_core::ambulation::evaluation::{SampleScores, TurnScores, WalkingReference, sample_wise};
use rotometer_core::ambulation::{AmbulationParams, detect_segments};
use rotometer_core::pipeline::{NoObserver, analyze};
use rotometer_core::recording::RecordingMeta;
use rotometer_core::source::VecSource;
use std::collections::BTreeMap;

#[derive(Default, Clone, Copy)]
struct Pool {
    indip: Option<SampleScores>,
    stereo: Option<SampleScores>,
    turns: TurnScores,
    /// The turns with ambulation off (real recordings).
    turns_off: TurnScores,
    nonwalk_ref_s: f64,
    nonwalk_det_s: f64,
}

fn add(a: Option<SampleScores>, b: SampleScores) -> Option<SampleScores> {
    Some(a.map(|a| a.add(&b)).unwrap_or(b))
}

fn scores(s: &rotometer_core::ambulation::evaluation::SampleWise) -> SampleScores {
    SampleScores {
        tp_s: s.tp_s,
        fp_s: s.fp_s,
        fn_s: s.fn_s,
    }
}

fn prf(s: Option<SampleScores>) -> String {
    match s {
        Some(s) if s.tp_s + s.fn_s > 0.0 => format!("{:.3} {:.3} {:.3}", s.precision(), s.recall(), s.f1()),
        Some(s) => format!("  –     –     –   (no reference walking; {:.1} s detected)", s.fp_s),
        None => "  (not covered)  ".into(),
    }
}

fn main() {
    let params: AmbulationParams = match std::env::args().nth(1) {
        Some(p) => serde_json::from_str(&std::fs::read_to_string(&p).expect("params file")).expect("params JSON"),
        None => AmbulationParams::default(),
    };
    let config = corpus::config(&params);
    let opts = EvaluationOptions::default();
    let mut groups: BTreeMap<&str, Pool> = BTreeMap::new();
    println!(
        "recording | P R F1 vs INDIP | P R F1 vs Stereophoto | bouts matched/ref (INDIP) | Stereophoto turns ≥80° found | 90° precision | non-walking s/min | counts 90 L/R"
    );
    for a in corpus::ANNOTATED {
        let report = corpus::analyse(a.file, a.mapping, &config);
        let (ri, rs) = (
            corpus::reference(&a, Some("INDIP")),
            corpus::reference(&a, Some("Stereophoto")),
        );
        let indip = evaluate_report(&report, &ri, opts);
        let stereo = evaluate_report(&report, &rs, opts);
        // A standard without a bout in a walking trial did not cover it (HA_002 Test 5: the
        // subject walks, INDIP has nothing, Stereophoto has nothing in Trial 1): not scored.
        let (has_i, has_s) = (!ri.walking_bouts.is_empty(), !rs.walking_bouts.is_empty());
        // Non-walking: farther than the margin from the bouts of both standards.
        let both = WalkingReference {
            standard: None,
            walking_bouts: indip
                .bouts
                .matched
                .iter()
                .map(|m| m.reference)
                .chain(indip.bouts.missed.iter().copied())
                .chain(corpus::reference(&a, Some("Stereophoto")).walking_bouts)
                .collect(),
            turns: vec![],
        };
        let nw = evaluate_report(&report, &both, opts).non_walking;
        let t = stereo.turns.unwrap_or_default();
        let q = report.counts["90"];
        // The same turns with ambulation off: what the heading finds without the gate.
        let off_config = rotometer_core::pipeline::AnalysisConfig {
            ambulation: rotometer_core::ambulation::AmbulationMode::Off,
            ..config.clone()
        };
        let off = corpus::analyse(a.file, a.mapping, &off_config);
        let t_off = evaluate_report(&off, &rs, opts).turns.unwrap_or_default();
        println!(
            "{:<34} | {} | {} | {}/{} | {}/{} | {}/{} | {:.2} | {}/{}",
            a.name,
            prf(has_i.then(|| scores(&indip.sample_wise))),
            prf(has_s.then(|| scores(&stereo.sample_wise))),
            indip.bouts.matched.len(),
            indip.bouts.matched.len() + indip.bouts.missed.len(),
            t.found,
            t.reference,
            t.true_events,
            t.events,
            nw.detected_s_per_min,
            q.left,
            q.right
        );
        for s in &report.segments {
            print!(" [{:.1}–{:.1} {}]", s.start_s, s.end_s, s.steps.unwrap_or(0));
        }
        println!();
        if t.reference > 0 {
            println!(
                "   ambulation off: Stereophoto turns found {}/{}, 90° precision {}/{}",
                t_off.found, t_off.reference, t_off.true_events, t_off.events
            );
        }
        if let Some(it) = indip.turns {
            println!(
                "   INDIP turns ≥80° found {}/{}, 90° precision {}/{}",
                it.found, it.reference, it.true_events, it.events
            );
        }
        let g = groups.entry(a.group).or_default();
        if has_i {
            g.indip = add(g.indip, scores(&indip.sample_wise));
        }
        if has_s {
            g.stereo = add(g.stereo, scores(&stereo.sample_wise));
        }
        g.turns = g.turns.add(&t);
        g.turns_off = g.turns_off.add(&t_off);
        if has_i || has_s {
            g.nonwalk_ref_s += nw.reference_s;
            g.nonwalk_det_s += nw.detected_s;
        }
    }
    synthetic_day(&params, &mut groups);
    simulated(&params, &mut groups);
    println!(
        "\nPOOLED per group | P R F1 vs INDIP | P R F1 vs Stereophoto | turns found | 90° precision | non-walking s/min"
    );
    let mut all = Pool::default();
    for (name, g) in &groups {
        print_pool(name, g);
        if *name == "HA_001" || *name == "HA_002" {
            all.indip = g.indip.map(|s| all.indip.map(|a| a.add(&s)).unwrap_or(s));
            all.stereo = g.stereo.map(|s| all.stereo.map(|a| a.add(&s)).unwrap_or(s));
            all.turns = all.turns.add(&g.turns);
            all.turns_off = all.turns_off.add(&g.turns_off);
            all.nonwalk_ref_s += g.nonwalk_ref_s;
            all.nonwalk_det_s += g.nonwalk_det_s;
        }
    }
    print_pool("REAL (HA_001 + HA_002)", &all);
    ax3_610(&params);
}

fn print_pool(name: &str, g: &Pool) {
    let off = if g.turns_off.reference > 0 {
        format!(
            " | ambulation off: {}/{} ({:.2}), {}/{} ({:.2})",
            g.turns_off.found,
            g.turns_off.reference,
            g.turns_off.found_share(),
            g.turns_off.true_events,
            g.turns_off.events,
            g.turns_off.precision()
        )
    } else {
        String::new()
    };
    println!(
        "{name:<30} | {} | {} | {}/{} ({:.2}) | {}/{} ({:.2}) | {:.2}{off}",
        prf(g.indip),
        prf(g.stereo),
        g.turns.found,
        g.turns.reference,
        g.turns.found_share(),
        g.turns.true_events,
        g.turns.events,
        g.turns.precision(),
        if g.nonwalk_ref_s > 0.0 {
            g.nonwalk_det_s / g.nonwalk_ref_s * 60.0
        } else {
            0.0
        }
    );
}

/// The synthetic day (core/src/sim/day.rs): walking, a turn on the spot, sitting, a car ride,
/// the sensor on a table, non-wear.
fn synthetic_day(params: &AmbulationParams, groups: &mut BTreeMap<&str, Pool>) {
    let (samples, truth) = rotometer_core::sim::day::day(50.0, 7);
    let meta = RecordingMeta {
        source: "synthetic-day".into(),
        has_gyroscope: true,
        ..RecordingMeta::default()
    };
    let mut src = VecSource::new(meta, samples);
    let report = analyze(&mut src, &corpus::config(params), &mut NoObserver).unwrap();
    let reference = WalkingReference {
        standard: None,
        walking_bouts: {
            let w = &truth.walking;
            vec![(w[0].0, w[1].1), w[2], w[3]]
        },
        turns: truth
            .walking_turns
            .iter()
            .map(|&(s, e, a)| rotometer_core::ambulation::evaluation::ReferenceTurn {
                start_s: s,
                end_s: e,
                angle_deg: a,
            })
            .collect(),
    };
    let det: Vec<(f64, f64)> = report.segments.iter().map(|s| (s.start_s, s.end_s)).collect();
    let e = evaluate_segments(
        &det,
        report.input.duration_s,
        &report.turns,
        &reference,
        EvaluationOptions::default(),
    );
    let t = e.turns.unwrap_or_default();
    let s = scores(&e.sample_wise);
    println!(
        "{:<34} | {} | (truth) | {}/{} | {}/{} | {}/{} | {:.2} | {}/{}",
        "synthetic day",
        prf(Some(s)),
        e.bouts.matched.len(),
        e.bouts.matched.len() + e.bouts.missed.len(),
        t.found,
        t.reference,
        t.true_events,
        t.events,
        e.non_walking.detected_s_per_min,
        report.counts["90"].left,
        report.counts["90"].right
    );
    let g = groups.entry("synthetic").or_default();
    g.indip = add(g.indip, s);
    g.turns = g.turns.add(&t);
    g.nonwalk_ref_s += e.non_walking.reference_s;
    g.nonwalk_det_s += e.non_walking.detected_s;
}

/// The simulated gaits and non-walking activities (core/src/sim/activities.rs).
fn simulated(params: &AmbulationParams, groups: &mut BTreeMap<&str, Pool>) {
    use rotometer_core::ambulation::evaluation::ReferenceTurn;
    for case in rotometer_core::sim::activities::cases(1) {
        let meta = RecordingMeta {
            source: case.name.into(),
            has_gyroscope: true,
            ..RecordingMeta::default()
        };
        let mut src = VecSource::new(meta, case.samples);
        // The cases are in the body frame: the study's mounting of the belt sensor is given
        // (automatic detection would take the bag's tilted sensor for an upright one).
        let config = rotometer_core::pipeline::AnalysisConfig {
            mounting: "x,y,z".parse().expect("a mounting"),
            ..corpus::config(params)
        };
        let report = analyze(&mut src, &config, &mut NoObserver).unwrap();
        let reference = WalkingReference {
            standard: None,
            walking_bouts: case.truth.walking.clone(),
            turns: case
                .truth
                .turns
                .iter()
                .map(|&(s, e, a)| ReferenceTurn {
                    start_s: s,
                    end_s: e,
                    angle_deg: a,
                })
                .collect(),
        };
        let e = evaluate_report(&report, &reference, EvaluationOptions::default());
        let t = e.turns.unwrap_or_default();
        let s = scores(&e.sample_wise);
        let steps: u64 = report.segments.iter().filter_map(|s| s.steps).sum();
        println!(
            "sim {:<30} | {} | steps {steps}/{} | {}/{} | {}/{} | {:.2} | {}/{}",
            case.name,
            prf(Some(s)),
            case.truth.steps,
            t.found,
            t.reference,
            t.true_events,
            t.events,
            e.non_walking.detected_s_per_min,
            report.counts["90"].left,
            report.counts["90"].right
        );
        let g = groups
            .entry(if case.group == "gait" {
                "sim gaits"
            } else {
                "sim non-walking"
            })
            .or_default();
        if !case.truth.walking.is_empty() {
            g.indip = add(g.indip, s);
        }
        g.turns = g.turns.add(&t);
        g.nonwalk_ref_s += e.non_walking.reference_s;
        g.nonwalk_det_s += e.non_walking.detected_s;
    }
}

/// The AX3 walk of 610 steps (accelerometer only: the detector alone, no counting).
fn ax3_610(params: &AmbulationParams) {
    let (samples, _) = mobilised::load_610_steps_cwa();
    let segs = detect_segments(&samples, params.clone()).expect("valid parameters");
    let steps: u64 = segs.iter().map(|s| s.steps).sum();
    let det: Vec<(f64, f64)> = segs.iter().map(|s| (s.start_s, s.end_s)).collect();
    let cover = |a: f64, b: f64| sample_wise(&det, &[(a, b)]).tp_s / (b - a);
    println!(
        "\nAX3 610 steps: {} segments, {steps} steps (610 taken), blocks covered {:.2} / {:.2}, walking in the rest between them {:.1} s",
        segs.len(),
        cover(40.0, 200.0),
        cover(395.0, 560.0),
        sample_wise(&det, &[(210.0, 385.0)]).tp_s
    );
}
