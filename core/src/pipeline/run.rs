//! The streaming loop behind [`super::analyze`].

use super::lag::{DelayLine, Filtered};
use super::prefix::{INIT_S, MIN_MOVING_FOR_MOUNTING_S, MovingGravity, PREFIX_MOVING_S, PrefixCollector, mean_of};
use super::rest::GyroOffset;
use super::{AnalysisConfig, AnalysisError, GyroBiasMode, Observer};
use crate::ambulation::{Ambulation, AmbulationMode, AmbulationSummary, GatedSample};
use crate::calibration::ProfileApplier;
use crate::calibration::drift::{GyroBiasTracker, TrackerParams};
use crate::checks::PlausibilityCheck;
use crate::counter::{TurnCounters, TurnEvent};
use crate::heading::HeadingTracker;
use crate::mounting::{Mounting, MountingSpec, detect_vertical};
use crate::orientation::{OrientationFilter, dps_to_rad};
use crate::report::{
    ALGORITHM_VERSION, AnalysisReport, CalibrationUsed, Gap, GyroBiasSummary, HeadingSeries, InputSummary,
    MethodSummary, Segment, count_levels_at,
};
use crate::sample::Sample;
use crate::source::SampleSource;

/// The tracker's thresholds in the pipeline (mode "track"): its defaults, with the rest
/// spread widened to 1 °/s because a worn sensor sways (quiet standing 0.3–1.4 °/s per axis
/// on the shared lower-back sample, see `rest.rs`).
const TRACKER_PARAMS: TrackerParams = TrackerParams {
    chunk_s: 0.5,
    rest_gyro_std_dps: 1.0,
    rest_acc_std_g: 0.01,
    rest_max_rate_dps: 5.0,
    rest_min_s: 4.0,
    max_rest_piece_s: 60.0,
    delay_s: 120.0,
    max_gap_s: 1.0,
};

/// Samples requested from the reader per call.
const BLOCK: usize = 8192;

