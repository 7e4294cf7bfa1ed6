//! The supervisor: `vlm-tamp run` with a pipeline file starts every actor as a child process
//! (`vlm-tamp actor <kind>`), in dependency order with subscribers first (each child prints
//! `ready` once its ports exist), watches them, restarts a crashed solver worker (dora's policy:
//! at most `max_restarts` within `restart_window_s`, exponential back-off), and shuts everything
//! down at the end or on Ctrl-C (ROS 2 launch's SIGINT, then SIGTERM, then SIGKILL).
//!
//! Once every actor is ready it publishes the episode's Goal (DESIGN §3): the manager starts on
//! that message, not on flags, and the recorder records it as the run's first episode message.
//!
//! Stale iceoryx2 nodes of earlier (killed) runs are removed at start; the run's own are
//! removed at the end, also when a child was SIGKILLed.

pub mod pipeline;

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use bus::local::{LocalBus, LocalConfig, cleanup_dead_nodes, remove_domain};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

pub use pipeline::Pipeline;

/// One child process and how to start it again.
struct Actor {
    name: String,
    kind: &'static str,
    argv: Vec<String>,
    child: Child,
    /// When each `ready` line came.
    ready: mpsc::Receiver<Instant>,
    started: Instant,
    restarts: Vec<Instant>,
    exited: bool,
}

fn spawn(exe: &Path, name: &str, kind: &'static str, argv: Vec<String>) -> anyhow::Result<Actor> {
    use std::os::unix::process::CommandExt;
    let started = Instant::now();
    let mut child = Command::new(exe)
        .args(&argv)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        // Its own process group: Ctrl-C reaches the supervisor only, which then shuts the
        // children down in order.
        .process_group(0)
        .spawn()
        .with_context(|| format!("cannot start the {name} actor ({})", exe.display()))?;
    let (tx, ready) = mpsc::channel();
    if let Some(out) = child.stdout.take() {
        let tag = name.to_string();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(out).lines() {
                let Ok(line) = line else { break };
                if line.trim() == "ready" {
                    let _ = tx.send(Instant::now());
                } else {
                    eprintln!("[{tag}] {line}");
                }
            }
        });
    }
    Ok(Actor {
        name: name.to_string(),
        kind,
        argv,
        child,
        ready,
        started,
        restarts: Vec::new(),
        exited: false,
    })
}

impl Actor {
    fn pid(&self) -> Pid {
        Pid::from_raw(self.child.id() as i32)
    }

    /// Waits for the actor's `ready`; returns how long after its start it came.
    fn wait_ready(&mut self, timeout: Duration) -> anyhow::Result<Duration> {
        let deadline = Instant::now() + timeout;
        loop {
            match self.ready.recv_timeout(Duration::from_millis(50)) {
                Ok(at) => return Ok(at.saturating_duration_since(self.started)),
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    bail!(
                        "the {} actor exited before it was ready (see its errors above)",
                        self.name
                    )
                }
            }
            if let Some(status) = self.child.try_wait()? {
                bail!(
                    "the {} actor exited before it was ready: {status}",
                    self.name
                );
            }
            if Instant::now() > deadline {
                bail!("the {} actor was not ready within {timeout:?}", self.name);
            }
        }
    }

    /// Reaps the child if it exited.
    fn poll(&mut self) -> Option<std::process::ExitStatus> {
        if self.exited {
            return None;
        }
        match self.child.try_wait() {
            Ok(Some(s)) => {
                self.exited = true;
                Some(s)
            }
            _ => None,
        }
    }
}

/// What a pipeline run gives back.
#[derive(Debug)]
pub struct Outcome {
    /// The manager's report (as its JSON), if the episode finished.
    pub report_json: Option<String>,
    /// The recording, if one was made.
    pub recording: Option<PathBuf>,
    /// Worker restarts made.
    pub restarts: u32,
    /// True when Ctrl-C stopped the run.
    pub interrupted: bool,
}

