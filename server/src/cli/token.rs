//! `rotometer token` (being written).

/// Arguments of `rotometer token`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer token' is not implemented yet")
}