pub(super) fn run<S: SampleSource + ?Sized>(
    src: &mut S,
    config: &AnalysisConfig,
    observer: &mut dyn Observer,
) -> Result<AnalysisReport, AnalysisError> {
    config.validate()?;
    let meta = src.meta().clone();
    let file = meta.source.clone();
    let (method, method_reason) = config.resolve_method(meta.has_magnetometer);
    if method.uses_magnetometer() && !meta.has_magnetometer {
        return Err(AnalysisError::Unusable {
            file,
            reason: format!("method {method} needs magnetometer channels, and the recording has none (use imu)"),
        });
    }
    if !meta.has_gyroscope && method != crate::orientation::Method::Mag {
        return Err(AnalysisError::Unusable {
            file,
            reason: format!(
                "the recording has no gyroscope (accelerometer-only logger): method {method} cannot track heading"
            ),
        });
    }
    let applier: Option<ProfileApplier> = match (&config.calibration, method.applies_calibration()) {
        (Some(p), true) => Some(p.applier()?),
        _ => None,
    };
    let calibrate = |s: &Sample| match &applier {
        Some(a) => a.apply(s),
        None => *s,
    };
    let bias_mode = config.resolve_gyro_bias(method);
    let beta = config.beta.unwrap_or(method.default_beta());

    // 1. Buffer the prefix.
    let mut checks = PlausibilityCheck::default();
    let mut prefix = PrefixCollector::default();
    let mut block: Vec<Sample> = Vec::with_capacity(BLOCK);
    let mut carry: Vec<Sample> = Vec::new();
    let mut eof = false;
    'prefix: loop {
        block.clear();
        if src.read_block(&mut block, BLOCK)? == 0 {
            eof = true;
            break;
        }
        for (i, s) in block.iter().enumerate() {
            let c = calibrate(s);
            checks.push(&c);
            if prefix.push(c) {
                carry.extend(block[i + 1..].iter().map(&calibrate));
                for c in &carry {
                    checks.push(c);
                }
                break 'prefix;
            }
        }
    }
    if prefix.samples.is_empty() {
        return Err(AnalysisError::Unusable {
            file,
            reason: "the recording contains no samples".into(),
        });
    }

    // 2. Decide mounting, starting offset and initial orientation from the prefix.
    let (mounting, mounting_source) = match &config.mounting {
        MountingSpec::Fixed(m) => (*m, "given".to_string()),
        MountingSpec::Auto => (
            detect_vertical(prefix.mean_gravity()),
            "auto (vertical axis from mean gravity)".to_string(),
        ),
    };
    // A given mounting that puts gravity anywhere but up (the device's default mounting for
    // another placement, a typo) makes every sample look like lying down: no walking, no
    // turns, and no error. Judged from the same mean gravity automatic detection uses.
    // Only from moving windows: a recording that starts lying down (at night) has gravity
    // sideways in a correct mounting.
    let mounting_warning = match (&config.mounting, prefix.moving_gravity()) {
        (MountingSpec::Fixed(_), Some(g)) => mounting_contradicts_gravity(&mounting, g),
        _ => None,
    };
    let initial_offset = match bias_mode {
        GyroBiasMode::Auto | GyroBiasMode::Track => prefix.gyro_offset(),
        GyroBiasMode::Off => None,
    };
    let mut proc = Processor::new(config, method, beta, mounting, bias_mode, initial_offset)?;
    if matches!(config.mounting, MountingSpec::Auto) && prefix.mounting_is_provisional() {
        proc.mounting_watch = Some(prefix.moving.clone());
    }
    let t_first = prefix.samples[0].t_s;
    let init: Vec<Sample> = prefix
        .samples
        .iter()
        .take_while(|s| s.t_s - t_first < INIT_S)
        .map(|s| mounting.apply(s))
        .collect();
    let mag_init = init
        .iter()
        .all(|s| s.mag_ut.is_some())
        .then(|| mean_of(init.iter().filter_map(|s| s.mag_ut)));
    proc.filter.initialise(mean_of(init.iter().map(|s| s.acc_g)), mag_init);

    // 3. Stream: prefix, carry, then the rest of the input.
    for s in prefix.samples.iter().chain(carry.iter()) {
        proc.process(s, observer);
    }
    drop(prefix);
    drop(carry);
    proc.stop_if_unusable(&file)?;
    // After the prefix loop hit the end of input, nothing is left to stream.
    while !eof {
        block.clear();
        if src.read_block(&mut block, BLOCK)? == 0 {
            eof = true;
            continue;
        }
        match &applier {
            Some(a) => {
                for s in &block {
                    let c = a.apply(s);
                    checks.push(&c);
                    proc.process(&c, observer);
                }
            }
            // Without a profile the samples are used in place, not copied (88 bytes a sample
            // through the store buffer, ~1 % of the day's instructions).
            None => {
                for s in &block {
                    checks.push(s);
                    proc.process(s, observer);
                }
            }
        }
        proc.stop_if_unusable(&file)?;
        if let Some(p) = src.progress() {
            observer.progress(p);
        }
    }
    proc.flush(observer);
    proc.stop_if_unusable(&file)?;
    if let Some(reason) = crate::checks::too_fast(proc.intervals, proc.integrated_s) {
        return Err(AnalysisError::Unusable { file, reason });
    }
    observer.progress(1.0);

    checks.unit_issues(&file, meta.has_gyroscope).into_result(&file)?;
    let mut warnings = src.warnings().to_vec();
    warnings.extend(mounting_warning);
    warnings.extend(checks.magnetometer_warning());
    // A profile written with `calibrate --force` carries its failing verdict: say so.
    if let Some(p) = config.calibration.as_ref().filter(|_| applier.is_some())
        && p.session_passed() == Some(false)
    {
        warnings.push(crate::error::Warning {
            kind: "calibration_failed_checks".into(),
            message: "the calibration profile comes from a session that failed its checks (written with --force); see its quality report".into(),
            t_s: None,
        });
    }
    Ok(proc.finish(
        config,
        &meta,
        method,
        method_reason,
        beta,
        mounting_source,
        warnings,
        applier.is_some(),
    ))
}

