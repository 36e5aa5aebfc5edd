//! `rotometer convert` (being written).

/// Arguments of `rotometer convert`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer convert' is not implemented yet")
}
