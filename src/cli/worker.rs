//! `vlm-tamp worker --connect tcp/HOST:PORT`: a solver worker on another machine, joining a
//! distributed pipeline (`pipelines/distributed.toml`) over zenoh. It loads the scene named by
//! `--scene` from its own scenes folder (the world state comes with each job).

use std::process::ExitCode;

use clap::Args;

use super::actor::stop_flag;
use super::episode::load;

/// Flags of `vlm-tamp worker`.
#[derive(Debug, Args)]
pub struct WorkerArgs {
    /// The manager's zenoh endpoint(s), e.g. `tcp/10.0.0.5:7447`.
    #[arg(long, required = true)]
    pub connect: Vec<String>,
    /// The worker's name (must start with `solver`); default `solver-<pid>`.
    #[arg(long)]
    pub name: Option<String>,
    /// The pipeline's run id (`[transport] run_id` of its file).
    #[arg(long, default_value = "distributed")]
    pub run_id: String,
    /// Scene name or file (the same scene as the manager's).
    #[arg(long, default_value = "chicken-soup")]
    pub scene: String,
}

/// Runs a remote worker until Ctrl-C.
pub fn run(args: WorkerArgs) -> anyhow::Result<ExitCode> {
    let stop = stop_flag()?;
    let name = args
        .name
        .clone()
        .unwrap_or_else(|| format!("solver-{}", std::process::id()));
    if !name.starts_with("solver") {
        anyhow::bail!(
            "--name must start with `solver` (the manager takes only those), not `{name}`"
        );
    }
    let (scene, kitchen) = load(&args.scene)?;
    super::actor::warm(&scene);
    let connect: Vec<&str> = args.connect.iter().map(String::as_str).collect();
    let opts = solver::process::WorkerOptions {
        name: name.clone(),
        transport: solver::process::Transport::Remote(bus::remote::RemoteConfig::new(
            &args.run_id,
            &[],
            &connect,
        )),
    };
    eprintln!("worker {name}: connecting to {}", args.connect.join(", "));
    solver::process::run_worker(&scene, &kitchen, &opts, &stop)?;
    Ok(ExitCode::SUCCESS)
}
