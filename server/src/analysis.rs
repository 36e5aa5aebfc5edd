//! The one bridge between the server and the science in `rotometer-core`: opening a stored
//! recording, checking it, analysing it, and making a calibration profile from a session.
//! Everything here is synchronous and CPU-bound; callers run it on the blocking pool.

use rotometer_core::calibration::session::TOOL_VERSION;
use rotometer_core::calibration::{CalibrationOptions, CalibrationProfile, QualityReport, calibrate};
use rotometer_core::error::ReadError;
use rotometer_core::formats::{BoxedSource, OpenOptions};
use rotometer_core::pipeline::{AnalysisConfig, AnalysisError, Observer};
use rotometer_core::recording::RecordingMeta;
use rotometer_core::report::AnalysisReport;
use rotometer_core::sample::Sample;
use rotometer_core::source::SampleSource;
use rotometer_core::source_thread::ThreadedSource;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Samples read per block when checking an upload.
const CHECK_BLOCK_SAMPLES: usize = 65_536;

/// Most samples a calibration session may have (default 1 440 000: two hours at 200 Hz; the
/// protocol takes 3–5 minutes). A session is held in memory for the fits (≈ 90 bytes a sample,
/// so at most ≈ 130 MB), so a recording uploaded as a session by mistake is refused instead.
pub const MAX_SESSION_SAMPLES: u64 = 1_440_000;

/// Opens a stored recording of any supported format — canonical CSV, Axivity CWA, either of
/// them gzip- or zstd-compressed — recognised by content, with the same code as every offline
/// subcommand. `name` is the file name the user gave: errors, warnings and the report's
/// `input.source` name it, never the store's path. Progress is over the stored bytes.
pub fn open_source(path: &Path, name: &str) -> Result<BoxedSource, ReadError> {
    rotometer_core::formats::open_path_named(path, name, None, &OpenOptions::default())
}

/// What an upload check learned about a recording.
#[derive(Debug, Clone)]
pub struct Inspection {
    /// [`format_label`] of the file.
    pub format: Option<String>,
    pub start_time: Option<String>,
    pub device_serial: Option<String>,
    pub samples: u64,
    pub duration_s: f64,
}

/// Reads the whole file once (streaming, bounded memory) so that a malformed or truncated
/// upload is refused with every problem listed before anything is registered. With
/// `max_samples`, a longer file is refused as soon as it passes the limit.
pub fn inspect(path: &Path, name: &str, max_samples: Option<u64>) -> Result<Inspection, ReadError> {
    inspect_source(open_source(path, name)?, name, max_samples)
}

/// [`inspect`] over bytes arriving from a reader (an upload still streaming in).
pub fn inspect_reader<R: std::io::Read + Send + 'static>(reader: R, name: &str) -> Result<Inspection, ReadError> {
    let src = rotometer_core::formats::open_reader_with(
        std::io::BufReader::with_capacity(1 << 16, reader),
        name,
        None,
        &OpenOptions::default(),
    )?;
    inspect_source(src, name, None)
}

fn inspect_source(mut src: BoxedSource, name: &str, max_samples: Option<u64>) -> Result<Inspection, ReadError> {
    // Skimmed, not read: the check needs every line checked but keeps no values (a canonical
    // CSV line's sensor values are then validated, not converted: `formats::line_check`).
    let mut scratch: Vec<Sample> = Vec::with_capacity(CHECK_BLOCK_SAMPLES);
    let mut samples = 0u64;
    let mut first_t = None;
    let mut last_t = 0.0;
    loop {
        let block = src.skim_block(&mut scratch, CHECK_BLOCK_SAMPLES)?;
        let Some((first, last)) = block.span_s else {
            break;
        };
        first_t.get_or_insert(first);
        last_t = last;
        samples += block.samples as u64;
        if let Some(max) = max_samples
            && samples > max
        {
            return Err(ReadError::Unsupported {
                file: name.to_string(),
                reason: format!(
                    "more than {max} samples: too long for a calibration session (the protocol takes a few minutes)"
                ),
            });
        }
    }
    if samples == 0 {
        return Err(ReadError::Unsupported {
            file: name.to_string(),
            reason: "the recording contains no samples".into(),
        });
    }
    let duration_s = last_t - first_t.unwrap_or(last_t);
    // The one recording-level check the sample times alone decide: the analysis would refuse
    // this recording after the upload (`rotometer_core::checks::MAX_RECORDING_SPAN_S`).
    // (The sample times between blocks are not kept: a jump is reported as the span it makes.)
    if let Some(reason) = rotometer_core::checks::span_problem(last_t, last_t, first_t.unwrap_or(last_t)) {
        return Err(ReadError::Unsupported {
            file: name.to_string(),
            reason,
        });
    }
    let meta = src.meta();
    Ok(Inspection {
        format: format_label(meta),
        start_time: meta.start_time.clone(),
        device_serial: meta.device_id.clone(),
        samples,
        duration_s,
    })
}

