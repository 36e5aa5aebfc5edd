//! The hand-written Madgwick filter against the `ahrs` crate 0.8 (Madgwick's 2011 algorithm,
//! itself checked against Python's `ahrs` package to ~1e-12°), on the same inputs and the same
//! fixed sample period, for random and realistic sequences of several hundred samples.

use ahrs::Ahrs;
use nalgebra_ahrs::{Quaternion as NQuat, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotometer_core::orientation::{Madgwick, Quaternion};
use rotometer_core::sample::Vec3;

/// Largest component difference allowed between the two filters.
const TOL: f64 = 1e-9;

fn nv(v: Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn to_ours(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion::new(q.w, q.i, q.j, q.k)
}

fn oracle(q0: Quaternion, dt_s: f64, beta: f64) -> ahrs::Madgwick<f64> {
    let q = UnitQuaternion::from_quaternion(NQuat::new(q0.w, q0.x, q0.y, q0.z));
    ahrs::Madgwick::new_with_quat(dt_s, beta, q)
}

fn max_diff(a: Quaternion, b: Quaternion) -> f64 {
    [a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z]
        .iter()
        .fold(0.0f64, |m, d| m.max(d.abs()))
}

/// One input sample: gyroscope (rad/s), accelerometer (g), magnetometer (µT).
type Input = (Vec3, Vec3, Vec3);

/// Random inputs: rates up to ±4 rad/s, accelerometer and magnetometer of random direction
/// and norm (no relation to the orientation: the correction works hard every step).
fn random_inputs(seed: u64, n: usize) -> Vec<Input> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v = |lo: f64, hi: f64| -> Vec3 {
        [
            rng.random_range(lo..hi),
            rng.random_range(lo..hi),
            rng.random_range(lo..hi),
        ]
    };
    (0..n).map(|_| (v(-4.0, 4.0), v(-1.5, 1.5), v(-60.0, 60.0))).collect()
}

/// The true orientation of the realistic walk at time `t` (s).
fn truth(t: f64) -> Quaternion {
    // Yaw: a left turn of 90° between 2 and 3 s, a right one of 180° between 4.5 and 6 s,
    // plus trunk sway; pitch and roll sway at step frequency.
    let ramp = |t0: f64, t1: f64| ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let yaw = (90.0 * ramp(2.0, 3.0) - 180.0 * ramp(4.5, 6.0) + 4.0 * (2.0 * t).sin()).to_radians();
    let pitch = (6.0 + 3.0 * (11.0 * t).sin()).to_radians();
    let roll = (2.5 * (5.5 * t).sin()).to_radians();
    let qz = Quaternion::from_axis_angle([0.0, 0.0, 1.0], yaw);
    let qy = Quaternion::from_axis_angle([0.0, 1.0, 0.0], pitch);
    let qx = Quaternion::from_axis_angle([1.0, 0.0, 0.0], roll);
    qz.mul(&qy).mul(&qx)
}

/// Realistic inputs: a body walking with yaw turns and gait sway, sensed with noise. Gravity
/// and the earth field (48 µT, inclination 64°) are rotated into the body frame of the true
/// orientation; the gyroscope is the true body rate.
fn realistic_inputs(seed: u64, n: usize, dt_s: f64) -> Vec<Input> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let inc = 64f64.to_radians();
    let m_earth = [48.0 * inc.cos(), 0.0, -48.0 * inc.sin()];
    (0..n)
        .map(|i| {
            let t = i as f64 * dt_s;
            let (q0, q1) = (truth(t - dt_s), truth(t));
            // Body rate from the orientation change: q1 = q0 ⊗ exp(ω dt / 2).
            let d = q0.conjugate().mul(&q1);
            let k = 2.0 / dt_s * d.w.signum();
            let gyr = [
                d.x * k + rng.random_range(-0.01..0.01),
                d.y * k + rng.random_range(-0.01..0.01),
                d.z * k + rng.random_range(-0.01..0.01),
            ];
            let inv = q1.conjugate();
            let g = inv.rotate([0.0, 0.0, 1.0]);
            let m = inv.rotate(m_earth);
            let acc = [
                g[0] + 0.2 * (11.0 * t).sin() + rng.random_range(-0.02..0.02),
                g[1] + 0.05 * (5.5 * t).cos() + rng.random_range(-0.02..0.02),
                g[2] + 0.3 * (11.0 * t).cos() + rng.random_range(-0.02..0.02),
            ];
            let mag = [
                m[0] + rng.random_range(-1.0..1.0),
                m[1] + rng.random_range(-1.0..1.0),
                m[2] + rng.random_range(-1.0..1.0),
            ];
            (gyr, acc, mag)
        })
        .collect()
}