/// Everything the supervisor needs besides the pipeline file.
#[derive(Debug, Clone)]
pub struct Launch {
    /// The `vlm-tamp` binary (the children run `vlm-tamp actor ...`).
    pub exe: PathBuf,
    /// The episode flags every actor gets (`--scene`, `--goal`, ... as `vlm-tamp run` has them).
    pub episode_argv: Vec<String>,
    /// The run folder.
    pub out: PathBuf,
    /// Number of workers (overrides the file when set).
    pub workers: Option<u32>,
    /// Split the first round of skeletons among the workers (overrides the file when set).
    pub split: Option<bool>,
    /// Hedging delay in milliseconds (overrides `[solver] hedge_ms` when set).
    pub hedge_ms: Option<u64>,
    /// `--overlap` / `--no-overlap`, if given (else the pipeline file's `[manager] overlap`).
    pub overlap: Option<bool>,
    /// iceoryx2 prefix (overrides the file when set).
    pub iox_prefix: Option<String>,
    /// The episode's goal, published once every actor is ready (its `episode` field is
    /// filled in with the run id). The manager starts the episode on it.
    pub goal: schema::Goal,
}

fn free_port() -> anyhow::Result<u16> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").context("finding a free TCP port")?;
    Ok(l.local_addr()?.port())
}

/// The endpoint with port 0 replaced by a free port.
fn resolve_endpoint(e: &str) -> anyhow::Result<String> {
    match e.strip_suffix(":0") {
        Some(host) => Ok(format!("{host}:{}", free_port()?)),
        None => Ok(e.to_string()),
    }
}

