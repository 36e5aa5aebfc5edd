//! The twelve-vector heading against analytic rotations (ALGORITHM.md §4): yaw sweeps at tilts
//! up to and beyond ±90° (upside down), vector switching without jumps, unwrapping over many
//! turns, and the upside-down sign rule (left = counter-clockwise seen from above, positive).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotometer_core::heading::{HeadingTracker, PHI_RAD};
use rotometer_core::orientation::Quaternion;
use rotometer_core::sample::Vec3;

const X: Vec3 = [1.0, 0.0, 0.0];
const Y: Vec3 = [0.0, 1.0, 0.0];
const Z: Vec3 = [0.0, 0.0, 1.0];

/// Tilts of the test sweeps, degrees: upright, tilted, nearly lying, lying, beyond ±90°
/// (upside down at 180°).
const TILTS_DEG: [f64; 10] = [0.0, 30.0, 60.0, 89.0, 90.0, 120.0, 170.0, 180.0, -45.0, -135.0];

fn rot(axis: Vec3, deg: f64) -> Quaternion {
    Quaternion::from_axis_angle(axis, deg.to_radians())
}

/// Orientation `Rz(yaw) ⊗ R_axis(tilt)`: a body tilted about its own `axis`, then turned
/// about earth z.
fn yawed(yaw_deg: f64, axis: Vec3, tilt_deg: f64) -> Quaternion {
    rot(Z, yaw_deg).mul(&rot(axis, tilt_deg))
}