fn random_start(seed: u64) -> Quaternion {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    Quaternion::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalized()
}

/// Runs both filters over `inputs` and returns the largest difference seen at any step.
fn compare(inputs: &[Input], q0: Quaternion, dt_s: f64, beta: f64, marg: bool) -> f64 {
    let mut ours = Madgwick::with_quaternion(q0, beta);
    let mut theirs = oracle(ours.q, dt_s, beta);
    let mut worst = 0.0f64;
    for &(g, a, m) in inputs {
        if marg {
            ours.update_marg(g, a, m, dt_s);
            theirs.update(&nv(g), &nv(a), &nv(m)).unwrap();
        } else {
            ours.update_imu(g, a, dt_s);
            theirs.update_imu(&nv(g), &nv(a)).unwrap();
        }
        worst = worst.max(max_diff(ours.q, to_ours(&theirs.quat)));
    }
    worst
}

#[test]
fn imu_matches_ahrs_on_random_sequences() {
    for seed in 0..8 {
        let inputs = random_inputs(seed, 600);
        for (dt_s, beta) in [(0.02, 0.03), (0.01, 0.1), (1.0 / 256.0, 1.0)] {
            let worst = compare(&inputs, random_start(seed), dt_s, beta, false);
            assert!(worst < TOL, "seed {seed} dt {dt_s} beta {beta}: {worst:e}");
        }
    }
}

#[test]
fn marg_matches_ahrs_on_random_sequences() {
    for seed in 0..8 {
        let inputs = random_inputs(100 + seed, 600);
        for (dt_s, beta) in [(0.02, 0.03), (0.01, 0.1), (1.0 / 256.0, 1.0)] {
            let worst = compare(&inputs, random_start(seed), dt_s, beta, true);
            assert!(worst < TOL, "seed {seed} dt {dt_s} beta {beta}: {worst:e}");
        }
    }
}

#[test]
fn both_modes_match_ahrs_on_a_realistic_walk() {
    for (dt_s, beta) in [(0.02, 0.03), (0.01, 0.03), (0.02, 1.0)] {
        let inputs = realistic_inputs(7, (8.0 / dt_s) as usize, dt_s);
        for marg in [false, true] {
            for q0 in [Quaternion::IDENTITY, random_start(3)] {
                let worst = compare(&inputs, q0, dt_s, beta, marg);
                assert!(worst < TOL, "dt {dt_s} beta {beta} marg {marg}: {worst:e}");
            }
        }
    }
}

/// MAG mode (gyroscope forced to zero, β = 1) is the same update with a zero rate.
#[test]
fn mag_mode_matches_ahrs() {
    let inputs: Vec<Input> = realistic_inputs(11, 400, 0.02)
        .into_iter()
        .map(|(_, a, m)| ([0.0; 3], a, m))
        .collect();
    let worst = compare(&inputs, Quaternion::IDENTITY, 0.02, 1.0, true);
    assert!(worst < TOL, "{worst:e}");
}

