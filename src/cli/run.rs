//! `vlm-tamp run`: one whole episode.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use manager::{EpisodeConfig, EpisodeReport, Event};
use serde_json::json;

use super::episode::{RunMode, VlmArgs, episode, manager_mode, prompter, setup, tamp_goal};
use super::pure::tamp_episode;

/// The pipeline file `vlm-tamp run` uses unless told otherwise.
const DEFAULT_PIPELINE: &str = "pipelines/local.toml";

/// Flags of `vlm-tamp run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scene name (in the scenes folder) or scene file.
    #[arg(long, default_value = "chicken-soup")]
    pub scene: String,
    /// Scene variant (default: the scene's default, `obstacles-dual` for chicken-soup).
    #[arg(long)]
    pub variant: Option<String>,
    /// The natural-language goal.
    #[arg(long, default_value = "make chicken soup")]
    pub goal: String,
    /// Ask the VLM for subgoals (the paper's method) or actions (its baseline); `tamp` plans
    /// the whole goal in one call without a VLM.
    #[arg(long, value_enum, default_value = "subgoals")]
    pub mode: RunMode,
    /// N_reprompt: how often the VLM is asked again after a failure.
    #[arg(long, default_value_t = 2)]
    pub reprompts: u32,
    /// N_TAMP: solver attempts per subgoal, with growing object sets.
    #[arg(long, default_value_t = 3)]
    pub n_tamp: u32,
    /// Seed of the scene jitter, the VLM stand-in and every sampler.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output folder (default `runs/<date-time>/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Skip the labelled images (faster).
    #[arg(long)]
    pub no_images: bool,
    /// Time limit of the pure-TAMP call (`--mode tamp`), seconds.
    #[arg(long, default_value_t = 120.0)]
    pub tamp_time_limit: f64,
    /// Print the episode report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Where the VLM answers come from.
    #[command(flatten)]
    pub vlm: VlmArgs,
    /// Run everything in this one process (no actors, no bus, no recording).
    #[arg(long)]
    pub in_process: bool,
    /// The pipeline file: which actors, how many workers, transports.
    #[arg(long, default_value = "pipelines/local.toml")]
    pub pipeline: PathBuf,
    /// Number of solver workers (overrides the pipeline file's `[solver] workers`).
    #[arg(long)]
    pub workers: Option<u32>,
    /// The workers split each job's first round of skeletons among them; then worker 0 goes
    /// on alone (overrides the pipeline file's `[solver] split`, true by default).
    #[arg(long, overrides_with = "no_split")]
    pub split: bool,
    /// A plain seed portfolio: no splitting of skeletons (overrides `[solver] split`).
    #[arg(long)]
    pub no_split: bool,
    /// Milliseconds a job's slot 0 runs alone before the other workers start on it
    /// (overrides the pipeline file's `[solver] hedge_ms`, 100 by default; 0: all at once).
    #[arg(long)]
    pub hedge_ms: Option<u64>,
    /// The manager goes on to the next subgoal while the executor checks the last solution
    /// (overrides the pipeline file's `[manager] overlap`, true by default).
    #[arg(long, overrides_with = "no_overlap")]
    pub overlap: bool,
    /// The manager waits for each execution's check before going on (overrides `[manager]
    /// overlap`).
    #[arg(long)]
    pub no_overlap: bool,
    /// iceoryx2 prefix (overrides the pipeline file's; tests give each run its own).
    #[arg(long)]
    pub iox_prefix: Option<String>,
}

impl RunArgs {
    /// The flags the actors of a pipeline are started with: the scene, the seed (the scene's
    /// jitter and the VLM stand-in's), the VLM backend and the output folder. The episode's
    /// goal, mode and limits are not among them: the manager takes those from the Goal message.
    pub fn episode_argv(&self, out: &Path) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        let mut kv = |k: &str, val: String| {
            v.push(format!("--{k}"));
            v.push(val);
        };
        kv("scene", self.scene.clone());
        if let Some(var) = &self.variant {
            kv("variant", var.clone());
        }
        kv("seed", self.seed.to_string());
        kv("out", out.display().to_string());
        kv("vlm", self.vlm.vlm.clone());
        kv("vlm-url", self.vlm.vlm_url.clone());
        kv("vlm-model", self.vlm.vlm_model.clone());
        kv("vlm-key-env", self.vlm.vlm_key_env.clone());
        kv("vlm-timeout", self.vlm.vlm_timeout.to_string());
        if let Some(r) = &self.vlm.recipes {
            kv("recipes", r.display().to_string());
        }
        if self.no_images {
            v.push("--no-images".into());
        }
        v
    }
}

/// `runs/YYYY-MM-DD_HH-MM-SS` in UTC.
fn default_out() -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    PathBuf::from("runs").join(format!(
        "{y:04}-{m:02}-{d:02}_{:02}-{:02}-{:02}",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    ))
}

fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect::<String>()
        .trim_matches('_')
        .to_string()
}

