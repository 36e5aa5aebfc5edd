//! Initialisation of the orientation filter (ALGORITHM.md §3): the start orientation maps
//! gravity to earth +z and magnetic north to earth x, and a filter started from the first second
//! of data does not lose an early turn to convergence.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotometer_core::counter::{CounterParams, Direction, count_turns};
use rotometer_core::heading::HeadingTracker;
use rotometer_core::orientation::{Method, OrientationFilter, Quaternion, dps_to_rad, initial_orientation};
use rotometer_core::sample::{Sample, Vec3};

fn rot(axis: Vec3, deg: f64) -> Quaternion {
    Quaternion::from_axis_angle(axis, deg.to_radians())
}

fn unit(v: Vec3) -> Vec3 {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

fn random_q(rng: &mut ChaCha8Rng) -> Quaternion {
    Quaternion::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalized()
}

/// Earth field: 48 µT, inclination 64° (pointing north and down).
fn earth_field() -> Vec3 {
    let inc = 64f64.to_radians();
    [48.0 * inc.cos(), 0.0, -48.0 * inc.sin()]
}

#[test]
fn gravity_maps_to_up_and_north_to_earth_x() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2000 {
        let truth = random_q(&mut rng);
        let inv = truth.conjugate();
        let acc = inv.rotate([0.0, 0.0, 0.97]);
        let mag = inv.rotate(earth_field());
        let q = initial_orientation(acc, Some(mag));
        let up = q.rotate(unit(acc));
        assert!(
            (up[2] - 1.0).abs() < 1e-12 && up[0].abs() < 1e-9 && up[1].abs() < 1e-9,
            "{up:?}"
        );
        let north = q.rotate(mag);
        assert!(north[1].abs() < 1e-9 && north[0] > 0.0, "{north:?}");
        // Gravity and field fix the orientation completely: it is the truth (up to sign).
        let d = q.conjugate().mul(&truth);
        assert!(d.w.abs() > 1.0 - 1e-12, "{q:?} vs {truth:?}");
    }
}

#[test]
fn without_magnetometer_body_forward_sets_heading_zero() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..2000 {
        let truth = random_q(&mut rng);
        let acc = truth.conjugate().rotate([0.0, 0.0, 1.02]);
        let q = initial_orientation(acc, None);
        let up = q.rotate(unit(acc));
        assert!((up[2] - 1.0).abs() < 1e-12, "{up:?}");
        let fwd = q.rotate([1.0, 0.0, 0.0]);
        if fwd[2].abs() < 0.99 {
            assert!(fwd[1].abs() < 1e-9 && fwd[0] > 0.0, "{fwd:?}");
        }
    }
}

#[test]
fn degenerate_inputs_give_a_valid_orientation() {
    assert_eq!(initial_orientation([0.0; 3], None), Quaternion::IDENTITY);
    assert_eq!(initial_orientation([f64::NAN, 0.0, 1.0], None), Quaternion::IDENTITY);
    // Body x straight up (as the shared real sample's sensor): still gravity → up.
    for acc in [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]] {
        for mag in [None, Some([0.0; 3]), Some([f64::INFINITY, 0.0, 0.0]), Some(acc)] {
            let q = initial_orientation(acc, mag);
            assert!((q.norm() - 1.0).abs() < 1e-12);
            assert!((q.rotate(acc)[2] - 1.0).abs() < 1e-12, "{acc:?} {mag:?}");
        }
    }
}