/// The realistic MARG run also converges to the truth, so the oracle comparison is not
/// between two equally wrong filters (a guard against both sharing a convention error).
#[test]
fn marg_converges_to_the_true_orientation() {
    let dt_s = 0.02;
    let inputs = realistic_inputs(5, 1000, dt_s);
    // Start 20° off in yaw and 10° off in tilt; β = 0.1 rad/s corrects ~6°/s at most.
    let start = Quaternion::from_axis_angle([0.0, 0.0, 1.0], 20f64.to_radians())
        .mul(&Quaternion::from_axis_angle([1.0, 0.0, 0.0], 10f64.to_radians()));
    let mut f = Madgwick::with_quaternion(start, 0.1);
    for (i, &(g, a, m)) in inputs.iter().enumerate() {
        f.update_marg(g, a, m, dt_s);
        let t = i as f64 * dt_s;
        if t < 15.0 {
            continue;
        }
        let (est, tru) = (f.q, truth(t));
        let yaw = |q: Quaternion| {
            let fwd = q.rotate([1.0, 0.0, 0.0]);
            fwd[1].atan2(fwd[0]).to_degrees()
        };
        let yaw_err = yaw(est) - yaw(tru);
        assert!(yaw_err.abs() < 2.5, "t {t}: yaw error {yaw_err}");
        let (ue, ut) = (
            est.conjugate().rotate([0.0, 0.0, 1.0]),
            tru.conjugate().rotate([0.0, 0.0, 1.0]),
        );
        let tilt_err = (ue[0] * ut[0] + ue[1] * ut[1] + ue[2] * ut[2])
            .min(1.0)
            .acos()
            .to_degrees();
        assert!(tilt_err < 3.0, "t {t}: tilt error {tilt_err}");
    }
}

/// Single steps from random states, including huge ones (β·dt up to 3, where the filter
/// sums the next norm directly instead of expanding it): each agrees with the oracle to
/// rounding. (Sequences of such steps are chaotic — each one overshoots — so they are
/// compared one step at a time.)
#[test]
fn single_steps_match_ahrs_at_any_step_size() {
    let inputs = random_inputs(31, 3000);
    for (i, &(g, a, m)) in inputs.iter().enumerate() {
        let q0 = random_start(i as u64);
        let dt_s = [0.001, 0.02, 0.1, 0.5][i % 4];
        let beta = [0.03, 1.0, 6.0][i % 3];
        for marg in [false, true] {
            let worst = compare(&[(g, a, m)], q0, dt_s, beta, marg);
            assert!(worst < 1e-13, "step {i} dt {dt_s} beta {beta} marg {marg}: {worst:e}");
        }
    }
}

/// Assigning `q` between steps restarts the filter there (the internal un-normalised state
/// follows), as the oracle restarted from the same quaternion does.
#[test]
fn assigning_q_restarts_the_filter_there() {
    let dt_s = 0.02;
    let inputs = realistic_inputs(13, 600, dt_s);
    let mut ours = Madgwick::new(0.03);
    for &(g, a, m) in &inputs[..300] {
        ours.update_marg(g, a, m, dt_s);
    }
    let restart = random_start(21);
    ours.q = Quaternion::new(2.0 * restart.w, 2.0 * restart.x, 2.0 * restart.y, 2.0 * restart.z);
    let mut theirs = oracle(restart, dt_s, 0.03);
    for &(g, a, m) in &inputs[300..] {
        ours.update_marg(g, a, m, dt_s);
        theirs.update(&nv(g), &nv(a), &nv(m)).unwrap();
        assert!(max_diff(ours.q, to_ours(&theirs.quat)) < TOL);
    }
}

// --- unusable accelerometer / magnetometer samples ---------------------------------------

fn assert_finite_unit(q: Quaternion) {
    assert!(
        q.w.is_finite() && q.x.is_finite() && q.y.is_finite() && q.z.is_finite(),
        "{q:?}"
    );
    assert!((q.norm() - 1.0).abs() < 1e-12, "{q:?}");
}

const BAD: [Vec3; 5] = [
    [0.0, 0.0, 0.0],
    [f64::NAN, 0.0, 1.0],
    [0.0, f64::INFINITY, 0.0],
    [f64::NEG_INFINITY, 1.0, 1.0],
    [f64::NAN, f64::NAN, f64::NAN],
];

