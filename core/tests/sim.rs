//! The simulator: determinism, physical consistency (gyroscope ↔ orientation, gravity,
//! mounting, magnetic field), ground truth, presets, writers.

use rotometer_core::counter::{CounterParams, Direction, count_turns};
use rotometer_core::formats::open_reader;
use rotometer_core::heading::HeadingTracker;
use rotometer_core::mounting::detect_vertical;
use rotometer_core::orientation::{Madgwick, Quaternion, dps_to_rad};
use rotometer_core::sample::{Vec3, norm};
use rotometer_core::sim::presets::{PAPER_REFERENCE_COUNTS, paper_path, walk};
use rotometer_core::sim::*;
use rotometer_core::source::{SampleSource, read_all};

fn ideal(mut sc: Scenario) -> Scenario {
    sc.sensor = SensorErrors::ideal();
    sc.magnetic = MagneticParams::undisturbed();
    sc
}

fn mat_vec(m: &[[f64; 3]; 3], v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// Integrates the gyroscope alone from the true initial orientation and returns the largest
/// deviation of the integrated heading change from the heading change of the true orientation
/// (same 12-vector heading definition), degrees. `exact`: the exponential map per step (tests
/// the simulator's consistency); otherwise Madgwick's filter with β = 0 (pure strapdown
/// integration with its first-order step, as the pipeline does).
fn gyro_integration_error(samples: &[SimSample], sensor_to_body: &[[f64; 3]; 3], exact: bool) -> f64 {
    let mut f = Madgwick::with_quaternion(samples[0].truth.orientation, 0.0);
    let mut h = HeadingTracker::new();
    let mut ht = HeadingTracker::new();
    let h0 = h.update(&f.q);
    let t0 = ht.update(&samples[0].truth.orientation);
    let mut worst: f64 = 0.0;
    for w in samples.windows(2) {
        let s = &w[1].sample;
        let dt = s.t_s - w[0].sample.t_s;
        let g = dps_to_rad(mat_vec(sensor_to_body, s.gyr_dps));
        if exact {
            let n = norm(g);
            f.q = f.q.mul(&Quaternion::from_axis_angle(g, n * dt)).normalized();
        } else {
            f.update_imu(g, [0.0, 0.0, 1.0], dt);
        }
        let d = (h.update(&f.q) - h0) - (ht.update(&w[1].truth.orientation) - t0);
        worst = worst.max(d.abs());
    }
    worst
}

/// The exact integration's error (asserting on the way that Madgwick's first-order integrator
/// stays close, that the truth heading is the 12-vector heading of the true orientation, and
/// that the model's yaw ψ differs from it only by the second-order tilt effect, < 1°).
fn gyro_integration_error_deg(samples: &[SimSample], sensor_to_body: &[[f64; 3]; 3]) -> f64 {
    let exact = gyro_integration_error(samples, sensor_to_body, true);
    let madgwick = gyro_integration_error(samples, sensor_to_body, false);
    assert!(madgwick < 0.5, "Madgwick β = 0 integration: {madgwick}°");
    let mut ht = HeadingTracker::new();
    let (h0, p0) = (ht.update(&samples[0].truth.orientation), samples[0].truth.yaw_deg);
    let mut gap: f64 = 0.0;
    for x in samples {
        let h = ht.update(&x.truth.orientation);
        assert_eq!(h, x.truth.heading_deg);
        gap = gap.max(((h - h0) - (x.truth.yaw_deg - p0)).abs());
    }
    assert!(gap < 1.0, "ψ vs 12-vector heading: {gap}°");
    exact
}

#[test]
fn same_seed_same_recording_and_other_seed_other_recording() {
    let sc = walk();
    let (a, ta) = simulate(&sc).unwrap();
    let (b, tb) = simulate(&sc).unwrap();
    assert_eq!(a, b);
    assert_eq!(ta, tb);
    let mut other = sc.clone();
    other.seed = 2;
    let (c, _) = simulate(&other).unwrap();
    assert_eq!(a.len(), c.len());
    assert_ne!(a[100].sample, c[100].sample);
}

#[test]
fn sensor_errors_do_not_change_the_motion() {
    let sc = walk();
    let (noisy, tn) = simulate(&sc).unwrap();
    let (clean, tc) = simulate(&ideal(sc.clone())).unwrap();
    assert_eq!(tn.events, tc.events);
    for (a, b) in noisy.iter().zip(&clean) {
        assert_eq!(a.truth.heading_deg, b.truth.heading_deg);
    }
    assert_ne!(noisy[500].sample.gyr_dps, clean[500].sample.gyr_dps);
}

#[test]
fn integrating_the_error_free_gyroscope_reproduces_the_true_heading() {
    let sc = ideal(walk());
    let (s, truth) = simulate(&sc).unwrap();
    let err = gyro_integration_error_deg(&s, &truth.mounting_matrix);
    assert!(err < 1e-4, "largest heading error {err}° over {} s", truth.duration_s);

    // Tilted mounting, timestamp jitter and 100 Hz.
    let mut sc = ideal(paper_path());
    sc.timestamp_jitter_s = 0.003;
    sc.rate_hz = 100.0;
    let (s, truth) = simulate(&sc).unwrap();
    let err = gyro_integration_error_deg(&s, &truth.mounting_matrix);
    assert!(err < 1e-4, "largest heading error {err}° over {} s", truth.duration_s);
}

#[test]
fn accelerometer_is_one_g_up_in_the_body_frame() {
    let mut sc = ideal(walk());
    sc.subject.lean_deg = 0.0;
    let (s, truth) = simulate(&sc).unwrap();
    assert_eq!(truth.mounting, "x,y,z");
    // Standing still at the start: exactly gravity.
    for x in &s[..400] {
        let a = x.clean.acc_g;
        assert!(
            a[0].abs() < 1e-9 && a[1].abs() < 1e-9 && (a[2] - 1.0).abs() < 1e-9,
            "{a:?}"
        );
    }
    // Walking: oscillating, but 1 g up on average.
    let walking: Vec<&SimSample> = s.iter().filter(|x| x.truth.ambulatory).collect();
    let n = walking.len() as f64;
    let mean: Vec<f64> = (0..3)
        .map(|k| walking.iter().map(|x| x.clean.acc_g[k]).sum::<f64>() / n)
        .collect();
    assert!(mean[0].abs() < 0.02 && mean[1].abs() < 0.02, "{mean:?}");
    assert!((mean[2] - 1.0).abs() < 0.02, "{mean:?}");
    let sd_z = (walking
        .iter()
        .map(|x| (x.clean.acc_g[2] - mean[2]).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    assert!(sd_z > 0.1 && sd_z < 0.4, "vertical gait acceleration SD {sd_z} g");
}

#[test]
fn mounting_puts_gravity_on_the_expected_sensor_axis_and_keeps_the_turn_sign() {
    for (axes, gravity_axis, sign) in [
        ("-z,y,x", 0, 1.0),
        ("y,z,x", 0, 1.0),
        ("x,-y,-z", 2, -1.0),
        ("z,x,y", 1, 1.0),
    ] {
        let mut sc = ideal(walk());
        sc.mounting = SimMounting {
            axes: axes.into(),
            misalignment_deg: [0.0; 3],
        };
        let (s, truth) = simulate(&sc).unwrap();
        let a = s[10].clean.acc_g;
        for k in 0..3 {
            let want = if k == gravity_axis { sign } else { 0.0 };
            assert!((a[k] - want).abs() < 1e-9, "{axes}: sensor acc {a:?}");
        }
        // The pipeline's auto-detection maps it back, and a left turn stays positive.
        let m = detect_vertical(a);
        assert!(mat_vec(&m.matrix, a)[2] > 0.999);
        let err = gyro_integration_error_deg(&s, &m.matrix);
        assert!(err < 1e-4, "{axes}: heading error {err}°");
        assert_eq!(truth.mounting, axes);
    }
}

#[test]
fn truth_events_are_the_counters_on_the_true_heading_and_match_the_path() {
    let sc = walk();
    let (s, truth) = simulate(&sc).unwrap();
    let t: Vec<f64> = s.iter().map(|x| x.sample.t_s).collect();
    let h: Vec<f64> = s.iter().map(|x| x.truth.heading_deg).collect();
    assert_eq!(count_turns(&t, &h, &CounterParams::default()), truth.events);
    assert_eq!(truth.heading.deg, h);

    // Each path turn, isolated by a turn the other way, gives ⌊angle / (level − 10)⌋ events
    // at each level, inside the turn, in its direction.
    assert_eq!(truth.path_turns.len(), 8);
    let mut matched = 0;
    for pt in &truth.path_turns {
        let dir = if pt.actual_deg > 0.0 {
            Direction::Left
        } else {
            Direction::Right
        };
        for level in [90u32, 180, 270, 360] {
            let expect = (pt.actual_deg.abs() / (level as f64 - 10.0)).floor() as usize;
            let got = truth
                .events
                .iter()
                .filter(|e| e.level_deg == level && e.end_s >= pt.start_s && e.end_s <= pt.end_s + 0.5)
                .inspect(|e| assert_eq!(e.direction, dir))
                .count();
            assert_eq!(got, expect, "turn {pt:?} level {level}");
            matched += got;
        }
    }
    assert_eq!(matched, truth.events.len(), "no event outside the turns");
    assert_eq!(truth.counts["90"].left, 10);
    assert_eq!(truth.counts["360"].right, 1);
}

#[test]
fn the_true_profile_undoes_the_deterministic_errors() {
    let mut sc = walk();
    for e in [
        &mut sc.sensor.accelerometer,
        &mut sc.sensor.gyroscope,
        &mut sc.sensor.magnetometer,
    ] {
        e.noise_sd = 0.0;
        e.bias_drift_sd = 0.0;
        e.resolution = 0.0;
    }
    let (s, truth) = simulate(&sc).unwrap();
    let ap = truth.calibration_profile.applier().unwrap();
    for x in &s {
        let c = ap.apply(&x.sample);
        for k in 0..3 {
            assert!((c.acc_g[k] - x.clean.acc_g[k]).abs() < 1e-9);
            assert!((c.gyr_dps[k] - x.clean.gyr_dps[k]).abs() < 1e-9);
            assert!((c.mag_ut.unwrap()[k] - x.clean.mag_ut.unwrap()[k]).abs() < 1e-9);
        }
    }
    // Without calibration the errors are there: measured − K·true is the bias.
    let (k, b) = (sc.sensor.gyroscope.k, sc.sensor.gyroscope.b);
    for x in &s {
        let kc = mat_vec(&k, x.clean.gyr_dps);
        for i in 0..3 {
            assert!((x.sample.gyr_dps[i] - kc[i] - b[i]).abs() < 1e-9);
        }
    }
    assert!(b.iter().any(|v| v.abs() > 1.0));
}

#[test]
fn realistic_errors_are_quantised_and_noisy() {
    let sc = walk();
    let (s, truth) = simulate(&sc).unwrap();
    let lsb = sc.sensor.gyroscope.resolution;
    for x in &s[..1000] {
        for v in x.sample.gyr_dps {
            assert!(
                ((v / lsb) - (v / lsb).round()).abs() < 1e-6,
                "{v} is not a multiple of {lsb}"
            );
        }
    }
    let rest = &s[50..450];
    let m = rest.iter().map(|x| x.sample.acc_g[2]).sum::<f64>() / rest.len() as f64;
    let sd = (rest.iter().map(|x| (x.sample.acc_g[2] - m).powi(2)).sum::<f64>() / rest.len() as f64).sqrt();
    assert!(sd > 0.002 && sd < 0.008, "accelerometer noise SD {sd} g");
    assert_ne!(truth.calibration_profile, truth.estimated_calibration_profile);
}

#[test]
fn magnetometer_sees_the_earth_field_and_indoor_disturbances() {
    let sc = ideal(walk());
    let (s, _) = simulate(&sc).unwrap();
    let mut still = 0;
    for x in s.iter().step_by(7) {
        let m = x.clean.mag_ut.unwrap();
        let a = x.clean.acc_g;
        assert!((norm(m) - 47.6).abs() < 1e-9);
        // Without linear acceleration, gravity and field are 90° + inclination apart.
        if (norm(a) - 1.0).abs() < 1e-12 {
            let cos = (m[0] * a[0] + m[1] * a[1] + m[2] * a[2]) / (norm(m) * norm(a));
            assert!((cos.acos().to_degrees() - (90.0 + 63.4)).abs() < 1e-6);
            still += 1;
        }
    }
    assert!(still > 100, "{still} samples without linear acceleration");
    let mut sc = paper_path();
    sc.sensor = SensorErrors::ideal();
    let (s, truth) = simulate(&sc).unwrap();
    assert!(truth.magnetic_anomalies > 50);
    let dev = |indoor: bool| {
        s.iter()
            .filter(|x| {
                truth
                    .activities
                    .iter()
                    .any(|a| a.indoor == indoor && x.sample.t_s >= a.start_s && x.sample.t_s < a.end_s)
            })
            .map(|x| (norm(x.clean.mag_ut.unwrap()) - 47.6).abs())
            .fold(0.0, f64::max)
    };
    let (indoor, outdoor) = (dev(true), dev(false));
    assert!(indoor > 15.0, "largest indoor field deviation {indoor} µT");
    assert!(outdoor < indoor, "outdoor {outdoor} µT vs indoor {indoor} µT");
}

#[test]
fn paper_path_resembles_the_papers_validation_path() {
    for seed in 1..=4 {
        let mut sc = paper_path();
        sc.seed = seed;
        let (_, t) = simulate(&sc).unwrap();
        assert!((13.0 * 60.0..16.0 * 60.0).contains(&t.duration_s), "{} s", t.duration_s);
        assert!((900.0..1100.0).contains(&t.distance_m), "{} m", t.distance_m);
        for (level, left, right) in PAPER_REFERENCE_COUNTS {
            let c = &t.counts[&level.to_string()];
            let tol = 3;
            assert!(
                c.left.abs_diff(left) <= tol && c.right.abs_diff(right) <= tol,
                "seed {seed}, {level}°: L{} R{} vs paper L{left} R{right}",
                c.left,
                c.right
            );
        }
    }
}

#[test]
fn jittered_timestamps_increase_strictly_around_the_nominal_rate() {
    let mut sc = walk();
    sc.timestamp_jitter_s = 0.004;
    let (s, _) = simulate(&sc).unwrap();
    let p = 1.0 / sc.rate_hz;
    for w in s.windows(2) {
        let dt = w[1].sample.t_s - w[0].sample.t_s;
        assert!(dt >= 0.5 * p - 1e-12 && dt <= 1.5 * p + 1e-12, "{dt}");
    }
    let mean = (s.last().unwrap().sample.t_s - s[0].sample.t_s) / (s.len() - 1) as f64;
    assert!((mean - p).abs() < 1e-5);
    assert!(
        s.windows(2)
            .any(|w| ((w[1].sample.t_s - w[0].sample.t_s) - p).abs() > 1e-4)
    );
}

#[test]
fn csv_has_the_canonical_layout_and_reads_back_through_the_canonical_reader() {
    let sc = walk();
    let (s, _) = simulate(&sc).unwrap();
    let mut out = Vec::new();
    let (truth, bytes) = write_recording(&sc, SimOptions::default(), &mut out).unwrap();
    assert_eq!(bytes as usize, out.len());
    let text = String::from_utf8(out.clone()).unwrap();
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(
        header,
        "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut"
    );
    assert!(text.lines().any(|l| l == "# nominal_rate_hz: 50"), "{}", &text[..300]);

    // Through format detection, as `analyze` opens files (it applies the metadata comments).
    let mut reader = open_reader(std::io::Cursor::new(out), "walk.csv", None).unwrap();
    let back = read_all(&mut reader).unwrap();
    assert_eq!(reader.meta().nominal_rate_hz, Some(50.0));
    assert_eq!(reader.meta().device_id.as_deref(), Some("sim-walk-1"));
    assert_eq!(back.len() as u64, truth.samples);
    // Half a unit of the last decimal written: t 1 ms, acc 0.1 mg, gyr 0.001 °/s, mag 0.01 µT.
    let tol = [5e-4, 5e-5, 5e-4, 5e-3].map(|t: f64| t * 1.0001);
    for (r, x) in back.iter().zip(&s) {
        let (a, b) = (r, &x.sample);
        assert!((a.t_s - b.t_s).abs() <= tol[0]);
        for k in 0..3 {
            assert!((a.acc_g[k] - b.acc_g[k]).abs() <= tol[1]);
            assert!((a.gyr_dps[k] - b.gyr_dps[k]).abs() <= tol[2]);
            assert!((a.mag_ut.unwrap()[k] - b.mag_ut.unwrap()[k]).abs() <= tol[3]);
        }
    }
    // Without magnetometer: seven columns.
    let mut sc7 = sc.clone();
    sc7.magnetometer = false;
    let mut out = Vec::new();
    write_recording(&sc7, SimOptions::default(), &mut out).unwrap();
    let mut reader = open_reader(std::io::Cursor::new(out), "walk7.csv", None).unwrap();
    let back = read_all(&mut reader).unwrap();
    assert!(!reader.meta().has_magnetometer);
    assert!(back.iter().all(|x| x.mag_ut.is_none()));
}

#[test]
fn sim_source_streams_the_same_samples_and_keeps_the_truth() {
    let sc = walk();
    let (s, truth) = simulate(&sc).unwrap();
    let mut src = SimSource::new(&sc, SimOptions::default()).unwrap();
    assert_eq!(src.meta().nominal_rate_hz, Some(50.0));
    let got = read_all(&mut src).unwrap();
    assert_eq!(got.len(), s.len());
    assert!(got.iter().zip(&s).all(|(a, b)| *a == b.sample));
    assert_eq!(src.into_truth(), truth);
}

#[test]
fn scenarios_round_trip_through_json_and_bad_ones_are_refused_with_the_field() {
    for name in ["walk", "day24h", "paper-path"] {
        let sc = preset(name).unwrap();
        let text = serde_json::to_string_pretty(&sc).unwrap();
        assert_eq!(Scenario::from_json(&text).unwrap(), sc, "{name}");
    }
    let text = serde_json::to_string(&walk()).unwrap();
    let typo = text.replacen("\"rate_hz\"", "\"rate_hertz\"", 1);
    assert!(Scenario::from_json(&typo).unwrap_err().contains("rate_hertz"));
    let mut sc = walk();
    sc.rate_hz = 0.0;
    assert_eq!(Simulator::new(&sc, SimOptions::default()).unwrap_err().field, "rate_hz");
    let mut sc = walk();
    sc.mounting.axes = "x,y,-z".into();
    assert_eq!(
        Simulator::new(&sc, SimOptions::default()).unwrap_err().field,
        "mounting.axes"
    );
    let mut sc = walk();
    sc.sensor.gyroscope.k = [[0.0; 3]; 3];
    assert_eq!(
        Simulator::new(&sc, SimOptions::default()).unwrap_err().field,
        "sensor.gyroscope.k"
    );
    let minimal = r#"{"name":"m","seed":3,"path":[{"kind":"walk","duration_s":5},{"kind":"turn","angle_deg":-90}]}"#;
    let sc = Scenario::from_json(minimal).unwrap();
    let (s, t) = simulate(&sc).unwrap();
    assert!(s.len() > 250);
    assert_eq!(t.counts["90"].right, 1);
}

#[test]
fn a_whole_day_streams_with_realistic_walking_time() {
    let sc = preset("day24h").unwrap();
    let mut sim = Simulator::new(
        &sc,
        SimOptions {
            truth_heading_rate_hz: Some(1.0),
        },
    )
    .unwrap();
    assert_eq!(sim.len(), 24 * 3600 * 50);
    let mut n = 0u64;
    let mut last = -1.0;
    let mut walking = 0u64;
    while let Some(s) = sim.next_sample() {
        assert!(s.sample.t_s > last);
        last = s.sample.t_s;
        walking += s.truth.ambulatory as u64;
        n += 1;
    }
    let truth = sim.finish();
    assert_eq!(n, 24 * 3600 * 50);
    assert_eq!(truth.heading.deg.len(), 24 * 3600);
    let hours = walking as f64 / 50.0 / 3600.0;
    assert!((1.0..2.5).contains(&hours), "{hours} h walking");
    assert!((truth.ambulatory_s / 3600.0 - hours).abs() < 0.01);
    assert!(truth.events.len() > 300, "{} turn events", truth.events.len());
}

/// The heading kept for the truth of a long recording is bounded by the decimation.
#[test]
fn truth_heading_is_decimated_when_asked() {
    let sc = walk();
    let sim = Simulator::new(
        &sc,
        SimOptions {
            truth_heading_rate_hz: Some(5.0),
        },
    )
    .unwrap();
    let n = sim.len();
    let t = sim.finish();
    assert_eq!(t.heading.rate_hz, 5.0);
    assert_eq!(t.heading.deg.len() as u64, n.div_ceil(10));
}