/// Rotation angle (degrees) taking orientation `a` to orientation `b`.
fn angle_between(a: &Quaternion, b: &Quaternion) -> f64 {
    let d = a.conjugate().mul(b);
    let v = (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
    (2.0 * v.atan2(d.w.abs())).to_degrees()
}

fn wrap180(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// Feeds a yaw schedule at a fixed tilt, checks that every increment equals the yaw step and
/// returns the total heading change.
fn sweep(axis: Vec3, tilt_deg: f64, yaws: &[f64]) -> f64 {
    let mut t = HeadingTracker::new();
    let first = t.update(&yawed(yaws[0], axis, tilt_deg));
    let mut prev = first;
    for w in yaws.windows(2) {
        let h = t.update(&yawed(w[1], axis, tilt_deg));
        let (got, want) = (h - prev, w[1] - w[0]);
        assert!(
            (got - want).abs() < 1e-9,
            "axis {axis:?} tilt {tilt_deg}: increment {got} for a yaw step of {want}"
        );
        prev = h;
    }
    prev - first
}

/// A yaw schedule: 720° left in 3° steps, 1080° right in 7.5° steps, a slow 1° wobble.
fn schedule() -> Vec<f64> {
    let mut v: Vec<f64> = (0..=240).map(|i| 17.0 + 3.0 * i as f64).collect();
    let top = *v.last().unwrap();
    v.extend((1..=144).map(|i| top - 7.5 * i as f64));
    let bottom = *v.last().unwrap();
    v.extend((1..=200).map(|i| bottom + (i as f64 * 0.3).sin()));
    v
}

#[test]
fn yaw_sweeps_at_every_tilt_match_the_yaw_exactly() {
    let yaws = schedule();
    let diag = [std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2, 0.0];
    for axis in [X, Y, diag] {
        for tilt in TILTS_DEG {
            let got = sweep(axis, tilt, &yaws);
            let total = yaws[yaws.len() - 1] - yaws[0];
            assert!(
                (got - total).abs() < 1e-7,
                "axis {axis:?} tilt {tilt}: {got} vs {total}"
            );
        }
    }
}

/// Left (counter-clockwise from above) is positive at every tilt, upside down included.
#[test]
fn counter_clockwise_from_above_is_positive_at_every_tilt() {
    for axis in [X, Y] {
        for tilt in TILTS_DEG {
            let mut t = HeadingTracker::new();
            let mut prev = t.update(&yawed(0.0, axis, tilt));
            for i in 1..=90 {
                let h = t.update(&yawed(i as f64, axis, tilt));
                assert!(h > prev, "axis {axis:?} tilt {tilt}: heading fell from {prev} to {h}");
                prev = h;
            }
            assert!((prev - t.heading_deg()).abs() < 1e-12);
        }
    }
}

/// A body lying face down (chest = body x pointing down, head = body z pointing north) that
/// rotates counter-clockwise about earth z makes a left turn: +90°.
#[test]
fn face_down_body_rotating_counter_clockwise_turns_left() {
    let prone = rot(Y, 90.0);
    assert!((prone.rotate(X)[2] + 1.0).abs() < 1e-12, "body x points down");
    assert!((prone.rotate(Z)[0] - 1.0).abs() < 1e-12, "body z points north");
    let mut t = HeadingTracker::new();
    let h0 = t.update(&prone);
    let mut h = h0;
    for i in 1..=45 {
        h = t.update(&rot(Z, 2.0 * i as f64).mul(&prone));
    }
    assert!((h - h0 - 90.0).abs() < 1e-9, "{}", h - h0);
}

/// Upside down (body z pointing down): a counter-clockwise rotation about earth z is still a
/// left turn; a rotation about the body's own +z axis is clockwise seen from above — a right
/// turn — which is what the paper's "direction reversed beyond ±90°" describes.
#[test]
fn upside_down_body_earth_and_body_rotations() {
    let inverted = rot(X, 180.0);
    assert!((inverted.rotate(Z)[2] + 1.0).abs() < 1e-12);
    let mut earth = HeadingTracker::new();
    let mut body = HeadingTracker::new();
    let (e0, b0) = (earth.update(&inverted), body.update(&inverted));
    let (mut e, mut b) = (e0, b0);
    for i in 1..=60 {
        let a = 3.0 * i as f64;
        e = earth.update(&rot(Z, a).mul(&inverted));
        b = body.update(&inverted.mul(&rot(Z, a)));
    }
    assert!((e - e0 - 180.0).abs() < 1e-9, "earth-z rotation: {}", e - e0);
    assert!((b - b0 + 180.0).abs() < 1e-9, "body-z rotation: {}", b - b0);
}

/// The heading vector in use is always (one of) the most horizontal of the twelve.
#[test]
fn the_chosen_vector_is_the_most_horizontal() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut t = HeadingTracker::new();
    for _ in 0..5000 {
        let q = Quaternion::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalized();
        t.update(&q);
        let z = |n: usize| {
            let a = n as f64 * PHI_RAD;
            q.rotate([a.cos(), a.sin(), 0.0])[2].abs()
        };
        let best = (0..12).map(z).fold(f64::INFINITY, f64::min);
        assert!(
            z(t.chosen_vector()) <= best + 1e-12,
            "{q:?}: chose {}",
            t.chosen_vector()
        );
    }
}

/// Body spinning about its own z axis while tilted about body x: the vector in use switches
/// every 30° of spin. Each vector is used while it is within ±15° of the horizontal line of
/// the transverse plane, where its azimuth is `atan(tan u · cos T)`, so one revolution adds
/// exactly `24·atan(tan 15° · cos T)` — close to the earth-vertical rotation `360°·cos T` —
/// and no step ever exceeds the true rotation by more than the chosen vector's slant allows.
#[test]
fn switching_vectors_injects_no_jumps() {
    for tilt in [0.0, 30.0, 60.0, 89.0, 120.0, 170.0] {
        let tilted = rot(X, tilt);
        let mut t = HeadingTracker::new();
        let mut prev_q = tilted;
        let mut prev = t.update(&tilted);
        let h0 = prev;
        let mut switches = 0;
        let mut chosen = t.chosen_vector();
        let steps = 3600;
        for i in 1..=steps {
            let q = tilted.mul(&rot(Z, 360.0 * i as f64 / steps as f64));
            let h = t.update(&q);
            let bound = angle_between(&prev_q, &q) / 15f64.to_radians().cos();
            assert!(
                (h - prev).abs() <= bound + 1e-9,
                "tilt {tilt}: step {} > {bound}",
                h - prev
            );
            if t.chosen_vector() != chosen {
                switches += 1;
                chosen = t.chosen_vector();
            }
            prev = h;
            prev_q = q;
        }
        let c = tilt.to_radians().cos();
        let want = 24.0 * (15f64.to_radians().tan() * c).atan().to_degrees();
        // Switches are seen at the first sample past a window's edge (0.1° of spin here); the
        // window's shift changes the sum only at second order (the azimuth curve is odd).
        assert!((prev - h0 - want).abs() < 1e-3, "tilt {tilt}: {} vs {want}", prev - h0);
        assert!((want - 360.0 * c).abs() <= 3.5, "close to the earth-vertical rotation");
        if tilt != 0.0 {
            assert!(switches >= 11, "tilt {tilt}: only {switches} switches");
        }
    }
}

/// Rolling over while lying (rotation about the horizontal body z axis): the vectors switch
/// through all twelve, yet the heading does not move.
#[test]
fn rolling_over_while_lying_does_not_change_the_heading() {
    let lying = rot(Z, 37.0).mul(&rot(Y, 90.0));
    let mut t = HeadingTracker::new();
    let h0 = t.update(&lying);
    let mut seen = [false; 6];
    for i in 1..=400 {
        let h = t.update(&lying.mul(&rot(Z, 1.3 * i as f64)));
        seen[t.chosen_vector()] = true;
        assert!((h - h0).abs() < 1e-9, "step {i}: {}", h - h0);
    }
    assert!(seen.iter().all(|&s| s), "all vectors used: {seen:?}");
}

/// Random smooth motion through every orientation: no step exceeds the true rotation angle
/// by more than the chosen vector's maximal slant (15° out of the transverse plane's
/// horizontal line) allows.
#[test]
fn random_motion_increments_are_bounded_by_the_rotation() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut q = Quaternion::IDENTITY;
    let mut w = [0.0f64; 3];
    let mut t = HeadingTracker::new();
    let mut prev = t.update(&q);
    let mut inverted_steps = 0;
    for _ in 0..40_000 {
        for c in &mut w {
            *c = (0.98 * *c + rng.random_range(-0.6..0.6)).clamp(-8.0, 8.0);
        }
        let n = q.mul(&Quaternion::from_axis_angle(w, norm(w) * 0.02));
        let h = t.update(&n);
        let bound = angle_between(&q, &n) / 15f64.to_radians().cos();
        assert!((h - prev).abs() <= bound * 1.0001 + 1e-9, "step {} > {bound}", h - prev);
        if n.rotate(Z)[2] < 0.0 {
            inverted_steps += 1;
        }
        prev = h;
        q = n;
    }
    assert!(
        inverted_steps > 4000,
        "the motion visits upside-down orientations: {inverted_steps}"
    );
}

