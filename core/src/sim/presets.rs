//! Ready-made scenarios: `walk` (a short demonstration), `day24h` (a whole day, for the
//! benchmark and the ambulation work) and `paper-path` (modelled on the paper's validation
//! path).

use super::gait::Subject;
use super::magnetic::MagneticParams;
use super::noise::{Stream, rng};
use super::scenario::{DEFAULT_RATE_HZ, PathElement, Posture, SCENARIO_SCHEMA_VERSION, Scenario, Side, SimMounting};
use super::sensor_errors::{CalibrationResiduals, SensorErrors};
use rand::RngExt;

/// The names `preset` accepts.
pub const PRESET_NAMES: [&str; 3] = ["walk", "day24h", "paper-path"];

/// A preset by name.
pub fn preset(name: &str) -> Option<Scenario> {
    match name {
        "walk" => Some(walk()),
        "day24h" => Some(day24h()),
        "paper-path" => Some(paper_path()),
        _ => None,
    }
}

/// Small helpers to write paths readably.
#[derive(Debug, Default)]
pub struct PathBuilder {
    pub elements: Vec<PathElement>,
}

impl PathBuilder {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn walk_s(&mut self, s: f64) -> &mut Self {
        self.push(PathElement::Walk {
            duration_s: Some(s),
            distance_m: None,
        })
    }
    pub fn walk_m(&mut self, m: f64) -> &mut Self {
        self.push(PathElement::Walk {
            duration_s: None,
            distance_m: Some(m),
        })
    }
    /// A walking turn (corner), degrees, positive = left.
    pub fn turn(&mut self, deg: f64) -> &mut Self {
        self.push(PathElement::Turn {
            angle_deg: deg,
            on_spot: false,
            duration_s: None,
            rate_dps: None,
        })
    }
    /// A turn on the spot.
    pub fn spot(&mut self, deg: f64) -> &mut Self {
        self.push(PathElement::Turn {
            angle_deg: deg,
            on_spot: true,
            duration_s: None,
            rate_dps: None,
        })
    }
    pub fn pause(&mut self, s: f64, posture: Posture) -> &mut Self {
        self.push(PathElement::Pause { duration_s: s, posture })
    }
    pub fn door(&mut self, side: Side) -> &mut Self {
        self.push(PathElement::Door {
            side,
            angle_deg: None,
            duration_s: None,
        })
    }
    pub fn stairs(&mut self, steps: u32, up: bool) -> &mut Self {
        self.push(PathElement::Stairs { steps, up })
    }
    pub fn indoors(&mut self) -> &mut Self {
        self.push(PathElement::Indoors)
    }
    pub fn outdoors(&mut self) -> &mut Self {
        self.push(PathElement::Outdoors)
    }
    pub fn push(&mut self, e: PathElement) -> &mut Self {
        self.elements.push(e);
        self
    }
    pub fn build(&mut self) -> Vec<PathElement> {
        std::mem::take(&mut self.elements)
    }
}

fn base(name: &str, description: &str, path: Vec<PathElement>) -> Scenario {
    Scenario {
        schema_version: SCENARIO_SCHEMA_VERSION,
        name: name.into(),
        description: description.into(),
        seed: 1,
        rate_hz: DEFAULT_RATE_HZ,
        duration_s: None,
        timestamp_jitter_s: 0.0,
        start_heading_deg: 0.0,
        magnetometer: true,
        subject: Subject::default(),
        sensor: SensorErrors::resense(),
        calibration_residuals: CalibrationResiduals::default(),
        mounting: SimMounting::default(),
        magnetic: MagneticParams::default(),
        path,
    }
}

/// About 2.5 minutes: stand, then left and right turns of 90, 180, 270 and 360° (the 90 and
/// 180 walking, the 270 and 360 on the spot), each in the opposite direction of the one before
/// so every turn is counted on its own, and a short sit. Outdoors (weak magnetic anomalies),
/// a ReSense-like device mounted upright.
pub fn walk() -> Scenario {
    let mut p = PathBuilder::new();
    p.pause(10.0, Posture::Stand).walk_s(12.0);
    for (deg, spot) in [
        (90.0, false),
        (-90.0, false),
        (180.0, false),
        (-180.0, false),
        (270.0, true),
        (-270.0, true),
        (360.0, true),
        (-360.0, true),
    ] {
        if spot {
            p.spot(deg);
        } else {
            p.turn(deg);
        }
        p.walk_s(8.0);
    }
    p.pause(3.0, Posture::Stand)
        .pause(20.0, Posture::Sit)
        .pause(3.0, Posture::Stand)
        .walk_s(10.0)
        .pause(5.0, Posture::Stand);
    base(
        "walk",
        "A short walk with left and right turns of 90, 180, 270 and 360 degrees",
        p.build(),
    )
}