/// Runs `vlm-tamp run`.
pub fn run(args: RunArgs) -> anyhow::Result<ExitCode> {
    let out = args.out.clone().unwrap_or_else(default_out);
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create the output folder {}", out.display()))?;
    if !args.in_process {
        return pipeline_entry(&args, &out);
    }
    let setup = setup(&args.scene, args.variant.as_deref(), args.seed)?;
    header(&args, &setup.scene.name, &setup.variant, &out);
    if !args.no_images
        && let Some(png) = crate::engine::png(&setup.scene, &setup.state)
    {
        std::fs::write(out.join("00-initial.png"), png)?;
    }
    let (report, end) = if args.mode == RunMode::Tamp {
        let literals = tamp_goal(&args.vlm, &args.goal)?;
        eprintln!("pure TAMP: {} literals in one call", literals.len());
        tamp_episode(
            &setup,
            &args.goal,
            &literals,
            args.seed,
            Duration::from_secs_f64(args.tamp_time_limit),
        )?
    } else {
        let mut prompter = prompter(&args.vlm, args.seed)?;
        eprintln!("VLM: {}", prompter.describe());
        let config = EpisodeConfig {
            goal: args.goal.clone(),
            mode: manager_mode(args.mode),
            max_reprompts: args.reprompts,
            n_tamp: args.n_tamp,
            seed: args.seed,
            render: !args.no_images,
        };
        let mut executed = 0usize;
        let scene = &setup.scene;
        let images = !args.no_images;
        let out_dir = out.clone();
        let mut on_event = |e: Event<'_>| progress(&e, &mut executed, scene, images, &out_dir);
        let r = episode(&setup, &config, &mut prompter, &mut on_event)?;
        write_transcript(&out.join("vlm.jsonl"), prompter.transcript())?;
        r
    };
    if !args.no_images
        && let Some(png) = crate::engine::png(&setup.scene, &end)
    {
        std::fs::write(out.join("99-final.png"), png)?;
    }
    std::fs::write(
        out.join("report.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    if args.json {
        println!("{}", serde_json::to_string(&summary_json(&report))?);
    } else {
        print_report(&report, &out);
    }
    if let Some((user, system)) = crate::cli::actor::cpu_seconds() {
        tracing::debug!(
            "in-process: CPU {:.3} s (user {user:.3} s, system {system:.3} s)",
            user + system
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The first line of a run.
fn header(args: &RunArgs, scene: &str, variant: &str, out: &Path) {
    eprintln!(
        "vlm-tamp: {scene} / {variant} — goal \"{}\", mode {:?}, output {}",
        args.goal,
        args.mode,
        out.display()
    );
}

/// The supervisor's side of a run: the scene and variant are checked before any actor starts;
/// the initial image, which needs the arms readied (a motion plan, ~0.1 s with the first
/// collision tables), is drawn while the actors start rather than before.
fn pipeline_entry(args: &RunArgs, out: &Path) -> anyhow::Result<ExitCode> {
    let path = crate::cli::scene::find_scene(&args.scene)?;
    let scene = world::Scene::load(&path)?;
    let variant = args
        .variant
        .clone()
        .unwrap_or_else(|| scene.default_variant.clone());
    let state = scene.state(&variant, Some(args.seed))?;
    header(args, &scene.name, &variant, out);
    let image = (!args.no_images).then(|| {
        let file = out.join("00-initial.png");
        std::thread::spawn(move || -> anyhow::Result<()> {
            let state = super::episode::ready(&scene, state)?;
            if let Some(png) = crate::engine::png(&scene, &state) {
                std::fs::write(&file, png)
                    .with_context(|| format!("writing {}", file.display()))?;
            }
            Ok(())
        })
    });
    let run = pipeline_run(args, out);
    if let Some(h) = image {
        match h.join() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => eprintln!("vlm-tamp: no initial image: {e:#}"),
            Err(_) => eprintln!("vlm-tamp: no initial image: its thread panicked"),
        }
    }
    run
}

/// `vlm-tamp run` as a pipeline of processes (the supervisor).
fn pipeline_run(args: &RunArgs, out: &Path) -> anyhow::Result<ExitCode> {
    // The default file is looked up in the working directory, then in the source tree; without
    // either the built-in defaults (the same values) apply.
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join(&args.pipeline);
    let pipeline = if args.pipeline.is_file() {
        crate::supervisor::Pipeline::load(&args.pipeline)?
    } else if args.pipeline == Path::new(DEFAULT_PIPELINE) && repo.is_file() {
        crate::supervisor::Pipeline::load(&repo)?
    } else if args.pipeline == Path::new(DEFAULT_PIPELINE) {
        crate::supervisor::Pipeline::default()
    } else {
        anyhow::bail!(
            "the pipeline file {} does not exist; see pipelines/local.toml",
            args.pipeline.display()
        );
    };
    let episode_argv = args.episode_argv(out);
    let mut mode = args.mode;
    if let Some(m) = &pipeline.episode.mode {
        use clap::ValueEnum;
        mode = RunMode::from_str(m, true).map_err(|_| {
            anyhow::anyhow!(
                "{}: [episode] mode must be `subgoals`, `actions` or `tamp`, not `{m}`",
                args.pipeline.display()
            )
        })?;
        eprintln!("pipeline: mode {m} (set by {})", args.pipeline.display());
    }
    if mode == RunMode::Tamp {
        // Fail here, before any actor starts, if the recipe has no whole goal.
        tamp_goal(&args.vlm, &args.goal)?;
    }
    let goal = schema::Goal {
        episode: String::new(),
        text: args.goal.clone(),
        mode: match mode {
            RunMode::Subgoals => schema::Mode::Subgoals,
            RunMode::Actions => schema::Mode::Actions,
            RunMode::Tamp => schema::Mode::Tamp,
        },
        seed: args.seed,
        max_reprompts: args.reprompts,
        max_tamp_attempts: args.n_tamp,
        render: !args.no_images,
        tamp_time_limit_s: args.tamp_time_limit,
    };
    let launch = crate::supervisor::Launch {
        exe: std::env::current_exe().context("finding the vlm-tamp binary")?,
        episode_argv,
        out: out.to_path_buf(),
        workers: args.workers,
        split: match (args.split, args.no_split) {
            (true, _) => Some(true),
            (_, true) => Some(false),
            _ => None,
        },
        hedge_ms: args.hedge_ms,
        overlap: match (args.overlap, args.no_overlap) {
            (true, _) => Some(true),
            (_, true) => Some(false),
            _ => None,
        },
        iox_prefix: args.iox_prefix.clone(),
        goal,
    };
    let outcome = crate::supervisor::run(&pipeline, &launch)?;
    let Some(json) = outcome.report_json else {
        if outcome.interrupted {
            eprintln!(
                "vlm-tamp: interrupted; the recording so far is in {}",
                out.display()
            );
            return Ok(ExitCode::from(130));
        }
        anyhow::bail!("the pipeline ended without an episode report");
    };
    let report: EpisodeReport =
        serde_json::from_str(&json).context("the manager's episode report is not valid JSON")?;
    std::fs::write(
        out.join("report.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    if outcome.restarts > 0 {
        eprintln!("pipeline: {} solver worker restart(s)", outcome.restarts);
    }
    if args.json {
        println!("{}", serde_json::to_string(&summary_json(&report))?);
    } else {
        print_report(&report, out);
        if let Some(r) = &outcome.recording {
            println!("  recording: {}", r.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The report as the documented `--json` object.
pub fn summary_json(r: &EpisodeReport) -> serde_json::Value {
    json!({
        "success": r.success,
        "completion": r.completion,
        "subproblems": r.subproblems,
        "solved": r.solved,
        "actions": r.actions,
        "inserted": r.inserted,
        "reprompts": r.reprompts,
        "planning_s": r.planning_s,
        "vlm_s": r.vlm_s,
        "wall_s": r.wall_s,
        "vlm": r.vlm,
    })
}

/// Prints one episode event on stderr (and writes the image of an executed step).
pub fn progress(
    e: &Event<'_>,
    executed: &mut usize,
    scene: &world::Scene,
    images: bool,
    out: &Path,
) {
    let mut err = std::io::stderr().lock();
    let _ = match e {
        Event::Plan { query, items } => {
            let list: Vec<String> = items.iter().map(|i| i.to_string()).collect();
            writeln!(
                err,
                "query {query}: {} items: {}",
                items.len(),
                list.join(", ")
            )
        }
        Event::Attempt {
            item,
            attempt,
            objects,
        } => {
            writeln!(
                err,
                "  {item}: attempt {attempt} with {} objects",
                objects.len()
            )
        }
        Event::Skipped { item } => writeln!(err, "  {item}: already holds, skipped"),
        Event::Executed {
            item,
            actions,
            state,
        } => {
            *executed += 1;
            if images && let Some(png) = crate::engine::png(scene, state) {
                let _ = std::fs::write(
                    out.join(format!("{:02}-{}.png", *executed, slug(&item.to_string()))),
                    png,
                );
            }
            writeln!(
                err,
                "  {item}: done in {} actions: {}",
                actions.len(),
                actions.join(" ")
            )
        }
        Event::Failed { item, reason } => writeln!(err, "  {item}: FAILED: {reason}"),
    };
}

fn write_transcript(
    path: &Path,
    exchanges: &[prompter::backend::replay::Exchange],
) -> anyhow::Result<()> {
    let mut f =
        std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    for ex in exchanges {
        writeln!(f, "{}", serde_json::to_string(ex)?)?;
    }
    Ok(())
}

fn print_report(r: &EpisodeReport, out: &Path) {
    println!("episode: {}", if r.success { "SUCCESS" } else { "FAILED" });
    if let Some(f) = &r.failure {
        println!("  why: {f}");
    }
    println!("  VLM: {}", r.vlm);
    println!(
        "  completion {:.0} % ({} of {} subproblems), {} actions ({} inserted by TAMP), {} reprompts",
        100.0 * r.completion,
        r.solved,
        r.subproblems,
        r.actions,
        r.inserted,
        r.reprompts
    );
    println!(
        "  time: planning {:.2} s, VLM {:.2} s, wall {:.2} s",
        r.planning_s, r.vlm_s, r.wall_s
    );
    println!("  report, images and VLM transcript in {}", out.display());
}
