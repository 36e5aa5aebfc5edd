//! How the simulated operator handles the cube: the protocol's steps and the habits (timing,
//! re-grips, speed, pauses, handling between blocks) that make a real session imperfect.

use crate::calibration::blocks::{Axis, Face, RotationDirection};
use crate::sample::Vec3;

/// How the human operator handles the cube. The defaults are a careful operator; the fields
/// marked *behaviour* are off by default (so default sessions stay as they were) and switched on
/// by the tests of sessions "as operators really make them" (issue 25).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operator {
    /// Tilt of the table from level, degrees (fixed for the session, random azimuth).
    pub table_tilt_deg: f64,
    /// Angle by which the sensor is glued askew on the cube, degrees (random axis).
    pub mount_misalignment_deg: f64,
    /// Rest on each face / after each rotation block, s (uniform in the range).
    pub rest_s: (f64, f64),
    /// Moving the cube to its next face, s.
    pub transition_s: (f64, f64),
    /// One hand stroke of a rotation block, degrees.
    pub stroke_deg: (f64, f64),
    /// Peak rate of a stroke, °/s.
    pub stroke_peak_dps: (f64, f64),
    /// Pause to re-grip between strokes, s.
    pub regrip_s: (f64, f64),
    /// SD of how far off the starting edge a rotation block ends, degrees.
    pub alignment_error_deg: f64,
    /// Typical tumbling rate of the free rotation per axis, °/s.
    pub free_rate_dps: f64,
    /// Hand's linear acceleration while moving the cube, g (amplitude).
    pub hand_accel_g: f64,
    /// *Behaviour* — quick re-grips with the hand on the cube: during each re-grip the cube is
    /// rocked back and forth about a random axis by up to this angle, degrees (0 = the hand
    /// lets go cleanly).
    pub regrip_wobble_deg: f64,
    /// *Behaviour* — varying speed: the share of strokes made slowly, at a peak rate in
    /// [`Operator::slow_stroke_peak_dps`] instead of [`Operator::stroke_peak_dps`].
    pub slow_stroke_share: f64,
    pub slow_stroke_peak_dps: (f64, f64),
    /// *Behaviour* — a pause inside every rotation block (hands off, long enough to be a
    /// static block), at a random whole-or-partial turn, s. `None`: no pause.
    pub pause_in_block_s: Option<(f64, f64)>,
    /// Position of the sensor from the point the cube turns about, in the cube's frame, m: its
    /// centripetal and tangential acceleration are felt while turning. Zero by default.
    pub sensor_offset_m: Vec3,
    /// *Broken session* — a cube face that is not flat: whenever the cube rests with this
    /// sensor axis up it lies tilted by this angle, degrees (random direction).
    pub uneven_face: Option<(Face, f64)>,
}

impl Default for Operator {
    fn default() -> Self {
        Self {
            table_tilt_deg: 1.0,
            mount_misalignment_deg: 1.0,
            rest_s: (3.0, 6.0),
            transition_s: (1.0, 2.0),
            stroke_deg: (120.0, 240.0),
            stroke_peak_dps: (200.0, 400.0),
            regrip_s: (0.05, 0.3),
            alignment_error_deg: 0.5,
            free_rate_dps: 120.0,
            hand_accel_g: 0.05,
            regrip_wobble_deg: 0.0,
            slow_stroke_share: 0.0,
            slow_stroke_peak_dps: (40.0, 90.0),
            pause_in_block_s: None,
            sensor_offset_m: [0.0; 3],
            uneven_face: None,
        }
    }
}

impl Operator {
    /// An operator with every habit of issue 25 switched on: re-grips with the hand on the
    /// cube (rocking it by up to 4°) that last up to 1.2 s, a third of the strokes slow
    /// (40–90 °/s) and the rest up to 550 °/s, a pause of 2.5–4 s inside every block, and the
    /// sensor 3 cm off the cube's turning point. Handling between blocks is a [`Step`]
    /// ([`Step::Handle`]), see [`handled_protocol`].
    pub fn hurried() -> Self {
        Self {
            regrip_s: (0.1, 1.2),
            regrip_wobble_deg: 4.0,
            stroke_peak_dps: (150.0, 550.0),
            slow_stroke_share: 0.33,
            pause_in_block_s: Some((2.5, 4.0)),
            sensor_offset_m: [0.02, -0.015, 0.03],
            alignment_error_deg: 1.0,
            ..Self::default()
        }
    }
}

