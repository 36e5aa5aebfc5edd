//! Scoring walking detection against annotated reference data: time-wise (sample-wise)
//! agreement and bout matches (`scores`), the reference file ([`reference`](mod@reference)), the reference
//! turns found by the counters ([`turns`]), and all of it for one analysis report
//! ([`report`], what `rotometer evaluate-walking` prints).

pub mod reference;
pub mod report;
mod scores;
pub mod turns;

pub use reference::{ReferenceError, ReferenceTurn, WalkingReference};
pub use report::{BoutScores, NonWalking, SampleWise, WalkingEvaluation, evaluate_report};
pub use scores::{BoutMatch, SampleScores, match_bouts, sample_wise, union};
pub use turns::{TurnScores, score_turns};
