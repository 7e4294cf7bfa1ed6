//! `vlm-tamp actor <kind>`: one actor of a pipeline as its own process (the supervisor starts
//! these; a user rarely does). Each prints `ready` on stdout once its ports exist, then serves
//! until SIGINT or SIGTERM.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::Context;
use bus::local::LocalConfig;
use bus::remote::RemoteConfig;
use clap::{Args, ValueEnum};
use manager::bus::{BusEngine, BusOptions};
use manager::{EpisodeConfig, Event, run_episode};

use super::episode::{RunMode, backend, load, manager_mode, prompter, setup, tamp_goal};
use super::run::{RunArgs, progress};

/// The kinds of actor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ActorKind {
    /// Records every topic into run.mcap.
    Recorder,
    /// Owns the world state; answers state requests with relations and images.
    Scene,
    /// Turns VLM queries into plans.
    Prompter,
    /// Plays solutions on the world model, checking them densely.
    Executor,
    /// A TAMP solver worker.
    Solver,
    /// Runs the episode (Algorithm 1) over the other actors.
    Manager,
}

/// Where an actor finds the rest of its pipeline (the supervisor fills these in).
#[derive(Debug, Clone, Args)]
pub struct Wiring {
    /// Run id: the pipeline segment of every topic (`vlm-tamp/<run-id>/...`).
    #[arg(long)]
    pub run_id: String,
    /// iceoryx2 prefix of the run's shared memory.
    #[arg(long, default_value = "vlmtamp_")]
    pub bus_prefix: String,
    /// zenoh endpoint the manager listens on (workers' liveliness tokens come here).
    #[arg(long)]
    pub zenoh_listen: Vec<String>,
    /// zenoh endpoints to connect to.
    #[arg(long)]
    pub zenoh_connect: Vec<String>,
    /// The actor's name (solver workers: `solver-0`, ...).
    #[arg(long)]
    pub name: Option<String>,
    /// Portfolio slots per subproblem (the manager; the pipeline's number of workers).
    #[arg(long, default_value_t = 1)]
    pub slots: u32,
    /// The recording file (the recorder).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Jobs and results between manager and workers over zenoh (the distributed pipeline).
    #[arg(long)]
    pub jobs_over_zenoh: bool,
    /// The recorder also writes Foxglove visualization channels (needs the scene flags).
    #[arg(long)]
    pub viz: bool,
    /// The manager waits until the scene, prompter and executor topics have this many
    /// subscribers (1, or 2 with a recorder) before it asks anything.
    #[arg(long, default_value_t = 1)]
    pub wait_subscribers: usize,
}

impl Wiring {
    /// The iceoryx2 side.
    pub fn local(&self) -> LocalConfig {
        LocalConfig::new(&self.run_id).with_prefix(&self.bus_prefix)
    }

    /// The zenoh side.
    pub fn remote(&self) -> RemoteConfig {
        RemoteConfig {
            pipeline: self.run_id.clone(),
            listen: self.zenoh_listen.clone(),
            connect: self.zenoh_connect.clone(),
        }
    }
}

/// Flags of `vlm-tamp actor`.
#[derive(Debug, Args)]
pub struct ActorArgs {
    /// Which actor.
    #[arg(value_enum)]
    pub kind: ActorKind,
    /// Where the actor is wired to.
    #[command(flatten)]
    pub wiring: Wiring,
    /// The episode's settings (the same flags as `vlm-tamp run`).
    #[command(flatten)]
    pub run: RunArgs,
}

/// SIGINT and SIGTERM set the returned flag (signal-hook: no handler code of ours runs in the
/// signal context), and so does the supervisor's death (the actor was re-parented), so no actor
/// outlives a SIGKILLed supervisor.
pub fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("installing a signal handler")?;
    }
    let parent = std::os::unix::process::parent_id();
    let orphaned = stop.clone();
    std::thread::spawn(move || {
        while std::os::unix::process::parent_id() == parent {
            std::thread::sleep(Duration::from_millis(100));
        }
        orphaned.store(true, Ordering::Relaxed);
    });
    Ok(stop)
}

fn ready() {
    println!("ready");
}