/// SIGINT, then SIGTERM, then SIGKILL, waiting for each child in turn.
fn shut_down(actors: &mut [Actor], policy: &pipeline::Policy) {
    let steps = [
        (Signal::SIGINT, policy.sigint_timeout_s),
        (Signal::SIGTERM, policy.sigterm_timeout_s),
        (Signal::SIGKILL, 5.0),
    ];
    for (sig, wait_s) in steps {
        let mut any = false;
        for a in actors.iter_mut() {
            if a.poll().is_none() && !a.exited {
                any = true;
                if sig != Signal::SIGINT {
                    tracing::warn!("{} did not stop; sending {sig}", a.name);
                }
                let _ = kill(a.pid(), sig);
            }
        }
        if !any {
            return;
        }
        let deadline = Instant::now() + Duration::from_secs_f64(wait_s.max(0.0));
        while Instant::now() < deadline {
            if actors.iter_mut().all(|a| {
                a.poll();
                a.exited
            }) {
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    for a in actors.iter_mut() {
        let _ = a.child.wait();
    }
}

/// Runs one episode as a pipeline of processes.
pub fn run(pipeline: &Pipeline, launch: &Launch) -> anyhow::Result<Outcome> {
    let interrupted = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, interrupted.clone())
            .context("installing the Ctrl-C handler")?;
    }
    let prefix = launch
        .iox_prefix
        .clone()
        .unwrap_or_else(|| pipeline.transport.iceoryx_prefix.clone());
    let run_id = if pipeline.transport.run_id.is_empty() {
        format!("r{}", std::process::id())
    } else {
        pipeline.transport.run_id.clone()
    };
    let zenoh_jobs = pipeline.solver.transport == pipeline::JobTransport::Zenoh;
    let local = LocalConfig::new(&run_id).with_prefix(&prefix);
    let stale = cleanup_dead_nodes(&local)?;
    if stale.removed > 0 {
        eprintln!(
            "pipeline: removed {} stale iceoryx2 node(s) of earlier runs",
            stale.removed
        );
    }
    let workers = launch.workers.unwrap_or_else(|| pipeline.workers()).max(1);
    let listen = resolve_endpoint(&pipeline.transport.zenoh_listen)?;
    // The supervisor's own workers reach a manager listening on every interface via loopback.
    let connect = listen.replace("0.0.0.0", "127.0.0.1");
    let wiring = |kind: &str, name: &str| -> Vec<String> {
        let mut v = vec![
            "actor".to_string(),
            kind.to_string(),
            "--run-id".into(),
            run_id.clone(),
            "--bus-prefix".into(),
            prefix.clone(),
            "--name".into(),
            name.to_string(),
        ];
        if zenoh_jobs {
            v.push("--jobs-over-zenoh".into());
        }
        v.extend(launch.episode_argv.iter().cloned());
        v
    };
    let policy = &pipeline.supervisor;
    let start_timeout = Duration::from_secs_f64(policy.start_timeout_s);
    let mut actors: Vec<Actor> = Vec::new();
    let recording = pipeline
        .recorder
        .enabled
        .then(|| launch.out.join(&pipeline.recorder.file));
    // The supervisor's own ear for the report, made before the manager can send it.
    let ear = LocalBus::new(&local, "supervisor")?;
    let reports = ear.subscriber::<schema::EpisodeReport>()?;
    // Kept until the end: a sample in a segment the manager has not mapped yet would go with
    // its port.
    let goals = ear.publisher::<schema::Goal>()?;
    // The pure-TAMP baseline asks no VLM.
    let with_prompter = launch.goal.mode != schema::Mode::Tamp;

    let result = (|| -> anyhow::Result<(Option<String>, u32)> {
        // Every actor starts at once; the goal goes out only when all are ready (subscribed),
        // so the recorder hears the whole episode and the scene, prompter and executor are up
        // before the manager asks them anything. (Concurrent creation of one service is
        // retried in the bus: iceoryx2 may report it as corrupted meanwhile.)
        if let Some(rec) = &recording {
            let mut argv = wiring("recorder", "recorder");
            argv.extend(["--record".into(), rec.display().to_string()]);
            if pipeline.recorder.viz {
                argv.push("--viz".into());
            }
            actors.push(spawn(&launch.exe, "recorder", "recorder", argv)?);
        }
        for kind in ["scene", "prompter", "executor"] {
            if kind == "prompter" && !with_prompter {
                continue;
            }
            actors.push(spawn(&launch.exe, kind, "core", wiring(kind, kind))?);
        }
        for i in 0..workers {
            let name = format!("solver-{i}");
            let mut argv = wiring("solver", &name);
            argv.extend(["--zenoh-connect".into(), connect.clone()]);
            actors.push(spawn(&launch.exe, &name, "solver", argv)?);
        }
        // The manager starts alongside them: it waits itself until their subscribers exist
        // (and the workers' tokens), so loading it overlaps with theirs.
        let mut argv = wiring("manager", "manager");
        argv.extend([
            "--zenoh-listen".into(),
            listen.clone(),
            "--slots".into(),
            (workers + pipeline.solver.remote_workers).to_string(),
            "--wait-subscribers".into(),
            (1 + usize::from(recording.is_some())).to_string(),
            "--hedge-ms".into(),
            launch
                .hedge_ms
                .unwrap_or(pipeline.solver.hedge_ms)
                .to_string(),
        ]);
        if launch.split.unwrap_or(pipeline.solver.split) {
            argv.push("--split".into());
        }
        if launch.overlap.unwrap_or(pipeline.manager.overlap) {
            argv.push("--overlap".into());
        }
        actors.push(spawn(&launch.exe, "manager", "manager", argv)?);
        let mut slowest = (Duration::ZERO, String::new());
        for a in actors.iter_mut() {
            let took = a.wait_ready(start_timeout)?;
            tracing::debug!("{} ready after {:.0} ms", a.name, 1e3 * took.as_secs_f64());
            if took > slowest.0 {
                slowest = (took, a.name.clone());
            }
        }
        // Every subscriber of the goal (the manager, the recorder) exists now.
        let goal = schema::Goal {
            episode: run_id.clone(),
            ..launch.goal.clone()
        };
        goals
            .send(&goal)
            .context("publishing the Goal to the manager")?;
        eprintln!(
            "pipeline: {} actors up in {:.2} s (the last: {}) ({workers} solver workers{}), \
             run id {run_id}",
            actors.len(),
            slowest.0.as_secs_f64(),
            slowest.1,
            if zenoh_jobs {
                format!(" over zenoh, manager at {listen}")
            } else {
                String::new()
            }
        );
        let mut restarts = 0u32;
        let mut pending_restarts: Vec<(usize, Instant)> = Vec::new();
        loop {
            if interrupted.load(Ordering::Relaxed) {
                eprintln!("pipeline: interrupted, shutting down");
                return Ok((None, restarts));
            }
            if let Some(r) = reports.try_recv()? {
                let r = r.decode()?;
                return Ok((Some(r.report_json), restarts));
            }
            for (i, a) in actors.iter_mut().enumerate() {
                let Some(status) = a.poll() else {
                    continue;
                };
                match a.kind {
                    "solver" => {
                        let now = Instant::now();
                        let window = Duration::from_secs_f64(policy.restart_window_s);
                        a.restarts.retain(|t| now.duration_since(*t) < window);
                        if a.restarts.len() as u32 >= policy.max_restarts {
                            eprintln!(
                                "pipeline: {} exited ({status}) {} times within {window:?}; not restarted",
                                a.name, policy.max_restarts
                            );
                            continue;
                        }
                        let backoff = (policy.backoff_initial_s
                            * 2f64.powi(a.restarts.len() as i32))
                        .min(policy.backoff_max_s);
                        eprintln!(
                            "pipeline: {} exited ({status}); restarting in {backoff:.1} s",
                            a.name
                        );
                        a.restarts.push(now);
                        pending_restarts.push((i, now + Duration::from_secs_f64(backoff)));
                    }
                    "manager" => {
                        // Its report may still be on its way.
                        if let Some(r) = reports.recv_timeout(Duration::from_millis(500))? {
                            return Ok((Some(r.decode()?.report_json), restarts));
                        }
                        bail!("the manager exited ({status}) without a report");
                    }
                    "recorder" => eprintln!("pipeline: the recorder exited early ({status})"),
                    _ => bail!(
                        "the {} actor exited ({status}); the episode cannot go on",
                        a.name
                    ),
                }
            }
            let now = Instant::now();
            let due: Vec<usize> = pending_restarts
                .iter()
                .filter(|(_, t)| *t <= now)
                .map(|(i, _)| *i)
                .collect();
            pending_restarts.retain(|(_, t)| *t > now);
            for i in due {
                // The dead worker's node would hold its publishers; remove it first.
                cleanup_dead_nodes(&local)?;
                let old = &actors[i];
                let mut fresh = spawn(&launch.exe, &old.name.clone(), "solver", old.argv.clone())?;
                fresh.restarts = old.restarts.clone();
                actors[i] = fresh;
                restarts += 1;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    })();

    // The recorder stops by itself once it has the report; give it the time to drain.
    let (report, restarts) = match &result {
        Ok((r, n)) => (r.clone(), *n),
        Err(_) => (None, 0),
    };
    if report.is_some() {
        let deadline = Instant::now() + Duration::from_secs(10);
        while let Some(rec) = actors
            .iter_mut()
            .find(|a| a.kind == "recorder" && !a.exited)
        {
            if rec.poll().is_some() || Instant::now() > deadline {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    shut_down(&mut actors, policy);
    drop(reports);
    drop(goals);
    drop(ear);
    let cleaned = cleanup_dead_nodes(&local);
    // The prefix's last segment goes only if no other run uses it.
    let _ = remove_domain(&local);
    if let Err(e) = cleaned {
        tracing::warn!("cleaning the run's shared memory: {e}");
    }
    let (report, restarts) = match result {
        Ok(_) => (report, restarts),
        Err(e) => return Err(e),
    };
    Ok(Outcome {
        report_json: report,
        recording,
        restarts,
        interrupted: interrupted.load(Ordering::Relaxed),
    })
}
