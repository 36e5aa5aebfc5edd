//! The simulated validation campaign: the paper's experiment rerun on the simulator.
//!
//! **Subjects.** Subject k walks the `paper-path` preset (≈ 1 km, ≈ 15 min, corners, U-turns,
//! two stairwells, doors, indoor magnetic disturbances) with scenario seed `seed + k` and a gait
//! drawn from the simulator's [`SubjectPopulation`] (speed, cadence, sway, turn rates, corner
//! cutting, door rotation, lean) with the same seed. As in the paper, **one device** is used for
//! every subject: the simulator's ReSense-like sensor errors, calibrated once (one estimated
//! calibration profile, drawn from the device seed `seed`).
//!
//! **Methods.** Each recording is analysed by the product's pipeline with MARG, IMU and MAG
//! (calibrated) and RAW (uncalibrated, no run-time gyroscope offset) — ALGORITHM.md §3 — plus
//! a `truth` column: the counters on the simulator's true heading, i.e. the best any filter
//! could do against a map-based reference (door rotations, sway and corner cutting remain).
//!
//! **Reference.** The map is the preset's path: legs, turns and the time a door or a flight of
//! stairs takes — but not the trunk rotation of opening a door, nor corner cutting: the paper's
//! reference ("derived from the map") did not know those either. See [`reference_from_map`].
//!
//! **Alignment.** One DTW per recording, on the MARG heading (the paper: "the heading profile
//! of each subject (based on the MARG algorithm) was aligned"), used for every method.
//!
//! **Multi-sensor agreement** (the paper's six modules in one pocket): one more subject walks
//! the path once; the same error-free sensor-frame signals (same motion, same field) go through
//! `sensors` independent error realisations — independent noise and bias drift, and an
//! independent calibration residual for each module (each module calibrated on its own). The
//! spread of their MARG and IMU headings after the walk and of their counts is reported.
//! Simplification: the modules share the nominal ReSense-like K and b (what differs between
//! calibrated modules is the calibration residual, which is modelled) and sit on the belt in
//! the same orientation (the paper's modules were in a trouser pocket).

use super::align::HeadingDecimator;
use super::path::{PathElement as RefElement, ReferencePath};
use super::table::fmt_opt;
use super::{MethodRun, Table, ValidationParams, ValidationReport};
use crate::calibration::CalibrationProfile;
use crate::counter::{Direction, LEVELS_DEG, TurnEvent};
use crate::orientation::Method;
use crate::pipeline::{AnalysisConfig, AnalysisError, GyroBiasMode, analyze};
use crate::recording::RecordingMeta;
use crate::report::LevelCounts;
use crate::sample::Sample;
use crate::sim::gait::{Subject, SubjectPopulation};
use crate::sim::scenario::{PathElement as SimElement, Scenario, ScenarioError};
use crate::sim::sensor_errors::ErrorState;
use crate::sim::{SimOptions, Simulator, preset};
use crate::source::VecSource;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;

/// The paper's Table 2 "Total turns" row (error rate %, mean over 8 subjects): per level
/// (90, 180, 270, 360), MARG, IMU, MAG, RAW.
pub const PAPER_TOTAL_PCT: [(u32, [f64; 4]); 4] = [
    (90, [13.90, 14.29, 29.90, 29.52]),
    (180, [6.67, 7.62, 24.29, 29.05]),
    (270, [4.51, 8.27, 25.56, 36.09]),
    (360, [1.10, 1.10, 34.07, 39.56]),
];

/// Method order of [`PAPER_TOTAL_PCT`].
pub const PAPER_METHODS: [Method; 4] = [Method::Marg, Method::Imu, Method::Mag, Method::Raw];

/// The paper's six-module experiment: heading span after ~15 min, degrees.
pub const PAPER_SENSOR_SPAN_DEG: f64 = 7.3;

/// Label of the true-heading column.
pub const TRUTH: &str = "truth";

/// Approximate time per stair step for the reference (a map knows the number of steps, not
/// the subject's cadence), s. ~100 steps/min on stairs.
pub const REFERENCE_STAIR_STEP_S: f64 = 0.6;