/// Runs one actor until it is told to stop.
pub fn run(args: ActorArgs) -> anyhow::Result<ExitCode> {
    if args.kind == ActorKind::Recorder {
        yield_to_the_episode();
    }
    let stop = stop_flag()?;
    let local = args.wiring.local();
    let result = run_kind(&args, &stop, &local);
    // Every bus object of the actor is gone by now; the last process of a prefix removes its
    // management segment (a standalone actor has no supervisor to do it).
    if let Err(e) = bus::local::leave_domain(&local) {
        tracing::warn!("cleaning the bus's shared memory: {e}");
    }
    if let Some((user, system)) = cpu_seconds() {
        // What each actor costs: the pipeline's overhead measured in CPU time (BENCHMARKS.md,
        // "Pipeline"), which a loaded machine does not blur as it does wall time.
        tracing::debug!(
            "{} ({:?}): CPU {:.3} s (user {user:.3} s, system {system:.3} s)",
            args.wiring.name.as_deref().unwrap_or("actor"),
            args.kind,
            user + system
        );
    }
    result
}

/// Puts this process (the recorder, before it starts any thread) in Linux's batch scheduling
/// class. The recorder subscribes to every topic, so every message wakes it too; as a normal
/// task a woken recorder preempted the sender in the middle of its notify (measured: a
/// publisher's notify of 2-3 listeners took 1.5-10 ms), delaying the wake-up of the actor the
/// message was for. A batch task never preempts on wake-up and still gets its share of CPU, so
/// the recording keeps up; being late by a few milliseconds costs it nothing.
fn yield_to_the_episode() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: sched_setscheduler only reads `param`, which lives across the call; pid 0 is
    // this thread (the main thread, before any other exists).
    #[allow(unsafe_code)]
    let r = unsafe { libc::sched_setscheduler(0, libc::SCHED_BATCH, &param) };
    if r != 0 {
        tracing::debug!(
            "recorder: SCHED_BATCH refused ({}); staying a normal task",
            std::io::Error::last_os_error()
        );
    }
}

/// This process's user and system CPU seconds so far.
pub(crate) fn cpu_seconds() -> Option<(f64, f64)> {
    use nix::sys::resource::{UsageWho, getrusage};
    let u = getrusage(UsageWho::RUSAGE_SELF).ok()?;
    let s = |t: nix::sys::time::TimeVal| t.tv_sec() as f64 + t.tv_usec() as f64 * 1e-6;
    Some((s(u.user_time()), s(u.system_time())))
}

/// Solves the robot's carry configurations and plans once while the actor starts (in parallel
/// with the others) rather than in its first job. A failure is only logged: that job reports it.
pub(crate) fn warm(scene: &world::Scene) {
    if let Err(e) = motion::config::prepare_carries(scene) {
        tracing::warn!("carry configurations: {e}");
    }
    // A process's first plan also builds what later plans reuse (collision tables, memory
    // touched for the first time). Done here, before the actor reports ready, the episode's
    // first subgoal does not pay for it: 24 -> 11 ms in a worker, as in process, where readying
    // the arms does it before the episode's clock starts.
    let first = scene
        .state(&scene.default_variant, Some(0))
        .map_err(anyhow::Error::from)
        .and_then(|st| super::episode::ready(scene, st));
    if let Err(e) = first {
        tracing::warn!("warming the planners up: {e:#}");
    }
}

fn run_kind(
    args: &ActorArgs,
    stop: &Arc<AtomicBool>,
    local: &LocalConfig,
) -> anyhow::Result<ExitCode> {
    let (w, r, local) = (&args.wiring, &args.run, local.clone());
    match args.kind {
        ActorKind::Recorder => {
            let path = w
                .record
                .clone()
                .context("the recorder needs --record FILE")?;
            let subs = recorder::Subscriptions::new(&local)?;
            // The scene for the visualization channels (`--viz`); loaded after subscribing so
            // nothing is missed meanwhile (messages wait in the queues).
            ready();
            let scene = if w.viz { Some(load(&r.scene)?.0) } else { None };
            let seen = recorder::run(subs, &path, stop, true, scene.as_ref())
                .with_context(|| format!("recording into {}", path.display()))?;
            tracing::info!("recorded {} messages ({} bytes)", seen.messages, seen.bytes);
        }
        ActorKind::Scene => {
            let s = setup(&r.scene, r.variant.as_deref(), r.seed)?;
            let scene = &s.scene;
            let render = |st: &world::WorldState| {
                let png = crate::engine::png(scene, st)?;
                let img = image::load_from_memory(&png).ok()?;
                Some((png, img.width(), img.height()))
            };
            scene_actor::process::run(scene, s.state.clone(), &local, &render, stop, &mut ready)?;
        }
        ActorKind::Prompter => {
            let mut p = prompter(&r.vlm, r.seed)?;
            let out = r.out.as_ref().map(|o| o.join("vlm.jsonl"));
            prompter::process::serve(&mut p, &local, out.as_deref(), stop, &mut ready)?;
        }
        ActorKind::Executor => {
            let (scene, _) = load(&r.scene)?;
            warm(&scene);
            executor::run(&scene, &local, stop, &mut ready)?;
        }
        ActorKind::Solver => {
            let (scene, kitchen) = load(&r.scene)?;
            warm(&scene);
            let transport = if w.jobs_over_zenoh {
                solver::process::Transport::Remote(w.remote())
            } else {
                solver::process::Transport::Local {
                    local,
                    remote: w.remote(),
                }
            };
            let opts = solver::process::WorkerOptions {
                name: w.name.clone().unwrap_or_else(|| "solver-0".into()),
                transport,
            };
            ready();
            solver::process::run_worker(&scene, &kitchen, &opts, stop)?;
        }
        ActorKind::Manager => return manager(args, stop),
    }
    Ok(ExitCode::SUCCESS)
}

