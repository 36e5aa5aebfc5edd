//! `rotometer bench` (being written).

/// Arguments of `rotometer bench`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer bench' is not implemented yet")
}
