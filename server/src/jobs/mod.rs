//! Job workers: claim a due job with a lease, heartbeat while it runs, finish fenced by the
//! lease owner. CPU-bound work runs on the blocking pool behind a semaphore sized to the cores,
//! so uploads and API requests stay responsive while analyses run.
//!
//! Shutdown: workers stop claiming at once; a running job gets `shutdown_grace_s` to finish,
//! then its lease is released and it goes back to the queue (attempt not counted). A process
//! that is killed outright leaves a lease that expires after `job_lease_s`; the job is then
//! claimed again (by this process after a restart, or by another).

pub mod analyze;
pub mod calibrate;
pub mod validate;

use crate::analysis::Progress;
use crate::app::AppState;
use crate::db::{self, jobs::Job};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{Notify, Semaphore, watch};

/// Longest back-off between attempts.
pub const MAX_BACKOFF: Duration = Duration::from_secs(3600);

/// How a job attempt ended, other than success.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The input cannot be processed: `failed`, not retried.
    #[error("{0}")]
    Permanent(String),
    /// Infrastructure trouble: retried with back-off.
    #[error("{0:#}")]
    Transient(#[from] anyhow::Error),
    /// Another worker owns the job now, or the job was deleted with its recording; nothing may
    /// be written.
    #[error("lease lost")]
    LeaseLost,
}

impl From<sqlx::Error> for JobError {
    fn from(e: sqlx::Error) -> Self {
        JobError::Transient(e.into())
    }
}
impl From<std::io::Error> for JobError {
    fn from(e: std::io::Error) -> Self {
        JobError::Transient(e.into())
    }
}

/// Shared by the workers and the upload handlers (which wake them).
#[derive(Debug, Clone)]
pub struct JobQueue {
    wake: Arc<Notify>,
    /// Bounds CPU-bound work (analyses and upload checks) to the number of cores.
    pub cpu: Arc<Semaphore>,
}

impl JobQueue {
    pub fn new(cpu_slots: usize) -> Self {
        Self {
            wake: Arc::new(Notify::new()),
            cpu: Arc::new(Semaphore::new(cpu_slots.max(1))),
        }
    }
    /// Tells idle workers that a job was enqueued.
    pub fn wake(&self) {
        self.wake.notify_waiters();
    }
}

/// Back-off after failed attempt `n` (1-based): base · 2^(n−1), capped.
pub fn backoff(base_s: f64, attempt: i64) -> Duration {
    let exp = (attempt.max(1) - 1).min(30) as i32;
    let s = base_s.max(0.0) * 2f64.powi(exp);
    Duration::from_secs_f64(s.min(MAX_BACKOFF.as_secs_f64()))
}

/// Starts `n` workers; they stop when `shutdown` turns true. Returns their handles.
pub fn spawn_workers(state: AppState, n: usize, shutdown: watch::Receiver<bool>) -> Vec<tokio::task::JoinHandle<()>> {
    let process = uuid::Uuid::new_v4().simple().to_string();
    (0..n)
        .map(|i| {
            let owner = format!("{}-{i}", &process[..12]);
            let state = state.clone();
            let shutdown = shutdown.clone();
            tokio::spawn(async move { worker_loop(state, owner, shutdown).await })
        })
        .collect()
}

/// The job lease, ms (`job_lease_s`): claimed with it, renewed by every heartbeat.
fn lease_ms(state: &AppState) -> i64 {
    (state.config.job_lease_s * 1000.0) as i64
}

async fn worker_loop(state: AppState, owner: String, mut shutdown: watch::Receiver<bool>) {
    let lease_ms = lease_ms(&state);
    let poll = Duration::from_secs_f64(state.config.job_poll_s.max(0.01));
    loop {
        if *shutdown.borrow() {
            break;
        }
        // Register interest before looking, so a wake between the look and the wait is kept.
        let woken = state.jobs.wake.notified();
        tokio::pin!(woken);
        woken.as_mut().enable();
        match claim(&state, &owner, lease_ms).await {
            Ok(Some(job)) => {
                // A panic in a job ends that job's attempt, not the worker: the heartbeat stops
                // with it (`AbortOnDrop`), so the lease runs out and the job is claimed again.
                let id = job.id.clone();
                let run = std::panic::AssertUnwindSafe(run_one(&state, &owner, job, &mut shutdown));
                if futures_util::FutureExt::catch_unwind(run).await.is_err() {
                    tracing::error!(worker = %owner, job = %id, "job panicked; it is retried once its lease runs out");
                }
            }
            Ok(None) => {
                tokio::select! {
                    _ = woken => {}
                    _ = tokio::time::sleep(poll) => {}
                    _ = shutdown.changed() => {}
                }
            }
            Err(e) => {
                tracing::warn!(worker = %owner, error = %e, "claiming a job failed; retrying");
                tokio::time::sleep(poll).await;
            }
        }
    }
    tracing::debug!(worker = %owner, "worker stopped");
}