/// Approximate duration of a door passage for the reference when the path gives none, s.
pub const REFERENCE_DOOR_S: f64 = 3.0;

/// How the campaign is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignConfig {
    /// Simulated subjects (the paper: 8).
    pub subjects: usize,
    /// Base seed: subject k uses `seed + k`; the device's calibration uses `seed`.
    pub seed: u64,
    /// Modules carried together in the agreement experiment (the paper: 6; 0 = skip).
    pub sensors: usize,
    pub methods: Vec<Method>,
    pub params: ValidationParams,
}

impl Default for CampaignConfig {
    fn default() -> Self {
        Self {
            subjects: 8,
            seed: 1,
            sensors: 6,
            methods: PAPER_METHODS.to_vec(),
            params: ValidationParams::default(),
        }
    }
}

/// Why the campaign could not run.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("simulator: {0}")]
    Scenario(#[from] ScenarioError),
    #[error("analysis: {0}")]
    Analysis(#[from] AnalysisError),
    #[error("alignment: {0}")]
    Align(#[from] super::DtwError),
    #[error("the paper-path preset is missing from the simulator")]
    NoPreset,
}

/// One simulated subject, as drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubjectSummary {
    pub seed: u64,
    pub speed_m_s: f64,
    pub yaw_sway_deg: f64,
    pub walk_turn_rate_dps: f64,
    pub corner_cut_mean_deg: f64,
    pub door_rotation_deg: f64,
    pub duration_s: f64,
    pub distance_m: f64,
    /// Counts of the true heading (keys "90" … "360").
    pub true_counts: BTreeMap<String, LevelCounts>,
}

/// A product figure beside the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    pub level_deg: u32,
    pub method: Method,
    pub product_mean_pct: Option<f64>,
    pub product_sd_pct: Option<f64>,
    pub paper_pct: f64,
}

/// Spread of one quantity over the modules.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub min: f64,
    pub max: f64,
    pub span: f64,
}

impl Spread {
    fn of(v: &[f64]) -> Spread {
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Spread {
            min,
            max,
            span: max - min,
        }
    }
}

/// One method in the agreement experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgreementMethod {
    pub method: Method,
    /// Heading change from the first to the last second of the walk, per module, degrees.
    pub final_heading_change_deg: Vec<f64>,
    /// Spread of those over the modules (the paper: within 7.3° after ~15 min).
    pub final_span_deg: f64,
    /// Largest span between modules at any instant of the walk, degrees (the paper: 77.9°).
    pub max_span_deg: f64,
    /// RMS of each module's deviation from the modules' mean heading change, degrees (the
    /// paper: 18.3° RMS between profiles).
    pub rms_deviation_deg: f64,
    /// Spread of the counts over modules, per level "90" … and direction.
    pub counts: BTreeMap<String, CountSpread>,
    /// Error rate (total, %) per level over modules, as mean and SD (the paper's Table 3).
    pub error_rate_pct: BTreeMap<String, super::table::Stat>,
}

/// Spread of the left and right counts at one level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CountSpread {
    pub left: Spread,
    pub right: Spread,
}

/// The agreement experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Agreement {
    pub sensors: usize,
    pub subject_seed: u64,
    pub duration_s: f64,
    pub methods: Vec<AgreementMethod>,
}

/// The campaign's result (`rotometer validate --campaign --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignReport {
    pub config: CampaignConfig,
    pub subjects: Vec<SubjectSummary>,
    /// Per-recording results and the Table 2 layout (methods plus `truth`).
    pub validation: ValidationReport,
    pub comparison: Vec<Comparison>,
    pub agreement: Option<Agreement>,
}

