//! The pipeline on simulated recordings against the simulator's ground truth (issue 2, Tests):
//!
//! - on clean data (error-free device, undisturbed field) the counts equal the truth exactly;
//! - with realistic sensor errors and a realistic calibration profile applied, the paper's
//!   error rate (eq. 5: false / (false + true), events matched by time, same level and
//!   direction; mean over eight simulated subjects, like the paper's eight runs) stays below the
//!   paper's IMU column at every level.
//!
//! The truth events are the counters on the true heading (what a perfect orientation filter
//! would produce), so these tests measure the orientation and heading stages, not the counters.

use rotometer_core::counter::{Direction, LEVELS_DEG, TurnEvent};
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, GyroBiasMode, NoObserver, analyze};
use rotometer_core::report::AnalysisReport;
use rotometer_core::sim::presets::{paper_path, walk};
use rotometer_core::sim::{
    GroundTruth, MagneticParams, PathElement, Posture, Scenario, SensorErrors, SimOptions, SimSource, Subject,
    SubjectPopulation,
};

/// The paper's IMU column (Table 2, total turns, %), by level.
const PAPER_IMU_ERROR_PCT: [(u32, f64); 4] = [(90, 14.29), (180, 7.62), (270, 8.27), (360, 1.10)];

/// A measured and a true event match when their end times (the moment the threshold is
/// reached) are this close, s. Heading errors of a few degrees move the crossing by well under a
/// second at turning rates of 60–180 °/s; 2 s still keeps neighbouring turns apart (legs take
/// 3–16 s).
const MATCH_TOLERANCE_S: f64 = 2.0;

/// Number of simulated subjects (the paper had eight runs).
const SUBJECTS: u64 = 8;

fn run(sc: &Scenario, config: &AnalysisConfig) -> (AnalysisReport, GroundTruth) {
    let mut src = SimSource::new(sc, SimOptions::default()).unwrap();
    let report = analyze(&mut src, config, &mut NoObserver).unwrap();
    (report, src.into_truth())
}

fn clean(mut sc: Scenario) -> Scenario {
    sc.sensor = SensorErrors::ideal();
    sc.magnetic = MagneticParams::undisturbed();
    sc
}

/// True and false events at one level (both directions): matched one-to-one in time order.
fn classify(measured: &[TurnEvent], truth: &[TurnEvent], level: u32) -> (usize, usize) {
    let (mut tp, mut fals) = (0, 0);
    for dir in [Direction::Left, Direction::Right] {
        let pick = |v: &[TurnEvent]| -> Vec<f64> {
            v.iter()
                .filter(|e| e.level_deg == level && e.direction == dir)
                .map(|e| e.end_s)
                .collect()
        };
        let (m, t) = (pick(measured), pick(truth));
        let mut used = vec![false; t.len()];
        let mut j0 = 0;
        for &tm in &m {
            // Earliest unused true event within the tolerance.
            while j0 < t.len() && t[j0] < tm - MATCH_TOLERANCE_S {
                j0 += 1;
            }
            let hit = (j0..t.len())
                .take_while(|&j| t[j] <= tm + MATCH_TOLERANCE_S)
                .find(|&j| !used[j]);
            match hit {
                Some(j) => {
                    used[j] = true;
                    tp += 1;
                }
                None => fals += 1,
            }
        }
        fals += used.iter().filter(|u| !**u).count();
    }
    (tp, fals)
}

fn counts_equal(report: &AnalysisReport, truth: &GroundTruth) -> bool {
    LEVELS_DEG.iter().all(|l| {
        let (a, b) = (&report.counts[&l.to_string()], &truth.counts[&l.to_string()]);
        a.left == b.left && a.right == b.right
    })
}

#[test]
fn clean_walk_counts_equal_the_truth_exactly() {
    let (report, truth) = run(&clean(walk()), &AnalysisConfig::default());
    assert!(
        counts_equal(&report, &truth),
        "{:?}\nvs truth {:?}",
        report.counts,
        truth.counts
    );
    for level in LEVELS_DEG {
        assert_eq!(classify(&report.turns, &truth.events, level).1, 0, "level {level}");
    }
}

