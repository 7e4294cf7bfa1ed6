//! `vlm-tamp scene ...`

use std::process::ExitCode;

use clap::Subcommand;

/// Scene sub-commands.
#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// List the scenes and their variants.
    List,
}

/// Runs a scene sub-command.
pub fn run(cmd: SceneCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        SceneCommand::List => anyhow::bail!("scene list is not implemented yet"),
    }
}