/// The reference path a map of a simulated path gives: legs, turns, pauses, doors and stairs
/// with approximate durations; no door rotations, no corner cutting.
pub fn reference_from_map(scenario: &Scenario) -> ReferencePath {
    let leg = |duration_s: Option<f64>, distance_m: Option<f64>, label: Option<&str>| RefElement::Leg {
        duration_s,
        distance_m,
        label: label.map(str::to_string),
    };
    let mut elements = Vec::new();
    for e in &scenario.path {
        match e {
            SimElement::Walk { duration_s, distance_m } => elements.push(leg(*duration_s, *distance_m, None)),
            SimElement::Turn {
                angle_deg,
                duration_s,
                rate_dps,
                on_spot,
            } => elements.push(RefElement::Turn {
                angle_deg: *angle_deg,
                duration_s: duration_s.or(rate_dps.map(|r| angle_deg.abs() / r)),
                label: on_spot.then(|| "on the spot".to_string()),
            }),
            SimElement::Pause { duration_s, .. } => elements.push(leg(Some(*duration_s), None, Some("pause"))),
            SimElement::Door { duration_s, .. } => {
                elements.push(leg(Some(duration_s.unwrap_or(REFERENCE_DOOR_S)), None, Some("door")))
            }
            SimElement::Stairs { steps, up } => elements.push(leg(
                Some((*steps as f64 * REFERENCE_STAIR_STEP_S).max(REFERENCE_STAIR_STEP_S)),
                None,
                Some(if *up { "stairs up" } else { "stairs down" }),
            )),
            SimElement::Indoors | SimElement::Outdoors => {}
        }
    }
    ReferencePath {
        schema_version: super::path::PATH_SCHEMA_VERSION,
        name: scenario.name.clone(),
        description: format!("map of the simulator's '{}' path", scenario.name),
        walking_speed_m_s: super::path::DEFAULT_WALKING_SPEED_M_S,
        turn_rate_dps: super::path::DEFAULT_TURN_RATE_DPS,
        start_heading_deg: scenario.start_heading_deg,
        elements,
    }
}

/// The scenario of subject `seed`: the preset path walked by a subject drawn from the
/// simulator's population.
fn subject_scenario(base: &Scenario, seed: u64) -> Scenario {
    let mut sc = base.clone();
    sc.seed = seed;
    sc.name = format!("{}-s{seed}", base.name);
    sc.subject = Subject::draw(&SubjectPopulation::default(), seed);
    sc
}

/// Analysis configuration of a method on the campaign's device.
fn method_config(method: Method, profile: &CalibrationProfile, params: &ValidationParams) -> AnalysisConfig {
    AnalysisConfig {
        method: Some(method),
        calibration: (method != Method::Raw).then(|| profile.clone()),
        gyro_bias: (method == Method::Raw).then_some(GyroBiasMode::Off),
        counter: params.counter.clone(),
        ..AnalysisConfig::default()
    }
}

/// Events and decimated heading of one method on in-memory samples.
fn run_method(
    meta: &RecordingMeta,
    samples: &[Sample],
    method: Method,
    profile: &CalibrationProfile,
    params: &ValidationParams,
) -> Result<(Vec<TurnEvent>, super::DecimatedHeading), CampaignError> {
    let mut src = VecSource::new(meta.clone(), samples.to_vec());
    let mut dec = HeadingDecimator::new(params.align.rate_hz);
    let report = analyze(&mut src, &method_config(method, profile, params), &mut dec)?;
    Ok((report.turns, dec.finish()))
}

