//! Command-line surface: one module per sub-command group.

mod actor;
mod bench;
mod bench_subgoals;
mod episode;
mod inspect;
mod motion;
mod pddl;
mod pure;
mod replay;
mod run;
mod scene;
mod solve;
mod solve_recorded;
mod worker;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit code for bad input (unreadable or malformed files, unknown names).
pub const EXIT_BAD_INPUT: u8 = 2;

/// VLM-guided task and motion planning for long-horizon household goals.
#[derive(Debug, Parser)]
#[command(name = "vlm-tamp", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

impl Cli {
    /// Log filter unless `VLM_TAMP_LOG` says otherwise: warnings, plus the progress of long
    /// TAMP calls for `solve` (episodes and benches print their own progress).
    pub fn default_log_filter(&self) -> &'static str {
        match self.command {
            Command::Solve(_) => "warn,progress=info",
            _ => "warn",
        }
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Kitchen scenes: list them, show one's relations and labelled image.
    #[command(subcommand)]
    Scene(scene::SceneCommand),
    /// The PDDL task planner on its own: solve or validate PDDL files.
    #[command(subcommand)]
    Pddl(pddl::PddlCommand),
    /// The motion layer on its own: benchmark IK and motion planning.
    #[command(subcommand)]
    Motion(motion::MotionCommand),
    /// Run one whole episode: a goal, the VLM's subgoals (or actions), TAMP for each.
    Run(run::RunArgs),
    /// One TAMP call: solve a goal (or refine one action) on a scene.
    Solve(solve::SolveArgs),
    /// Benchmarks of the whole system (the paper's experiment).
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// A solver worker on another machine, joining a distributed pipeline over zenoh.
    Worker(worker::WorkerArgs),
    /// Summarise a recording: topics, counts, the episode report.
    Inspect(inspect::InspectArgs),
    /// Republish a recording onto the bus.
    Replay(replay::ReplayArgs),
    /// One actor of a pipeline as its own process (started by `vlm-tamp run`).
    #[command(hide = true)]
    Actor(actor::ActorArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Scene(cmd) => scene::run(cmd),
        Command::Pddl(cmd) => pddl::run(cmd),
        Command::Motion(cmd) => motion::run(cmd),
        Command::Run(args) => run::run(args),
        Command::Solve(args) => solve::run(args),
        Command::Bench(cmd) => bench::run(cmd),
        Command::Actor(args) => actor::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Worker(args) => worker::run(args),
        Command::Replay(args) => replay::run(args),
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// clap checks flag names only in debug builds, when a command is parsed: a clash between
    /// flattened flag groups (the actor command takes `run`'s flags and its own) would make
    /// every actor exit at start-up. Checked here for every sub-command at once.
    #[test]
    fn the_command_line_has_no_clashing_flags() {
        super::Cli::command().debug_assert();
    }
}
