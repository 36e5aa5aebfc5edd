//! `rotometer calibrate` (being written).

/// Arguments of `rotometer calibrate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("'rotometer calibrate' is not implemented yet")
}
