//! The whole-turn list against the Stereophoto turns (≥ 45°) of the shared lower-back
//! recordings: detection F1, angle and duration errors, per recording and pooled.
//! docs/turns.md quotes its output.
//!
//! `cargo run --release -p rotometer-core --example turn_list_eval`

#[path = "../tests/support/corpus.rs"]
mod corpus;
#[path = "../tests/support/turn_list_eval.rs"]
mod turn_list_eval;

use rotometer_core::ambulation::AmbulationParams;
use turn_list_eval::{TurnListScores, score, stereophoto_turns};

fn main() {
    let config = corpus::config(&AmbulationParams::default());
    let mut pooled = TurnListScores::default();
    println!("recording                       ref  hit miss  FA    F1  angle MAE  duration MAE");
    for a in corpus::ANNOTATED.iter().filter(|a| a.group != "AX6") {
        let report = corpus::analyse(a.file, a.mapping, &config);
        let text = std::fs::read_to_string(corpus::data_dir().join(a.reference)).unwrap();
        let refs = stereophoto_turns(&text);
        let covered = corpus::reference(a, Some("Stereophoto")).walking_bouts;
        let s = score(&report, &refs, &covered, 45.0);
        println!(
            "{:<30} {:>4} {:>4} {:>4} {:>3} {:>5.2} {:>8.1}° {:>10.2} s",
            a.name,
            refs.iter().filter(|r| r.angle_deg.abs() >= 45.0).count(),
            s.hits,
            s.misses,
            s.false_alarms,
            s.f1(),
            s.angle_mae_deg(),
            s.duration_mae_s()
        );
        for t in &report.turn_list {
            println!(
                "    listed {:>7.2}–{:>7.2} s {:>+7.1}° peak {:>5.1} °/s level {:?}",
                t.start_s, t.end_s, t.angle_deg, t.peak_rate_dps, t.level_deg
            );
        }
        for r in refs.iter().filter(|r| r.angle_deg.abs() >= 45.0) {
            println!(
                "    ref    {:>7.2}–{:>7.2} s {:>+7.1}°",
                r.start_s, r.end_s, r.angle_deg
            );
        }
        pooled.add(&s);
    }
    println!(
        "pooled: {} hits, {} misses, {} false alarms: F1 {:.3}, angle MAE {:.1}°, duration MAE {:.2} s",
        pooled.hits,
        pooled.misses,
        pooled.false_alarms,
        pooled.f1(),
        pooled.angle_mae_deg(),
        pooled.duration_mae_s()
    );
}