/// The paper's reference counts on its validation path (ALGORITHM.md §8): (left, right) at
/// 90°, 180°, 270° and 360°.
pub const PAPER_REFERENCE_COUNTS: [(u32, u64, u64); 4] = [(90, 45, 34), (180, 17, 13), (270, 11, 7), (360, 7, 4)];

/// A path modelled on the paper's validation path (ETH Zurich central campus): about 1 km in
/// about 15 minutes, through and around buildings, with doors, two stairwells and indoor
/// magnetic disturbances.
///
/// Construction. The eight counters turn runs of same-direction quarter turns into counts: a
/// run of n quarter turns gives n / ⌊n/2⌋ / ⌊n/3⌋ / ⌊n/4⌋ events at 90/180/270/360° (for n ≤ 7).
/// Right runs 4×4, 3×3, 2×2, 5×1 reproduce the paper's right counts exactly (34/13/7/4); left
/// runs 7×4, 4×3, 4×1 give 44/18/11/7 against the paper's 45/17/11/7 — the closest that
/// alternating left and right runs of whole quarter turns allow. Runs of four are walked round a
/// building block or up/down a stairwell (two 180° landing turns); a run of two is a U-turn at
/// a corridor's end. Leg lengths are fixed (drawn once from seed 2015), so the *map* is the same
/// for every subject; the scenario seed only changes the subject's variability, corner cutting,
/// door rotations, the magnetic anomalies and the sensor noise. The counts the path actually
/// yields for a given subject are in the ground truth (`counts`).
pub fn paper_path() -> Scenario {
    // Runs in walking order, alternating left (even) and right (odd).
    let left = [4, 1, 3, 4, 1, 4, 3, 4, 1, 4, 3, 4, 1, 3, 4];
    let right = [1, 3, 2, 4, 1, 1, 3, 4, 2, 1, 4, 3, 1, 4];
    let mut r = rng(2015, Stream::Preset);
    let mut p = PathBuilder::new();
    p.outdoors().pause(10.0, Posture::Stand);
    let mut indoor = false;
    // Runs after which the subject enters or leaves a building (through a door).
    let transitions = [3, 7, 11, 15, 19, 23, 26];
    // Runs of four walked as stairwells (up, then later down).
    let stairwells = [(6, true), (21, false)];
    let leg = |r: &mut rand_chacha::ChaCha8Rng, indoor: bool| {
        centi(if indoor {
            r.random_range(4.5..12.5)
        } else {
            r.random_range(8.5..21.5)
        })
    };
    for j in 0..left.len() + right.len() {
        let (n, sign) = if j % 2 == 0 {
            (left[j / 2], 1.0)
        } else {
            (right[j / 2], -1.0)
        };
        if let Some(&(_, up)) = stairwells.iter().find(|(k, _)| *k == j && n == 4) {
            // Stairwell: flight, 180° landing turn, flight, 180° turn into the corridor.
            p.walk_m(leg(&mut r, indoor));
            for _ in 0..2 {
                p.stairs(11, up).turn(sign * 180.0);
            }
        } else if n == 2 {
            // U-turn at a corridor's end.
            p.walk_m(leg(&mut r, indoor)).turn(sign * 180.0);
        } else {
            for _ in 0..n {
                p.walk_m(leg(&mut r, indoor)).turn(sign * 90.0);
            }
        }
        if transitions.contains(&j) {
            p.walk_m(leg(&mut r, indoor));
            // Pulling a door open turns the trunk; on the paper's path mostly to the left.
            p.door(if j % 3 == 0 { Side::Right } else { Side::Left });
            indoor = !indoor;
            if indoor {
                p.indoors();
            } else {
                p.outdoors();
            }
        }
    }
    p.walk_m(leg(&mut r, indoor)).pause(5.0, Posture::Stand);
    let mut sc = base(
        "paper-path",
        "Modelled on the paper's ~1 km, 15 min validation path: corners, U-turns, stairwells, doors, indoor magnetic disturbances",
        p.build(),
    );
    // Subjects cut corners (the paper: turns of "slightly less than 90°").
    sc.subject.corner_cut_mean_deg = 3.0;
    sc.subject.corner_cut_sd_deg = 3.0;
    // Belt clip with the sensor's +x axis up, tilted a few degrees (never exactly vertical).
    sc.mounting = SimMounting {
        axes: "-z,y,x".into(),
        misalignment_deg: [2.0, -4.0, 0.0],
    };
    sc
}

