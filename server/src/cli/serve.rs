//! `rotometer serve`: run the study server (see docs/server.md).

/// Arguments of `rotometer serve` (every flag also has an environment variable).
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub config: rotometer_server::config::ServerConfig,
}

/// How long the process still waits, after the server has stopped, for work left on the
/// blocking pool.
const LEFTOVER_WAIT: std::time::Duration = std::time::Duration::from_secs(1);

pub fn run(args: Args) -> anyhow::Result<()> {
    args.config.validate()?;
    init_tracing(&args.config.log_format);
    let rt = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    let result = rt.block_on(rotometer_server::app::serve(args.config));
    shut_down(rt, LEFTOVER_WAIT);
    result
}

/// Ends the runtime without waiting for ever: dropping it would block until every
/// `spawn_blocking` task returns, so an analysis still computing when its job's grace period
/// ran out (the job is already back in the queue, and its result could not be written: the
/// lease is gone) would keep the process alive past the grace period, until the container
/// runtime kills it. HTTP requests (uploads included) have finished by the time `serve`
/// returns, so nothing left on the pool writes anything that must be kept.
fn shut_down(rt: tokio::runtime::Runtime, wait: std::time::Duration) {
    rt.shutdown_timeout(wait);
}

/// Structured logs on stderr; `RUST_LOG` filters (default `info`).
fn init_tracing(format: &str) {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    let _ = if format == "json" {
        builder.json().try_init()
    } else {
        builder.try_init()
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    /// Fails with `drop(rt)` in `shut_down`: that waits the task's whole 30 s.
    #[test]
    fn shutting_down_does_not_wait_for_a_long_blocking_task() {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()
            .unwrap();
        let (started_tx, started_rx) = std::sync::mpsc::channel();
        rt.spawn_blocking(move || {
            started_tx.send(()).unwrap();
            std::thread::sleep(Duration::from_secs(30));
        });
        started_rx.recv().unwrap();
        let t = Instant::now();
        shut_down(rt, Duration::from_millis(100));
        assert!(t.elapsed() < Duration::from_secs(10), "waited {:?}", t.elapsed());
    }
}