/// Runs the whole campaign. `progress` is told each finished step (for a command line).
pub fn run(config: &CampaignConfig, progress: &mut dyn FnMut(&str)) -> Result<CampaignReport, CampaignError> {
    let base = preset("paper-path").ok_or(CampaignError::NoPreset)?;
    let params = &config.params;
    let map = reference_from_map(&base);
    let profile = map.profile(params.align.rate_hz, &params.counter);
    // One device, calibrated once.
    let device = base.sensor.estimated_profile(&base.calibration_residuals, config.seed);

    let mut recordings = Vec::new();
    let mut subjects = Vec::new();
    for k in 0..config.subjects {
        let seed = config.seed.wrapping_add(k as u64);
        let sc = subject_scenario(&base, seed);
        let mut sim = Simulator::new(&sc, SimOptions::default())?;
        let meta = sim.meta();
        let mut samples = Vec::with_capacity(sim.len() as usize);
        while let Some(s) = sim.next_sample() {
            samples.push(s.sample);
        }
        let truth = sim.finish();
        let mut runs = Vec::new();
        let mut align_heading = None;
        for &m in &config.methods {
            let (events, heading) = run_method(&meta, &samples, m, &device, params)?;
            if m == Method::Marg {
                align_heading = Some(heading);
            }
            runs.push(MethodRun {
                method: m.name().to_string(),
                events,
            });
        }
        let (align_method, heading) = match align_heading {
            Some(h) => (Method::Marg, h),
            None => {
                let m = config.methods.first().copied().unwrap_or(Method::Imu);
                (m, run_method(&meta, &samples, m, &device, params)?.1)
            }
        };
        runs.push(MethodRun {
            method: TRUTH.to_string(),
            events: truth.events.clone(),
        });
        let v = super::validate_recording(
            &sc.name,
            truth.duration_s,
            &profile,
            align_method.name(),
            &heading,
            &runs,
            params,
        )?;
        subjects.push(SubjectSummary {
            seed,
            speed_m_s: sc.subject.speed_m_s,
            yaw_sway_deg: sc.subject.yaw_sway_deg,
            walk_turn_rate_dps: sc.subject.walk_turn_rate_dps,
            corner_cut_mean_deg: sc.subject.corner_cut_mean_deg,
            door_rotation_deg: sc.subject.door_rotation_deg,
            duration_s: truth.duration_s,
            distance_m: truth.distance_m,
            true_counts: truth.counts.clone(),
        });
        recordings.push(v);
        progress(&format!("subject {}/{} done", k + 1, config.subjects));
    }
    let mut names: Vec<String> = config.methods.iter().map(|m| m.name().to_string()).collect();
    names.push(TRUTH.to_string());
    let validation = super::report(&map, &profile, params, recordings, &names);
    let comparison = compare(&validation.table);
    let agreement = if config.sensors > 0 {
        let a = agreement(config, &base, &profile)?;
        progress("agreement experiment done");
        Some(a)
    } else {
        None
    };
    Ok(CampaignReport {
        config: config.clone(),
        subjects,
        validation,
        comparison,
        agreement,
    })
}

/// The product's total error rates beside the paper's.
fn compare(table: &Table) -> Vec<Comparison> {
    let mut out = Vec::new();
    for (level, paper) in PAPER_TOTAL_PCT {
        for (k, m) in PAPER_METHODS.iter().enumerate() {
            if let Some(c) = table.cell(m.name(), level) {
                out.push(Comparison {
                    level_deg: level,
                    method: *m,
                    product_mean_pct: c.total.mean_pct,
                    product_sd_pct: c.total.sd_pct,
                    paper_pct: paper[k],
                });
            }
        }
    }
    out
}