/// Clean here means: an error-free device, mounted as a signed axis permutation (no
/// misalignment), and no run-time gyroscope offset estimation (there is no offset to find; the
/// rest-window estimate would only pick up the subject's quiet-standing sway).
#[test]
fn clean_paper_path_counts_equal_the_truth_exactly_for_every_subject() {
    for seed in 1..=SUBJECTS {
        let mut sc = clean(paper_path());
        sc.seed = seed;
        sc.mounting.misalignment_deg = [0.0; 3];
        sc.subject = Subject {
            corner_cut_mean_deg: 3.0,
            corner_cut_sd_deg: 3.0,
            ..Subject::draw(&SubjectPopulation::default(), seed)
        };
        let config = AnalysisConfig {
            gyro_bias: Some(GyroBiasMode::Off),
            ..AnalysisConfig::default()
        };
        let (report, truth) = run(&sc, &config);
        assert!(
            counts_equal(&report, &truth),
            "seed {seed}: {:?}\nvs truth {:?}",
            report.counts,
            truth.counts
        );
    }
}

/// Mean per-subject error rate (%) at each level, for one method.
fn campaign(method: Method) -> Vec<(u32, f64)> {
    let mut rates = vec![Vec::new(); LEVELS_DEG.len()];
    for seed in 1..=SUBJECTS {
        let mut sc = paper_path();
        sc.seed = seed;
        sc.subject = Subject::draw(&SubjectPopulation::default(), seed);
        // The profile a realistic calibration session of this device gives (the truth's
        // `estimated_calibration_profile`), not the exact errors.
        let config = AnalysisConfig {
            method: Some(method),
            calibration: Some(sc.sensor.estimated_profile(&sc.calibration_residuals, sc.seed)),
            ..AnalysisConfig::default()
        };
        let (report, truth) = run(&sc, &config);
        for (i, level) in LEVELS_DEG.iter().enumerate() {
            let (tp, fals) = classify(&report.turns, &truth.events, *level);
            rates[i].push(100.0 * fals as f64 / (tp + fals).max(1) as f64);
        }
    }
    LEVELS_DEG
        .iter()
        .zip(rates)
        .map(|(l, r)| (*l, r.iter().sum::<f64>() / r.len() as f64))
        .collect()
}

#[test]
fn realistic_errors_with_calibration_stay_below_the_papers_imu_error_rates() {
    let got = campaign(Method::Imu);
    eprintln!("IMU error rates (%), mean of {SUBJECTS} subjects: {got:?}");
    for ((level, rate), (plevel, paper)) in got.iter().zip(PAPER_IMU_ERROR_PCT) {
        assert_eq!(*level, plevel);
        assert!(
            *rate < paper,
            "IMU {level}°: {rate:.2} % ≥ the paper's {paper} % (all levels: {got:?})"
        );
    }
}

/// A recording that starts lying down (a night before the first walk): the prefix holds no
/// movement, so its gravity points along the body's forward axis. The pipeline keeps watching
/// and re-decides the mounting once it has seen 30 s of movement; the walk's turns are then
/// counted exactly, and the report says that and when the mounting changed.
#[test]
fn a_recording_that_starts_lying_down_gets_its_mounting_from_the_walk() {
    let mut sc = clean(walk());
    sc.path.insert(
        0,
        PathElement::Pause {
            duration_s: 600.0,
            posture: Posture::Lie,
        },
    );
    let (report, truth) = run(&sc, &AnalysisConfig::default());
    assert_eq!(report.method.mounting, "x,y,z", "{}", report.method.mounting_source);
    assert!(
        report.method.mounting_source.contains("re-decided"),
        "{}",
        report.method.mounting_source
    );
    let w = report
        .input
        .warnings
        .iter()
        .find(|w| w.kind == "mounting_changed")
        .expect("a mounting_changed warning");
    let t = w.t_s.expect("the warning says when");
    assert!(t > 600.0 && t < 700.0, "changed at {t} s");
    assert!(
        counts_equal(&report, &truth),
        "{:?}\nvs truth {:?}",
        report.counts,
        truth.counts
    );
    // Without the re-decision the lying posture's axis would stay: the same scenario with the
    // mounting given as that axis counts nothing like the truth.
    let wrong = AnalysisConfig {
        mounting: "y,z,x".parse().unwrap(),
        ..AnalysisConfig::default()
    };
    let (bad, _) = run(&sc, &wrong);
    assert!(
        !counts_equal(&bad, &truth),
        "the wrong axis should miscount: {:?}",
        bad.counts
    );
}