/// A 24-hour day at 50 Hz: sleep (lying) until 07:00 with a short walk at night, then walking
/// bouts (indoors and outdoors, with 90° and 180° turns, occasional full turns on the spot and
/// doors), standing pauses and long sitting periods until 23:00, then lying again. About
/// 1.5 hours of walking, the order of an adult's daily walking time (~7000–10 000 steps/day at
/// ~1.9 steps/s). Built from seed 24 so the day is the same every time.
pub fn day24h() -> Scenario {
    let mut r = rng(24, Stream::Preset);
    let mut p = PathBuilder::new();
    let hour = 3600.0;
    p.indoors().pause(3.5 * hour, Posture::Lie);
    // Night: up for the bathroom.
    p.pause(5.0, Posture::Sit).pause(3.0, Posture::Stand);
    walking_bout(&mut p, &mut r, 40.0);
    p.pause(3.0, Posture::Stand).pause(5.0, Posture::Sit);
    p.pause(3.5 * hour - 64.0, Posture::Lie);
    let mut t = 7.0 * hour;
    let mut indoor = true;
    while t < 23.0 * hour {
        let roll: f64 = r.random();
        if roll < 0.5 {
            let dur = centi((r.random_range(2.3f64..5.8)).exp()); // 10 s … 5.5 min, median ~35 s
            if r.random::<f64>() < 0.3 {
                p.door(if r.random::<bool>() { Side::Left } else { Side::Right });
                indoor = !indoor;
                if indoor {
                    p.indoors();
                } else {
                    p.outdoors();
                }
                t += 3.0;
            }
            t += walking_bout(&mut p, &mut r, dur);
        } else if roll < 0.75 {
            let d = centi(r.random_range(5.0..90.0));
            p.pause(d, Posture::Stand);
            t += d;
        } else {
            let d = centi(r.random_range(5.0..60.0) * 60.0);
            p.pause(2.0, Posture::Stand)
                .pause(d, Posture::Sit)
                .pause(2.0, Posture::Stand);
            t += d + 4.0;
        }
    }
    p.pause(2.0, Posture::Sit).pause(2.0 * hour, Posture::Lie);
    let mut sc = base(
        "day24h",
        "A 24-hour day: sleep, walking bouts with turns, standing, sitting",
        p.build(),
    );
    sc.duration_s = Some(24.0 * hour);
    sc
}

/// Appends a walking bout of about `dur_s` with a turn every 5–25 s; returns its duration
/// estimate, s.
fn walking_bout(p: &mut PathBuilder, r: &mut rand_chacha::ChaCha8Rng, dur_s: f64) -> f64 {
    let mut t = 0.0;
    while t < dur_s {
        let leg = centi(r.random_range(5.0..25.0f64).min(dur_s - t + 2.0));
        p.walk_s(leg);
        t += leg;
        if t >= dur_s {
            break;
        }
        let sign = if r.random::<bool>() { 1.0 } else { -1.0 };
        let u: f64 = r.random();
        if u < 0.7 {
            p.turn(sign * 90.0);
            t += 1.5;
        } else if u < 0.85 {
            p.turn(sign * 45.0);
            t += 0.8;
        } else if u < 0.96 {
            p.spot(sign * 180.0);
            t += 2.0;
        } else {
            p.spot(sign * 360.0);
            t += 4.0;
        }
    }
    t
}

/// Rounds to two decimals (cm, cs): preset values read well and survive a JSON round trip
/// exactly.
fn centi(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}