/// Per-sample state of the chain mounting → offset → filter → heading → counters.
struct Processor {
    mounting: Mounting,
    filter: OrientationFilter,
    heading: HeadingTracker,
    counters: TurnCounters,
    offset: Option<GyroOffset>,
    /// Mode "track": the interpolating tracker (delays samples by its look-ahead).
    tracker: Option<GyroBiasTracker>,
    released: Vec<Sample>,
    bias_mode: GyroBiasMode,
    max_gap_s: f64,
    /// `max_gap_s` with the rounding slack of [`crate::checks::gap_limit_s`]: what is compared.
    gap_limit_s: f64,
    prev_t: Option<f64>,
    first_t: f64,
    samples: u64,
    integrated_s: f64,
    intervals: u64,
    gaps: Vec<Gap>,
    segments: Vec<Segment>,
    segment_start: f64,
    turns: Vec<TurnEvent>,
    /// Whole turns (`turn_list` of the report), from the same heading as the counters.
    turn_list: crate::turn_list::TurnListBuilder,
    heading_out: HeadingSeries,
    heading_period_s: f64,
    /// Walking detection and the delay line in front of the counters (ambulation on).
    ambulation: Option<Ambulation>,
    /// Automatic mounting decided on too little movement (the prefix was mostly still, e.g. a
    /// recording that starts at night): the moving-gravity sums keep running, and the mounting
    /// is decided again at every moving window from [`MIN_MOVING_FOR_MOUNTING_S`] of movement
    /// (so the first turns of the first walk still count) until [`PREFIX_MOVING_S`].
    mounting_watch: Option<MovingGravity>,
    /// When and from what the watch changed the mounting (for the report and a warning).
    mounting_changes: Vec<MountingChange>,
    /// The filter restarts at the next sample (after a mounting change).
    reinitialise: bool,
    /// Filtered samples on their way to heading and counters (see `lag.rs`: speed only).
    lag: DelayLine,
    /// Why the recording cannot be analysed, found while streaming (a time jump beyond
    /// [`crate::checks::MAX_RECORDING_SPAN_S`], a time column that is mostly gaps). Once set,
    /// no later sample is processed: see the gap branch of `process_corrected`.
    unusable: Option<String>,
}

/// A mounting re-decided during the stream.
#[derive(Debug, Clone)]
struct MountingChange {
    t_s: f64,
    from: String,
    to: String,
}

impl Processor {
    fn new(
        config: &AnalysisConfig,
        method: crate::orientation::Method,
        beta: f64,
        mounting: Mounting,
        bias_mode: GyroBiasMode,
        initial_offset: Option<(crate::sample::Vec3, u64)>,
    ) -> Result<Self, AnalysisError> {
        let rate = if config.heading_rate_hz > 0.0 {
            config.heading_rate_hz
        } else {
            1.0
        };
        let ambulation = match config.ambulation {
            AmbulationMode::On => Some(Ambulation::new(crate::ambulation::AmbulationParams {
                max_gap_s: config.max_gap_s,
                ..config.ambulation_params.clone()
            })?),
            AmbulationMode::Off => None,
        };
        Ok(Self {
            ambulation,
            mounting,
            filter: OrientationFilter::new(method, beta),
            heading: HeadingTracker::new(),
            counters: TurnCounters::new(&config.counter),
            offset: (bias_mode == GyroBiasMode::Auto).then(|| GyroOffset::new(initial_offset)),
            tracker: (bias_mode == GyroBiasMode::Track)
                .then(|| GyroBiasTracker::new(TRACKER_PARAMS, initial_offset.map(|o| o.0).unwrap_or([0.0; 3]))),
            released: Vec::new(),
            bias_mode,
            max_gap_s: config.max_gap_s,
            gap_limit_s: crate::checks::gap_limit_s(config.max_gap_s),
            prev_t: None,
            first_t: 0.0,
            samples: 0,
            integrated_s: 0.0,
            intervals: 0,
            gaps: Vec::new(),
            segments: Vec::new(),
            segment_start: 0.0,
            turns: Vec::new(),
            turn_list: crate::turn_list::TurnListBuilder::new(config.turn_list.clone()),
            heading_out: HeadingSeries {
                t0_s: 0.0,
                rate_hz: rate,
                deg: Vec::new(),
            },
            heading_period_s: 1.0 / rate,
            mounting_watch: None,
            mounting_changes: Vec::new(),
            reinitialise: false,
            lag: DelayLine::default(),
            unusable: None,
        })
    }

    /// The error for a recording found unusable while streaming, if it was. Also judges the
    /// span of a recording without gaps (once per block: the per-sample path stays as it is),
    /// so a recording longer than [`crate::checks::MAX_RECORDING_SPAN_S`] is refused whether
    /// or not it has a gap after day 31 — as the server's upload check refuses it.
    fn stop_if_unusable(&mut self, file: &str) -> Result<(), AnalysisError> {
        if self.unusable.is_none()
            && let Some(last) = self.prev_t
        {
            self.unusable = crate::checks::span_problem(last, last, self.first_t);
        }
        match self.unusable.take() {
            None => Ok(()),
            Some(reason) => Err(AnalysisError::Unusable {
                file: file.to_string(),
                reason,
            }),
        }
    }