/// The stable name of a format (`canonical_csv`, `mapped_csv`, `cwa`).
pub fn format_name(f: rotometer_core::recording::Format) -> String {
    f.name().to_string()
}

/// The format stored on a recording: [`format_name`], plus `+gzip` / `+zstd` when the upload
/// was compressed (e.g. `canonical_csv+gzip`, `cwa+zstd`).
pub fn format_label(meta: &RecordingMeta) -> Option<String> {
    let base = format_name(meta.format?);
    Some(match meta.annotations.get("input.compression") {
        Some(c) => format!("{base}+{c}"),
        None => base,
    })
}

/// Progress shared with the job's heartbeat: an `f64` fraction stored as bits.
#[derive(Debug, Clone, Default)]
pub struct Progress(Arc<AtomicU64>);

impl Progress {
    pub fn set(&self, fraction: f64) {
        self.0.store(fraction.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
    }
    pub fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }
}

struct ProgressObserver(Progress);

impl Observer for ProgressObserver {
    fn progress(&mut self, fraction: f64) {
        self.0.set(fraction);
    }
}

/// Analyses one stored recording with the given configuration, exactly as `rotometer analyze`
/// does (same opener, same pipeline, parsing on a second thread like the offline command), so
/// the stored report equals `rotometer analyze --json` for the same file and options.
pub fn analyze_file(
    path: &Path,
    name: &str,
    config: &AnalysisConfig,
    progress: Progress,
) -> Result<AnalysisReport, AnalysisError> {
    let mut src = ThreadedSource::spawn(open_source(path, name)?);
    let mut obs = ProgressObserver(progress);
    rotometer_core::pipeline::analyze(&mut src, config, &mut obs)
}

/// Options of a calibration from a session (the `rotometer calibrate` flags the server offers).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SessionOptions {
    /// Whole turns per rotation block; `None` = the core's default (10, the paper's protocol).
    pub turns: Option<u32>,
    /// Also fit a soft-iron ellipsoid and use it when it passes.
    pub soft_iron: bool,
    /// Make magnetometer findings fatal.
    pub require_magnetometer: bool,
}

impl SessionOptions {
    /// The core's options these describe.
    pub fn calibration_options(&self) -> CalibrationOptions {
        let d = CalibrationOptions::default();
        CalibrationOptions {
            expected_turns: self.turns.unwrap_or(d.expected_turns),
            soft_iron: self.soft_iron,
            require_magnetometer: self.require_magnetometer,
            ..d
        }
    }
}

/// A profile computed from a calibration session, with its quality report.
#[derive(Debug, Clone)]
pub struct SessionCalibration {
    pub profile: CalibrationProfile,
    pub quality: serde_json::Value,
    /// Start of the session (from the file), where known.
    pub session_start: Option<String>,
}

/// Whether this build can compute profiles from calibration sessions (it can: the session fit
/// is `rotometer_core::calibration::calibrate`). Kept as a constant so a build without it
/// could refuse session uploads with 501 instead of queueing jobs that cannot succeed.
pub const SESSION_CALIBRATION_AVAILABLE: bool = true;

