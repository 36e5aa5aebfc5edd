//! The one bridge between the server and the science in `rotometer-core`: opening a stored
//! recording, checking it, analysing it, and making a calibration profile from a session.
//! Everything here is synchronous and CPU-bound; callers run it on the blocking pool.

use rotometer_core::error::ReadError;
use rotometer_core::pipeline::{AnalysisConfig, AnalysisError, Observer};
use rotometer_core::report::AnalysisReport;
use rotometer_core::sample::Sample;
use rotometer_core::source::SampleSource;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Samples read per block when checking an upload.
const CHECK_BLOCK_SAMPLES: usize = 65_536;

/// Opens a recording file with the reader for its format. `name` is the file name the user
/// gave; errors and warnings name it.
///
/// Today this is the canonical CSV reader; when `formats::open_path` (CWA, mapped CSV,
/// compressed input, detection by content) lands it replaces this body and nothing else.
pub fn open_source(path: &Path, name: &str) -> Result<Box<dyn SampleSource + Send>, ReadError> {
    let io = |source| ReadError::Io {
        file: name.to_string(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let total = file.metadata().map_err(io)?.len();
    let reader = rotometer_core::formats::canonical_csv::CanonicalCsvReader::new(
        std::io::BufReader::with_capacity(1 << 16, file),
        name,
    )?
    .with_total_bytes(total);
    Ok(Box::new(reader))
}

/// What an upload check learned about a recording.
#[derive(Debug, Clone)]
pub struct Inspection {
    pub format: Option<String>,
    pub start_time: Option<String>,
    pub device_serial: Option<String>,
    pub samples: u64,
    pub duration_s: f64,
}

/// Reads the whole file once (streaming, bounded memory) so that a malformed or truncated
/// upload is refused with every problem listed before anything is registered.
pub fn inspect(path: &Path, name: &str) -> Result<Inspection, ReadError> {
    let mut src = open_source(path, name)?;
    let mut block: Vec<Sample> = Vec::with_capacity(CHECK_BLOCK_SAMPLES);
    let mut samples = 0u64;
    let mut first_t = None;
    let mut last_t = 0.0;
    loop {
        block.clear();
        let n = src.read_block(&mut block, CHECK_BLOCK_SAMPLES)?;
        if n == 0 {
            break;
        }
        first_t.get_or_insert(block[0].t_s);
        last_t = block[n - 1].t_s;
        samples += n as u64;
    }
    if samples == 0 {
        return Err(ReadError::Unsupported {
            file: name.to_string(),
            reason: "the recording contains no samples".into(),
        });
    }
    let meta = src.meta();
    Ok(Inspection {
        format: meta.format.map(format_name),
        start_time: meta.start_time.clone(),
        device_serial: meta.device_id.clone(),
        samples,
        duration_s: last_t - first_t.unwrap_or(last_t),
    })
}

/// The stable name of a format (`canonical_csv`, `mapped_csv`, `cwa`).
pub fn format_name(f: rotometer_core::recording::Format) -> String {
    serde_json::to_value(f)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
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

/// Analyses one stored recording with the given configuration.
pub fn analyze_file(
    path: &Path,
    name: &str,
    config: &AnalysisConfig,
    progress: Progress,
) -> Result<AnalysisReport, AnalysisError> {
    let mut src = open_source(path, name)?;
    let mut obs = ProgressObserver(progress);
    rotometer_core::pipeline::analyze(&mut src, config, &mut obs)
}

/// A profile computed from a calibration session, with its quality report.
#[derive(Debug, Clone)]
pub struct SessionCalibration {
    pub profile: rotometer_core::calibration::CalibrationProfile,
    pub quality: serde_json::Value,
    /// Start of the session (from the file), where known.
    pub session_start: Option<String>,
}

/// Whether this build can compute profiles from calibration sessions. The session code
/// (`rotometer_core::calibration` session fitting) is being written on its own branch; until it
/// is merged the server refuses session uploads with 501 instead of queueing jobs that cannot
/// succeed. Profile JSON uploads work regardless.
pub const SESSION_CALIBRATION_AVAILABLE: bool = false;

/// Computes a calibration profile from a raw calibration session file.
pub fn calibrate_session(_path: &Path, name: &str) -> Result<SessionCalibration, String> {
    Err(format!(
        "{name}: computing a profile from a calibration session is not available in this build"
    ))
}
