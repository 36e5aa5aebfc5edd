//! Server configuration: every setting is a flag and an environment variable (flags win).

use std::net::SocketAddr;
use std::path::PathBuf;

/// Default upload limit: 2 GiB (a day at 100 Hz in canonical CSV is ~0.6 GB).
pub const DEFAULT_MAX_UPLOAD_BYTES: u64 = 2 * 1024 * 1024 * 1024;

/// Where the data lives. Shared by `serve` and `token`.
#[derive(Debug, Clone, clap::Args)]
pub struct StoreArgs {
    /// Data directory: database (unless --database-url), file store, temporary uploads.
    #[arg(long, env = "ROTOMETER_DATA_DIR", default_value = "./rotometer-data")]
    pub data_dir: PathBuf,
    /// Database URL; default `sqlite://<data-dir>/rotometer.db` (created if missing).
    #[arg(long, env = "ROTOMETER_DATABASE_URL")]
    pub database_url: Option<String>,
}

impl StoreArgs {
    /// The database URL actually used.
    pub fn database_url(&self) -> String {
        match &self.database_url {
            Some(u) => u.clone(),
            None => format!("sqlite://{}", self.data_dir.join("rotometer.db").display()),
        }
    }
}

/// Everything `rotometer serve` can be told.
#[derive(Debug, Clone, clap::Args)]
pub struct ServerConfig {
    /// Address to listen on (port 0 = any free port; the chosen address is logged and printed).
    #[arg(long, env = "ROTOMETER_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,
    #[command(flatten)]
    pub store: StoreArgs,
    /// Analysis workers (jobs run at once); default = number of CPU cores.
    #[arg(long, env = "ROTOMETER_WORKERS")]
    pub workers: Option<usize>,
    /// Largest accepted recording upload, bytes (default 2 GiB).
    #[arg(long, env = "ROTOMETER_MAX_UPLOAD_BYTES", default_value_t = DEFAULT_MAX_UPLOAD_BYTES)]
    pub max_upload_bytes: u64,
    /// Largest accepted JSON body, bytes (default 2 MiB).
    #[arg(long, env = "ROTOMETER_MAX_JSON_BYTES", default_value_t = 2 * 1024 * 1024)]
    pub max_json_bytes: usize,
    /// Timeout for requests other than uploads and downloads, s (uploads stream for as long as
    /// bytes keep arriving).
    #[arg(long, env = "ROTOMETER_REQUEST_TIMEOUT_S", default_value_t = 60.0)]
    pub request_timeout_s: f64,
    /// A running job's lease, s: a job whose worker stopped heart-beating for this long is
    /// handed to another worker (or picked up after a restart). Heartbeats come every lease/3.
    #[arg(long, env = "ROTOMETER_JOB_LEASE_S", default_value_t = 30.0)]
    pub job_lease_s: f64,
    /// Attempts before a job that keeps failing for transient reasons is `dead`.
    #[arg(long, env = "ROTOMETER_JOB_MAX_ATTEMPTS", default_value_t = 5)]
    pub job_max_attempts: u32,
    /// Back-off after a failed attempt n: base · 2^(n−1) s, capped at 1 hour.
    #[arg(long, env = "ROTOMETER_JOB_BACKOFF_BASE_S", default_value_t = 2.0)]
    pub job_backoff_base_s: f64,
    /// How often idle workers look for due jobs when not woken by an upload, s.
    #[arg(long, env = "ROTOMETER_JOB_POLL_S", default_value_t = 1.0)]
    pub job_poll_s: f64,
    /// A calibration profile older than this at the recording's start gives a warning, days.
    #[arg(long, env = "ROTOMETER_CALIBRATION_MAX_AGE_DAYS", default_value_t = 30.0)]
    pub calibration_max_age_days: f64,
    /// On shutdown, how long running jobs may take to finish before they go back to the queue, s.
    #[arg(long, env = "ROTOMETER_SHUTDOWN_GRACE_S", default_value_t = 20.0)]
    pub shutdown_grace_s: f64,
    /// Free space the data directory keeps in reserve, bytes (default 64 MiB): an upload that
    /// would leave less is refused with 507 before or while it streams, so the database still
    /// has room for its own small writes; `/healthz` fails below it.
    #[arg(long, env = "ROTOMETER_MIN_FREE_BYTES", default_value_t = DEFAULT_MIN_FREE_BYTES)]
    pub min_free_bytes: u64,
    /// Directory of the dashboard's static files, served at `/` (missing = no dashboard).
    #[arg(long, env = "ROTOMETER_WEB_DIR", default_value = "web-static")]
    pub web_dir: PathBuf,
    /// Log format: `text` or `json`.
    #[arg(long, env = "ROTOMETER_LOG_FORMAT", default_value = "text")]
    pub log_format: String,
}