/// Computes a calibration profile from a raw calibration session file of device `serial`, with
/// the core's [`calibrate`] (the code `rotometer calibrate` runs). `Err` is the reason for the
/// failed job: an unreadable file, a session of another device, or a session that fails its
/// checks (every fatal finding listed) — no profile is made from a failing session.
pub fn calibrate_session(
    path: &Path,
    name: &str,
    serial: &str,
    options: &SessionOptions,
) -> Result<SessionCalibration, String> {
    let mut src = open_source(path, name).map_err(|e| e.to_string())?;
    let samples = read_session(&mut src, name).map_err(|e| e.to_string())?;
    let mut meta = src.meta().clone();
    match meta.device_id.as_deref() {
        Some(id) if id != serial => {
            return Err(format!("{name}: the session is of device '{id}', not '{serial}'"));
        }
        Some(_) => {}
        None => meta.device_id = Some(serial.to_string()),
    }
    let opts = options.calibration_options();
    if opts.expected_turns == 0 {
        return Err("turns must be at least 1".into());
    }
    let cal = calibrate(&samples, &meta, None, &opts).map_err(|e| e.to_string())?;
    if !cal.passed() {
        return Err(failed_session_message(name, &cal.report));
    }
    let mut profile = cal.profile;
    stamp_profile(&mut profile);
    let quality = serde_json::to_value(&cal.report).map_err(|e| format!("quality report: {e}"))?;
    Ok(SessionCalibration {
        profile,
        quality,
        session_start: meta.start_time,
    })
}

/// Reads a whole session (the fits need several passes), refusing one longer than
/// [`MAX_SESSION_SAMPLES`] before it fills the memory.
fn read_session(src: &mut BoxedSource, name: &str) -> Result<Vec<Sample>, ReadError> {
    let mut out = Vec::new();
    while src.read_block(&mut out, CHECK_BLOCK_SAMPLES)? > 0 {
        if out.len() as u64 > MAX_SESSION_SAMPLES {
            return Err(ReadError::Unsupported {
                file: name.to_string(),
                reason: format!("more than {MAX_SESSION_SAMPLES} samples: too long for a calibration session"),
            });
        }
    }
    Ok(out)
}

/// `"NAME: calibration session failed N check(s): [code] message; … — repeat step …"` (the
/// steps to repeat: `rotometer calibrate --check`'s, docs/calibration.md).
fn failed_session_message(name: &str, report: &QualityReport) -> String {
    let fatal: Vec<String> = report
        .verdict
        .reasons
        .iter()
        .filter(|r| r.fatal)
        .map(|r| format!("[{}] {}", reason_code(r), r.message))
        .collect();
    let repeat: Vec<&str> = report
        .repeat
        .iter()
        .filter(|s| s.required)
        .map(|s| s.message.as_str())
        .collect();
    format!(
        "{name}: calibration session failed {} check(s): {}{}",
        fatal.len(),
        fatal.join("; "),
        if repeat.is_empty() {
            String::new()
        } else {
            format!(" — {}", repeat.join("; "))
        }
    )
}

/// The stable (snake_case) name of a reason's code.
fn reason_code(r: &rotometer_core::calibration::Reason) -> String {
    serde_json::to_value(r.code)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{:?}", r.code))
}

/// Marks a computed profile with when and by what it was made (`rotometer calibrate` and the
/// server's calibrate job both call this, so their profiles carry the same fields).
pub fn stamp_profile(profile: &mut CalibrationProfile) {
    profile.created_at = Some(now_utc_iso8601());
    profile.tool_version = Some(format!("rotometer {} ({TOOL_VERSION})", env!("CARGO_PKG_VERSION")));
}

/// The current time as ISO-8601 UTC, whole seconds (`2026-01-31T12:00:00Z`).
pub fn now_utc_iso8601() -> String {
    jiff::Timestamp::now().strftime("%Y-%m-%dT%H:%M:%SZ").to_string()
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_profile_timestamp_parses_back_as_utc() {
        let s = super::now_utc_iso8601();
        let t: jiff::Timestamp = s.parse().unwrap();
        assert_eq!(t.strftime("%Y-%m-%dT%H:%M:%SZ").to_string(), s);
        assert!(s.ends_with('Z') && s.len() == 20, "{s}");
    }
}