    /// Whether the gap from `prev_s` to `t_s` makes the recording unusable (recorded in
    /// `unusable`): its span beyond [`crate::checks::MAX_RECORDING_SPAN_S`] (the heading series
    /// covers gaps, so it would grow without bound), or more gaps than intervals.
    #[cold]
    #[inline(never)]
    fn gap_makes_unusable(&mut self, prev_s: f64, t_s: f64) -> bool {
        use crate::checks::{mostly_gaps, span_problem};
        if self.unusable.is_none() {
            self.unusable = span_problem(prev_s, t_s, self.first_t)
                .or_else(|| mostly_gaps(self.gaps.len() as u64 + 1, self.intervals, self.max_gap_s));
        }
        self.unusable.is_some()
    }

    /// One calibrated, sensor-frame sample.
    #[inline]
    fn process(&mut self, s: &Sample, observer: &mut dyn Observer) {
        if let Some(tr) = &mut self.tracker {
            let mut out = std::mem::take(&mut self.released);
            tr.push(*s, &mut out);
            for r in out.drain(..) {
                self.process_corrected(&r, observer);
            }
            self.released = out;
            return;
        }
        if let Some(off) = &mut self.offset {
            off.push(s.t_s, s.gyr_dps, s.acc_g);
        }
        self.process_corrected(s, observer);
    }

    /// Releases what the tracker still holds (mode "track") at the end of the input.
    fn flush(&mut self, observer: &mut dyn Observer) {
        if let Some(tr) = &mut self.tracker {
            let mut out = Vec::new();
            tr.finish(&mut out);
            for r in &out {
                self.process_corrected(r, observer);
            }
        }
        while let Some(f) = self.lag.pop() {
            self.consume(&f, observer);
        }
    }

    /// One sample, less the run-time gyroscope offset (mode "auto"; the tracker of mode
    /// "track" hands over samples already corrected, and then there is no offset here).
    #[inline]
    fn process_corrected(&mut self, s: &Sample, observer: &mut dyn Observer) {
        // Subtracted here rather than by the caller: a corrected vector handed over through
        // memory was written as three 8-byte stores and read back as 16-byte loads, which
        // cannot be forwarded from the store buffer (perf: ~4 % of the day stalled on them).
        let gyr = match &self.offset {
            Some(off) => {
                let o = off.current_dps;
                [s.gyr_dps[0] - o[0], s.gyr_dps[1] - o[1], s.gyr_dps[2] - o[2]]
            }
            None => s.gyr_dps,
        };
        if let Some(w) = &mut self.mounting_watch
            && w.push(s.t_s, s.acc_g)
            && w.moving_s >= MIN_MOVING_FOR_MOUNTING_S
        {
            self.redecide_mounting(s.t_s);
        }
        let body = Sample {
            t_s: s.t_s,
            acc_g: self.mounting.to_body(s.acc_g),
            gyr_dps: self.mounting.to_body(gyr),
            // Only MARG and MAG read the magnetometer: IMU and RAW skip its rotation (a 3×3
            // product per sample, ~1 % of the day's instructions).
            mag_ut: if self.filter.method.uses_magnetometer() {
                s.mag_ut.map(|m| self.mounting.to_body(m))
            } else {
                None
            },
        };
        let (mut break_heading, mut reset_counters) = (false, false);
        match self.prev_t {
            None => {
                self.first_t = s.t_s;
                self.segment_start = s.t_s;
                self.heading_out.t0_s = s.t_s;
            }
            Some(prev) => {
                let dt = s.t_s - prev;
                // A recording found unusable stops here, before `prev_t` moves on: every later
                // sample is again more than a gap after `prev_t` and comes back here, so
                // nothing after it is processed.
                if dt > self.gap_limit_s && self.gap_makes_unusable(prev, s.t_s) {
                    return;
                }
                if self.reinitialise {
                    // The mounting changed: the orientation so far is about the wrong axis.
                    self.reinitialise = false;
                    self.filter.initialise(body.acc_g, body.mag_ut);
                    break_heading = true;
                    reset_counters = true;
                } else if dt > self.gap_limit_s {
                    // Nothing is integrated across a gap: restart the filter from this sample's
                    // gravity (and field), keep the heading's value, reset turns in progress.
                    self.gaps.push(Gap {
                        start_s: prev,
                        end_s: s.t_s,
                    });
                    self.segments.push(Segment {
                        start_s: self.segment_start,
                        end_s: prev,
                        steps: None,
                    });
                    self.segment_start = s.t_s;
                    self.filter.initialise(body.acc_g, body.mag_ut);
                    break_heading = true;
                    // With ambulation on, the detector ends the segment at the gap and the gate
                    // resets the counters at the next segment start, in order.
                    reset_counters = self.ambulation.is_none();
                    if let Some(off) = &mut self.offset {
                        off.break_continuity();
                    }
                } else {
                    self.filter.update(&body, dps_to_rad(body.gyr_dps), dt);
                    self.integrated_s += dt;
                    self.intervals += 1;
                }
            }
        }
        self.prev_t = Some(s.t_s);
        self.samples += 1;
        let filtered = Filtered {
            t_s: s.t_s,
            q: self.filter.quaternion(),
            acc_g: body.acc_g,
            gyr_dps: body.gyr_dps,
            break_heading,
            reset_counters,
        };
        if let Some(f) = self.lag.push(filtered) {
            self.consume(&f, observer);
        }
    }