/// A task aborted when this is dropped, on every way out of the scope, a panic's included.
struct AbortOnDrop(tokio::task::JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

async fn claim(state: &AppState, owner: &str, lease_ms: i64) -> sqlx::Result<Option<Job>> {
    let mut tx = db::begin_write(&state.pool).await?;
    let job = db::jobs::claim_next(&mut tx, owner, lease_ms).await?;
    tx.commit().await?;
    Ok(job)
}

/// Runs one claimed job to an end state (or releases it on shutdown).
async fn run_one(state: &AppState, owner: &str, job: Job, shutdown: &mut watch::Receiver<bool>) {
    let span = tracing::info_span!("job", job = %job.id, kind = %job.kind, attempt = job.attempts);
    tracing::info!(parent: &span, "job started");
    let progress = Progress::default();
    let lease_ms = lease_ms(state);
    let hb = AbortOnDrop(tokio::spawn(heartbeat_loop(
        state.clone(),
        job.id.clone(),
        owner.to_string(),
        lease_ms,
        progress.clone(),
    )));

    let work = execute(state, owner, &job, progress.clone());
    tokio::pin!(work);
    let grace = Duration::from_secs_f64(state.config.shutdown_grace_s.max(0.0));
    let outcome = tokio::select! {
        r = &mut work => Some(r),
        _ = wait_then_sleep(shutdown, grace) => None,
    };
    drop(hb);
    let pool = &state.pool;
    match outcome {
        Some(Ok(())) => tracing::info!(parent: &span, "job succeeded"),
        Some(Err(JobError::LeaseLost)) => {
            tracing::warn!(parent: &span, "lease lost or job deleted; result discarded")
        }
        Some(Err(JobError::Permanent(msg))) => {
            tracing::warn!(parent: &span, error = %msg, "job failed");
            if let Err(e) = db::jobs::fail(pool, &job.id, owner, &msg).await {
                tracing::error!(parent: &span, error = %e, "recording the failure failed");
            }
        }
        Some(Err(JobError::Transient(e))) => {
            let wait = backoff(state.config.job_backoff_base_s, job.attempts);
            let msg = format!("{e:#}");
            tracing::warn!(parent: &span, error = %msg, retry_in_s = wait.as_secs_f64(), "job attempt failed");
            if let Err(e) = db::jobs::retry_or_bury(pool, &job.id, owner, &msg, wait.as_millis() as i64).await {
                tracing::error!(parent: &span, error = %e, "recording the failure failed");
            }
        }
        None => {
            tracing::info!(parent: &span, "shutting down: job returned to the queue");
            let _ = db::jobs::release(pool, &job.id, owner).await;
        }
    }
}

/// Resolves `grace` after shutdown was requested (never, while it is not).
async fn wait_then_sleep(shutdown: &mut watch::Receiver<bool>, grace: Duration) {
    while !*shutdown.borrow() {
        if shutdown.changed().await.is_err() {
            std::future::pending::<()>().await;
        }
    }
    tokio::time::sleep(grace).await;
}

async fn heartbeat_loop(state: AppState, id: String, owner: String, lease_ms: i64, progress: Progress) {
    let every = Duration::from_millis((lease_ms / 3).max(50) as u64);
    loop {
        tokio::time::sleep(every).await;
        match db::jobs::heartbeat(&state.pool, &id, &owner, lease_ms, progress.get()).await {
            Ok(true) => {}
            Ok(false) => {
                tracing::warn!(job = %id, "heartbeat: lease lost");
                return;
            }
            Err(e) => tracing::warn!(job = %id, error = %e, "heartbeat failed"),
        }
    }
}

async fn execute(state: &AppState, owner: &str, job: &Job, progress: Progress) -> Result<(), JobError> {
    match job.kind.as_str() {
        db::jobs::KIND_ANALYZE => analyze::execute(state, owner, job, progress).await,
        db::jobs::KIND_CALIBRATE => calibrate::execute(state, owner, job, progress).await,
        db::jobs::KIND_VALIDATE => validate::execute(state, owner, job, progress).await,
        other => Err(JobError::Permanent(format!("unknown job kind '{other}'"))),
    }
}

/// Runs CPU-bound `f` on the blocking pool once a CPU slot is free (a job's analysis, an
/// upload's check). The slot is held by the task itself, so it stays taken until `f` returns
/// even when the caller stops waiting.
pub async fn on_cpu<T: Send + 'static>(state: &AppState, f: impl FnOnce() -> T + Send + 'static) -> anyhow::Result<T> {
    let permit = state.jobs.cpu.clone().acquire_owned().await?;
    tokio::task::spawn_blocking(move || {
        let out = f();
        drop(permit);
        out
    })
    .await
    .map_err(|e| anyhow::anyhow!("CPU task panicked: {e}"))
}

/// [`on_cpu`] for a job: trouble running it is transient (retried).
pub async fn run_cpu<T: Send + 'static>(
    state: &AppState,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, JobError> {
    on_cpu(state, f).await.map_err(JobError::Transient)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_doubles_and_is_capped() {
        assert_eq!(backoff(2.0, 1), Duration::from_secs(2));
        assert_eq!(backoff(2.0, 2), Duration::from_secs(4));
        assert_eq!(backoff(2.0, 4), Duration::from_secs(16));
        assert_eq!(backoff(2.0, 40), MAX_BACKOFF);
    }

    /// A job's heartbeat must stop when the job panics, or the job stays `running` for ever
    /// (its lease renewed by a heartbeat nobody stops).
    #[tokio::test]
    async fn a_panic_stops_the_heartbeat() {
        let beats = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let counter = beats.clone();
        let heartbeat = tokio::spawn(async move {
            loop {
                counter.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
        });
        let job = std::panic::AssertUnwindSafe(async move {
            let _hb = AbortOnDrop(heartbeat);
            tokio::time::sleep(Duration::from_millis(20)).await;
            panic!("the job panicked");
        });
        assert!(futures_util::FutureExt::catch_unwind(job).await.is_err());
        tokio::time::sleep(Duration::from_millis(20)).await;
        let after_panic = beats.load(std::sync::atomic::Ordering::SeqCst);
        tokio::time::sleep(Duration::from_millis(50)).await;
        assert_eq!(
            beats.load(std::sync::atomic::Ordering::SeqCst),
            after_panic,
            "the heartbeat still runs"
        );
    }
}
