//! Prints how the walking detector agrees with the INDIP (and Stereophoto) reference bouts of
//! the shared Mobilise-D lower-back recordings.
//!
//! `cargo run --release -p rotometer-core --example ambulation_eval`

#[path = "../tests/support/mobilised.rs"]
mod mobilised;

use rotometer_core::ambulation::evaluation::{SampleScores, match_bouts, sample_wise};
use rotometer_core::ambulation::{AmbulationParams, detect_segments};

fn main() {
    ax3_610();
    let params = AmbulationParams::default();
    let zero = SampleScores {
        tp_s: 0.0,
        fp_s: 0.0,
        fn_s: 0.0,
    };
    let (mut pooled_indip, mut pooled_stereo) = (zero, zero);
    let (mut bm, mut bf, mut bmiss) = (0, 0, 0);
    for name in mobilised::RECORDINGS {
        let rec = mobilised::load(name);
        let segs = detect_segments(&rec.samples, params.clone()).expect("default parameters are valid");
        let det: Vec<(f64, f64)> = segs.iter().map(|s| (s.start_s, s.end_s)).collect();
        println!("{name}");
        for s in &segs {
            println!("  detected  {:7.2} – {:7.2} s  {:3} steps", s.start_s, s.end_s, s.steps);
        }
        for (a, b) in &rec.indip_bouts {
            println!("  INDIP     {a:7.2} – {b:7.2} s");
        }
        let si = sample_wise(&det, &rec.indip_bouts);
        let ss = sample_wise(&det, &rec.stereophoto_bouts);
        let m = match_bouts(&det, &rec.indip_bouts, 0.5);
        println!(
            "  vs INDIP: precision {:.3} recall {:.3} F1 {:.3}; bouts matched {} (IoU ≥ 0.5), false {} missed {}",
            si.precision(),
            si.recall(),
            si.f1(),
            m.matched.len(),
            m.false_positive.len(),
            m.missed.len()
        );
        println!(
            "  vs Stereophoto: precision {:.3} recall {:.3} F1 {:.3}",
            ss.precision(),
            ss.recall(),
            ss.f1()
        );
        pooled_indip = pooled_indip.add(&si);
        pooled_stereo = pooled_stereo.add(&ss);
        bm += m.matched.len();
        bf += m.false_positive.len();
        bmiss += m.missed.len();
    }
    println!(
        "POOLED vs INDIP: precision {:.3} recall {:.3} F1 {:.3}; bouts matched {bm}, false {bf}, missed {bmiss}",
        pooled_indip.precision(),
        pooled_indip.recall(),
        pooled_indip.f1()
    );
    println!(
        "POOLED vs Stereophoto: precision {:.3} recall {:.3} F1 {:.3}",
        pooled_stereo.precision(),
        pooled_stereo.recall(),
        pooled_stereo.f1()
    );
}

/// The AX3 walk of 610 steps, read by the CWA reader.
fn ax3_610() {
    let (samples, m) = mobilised::load_610_steps_cwa();
    let segs = detect_segments(&samples, AmbulationParams::default()).expect("valid");
    let steps: u64 = segs.iter().map(|s| s.steps).sum();
    let walking: f64 = segs.iter().map(|s| s.duration_s()).sum();
    println!(
        "AX3 example-610-steps: {} samples, {:.1} s, mounting {}",
        samples.len(),
        samples.last().map(|s| s.t_s).unwrap_or(0.0),
        m.describe()
    );
    for s in &segs {
        println!("  detected  {:7.2} – {:7.2} s  {:3} steps", s.start_s, s.end_s, s.steps);
    }
    println!("  walking {walking:.1} s, steps detected {steps} (truth 610)");
}
