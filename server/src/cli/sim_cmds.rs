//! Simulation subcommands: `homeward simulate`, `homeward montecarlo`.

use clap::Subcommand;

#[derive(Debug, Subcommand)]
pub enum SimCommand {}

pub fn run(cmd: SimCommand) -> anyhow::Result<()> {
    match cmd {}
}