/// The multi-sensor agreement experiment (see the module docs).
fn agreement(
    config: &CampaignConfig,
    base: &Scenario,
    profile: &super::ReferenceProfile,
) -> Result<Agreement, CampaignError> {
    let params = &config.params;
    // A subject not among the campaign's.
    let seed = config.seed.wrapping_add(1000);
    let sc = subject_scenario(base, seed);
    let mut sim = Simulator::new(&sc, SimOptions::default())?;
    let meta = sim.meta();
    let mut clean = Vec::with_capacity(sim.len() as usize);
    while let Some(s) = sim.next_sample() {
        clean.push(s.clean);
    }
    let truth = sim.finish();
    let methods = [Method::Marg, Method::Imu];
    // Per method: per module (events, decimated heading).
    let mut per_method: Vec<Vec<(Vec<TurnEvent>, super::DecimatedHeading)>> = vec![Vec::new(); methods.len()];
    for module in 0..config.sensors {
        let module_seed = seed.wrapping_mul(31).wrapping_add(module as u64 + 1);
        let mut errors = ErrorState::new(&sc.sensor, module_seed);
        let mut prev_t = None;
        let measured: Vec<Sample> = clean
            .iter()
            .map(|c| {
                let dt = prev_t.map(|p| c.t_s - p).unwrap_or(0.0);
                prev_t = Some(c.t_s);
                let (a, g, m) = errors.apply(c.acc_g, c.gyr_dps, c.mag_ut, dt);
                Sample {
                    t_s: c.t_s,
                    acc_g: a,
                    gyr_dps: g,
                    mag_ut: m,
                }
            })
            .collect();
        let module_profile = sc.sensor.estimated_profile(&sc.calibration_residuals, module_seed);
        for (k, &m) in methods.iter().enumerate() {
            per_method[k].push(run_method(&meta, &measured, m, &module_profile, params)?);
        }
    }
    let mut out = Vec::new();
    for (k, &m) in methods.iter().enumerate() {
        let runs = &per_method[k];
        // Heading change relative to each module's own first second.
        let rate = params.align.rate_hz;
        let first_n = (rate.round() as usize).max(1);
        let len = runs.iter().map(|r| r.1.deg.len()).min().unwrap_or(0);
        let rel: Vec<Vec<f64>> = runs
            .iter()
            .map(|(_, h)| {
                let n0 = first_n.min(h.deg.len()).max(1);
                let start = h.deg[..n0].iter().sum::<f64>() / n0 as f64;
                h.deg[..len].iter().map(|v| v - start).collect()
            })
            .collect();
        let last_n = first_n.min(len).max(1);
        let finals: Vec<f64> = rel
            .iter()
            .map(|r| r[len - last_n..].iter().sum::<f64>() / last_n as f64)
            .collect();
        let mut max_span: f64 = 0.0;
        let mut sq = 0.0;
        let mut n_sq = 0usize;
        for t in 0..len {
            let col: Vec<f64> = rel.iter().map(|r| r[t]).collect();
            let s = Spread::of(&col);
            max_span = max_span.max(s.span);
            let mean = col.iter().sum::<f64>() / col.len() as f64;
            for v in &col {
                sq += (v - mean).powi(2);
                n_sq += 1;
            }
        }
        let mut counts = BTreeMap::new();
        let mut error_rate_pct = BTreeMap::new();
        let mut rates: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
        for (module, (events, _)) in runs.iter().enumerate() {
            // Aligned on the module's MARG heading, as in the campaign.
            let v = super::validate_recording(
                "module",
                truth.duration_s,
                profile,
                Method::Marg.name(),
                &per_method[0][module].1,
                &[MethodRun {
                    method: m.name().to_string(),
                    events: events.clone(),
                }],
                params,
            )?;
            for l in LEVELS_DEG {
                if let Some(r) = v.methods[0].classification.levels[&l.to_string()].total.error_rate_pct {
                    rates.entry(l).or_default().push(r);
                }
            }
        }
        for l in LEVELS_DEG {
            let count = |d: Direction| -> Vec<f64> {
                runs.iter()
                    .map(|(ev, _)| ev.iter().filter(|e| e.level_deg == l && e.direction == d).count() as f64)
                    .collect()
            };
            counts.insert(
                l.to_string(),
                CountSpread {
                    left: Spread::of(&count(Direction::Left)),
                    right: Spread::of(&count(Direction::Right)),
                },
            );
            error_rate_pct.insert(
                l.to_string(),
                super::table::Stat::of(rates.get(&l).map(Vec::as_slice).unwrap_or(&[])),
            );
        }
        out.push(AgreementMethod {
            method: m,
            final_span_deg: Spread::of(&finals).span,
            final_heading_change_deg: finals,
            max_span_deg: max_span,
            rms_deviation_deg: if n_sq > 0 { (sq / n_sq as f64).sqrt() } else { 0.0 },
            counts,
            error_rate_pct,
        });
    }
    Ok(Agreement {
        sensors: config.sensors,
        subject_seed: seed,
        duration_s: truth.duration_s,
        methods: out,
    })
}

