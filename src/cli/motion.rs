//! `vlm-tamp motion ...`: the motion layer on its own.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Subcommand;

/// Motion sub-commands.
#[derive(Debug, Subcommand)]
pub enum MotionCommand {
    /// Time the fixed suite of kitchen motion problems (IK, arm reaches into the fridge and the
    /// cabinet and over the stove, base moves, base + arm, door pulls): success rate and
    /// p50/p90/p99 times per kind.
    Bench {
        /// The scene file.
        #[arg(long, default_value = "scenes/chicken-soup.toml")]
        scene: PathBuf,
        /// Timed calls per kind.
        #[arg(long, default_value_t = 100)]
        trials: usize,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a motion sub-command.
pub fn run(cmd: MotionCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        MotionCommand::Bench {
            scene,
            trials,
            json,
        } => {
            let s = world::Scene::load(&scene)
                .with_context(|| format!("loading scene {}", scene.display()))?;
            let report = motion::bench::run(&s, trials)
                .with_context(|| format!("running the motion bench on {}", scene.display()))?;
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                print!("{}", motion::bench::table(&report));
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