/// The episode settings a Goal message carries, as the manager's episode loop wants them.
fn episode_config(goal: &schema::Goal) -> anyhow::Result<(RunMode, EpisodeConfig)> {
    let mode = match goal.mode {
        schema::Mode::Subgoals => RunMode::Subgoals,
        schema::Mode::Actions => RunMode::Actions,
        schema::Mode::Tamp => RunMode::Tamp,
        other => anyhow::bail!(
            "the Goal message has mode {}, which this build does not know (schema version {})",
            other.0,
            schema::SCHEMA_VERSION
        ),
    };
    Ok((
        mode,
        EpisodeConfig {
            goal: goal.text.clone(),
            mode: manager_mode(mode),
            max_reprompts: goal.max_reprompts,
            n_tamp: goal.max_tamp_attempts,
            seed: goal.seed,
            render: goal.render,
        },
    ))
}

/// The Goal the supervisor publishes once every actor is up; the episode starts with it.
fn wait_for_goal(
    goals: &bus::local::LocalSubscriber<schema::Goal>,
    timeout: Duration,
) -> anyhow::Result<schema::Goal> {
    let deadline = std::time::Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        if left.is_zero() {
            anyhow::bail!(
                "no Goal message on {} within {timeout:?}: the supervisor publishes it once \
                 every actor is ready (`vlm-tamp run`)",
                goals.topic()
            );
        }
        if let Some(g) = goals.recv_timeout(left)? {
            return Ok(g.decode()?);
        }
    }
}