    /// Heading, heading series, observer, walking detection and counters for one filtered
    /// sample, [`LAG`](super::lag::LAG) samples behind the filter (in order; `flush` drains the rest).
    #[inline(always)]
    fn consume(&mut self, f: &Filtered, observer: &mut dyn Observer) {
        if f.break_heading {
            self.heading.break_continuity();
            self.turn_list.reset();
        }
        // With ambulation on the counters run behind the gate: the reset travels with the
        // sample through it.
        if f.reset_counters {
            match &mut self.ambulation {
                None => self.counters.reset(),
                Some(a) => a.reset_counters_at(f.t_s),
            }
        }
        let h = self.heading.update(&f.q);
        observer.heading(f.t_s, h);
        self.turn_list.push(f.t_s, h);
        let out = &mut self.heading_out;
        while f.t_s >= out.t0_s + out.deg.len() as f64 * self.heading_period_s {
            out.deg.push(h);
        }
        match &mut self.ambulation {
            None => self.counters.push(f.t_s, h, &mut self.turns),
            Some(a) => {
                a.push(f.t_s, f.acc_g, f.gyr_dps, h);
                while let Some(g) = a.pop() {
                    count_gated(&mut self.counters, &mut self.turns, g);
                }
            }
        }
    }

    fn redecide_mounting(&mut self, t_s: f64) {
        let Some(w) = &self.mounting_watch else {
            return;
        };
        let Some(mean) = w.mean() else {
            return;
        };
        if w.moving_s >= PREFIX_MOVING_S {
            self.mounting_watch = None;
        }
        let new = detect_vertical(mean);
        if new != self.mounting {
            self.mounting_changes.push(MountingChange {
                t_s,
                from: self.mounting.describe(),
                to: new.describe(),
            });
            self.mounting = new;
            self.reinitialise = true;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        mut self,
        config: &AnalysisConfig,
        meta: &crate::recording::RecordingMeta,
        method: crate::orientation::Method,
        method_reason: String,
        beta: f64,
        mut mounting_source: String,
        mut warnings: Vec<crate::error::Warning>,
        calibrated: bool,
    ) -> AnalysisReport {
        for c in &self.mounting_changes {
            let t_rel = c.t_s - self.first_t;
            warnings.push(crate::error::Warning {
                kind: "mounting_changed".into(),
                message: format!(
                    "the first minutes were too still to see the vertical axis while moving: it was taken from a still posture ({}) and changed to {} at {t_rel:.0} s, once the recording moved. Turns before that time are about the wrong axis; give --mounting to avoid this",
                    c.from, c.to
                ),
                t_s: Some(t_rel),
            });
        }
        if let Some(c) = self.mounting_changes.last() {
            mounting_source = format!(
                "{mounting_source}; re-decided while moving at {:.0} s (the first minutes were too still: {} before)",
                c.t_s - self.first_t,
                self.mounting_changes[0].from
            );
        }
        let last_t = self.prev_t.unwrap_or(self.first_t);
        self.segments.push(Segment {
            start_s: self.segment_start,
            end_s: last_t,
            steps: None,
        });
        let mut ambulation_summary = None;
        if let Some(mut a) = self.ambulation.take() {
            a.finish();
            while let Some(g) = a.pop() {
                count_gated(&mut self.counters, &mut self.turns, g);
            }
            // The walking segments replace the stretches between gaps.
            self.segments = a
                .segments()
                .iter()
                .map(|w| Segment {
                    start_s: w.start_s,
                    end_s: w.end_s,
                    steps: Some(w.steps),
                })
                .collect();
            ambulation_summary = Some(a);
        }
        let counts = count_levels_at(config.counter.levels.iter().map(|l| l.level_deg), &self.turns);
        let turn_list = self.turn_list.finish(&self.segments, &self.turns);
        let ambulation_summary = ambulation_summary.map(|a| {
            AmbulationSummary::new(
                a.detector().params(),
                a.segments(),
                a.detector().wear(),
                &counts,
                a.detector().max_delay_s(),
            )
        });
        let input = InputSummary {
            source: meta.source.clone(),
            format: meta.format,
            samples: self.samples,
            duration_s: last_t - self.first_t,
            rate_hz: if self.integrated_s > 0.0 {
                self.intervals as f64 / self.integrated_s
            } else {
                0.0
            },
            gaps: self.gaps,
            warnings,
            device_id: meta.device_id.clone(),
            start_time: meta.start_time.clone(),
        };
        let calibration = config
            .calibration
            .as_ref()
            .filter(|_| calibrated)
            .map(|p| CalibrationUsed {
                device_id: p.device_id.clone(),
                calibrated_at: p.calibrated_at.clone(),
                magnetometer_passed: p.magnetometer_passed(),
            });
        let (initial_dps, rest_periods, max_drift_dps) = match (&self.offset, &self.tracker) {
            (Some(o), _) => (o.initial_dps, o.rest_windows(), o.max_norm_dps),
            (None, Some(t)) => {
                let s = t.summary();
                (t.initial_dps(), s.estimates, s.max_drift_dps)
            }
            (None, None) => ([0.0; 3], 0, 0.0),
        };
        AnalysisReport {
            input,
            method: MethodSummary {
                name: method.name().to_string(),
                beta,
                calibration,
                mounting: self.mounting.describe(),
                mounting_source,
                algorithm_version: ALGORITHM_VERSION.to_string(),
                gyro_bias: GyroBiasSummary {
                    mode: match self.bias_mode {
                        GyroBiasMode::Auto => "auto".into(),
                        GyroBiasMode::Off => "off".into(),
                        GyroBiasMode::Track => "track".into(),
                    },
                    initial_dps,
                    rest_windows: rest_periods,
                    max_drift_dps,
                },
                counter: config.counter.clone(),
                max_gap_s: self.max_gap_s,
                method_reason: Some(method_reason),
            },
            segments: self.segments,
            counts,
            turns: self.turns,
            turn_list,
            heading: self.heading_out,
            ambulation: ambulation_summary,
        }
    }
}

/// Feeds one gated heading sample to the counters: reset at a segment start, count only inside.
#[inline]
fn count_gated(counters: &mut TurnCounters, turns: &mut Vec<TurnEvent>, g: GatedSample) {
    if g.segment_start || g.reset_counters {
        counters.reset();
    }
    if g.inside {
        counters.push(g.t_s, g.heading_deg, turns);
    }
}

/// Least share of the mean gravity a given mounting must put on body +z (up) not to be warned
/// about: cos 60°. An upright trunk leans forward by at most a few tens of degrees.
const MOUNTING_MIN_UP_SHARE: f64 = 0.5;

/// The warning for a given mounting under which the recording's mean gravity does not point
/// up (body +z), `None` when it does (or there is no gravity to judge by).
fn mounting_contradicts_gravity(
    mounting: &Mounting,
    mean_gravity_g: crate::sample::Vec3,
) -> Option<crate::error::Warning> {
    let n = crate::sample::norm(mean_gravity_g);
    if n.is_nan() || n <= 0.1 {
        return None;
    }
    let up = mounting.to_body(mean_gravity_g)[2] / n;
    (up < MOUNTING_MIN_UP_SHARE).then(|| crate::error::Warning {
        kind: "mounting_contradicts_gravity".into(),
        message: format!(
            "with the given mounting, gravity points {:.0}° away from body up (+z) on average: the sensor's vertical axis is probably another one (--mounting auto detects it); walking and turns are judged about the wrong axis",
            up.clamp(-1.0, 1.0).acos().to_degrees()
        ),
        t_s: None,
    })
}