/// Handling of the cube right before or after a rotation block, with only a short stop on the
/// table (too short for a static block) in between: the operator lifts the cube, turns it in
/// the hand about the vertical, tilts it, and sets it down at that new angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Handling {
    /// How long the cube lies still before the handling starts, s. It replaces the rest the
    /// previous step would end with; keep it under 2 s (the shortest static block) to make the
    /// handling follow the previous block with no detectable rest.
    pub pause_before_s: f64,
    /// Turn about the vertical while lifted, degrees, signed about the sensor axis that is up
    /// (positive = counter-clockwise seen from its tip).
    pub yaw_deg: f64,
    /// Largest tilt while lifted, degrees.
    pub tilt_deg: f64,
    /// How long the handling takes, s.
    pub duration_s: f64,
    /// The rest after setting the cube down, s; `None`: the operator's usual rest.
    pub rest_after_s: Option<f64>,
    /// Turn first, with the cube still level, then tilt it (the turn looks like more turning
    /// on the table until the tilt). Default order: tilt, turn, set down.
    pub yaw_first: bool,
    /// Amplitude of the hand's linear acceleration, g; `None`: the operator's usual
    /// ([`Operator::hand_accel_g`]); 0 for a lift so gentle the accelerometer does not feel it.
    pub hand_accel_g: Option<f64>,
}

impl Handling {
    /// A lift right after a block: a stop of `pause_before_s`, a turn of `yaw_deg` and a tilt
    /// of `tilt_deg` in 1.5 s, then the usual rest.
    pub fn after(pause_before_s: f64, yaw_deg: f64, tilt_deg: f64) -> Self {
        Self {
            pause_before_s,
            yaw_deg,
            tilt_deg,
            duration_s: 1.5,
            rest_after_s: None,
            yaw_first: false,
            hand_accel_g: None,
        }
    }
}

/// One step of the protocol as the operator performs it. Every step ends with a rest on the
/// table (on the face reached); when the next step is [`Step::Handle`], that rest is the
/// handling's [`Handling::pause_before_s`] instead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// Put the cube down with this sensor axis up.
    Place(Face),
    /// Turn the cube on the table about the sensor axis that is up (or down): `turns` whole
    /// turns (fractional to simulate a miscount), sense relative to that sensor axis.
    Rotate { direction: RotationDirection, turns: f64 },
    /// Tumble the cube in space for this long, then put it back on its last face.
    FreeRotation { duration_s: f64 },
    /// Lift the cube, turn and tilt it in the hand, set it down again on the same face.
    Handle(Handling),
}

/// The paper's protocol: for each axis, place it up, ten turns each way, turn the cube over;
/// then 18 s of free rotation.
pub fn protocol(turns: f64) -> Vec<Step> {
    let mut steps = Vec::new();
    for axis in [Axis::Z, Axis::X, Axis::Y] {
        steps.push(Step::Place(Face::new(axis, true)));
        steps.push(Step::Rotate {
            direction: RotationDirection::Positive,
            turns,
        });
        steps.push(Step::Rotate {
            direction: RotationDirection::Negative,
            turns,
        });
        steps.push(Step::Place(Face::new(axis, false)));
    }
    steps.push(Step::FreeRotation { duration_s: 18.0 });
    steps
}

/// The protocol with handling around the rotation blocks: `before(k)` / `after(k)` give the
/// handling right before / after the k-th rotation block (0-based, in protocol order +z, −z,
/// +x, −x, +y, −y), or `None`.
pub fn handled_protocol(
    turns: f64,
    before: impl Fn(usize) -> Option<Handling>,
    after: impl Fn(usize) -> Option<Handling>,
) -> Vec<Step> {
    let mut out = Vec::new();
    let mut k = 0;
    for s in protocol(turns) {
        if matches!(s, Step::Rotate { .. }) {
            out.extend(before(k).map(Step::Handle));
            out.push(s);
            out.extend(after(k).map(Step::Handle));
            k += 1;
        } else {
            out.push(s);
        }
    }
    out
}