fn norm(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Many turns stay unwrapped: 20 left and 25 right at a tilt beyond 90°.
#[test]
fn many_turns_are_unwrapped() {
    let mut t = HeadingTracker::new();
    let h0 = t.update(&yawed(0.0, Y, 120.0));
    let mut h = h0;
    for i in 1..=20 * 36 {
        h = t.update(&yawed(10.0 * i as f64, Y, 120.0));
    }
    assert!((h - h0 - 7200.0).abs() < 1e-6, "{}", h - h0);
    for i in 1..=25 * 24 {
        h = t.update(&yawed(7200.0 - 15.0 * i as f64, Y, 120.0));
    }
    assert!((h - h0 + 1800.0).abs() < 1e-6, "{}", h - h0);
}

/// The first sample sets the absolute heading: the azimuth of the body's forward (x) axis for
/// tilts about body x or y, upright or inverted (the sign rule applied to the nφ offset).
#[test]
fn the_first_sample_anchors_the_body_forward_azimuth() {
    for yaw in [0.0, 25.0, -100.0, 170.0] {
        for tilt in TILTS_DEG {
            // Tilt about body x keeps body x horizontal, at azimuth `yaw`.
            let h = HeadingTracker::new().update(&yawed(yaw, X, tilt));
            assert!(wrap180(h - yaw).abs() < 1e-9, "x tilt {tilt} yaw {yaw}: {h}");
            // Tilt about body y beyond 90° turns body x's horizontal projection backwards.
            if tilt.abs() != 90.0 {
                let want = if tilt.abs() > 90.0 { yaw + 180.0 } else { yaw };
                let h = HeadingTracker::new().update(&yawed(yaw, Y, tilt));
                assert!(wrap180(h - want).abs() < 1e-9, "y tilt {tilt} yaw {yaw}: {h} vs {want}");
            }
        }
        // Upside down and spun about the body axis: body x is at azimuth yaw − spin, whichever
        // heading vector is chosen.
        for spin in [10.0, 40.0, 75.0, 100.0, 200.0] {
            let q = rot(Z, yaw).mul(&rot(X, 180.0)).mul(&rot(Z, spin));
            let fwd = q.rotate(X);
            let want = fwd[1].atan2(fwd[0]).to_degrees();
            let h = HeadingTracker::new().update(&q);
            assert!(wrap180(h - want).abs() < 1e-9, "inverted spin {spin}: {h} vs {want}");
        }
    }
}

/// After a gap the next sample adds nothing; a non-finite orientation is ignored.
#[test]
fn gaps_and_bad_samples() {
    let mut t = HeadingTracker::new();
    t.update(&rot(Z, 10.0));
    let h = t.update(&rot(Z, 20.0));
    t.break_continuity();
    assert_eq!(t.update(&rot(Z, 120.0)), h, "no increment across a gap");
    assert!((t.update(&rot(Z, 125.0)) - h - 5.0).abs() < 1e-9, "increments resume");
    let before = t.heading_deg();
    let nan = Quaternion::new(f64::NAN, 0.0, 0.0, 1.0);
    assert_eq!(t.update(&nan), before);
    assert!(t.update(&rot(Z, 130.0)).is_finite());
}

/// `HeadingTracker::track` (filter and heading interleaved over a block) gives exactly what
/// alternating `filter.update` and `HeadingTracker::update` per sample gives, for any block
/// size, including blocks shorter than its internal lag.
#[test]
fn track_equals_per_sample_updates() {
    use rotometer_core::orientation::{Method, OrientationFilter, dps_to_rad};
    use rotometer_core::sample::Sample;
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let samples: Vec<Sample> = (0..3000)
        .map(|i| Sample {
            t_s: i as f64 * 0.02 + rng.random_range(0.0..0.004),
            acc_g: [rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3), 1.0],
            gyr_dps: [
                rng.random_range(-30.0..30.0),
                rng.random_range(-30.0..30.0),
                rng.random_range(-150.0..150.0),
            ],
            mag_ut: Some([20.0, rng.random_range(-5.0..5.0), -40.0]),
        })
        .collect();
    for method in [Method::Imu, Method::Marg] {
        let mut f = OrientationFilter::new(method, 0.03);
        let mut h = HeadingTracker::new();
        let mut prev = samples[0].t_s;
        let want: Vec<f64> = samples
            .iter()
            .map(|s| {
                let q = f.update(s, dps_to_rad(s.gyr_dps), s.t_s - prev);
                prev = s.t_s;
                h.update(&q)
            })
            .collect();
        for block in [1, 3, 7, 8, 9, 64, 1000, 3000] {
            let mut f = OrientationFilter::new(method, 0.03);
            let mut h = HeadingTracker::new();
            let mut got = Vec::new();
            let mut prev = samples[0].t_s;
            for chunk in samples.chunks(block) {
                h.track(&mut f, chunk, prev, &mut got);
                prev = chunk[chunk.len() - 1].t_s;
            }
            assert_eq!(got, want, "{method} block {block}");
        }
    }
}
