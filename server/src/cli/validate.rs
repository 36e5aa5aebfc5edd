//! `rotometer validate` (being written).

/// Arguments of `rotometer validate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer validate' is not implemented yet")
}
