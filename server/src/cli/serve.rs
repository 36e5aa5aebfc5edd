//! `rotometer serve`: run the study server (see docs/server.md).

/// Arguments of `rotometer serve` (every flag also has an environment variable).
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub config: rotometer_server::config::ServerConfig,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    init_tracing(&args.config.log_format);
    let rt = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    rt.block_on(rotometer_server::app::serve(args.config))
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
