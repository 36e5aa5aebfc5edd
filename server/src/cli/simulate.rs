//! `rotometer simulate` (being written).

/// Arguments of `rotometer simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer simulate' is not implemented yet")
}
