//! `rotometer analyze` (being written).

/// Arguments of `rotometer analyze`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer analyze' is not implemented yet")
}