/// Default of `--min-free-bytes`.
pub const DEFAULT_MIN_FREE_BYTES: u64 = 64 * 1024 * 1024;

/// Most analysis workers accepted: CPU work is bounded by the cores anyway, and every idle
/// worker polls the database.
pub const MAX_WORKERS: usize = 64;

impl ServerConfig {
    /// Refuses settings the server cannot run with, naming the flag and its environment
    /// variable. A lease of 0 made every worker run the same job at once; an infinite grace or
    /// poll interval panicked inside a worker; these must fail at start-up, not mid-job.
    pub fn validate(&self) -> anyhow::Result<()> {
        fn range(name: &str, env: &str, v: f64, min: f64, max: f64, unit: &str) -> anyhow::Result<()> {
            if !(v.is_finite() && v >= min && v <= max) {
                anyhow::bail!("--{name} ({env}) is {v}: it must be between {min} and {max} {unit}");
            }
            Ok(())
        }
        range(
            "request-timeout-s",
            "ROTOMETER_REQUEST_TIMEOUT_S",
            self.request_timeout_s,
            1.0,
            86_400.0,
            "s",
        )?;
        range(
            "job-lease-s",
            "ROTOMETER_JOB_LEASE_S",
            self.job_lease_s,
            1.0,
            86_400.0,
            "s",
        )?;
        range(
            "job-backoff-base-s",
            "ROTOMETER_JOB_BACKOFF_BASE_S",
            self.job_backoff_base_s,
            0.0,
            3_600.0,
            "s",
        )?;
        range(
            "job-poll-s",
            "ROTOMETER_JOB_POLL_S",
            self.job_poll_s,
            0.01,
            3_600.0,
            "s",
        )?;
        range(
            "shutdown-grace-s",
            "ROTOMETER_SHUTDOWN_GRACE_S",
            self.shutdown_grace_s,
            0.0,
            86_400.0,
            "s",
        )?;
        range(
            "calibration-max-age-days",
            "ROTOMETER_CALIBRATION_MAX_AGE_DAYS",
            self.calibration_max_age_days,
            0.0,
            36_500.0,
            "days",
        )?;
        if self.job_max_attempts == 0 {
            anyhow::bail!("--job-max-attempts (ROTOMETER_JOB_MAX_ATTEMPTS) is 0: a job needs at least one attempt");
        }
        if let Some(w) = self.workers
            && w > MAX_WORKERS
        {
            anyhow::bail!(
                "--workers (ROTOMETER_WORKERS) is {w}: at most {MAX_WORKERS} (analysis is bounded by the CPU cores anyway)"
            );
        }
        if !matches!(self.log_format.as_str(), "text" | "json") {
            anyhow::bail!(
                "--log-format (ROTOMETER_LOG_FORMAT) is {:?}: it must be text or json",
                self.log_format
            );
        }
        Ok(())
    }

    /// Number of analysis workers actually used.
    pub fn worker_count(&self) -> usize {
        self.workers.unwrap_or_else(cores).max(1)
    }
}

/// Number of CPU cores available to this process (1 when unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        config: ServerConfig,
    }

    fn config(args: &[&str]) -> ServerConfig {
        let mut all = vec!["serve"];
        all.extend_from_slice(args);
        Cli::parse_from(all).config
    }

    #[test]
    fn unusable_settings_are_refused_with_their_names() {
        assert!(config(&[]).validate().is_ok());
        for (args, named) in [
            (&["--job-lease-s", "0"][..], "ROTOMETER_JOB_LEASE_S"),
            (&["--job-lease-s", "NaN"], "ROTOMETER_JOB_LEASE_S"),
            (&["--job-lease-s", "1e300"], "ROTOMETER_JOB_LEASE_S"),
            (&["--shutdown-grace-s", "inf"], "ROTOMETER_SHUTDOWN_GRACE_S"),
            (&["--job-poll-s", "inf"], "ROTOMETER_JOB_POLL_S"),
            (&["--request-timeout-s", "inf"], "ROTOMETER_REQUEST_TIMEOUT_S"),
            (&["--job-backoff-base-s=-1"], "ROTOMETER_JOB_BACKOFF_BASE_S"),
            (&["--job-max-attempts", "0"], "ROTOMETER_JOB_MAX_ATTEMPTS"),
            (&["--workers", "5000"], "ROTOMETER_WORKERS"),
            (&["--log-format", "yaml"], "ROTOMETER_LOG_FORMAT"),
        ] {
            let err = config(args)
                .validate()
                .expect_err(&format!("{args:?} accepted"))
                .to_string();
            assert!(err.contains(named), "{args:?}: {err}");
        }
    }
}
