//! `rotometer serve` (being written).

/// Arguments of `rotometer serve`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer serve' is not implemented yet")
}
