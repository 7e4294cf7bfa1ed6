//! `vlm-tamp pddl ...`

use std::process::ExitCode;

use clap::Subcommand;

/// PDDL sub-commands.
#[derive(Debug, Subcommand)]
pub enum PddlCommand {
    /// Solve a PDDL problem.
    Solve,
}

/// Runs a PDDL sub-command.
pub fn run(cmd: PddlCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        PddlCommand::Solve => anyhow::bail!("pddl solve is not implemented yet"),
    }
}
