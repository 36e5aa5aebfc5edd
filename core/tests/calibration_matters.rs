//! Evidence that calibration matters (the paper: calibration lowers the error rate by up to
//! 38 %): the same simulated walks along the paper-like path, analysed RAW (uncalibrated) and
//! IMU with a profile that `calibrate` computed from a simulated cube session of the *same*
//! device — the whole chain a user runs, end to end.
//!
//! Error rate per level as eq. 5 (ALGORITHM.md §8): `false / (false + true)`, where a measured
//! event is true when a ground-truth event of the same level and direction ends within
//! [`MATCH_TOL_S`] of it (each truth event matched once), false otherwise, and every unmatched
//! truth event is false (missed). Truth and measurement share one clock here, so the DTW
//! alignment of §8 (which corrects for a subject's walking speed against a map) is not needed.
//! Counting runs on all data (ambulation off), as the ground-truth events do.
//!
//! `cargo test -p rotometer-core --release --test calibration_matters -- --nocapture` prints
//! the table.

use rotometer_core::ambulation::AmbulationMode;
use rotometer_core::calibration::sim_session::{self, SessionConfig};
use rotometer_core::calibration::{CalibrationOptions, CalibrationProfile, calibrate};
use rotometer_core::counter::TurnEvent;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, GyroBiasMode, NoObserver, analyze};
use rotometer_core::sim::{SimOptions, SimSource, preset};

/// Largest distance between a measured and a true event's end time for a match, s.
const MATCH_TOL_S: f64 = 4.0;
/// Walks (subjects), as the paper's eight.
const SUBJECTS: u64 = 8;

/// (true, false) counts per level 90/180/270/360.
fn classify(measured: &[TurnEvent], truth: &[TurnEvent]) -> [(u64, u64); 4] {
    let mut out = [(0, 0); 4];
    for (li, level) in [90u32, 180, 270, 360].into_iter().enumerate() {
        let m: Vec<&TurnEvent> = measured.iter().filter(|e| e.level_deg == level).collect();
        let t: Vec<&TurnEvent> = truth.iter().filter(|e| e.level_deg == level).collect();
        let mut used = vec![false; t.len()];
        for e in &m {
            let best = t
                .iter()
                .enumerate()
                .filter(|(j, r)| !used[*j] && r.direction == e.direction && (r.end_s - e.end_s).abs() <= MATCH_TOL_S)
                .min_by(|a, b| (a.1.end_s - e.end_s).abs().total_cmp(&(b.1.end_s - e.end_s).abs()));
            match best {
                Some((j, _)) => {
                    used[j] = true;
                    out[li].0 += 1;
                }
                None => out[li].1 += 1,
            }
        }
        out[li].1 += used.iter().filter(|u| !**u).count() as u64;
    }
    out
}

/// The profile a user would get: a simulated cube session of the device, through `calibrate`.
fn profile_from_session(sensor: &rotometer_core::sim::SensorErrors, seed: u64) -> CalibrationProfile {
    let cfg = SessionConfig {
        seed,
        errors: sensor.session_errors(),
        ..SessionConfig::default()
    };
    let s = sim_session::simulate_session(&cfg);
    let opts = CalibrationOptions {
        soft_iron: true,
        ..CalibrationOptions::default()
    };
    let cal = calibrate(&s.samples, &s.meta, None, &opts).unwrap();
    assert!(cal.passed(), "{}", cal.report.summary());
    cal.profile
}

#[test]
fn calibration_lowers_the_error_rate_against_raw() {
    let mut raw = [(0u64, 0u64); 4];
    let mut raw_offset = [(0u64, 0u64); 4];
    let mut imu = [(0u64, 0u64); 4];
    for seed in 1..=SUBJECTS {
        let mut sc = preset("paper-path").unwrap();
        sc.seed = seed;
        let profile = profile_from_session(&sc.sensor, 100 + seed);
        let run = |method: Method, calibration: Option<CalibrationProfile>, gyro_bias: Option<GyroBiasMode>| {
            let mut src = SimSource::new(&sc, SimOptions::default()).unwrap();
            let cfg = AnalysisConfig {
                method: Some(method),
                calibration,
                gyro_bias,
                ambulation: AmbulationMode::Off,
                ..AnalysisConfig::default()
            };
            let report = analyze(&mut src, &cfg, &mut NoObserver).unwrap();
            (report, src.into_truth())
        };
        let (r_raw, truth) = run(Method::Raw, None, None);
        // Uncalibrated, but with the run-time offset from rest periods: what the profile adds
        // beyond the bias (scale, and the bias when the recording starts without rest).
        let (r_raw_offset, _) = run(Method::Raw, None, Some(GyroBiasMode::Auto));
        let (r_imu, _) = run(Method::Imu, Some(profile), None);
        for (acc, r) in [(&mut raw, &r_raw), (&mut raw_offset, &r_raw_offset), (&mut imu, &r_imu)] {
            for (a, c) in acc.iter_mut().zip(classify(&r.turns, &truth.events)) {
                a.0 += c.0;
                a.1 += c.1;
            }
        }
    }
    let rate = |c: (u64, u64)| 100.0 * c.1 as f64 / (c.0 + c.1).max(1) as f64;
    println!("error rate (eq. 5), {SUBJECTS} simulated walks of the paper-like path, %");
    println!("level   RAW     RAW+offset  IMU (profile from calibrate)");
    let (mut raw_all, mut imu_all, mut ro_all) = ((0, 0), (0, 0), (0, 0));
    for (li, level) in [90, 180, 270, 360].into_iter().enumerate() {
        println!(
            "{level:>4}°  {:>6.2}  {:>10.2}  {:>6.2}",
            rate(raw[li]),
            rate(raw_offset[li]),
            rate(imu[li])
        );
        raw_all = (raw_all.0 + raw[li].0, raw_all.1 + raw[li].1);
        imu_all = (imu_all.0 + imu[li].0, imu_all.1 + imu[li].1);
        ro_all = (ro_all.0 + raw_offset[li].0, ro_all.1 + raw_offset[li].1);
    }
    let (r, i) = (rate(raw_all), rate(imu_all));
    println!(
        " all   {r:>6.2}  {:>10.2}  {i:>6.2}   (RAW → IMU: relative drop {:.0} %)",
        rate(ro_all),
        100.0 * (r - i) / r
    );
    // Calibration must help clearly, overall and at every level.
    assert!(i < 0.8 * r, "calibrated {i:.2} % vs raw {r:.2} %");
    for li in 0..4 {
        assert!(rate(imu[li]) <= rate(raw[li]), "level {li}: {imu:?} vs {raw:?}");
    }
}