impl CampaignReport {
    /// The text report: subjects, the Table 2 layout, the comparison with the paper, agreement.
    pub fn write_text(&self, out: &mut impl Write) -> std::io::Result<()> {
        let r = &self.validation.reference;
        let counts = |c: &BTreeMap<String, LevelCounts>| -> String {
            LEVELS_DEG
                .iter()
                .map(|l| {
                    let x = c.get(&l.to_string()).copied().unwrap_or_default();
                    format!(" {l}° {}L/{}R", x.left, x.right)
                })
                .collect()
        };
        writeln!(
            out,
            "Simulated validation campaign: {} subject(s) on '{}' (map: {:.0} s, {} turns), seed {}",
            self.subjects.len(),
            r.name,
            r.duration_s,
            r.turns,
            self.config.seed
        )?;
        writeln!(out, "reference counts (map):{}", counts(&r.counts))?;
        writeln!(
            out,
            "paper's reference:      90° 45L/34R 180° 17L/13R 270° 11L/7R 360° 7L/4R"
        )?;
        for s in &self.subjects {
            writeln!(
                out,
                "  subject seed {:>4}: {:.0} s, {:.0} m, {:.2} m/s, sway ±{:.1}°, corner cut {:.1}°, door {:.0}°; true counts:{}",
                s.seed,
                s.duration_s,
                s.distance_m,
                s.speed_m_s,
                s.yaw_sway_deg,
                s.corner_cut_mean_deg,
                s.door_rotation_deg,
                counts(&s.true_counts)
            )?;
        }
        writeln!(out)?;
        self.validation.table.write_text(out)?;
        writeln!(out)?;
        writeln!(
            out,
            "Total error rate (%), product (mean ± SD over subjects) beside the paper's Table 2:"
        )?;
        writeln!(out, "{:>6} {:<5} {:>16} {:>8}  ", "level", "", "product", "paper")?;
        for c in &self.comparison {
            let verdict = match c.product_mean_pct {
                Some(p) if p < c.paper_pct => "lower",
                Some(p) if p == c.paper_pct => "equal",
                Some(_) => "HIGHER",
                None => "—",
            };
            writeln!(
                out,
                "{:>5}° {:<5} {:>16} {:>8.2}  {}",
                c.level_deg,
                c.method.name().to_uppercase(),
                format!(
                    "{} ± {}",
                    fmt_opt(c.product_mean_pct, false),
                    fmt_opt(c.product_sd_pct, false)
                ),
                c.paper_pct,
                verdict
            )?;
        }
        if let Some(a) = &self.agreement {
            writeln!(out)?;
            writeln!(
                out,
                "Multi-sensor agreement: {} modules carried together (subject seed {}, {:.0} s)",
                a.sensors, a.subject_seed, a.duration_s
            )?;
            for m in &a.methods {
                writeln!(
                    out,
                    "  {:<5} heading span at the end {:.2}° (paper {PAPER_SENSOR_SPAN_DEG}°), largest span {:.2}°, RMS deviation {:.2}°",
                    m.method.name().to_uppercase(),
                    m.final_span_deg,
                    m.max_span_deg,
                    m.rms_deviation_deg
                )?;
                let spread: String = LEVELS_DEG
                    .iter()
                    .map(|l| {
                        let c = m.counts[&l.to_string()];
                        let e = m.error_rate_pct[&l.to_string()];
                        format!(
                            " {l}° L {}–{} R {}–{} err {}±{} |",
                            c.left.min,
                            c.left.max,
                            c.right.min,
                            c.right.max,
                            fmt_opt(e.mean_pct, false),
                            fmt_opt(e.sd_pct, false)
                        )
                    })
                    .collect();
                writeln!(out, "        counts over modules:{spread}")?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::count_levels;

    #[test]
    fn the_map_of_the_paper_path_gives_the_papers_reference_counts_closely() {
        let sc = preset("paper-path").unwrap();
        let map = reference_from_map(&sc);
        let p = map.profile(5.0, &crate::counter::CounterParams::default());
        let c = count_levels(&p.events);
        let got: Vec<(u64, u64)> = LEVELS_DEG
            .iter()
            .map(|l| (c[&l.to_string()].left, c[&l.to_string()].right))
            .collect();
        // Measured on the map: 44L/33R at 90° (the preset's comment expects 34R; not yet
        // explained), then 18/13, 11/7, 7/4 (paper: 45/34, 17/13, 11/7, 7/4).
        assert_eq!(got, vec![(44, 33), (18, 13), (11, 7), (7, 4)]);
        // About 15 minutes.
        assert!(p.duration_s > 700.0 && p.duration_s < 1100.0, "{}", p.duration_s);
        // Doors are in the reference as legs, without rotation.
        assert!(
            map.elements
                .iter()
                .any(|e| matches!(e, RefElement::Leg { label: Some(l), .. } if l == "door"))
        );
    }
}