/// Samples of a body tilted by `tilt` (about body x) and facing `yaw0` degrees, at rest for
/// `rest_s`, then turning left by `turn_deg` at 60°/s about earth z, then at rest; 50 Hz.
fn turn_recording(tilt_deg: f64, yaw0_deg: f64, rest_s: f64, turn_deg: f64, total_s: f64) -> Vec<Sample> {
    let dt = 0.02;
    let rate_dps = 60.0;
    let yaw = |t: f64| yaw0_deg + ((t - rest_s) * rate_dps).clamp(0.0, turn_deg);
    let truth = |t: f64| rot([0.0, 0.0, 1.0], yaw(t)).mul(&rot([1.0, 0.0, 0.0], tilt_deg));
    (0..(total_s / dt) as usize)
        .map(|i| {
            let t = i as f64 * dt;
            let q = truth(t);
            let inv = q.conjugate();
            // Earth-frame rate over the step (t−dt, t], expressed in the body frame.
            let w_earth = (yaw(t) - yaw(t - dt)) / dt;
            Sample {
                t_s: t,
                acc_g: inv.rotate([0.0, 0.0, 1.0]),
                gyr_dps: inv.rotate([0.0, 0.0, w_earth]),
                mag_ut: Some(inv.rotate(earth_field())),
            }
        })
        .collect()
}

/// Runs filter → heading → counters; returns (heading change, 90° left count, 90° right count).
fn run(samples: &[Sample], method: Method, initialise: bool) -> (f64, usize, usize) {
    let mut f = OrientationFilter::new(method, method.default_beta());
    if initialise {
        assert!(f.initialise_from_samples(samples));
    }
    let mut h = HeadingTracker::new();
    let mut t_s = Vec::new();
    let mut heading = Vec::new();
    let mut prev_t = samples[0].t_s;
    for s in samples {
        let q = f.update(s, dps_to_rad(s.gyr_dps), s.t_s - prev_t);
        prev_t = s.t_s;
        t_s.push(s.t_s);
        heading.push(h.update(&q));
    }
    let events = count_turns(&t_s, &heading, &CounterParams::default());
    let count = |d| events.iter().filter(|e| e.level_deg == 90 && e.direction == d).count();
    (
        heading[heading.len() - 1] - heading[0],
        count(Direction::Left),
        count(Direction::Right),
    )
}

/// A 90° left turn right after one second of rest, with the body tilted 40°: initialised from
/// that second, the filter sees the whole turn (one 90° left event); started at identity it
/// believes the body upright, turns about the wrong axis and the turn is lost.
#[test]
fn initialised_filter_keeps_an_early_turn() {
    let samples = turn_recording(40.0, 150.0, 1.0, 90.0, 5.0);
    for method in [Method::Imu, Method::Marg] {
        let (turned, left, right) = run(&samples, method, true);
        assert!((turned - 90.0).abs() < 1.0, "{method}: turned {turned}");
        assert_eq!((left, right), (1, 0), "{method}");
        let (turned_id, left_id, _) = run(&samples, method, false);
        assert_eq!(left_id, 0, "{method}: from identity the turn reads {turned_id}°");
    }
}

/// The start-up window is the first second only, and unusable samples in it are skipped.
#[test]
fn initialisation_uses_the_first_second_and_skips_bad_samples() {
    let mut samples = turn_recording(25.0, 0.0, 1.0, 90.0, 3.0);
    samples[3].acc_g = [f64::NAN, 0.0, 0.0];
    samples[4].mag_ut = Some([f64::INFINITY, 0.0, 0.0]);
    // After the first second the data would claim the body is upside down.
    for s in samples.iter_mut().skip(50) {
        s.acc_g = [0.0, 0.0, -1.0];
    }
    let mut f = OrientationFilter::new(Method::Marg, 0.03);
    assert!(f.initialise_from_samples(&samples));
    let want = rot([1.0, 0.0, 0.0], 25.0);
    assert!(
        f.quaternion().conjugate().mul(&want).w.abs() > 1.0 - 1e-9,
        "{:?}",
        f.quaternion()
    );
    // No usable accelerometer sample: nothing changes.
    let mut g = OrientationFilter::new(Method::Imu, 0.03);
    let bad = vec![
        Sample {
            acc_g: [f64::NAN; 3],
            ..Sample::default()
        };
        10
    ];
    assert!(!g.initialise_from_samples(&bad));
    assert!(!g.initialise_from_samples(&[]));
    assert_eq!(g.quaternion(), Quaternion::IDENTITY);
}
