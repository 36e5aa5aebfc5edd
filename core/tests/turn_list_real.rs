//! The whole-turn list on the shared lower-back recordings against their Stereophoto turns
//! (≥ 45°): detection, angle and duration. `cargo run --release -p rotometer-core --example
//! turn_list_eval` prints every turn; docs/turns.md gives the figures.

#[path = "support/corpus.rs"]
mod corpus;
#[path = "support/turn_list_eval.rs"]
mod turn_list_eval;

use rotometer_core::ambulation::AmbulationParams;
use turn_list_eval::{TurnListScores, score, stereophoto_turns};

#[test]
fn whole_turns_match_the_stereophoto_turns() {
    let config = corpus::config(&AmbulationParams::default());
    let mut pooled = TurnListScores::default();
    for a in corpus::ANNOTATED.iter().filter(|a| a.group != "AX6") {
        let report = corpus::analyse(a.file, a.mapping, &config);
        let text = std::fs::read_to_string(corpus::data_dir().join(a.reference)).unwrap();
        let covered = corpus::reference(a, Some("Stereophoto")).walking_bouts;
        let s = score(&report, &stereophoto_turns(&text), &covered, 45.0);
        pooled.add(&s);
        // Every listed turn is one whole turn: ≥ 45°, its direction the sign of its angle,
        // its counter level one it can have completed.
        for t in &report.turn_list {
            assert!(t.angle_deg.abs() >= 45.0 && t.duration_s > 0.0, "{}: {t:?}", a.name);
            assert_eq!(t.direction.sign(), t.angle_deg.signum(), "{}: {t:?}", a.name);
            if let Some(l) = t.level_deg {
                assert!(t.angle_deg.abs() + 20.0 >= l as f64 - 10.0, "{}: {t:?}", a.name);
            }
        }
    }
    assert!(pooled.hits + pooled.misses >= 9, "{pooled:?}");
    assert!(pooled.f1() >= 0.80, "F1 {:.3}: {pooled:?}", pooled.f1());
    assert!(
        pooled.angle_mae_deg() <= 25.0,
        "angle MAE {:.1}",
        pooled.angle_mae_deg()
    );
    assert!(
        pooled.duration_mae_s() <= 0.9,
        "duration MAE {:.2}",
        pooled.duration_mae_s()
    );
}