/// The manager: waits for its Goal and the workers, plays the episode, publishes the report,
/// and stays until told to stop (so its last messages are read before its ports go). Its goal,
/// mode, seed and limits come from the Goal message (DESIGN §3), not from its flags; the flags
/// name the scene and the VLM backend, which the other actors were started with too.
fn manager(args: &ActorArgs, stop: &Arc<AtomicBool>) -> anyhow::Result<ExitCode> {
    let w = &args.wiring;
    let r = &args.run;
    // The initial state comes from the scene actor.
    let (loaded, kitchen) = load(&r.scene)?;
    let scene = &loaded;
    let b = backend(&r.vlm, r.seed)?;
    let (describe, stand_in) = (b.describe(), b.is_stand_in());
    let mut engine = BusEngine::new(
        scene,
        &kitchen,
        BusOptions {
            local: w.local(),
            remote: w.remote(),
            slots: w.slots.max(1),
            // `--split` is `vlm-tamp run`'s flag; the supervisor hands it to the manager.
            split: r.split,
            // `--hedge-ms` too (none given: every slot at once).
            hedge: Duration::from_millis(r.hedge_ms.unwrap_or(0)),
            timeout: Duration::from_secs(120),
            no_worker_timeout: Duration::from_secs(60),
            jobs_over_zenoh: w.jobs_over_zenoh,
            overlap: r.overlap,
        },
    )?;
    let mut vlm = prompter::process::Client::new(
        &w.local(),
        describe,
        stand_in,
        Duration::from_secs_f64(r.vlm.vlm_timeout.max(1.0) * 4.0),
    )?;
    vlm.image = engine.image.clone();
    // The episode loop has no stop check of its own: a stop mid-episode ends the process (the
    // supervisor removes its iceoryx2 node afterwards); after the report it ends normally.
    let done = Arc::new(AtomicBool::new(false));
    {
        let done = done.clone();
        let stop_now = stop.clone();
        std::thread::spawn(move || {
            loop {
                if done.load(Ordering::Relaxed) {
                    return;
                }
                if stop_now.load(Ordering::Relaxed) {
                    eprintln!("manager: stopped mid-episode");
                    std::process::exit(130);
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        });
    }
    let report_pub = bus::local::LocalBus::new(&w.local(), "manager-report")?;
    let reports = report_pub.publisher::<schema::EpisodeReport>()?;
    let goals = report_pub.subscriber::<schema::Goal>()?;
    ready();
    let goal = wait_for_goal(&goals, Duration::from_secs(120))?;
    let (mode, config) = episode_config(&goal)?;
    let n = w.wait_subscribers;
    // The pure-TAMP baseline asks no VLM: the supervisor starts no prompter for it.
    let prompter_up = || mode == RunMode::Tamp || vlm.subscribers() >= n;
    if !engine.wait_for_actors(n, &prompter_up, Duration::from_secs(120)) {
        anyhow::bail!("the scene, prompter or executor actor did not come up within 120 s");
    }
    let live = engine.wait_for_workers(w.slots.max(1) as usize, Duration::from_secs(60));
    eprintln!(
        "pipeline: {live} of {} solver workers alive",
        w.slots.max(1)
    );
    let initial = engine
        .request_state(false, None)
        .map_err(anyhow::Error::msg)
        .context("asking the scene actor for the initial state")?;
    let initial = scene_actor::wire::from_wire(scene, &initial)?;
    let objects = scene_actor::prompt_objects(scene)?;
    let arms = initial.usable_arms.clone();
    let surf = |n: &str| scene_actor::is_surface(scene, n);
    let space = |n: &str| scene_actor::is_space(scene, n);
    let images = config.render;
    let out = r.out.clone().unwrap_or_else(|| PathBuf::from("."));
    let (report, end) = if mode == RunMode::Tamp {
        let literals = tamp_goal(&r.vlm, &config.goal)?;
        eprintln!("pure TAMP: {} literals in one call", literals.len());
        let all: Vec<String> = scene.objects.iter().map(|o| o.name.clone()).collect();
        engine.budget = schema::Budget {
            timeout_s: goal.tamp_time_limit_s,
            max_samples: u32::MAX,
            max_skeletons: 0,
        };
        let p = manager::pure::PureTamp {
            goal: &config.goal,
            literals: &literals,
            objects: &all,
            arms: &arms,
            is_surface: &surf,
            is_space: &space,
            seed: config.seed,
        };
        manager::pure::tamp_episode(&mut engine, &p, initial)?
    } else {
        let mut executed = 0usize;
        let mut on_event = |e: Event<'_>| progress(&e, &mut executed, scene, images, &out);
        run_episode(
            &config,
            &objects,
            &arms,
            &surf,
            &space,
            scene,
            initial,
            &mut vlm,
            &mut engine,
            &mut on_event,
        )?
    };
    if images && let Some(png) = crate::engine::png(scene, &end) {
        std::fs::write(out.join("99-final.png"), png)?;
    }
    if !engine.dispatch_s.is_empty() {
        let mut d = engine.dispatch_s.clone();
        d.sort_by(f64::total_cmp);
        eprintln!(
            "pipeline: subproblem to first worker start: median {:.2} ms, max {:.2} ms over {} jobs",
            1e3 * d[d.len() / 2],
            1e3 * d[d.len() - 1],
            d.len()
        );
    }
    if !engine.cancel_s.is_empty() {
        let mut d = engine.cancel_s.clone();
        d.sort_by(f64::total_cmp);
        eprintln!(
            "pipeline: cancel to the solving worker's stop: median {:.2} ms, max {:.2} ms over {} slots",
            1e3 * d[d.len() / 2],
            1e3 * d[d.len() - 1],
            d.len()
        );
    }
    let msg = schema::EpisodeReport {
        episode: goal.episode.clone(),
        success: report.success,
        completion: report.completion,
        subproblems: report.subproblems as u32,
        solved: report.solved as u32,
        actions: report.actions as u32,
        inserted: report.inserted as u32,
        reprompts: report.reprompts,
        planning_s: report.planning_s,
        vlm_s: report.vlm_s,
        wall_s: report.wall_s,
        report_json: serde_json::to_string(&report)?,
    };
    done.store(true, Ordering::Relaxed);
    reports.send(&msg)?;
    while !stop.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(20));
    }
    engine.close();
    Ok(ExitCode::SUCCESS)
}