/// A bad accelerometer skips the correction: the result is exactly the oracle's gyroscope-only
/// integration (ahrs itself refuses such a sample and does not move at all).
#[test]
fn unusable_accelerometer_skips_the_correction() {
    let q0 = random_start(1);
    let g = [0.3, -1.2, 2.0];
    for bad in BAD {
        for marg in [false, true] {
            let mut ours = Madgwick::with_quaternion(q0, 0.5);
            let mut theirs = oracle(ours.q, 0.02, 0.5);
            if marg {
                ours.update_marg(g, bad, [20.0, 1.0, -40.0], 0.02);
            } else {
                ours.update_imu(g, bad, 0.02);
            }
            theirs.update_gyro(&nv(g));
            assert_finite_unit(ours.q);
            assert!(max_diff(ours.q, to_ours(&theirs.quat)) < 1e-15, "{bad:?} marg {marg}");
        }
    }
}

/// A bad magnetometer in MARG falls back to the IMU update (exactly the oracle's IMU step).
#[test]
fn unusable_magnetometer_falls_back_to_imu() {
    let q0 = random_start(2);
    let (g, a) = ([0.3, -1.2, 2.0], [0.1, 0.2, 0.95]);
    for bad in BAD {
        let mut ours = Madgwick::with_quaternion(q0, 0.5);
        let mut theirs = oracle(ours.q, 0.02, 0.5);
        ours.update_marg(g, a, bad, 0.02);
        theirs.update_imu(&nv(g), &nv(a)).unwrap();
        assert_finite_unit(ours.q);
        assert!(max_diff(ours.q, to_ours(&theirs.quat)) < 1e-15, "{bad:?}");
    }
}

/// Long runs with interspersed bad samples stay finite and unit, and agree with the oracle
/// fed the equivalent calls (gyro-only / IMU) on those samples.
#[test]
fn interspersed_bad_samples_never_produce_nan() {
    let dt_s = 0.01;
    let mut inputs = realistic_inputs(9, 800, dt_s);
    for (i, s) in inputs.iter_mut().enumerate() {
        if i % 7 == 3 {
            s.1 = BAD[i % BAD.len()];
        }
        if i % 11 == 5 {
            s.2 = BAD[(i / 3) % BAD.len()];
        }
    }
    let mut ours = Madgwick::new(0.1);
    let mut theirs = oracle(ours.q, dt_s, 0.1);
    for &(g, a, m) in &inputs {
        ours.update_marg(g, a, m, dt_s);
        let acc_ok = a.iter().all(|v| v.is_finite()) && a != [0.0; 3];
        let mag_ok = m.iter().all(|v| v.is_finite()) && m != [0.0; 3];
        match (acc_ok, mag_ok) {
            (false, _) => {
                theirs.update_gyro(&nv(g));
            }
            (true, false) => {
                theirs.update_imu(&nv(g), &nv(a)).unwrap();
            }
            (true, true) => {
                theirs.update(&nv(g), &nv(a), &nv(m)).unwrap();
            }
        }
        assert_finite_unit(ours.q);
        assert!(max_diff(ours.q, to_ours(&theirs.quat)) < TOL);
    }
}

/// A non-finite gyroscope sample or `dt` leaves the state unchanged instead of poisoning it.
#[test]
fn non_finite_gyroscope_or_dt_keeps_the_state() {
    let q0 = random_start(4);
    for (g, dt) in [
        ([f64::NAN, 0.0, 0.0], 0.02),
        ([0.1, 0.2, 0.3], f64::NAN),
        ([f64::INFINITY, 0.0, 0.0], 0.02),
    ] {
        let mut f = Madgwick::with_quaternion(q0, 0.03);
        f.update_imu(g, [0.0, 0.0, 1.0], dt);
        assert_eq!(f.q, q0.normalized());
        f.update_marg(g, [0.0, 0.0, 1.0], [20.0, 0.0, -40.0], dt);
        assert_eq!(f.q, q0.normalized());
    }
}
