//! `rotometer info` (being written).

/// Arguments of `rotometer info`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer info' is not implemented yet")
}
