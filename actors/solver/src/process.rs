//! The worker process: a receiving thread (subproblems, cancels) and a solving thread, with a
//! zenoh liveliness token so the manager sees the worker join and die, and a status thread
//! that publishes the beats (`started`, and in split mode `share-failed`, `share-done`).
//!
//! Two transports. `Local`: subproblems and results on iceoryx2 (zero copy; the pipeline's
//! default), zenoh for the liveliness token only. `Remote`: everything over zenoh, for a worker
//! on another machine (`vlm-tamp worker --connect tcp/HOST:PORT`). The solving thread publishes
//! its own results (iceoryx2 ports are not `Send`, so it makes its own node), which keeps the
//! receiving thread free to take a Cancel while a solve runs.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Condvar, Mutex};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use bus::local::{LocalBus, LocalConfig, Waiter};
use bus::remote::{RemoteBus, RemoteConfig};
use bus::{BusError, TopicName};
use tamp::kitchen::Kitchen;
use world::Scene;

use crate::queue::Queue;
use crate::solve::solve;

/// The topic of a worker's status beats (`started` when it begins a slot).
pub const STATUS_TOPIC: &str = "solver/status";

/// How a worker reaches the manager.
#[derive(Debug, Clone)]
pub enum Transport {
    /// iceoryx2 on this machine; zenoh only for liveliness.
    Local {
        /// The iceoryx2 side.
        local: LocalConfig,
        /// The zenoh side (liveliness).
        remote: RemoteConfig,
    },
    /// zenoh for everything.
    Remote(RemoteConfig),
}

/// A worker's settings.
#[derive(Debug, Clone)]
pub struct WorkerOptions {
    /// The worker's name (`solver-0`): the liveliness token, the assignee of slots.
    pub name: String,
    /// How it talks.
    pub transport: Transport,
}

/// Why a worker stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    /// The bus failed.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// The async runtime for zenoh could not start.
    #[error("cannot start the runtime for zenoh: {0}")]
    Runtime(std::io::Error),
    /// The solving thread panicked (a bug in the solver).
    #[error("the solving thread of {0} panicked")]
    Panicked(String),
}

/// Nanoseconds since the Unix epoch (0 if the clock is before it).
pub fn unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

/// What the receiving thread hands the solving thread.
struct Shared {
    queue: Mutex<Queue>,
    wake: Condvar,
}

impl Shared {
    fn offer(&self, me: &str, job: schema::Subproblem) {
        let mut q = self.queue.lock().unwrap_or_else(|p| p.into_inner());
        if q.offer(me, job) {
            self.wake.notify_all();
        }
    }
    fn cancel(&self, c: &schema::Cancel) {
        let mut q = self.queue.lock().unwrap_or_else(|p| p.into_inner());
        let dropped = q.cancel(c);
        if !dropped.is_empty() {
            tracing::debug!("job {}: dropped {} queued slots", c.job_id, dropped.len());
        }
    }
}

/// Where the solving thread sends results.
trait Outbox {
    fn solved(&mut self, s: &schema::Solution) -> Result<(), BusError>;
    fn failed(&mut self, f: &schema::Failure) -> Result<(), BusError>;
}

struct LocalOutbox {
    _bus: LocalBus,
    solutions: bus::local::LocalPublisher<schema::Solution>,
    failures: bus::local::LocalPublisher<schema::Failure>,
}

impl LocalOutbox {
    fn new(config: &LocalConfig, name: &str) -> Result<Self, BusError> {
        let bus = LocalBus::new(config, &format!("{name}-out"))?;
        Ok(LocalOutbox {
            solutions: bus.publisher()?,
            failures: bus.publisher()?,
            _bus: bus,
        })
    }
}

/// The status thread: publishes the beats the solving thread queues, also while it solves
/// (a split solve reports its failed share skeletons mid-solve); ends when the queue closes.
fn publish_beats(
    rx: &mpsc::Receiver<schema::Heartbeat>,
    mut send: impl FnMut(&schema::Heartbeat) -> Result<(), BusError>,
) -> Result<(), BusError> {
    while let Ok(beat) = rx.recv() {
        send(&beat)?;
    }
    Ok(())
}

/// A dead subscriber (a killed actor not cleaned up yet) makes a send report fewer deliveries;
/// the live ones got the message, so that is logged, not fatal.
fn tolerate_dead(r: Result<(), BusError>) -> Result<(), BusError> {
    match r {
        Err(e @ BusError::NotDelivered { .. }) => {
            tracing::warn!("{e}");
            Ok(())
        }
        other => other,
    }
}

impl Outbox for LocalOutbox {
    fn solved(&mut self, s: &schema::Solution) -> Result<(), BusError> {
        tolerate_dead(self.solutions.send(s))
    }
    fn failed(&mut self, f: &schema::Failure) -> Result<(), BusError> {
        tolerate_dead(self.failures.send(f))
    }
}

struct RemoteOutbox {
    rt: tokio::runtime::Handle,
    solutions: bus::remote::RemotePublisher<schema::Solution>,
    failures: bus::remote::RemotePublisher<schema::Failure>,
}

impl Outbox for RemoteOutbox {
    fn solved(&mut self, s: &schema::Solution) -> Result<(), BusError> {
        self.rt.block_on(self.solutions.send(s))
    }
    fn failed(&mut self, f: &schema::Failure) -> Result<(), BusError> {
        self.rt.block_on(self.failures.send(f))
    }
}

/// The solving thread: takes queued slots one at a time until `stop`.
fn solve_loop(
    scene: &Scene,
    kitchen: &Kitchen,
    name: &str,
    shared: &Shared,
    stop: &AtomicBool,
    out: &mut dyn Outbox,
    beats: mpsc::Sender<schema::Heartbeat>,
) -> Result<(), BusError> {
    let mut seq = 0u64;
    loop {
        let (job, cancel) = {
            let mut q = shared.queue.lock().unwrap_or_else(|p| p.into_inner());
            loop {
                if stop.load(Ordering::Relaxed) {
                    return Ok(());
                }
                if let Some(next) = q.start_next() {
                    break next;
                }
                q = shared
                    .wake
                    .wait_timeout(q, Duration::from_millis(100))
                    .unwrap_or_else(|p| p.into_inner())
                    .0;
            }
        };
        seq += 1;
        let beat = schema::Heartbeat {
            actor: name.to_string(),
            pid: std::process::id(),
            seq,
            state: "started".into(),
            job_id: job.job_id,
            slot: job.slot,
            unix_ns: unix_ns(),
            ..Default::default()
        };
        // The status thread is gone only when its publisher failed: that error ends the worker.
        let _ = beats.send(beat.clone());
        tracing::info!(
            "{name}: job {} slot {} ({}) started",
            job.job_id,
            job.slot,
            job.item
        );
        fault_kill_once(name, seq);
        let share = (job.split_slots > 1).then(|| share_sink(&beat, beats.clone()));
        let result = solve(scene, kitchen, name, &job, cancel, share);
        shared
            .queue
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .finish();
        match result {
            Ok(s) => out.solved(&s)?,
            Err(f) => out.failed(&f)?,
        }
    }
}

/// Split mode: the solve's share events as status beats of its job and slot.
fn share_sink(
    started: &schema::Heartbeat,
    beats: mpsc::Sender<schema::Heartbeat>,
) -> tamp::ShareSink {
    let template = started.clone();
    // mpsc::Sender is Sync: the sink may be called from the solving thread only, but Settings
    // (which carries it) must be Send + Sync.
    tamp::ShareSink(std::sync::Arc::new(move |event| {
        let mut beat = template.clone();
        beat.unix_ns = unix_ns();
        match event {
            tamp::ShareEvent::Failed { position } => {
                beat.state = "share-failed".into();
                beat.position = position as u32 + 1;
            }
            tamp::ShareEvent::Done { first_round } => {
                beat.state = "share-done".into();
                beat.first_round = first_round as u32;
            }
        }
        let _ = beats.send(beat);
    }))
}

/// Fault injection for the end-to-end tests: with
/// `VLM_TAMP_FAULT_KILL=<worker>:<marker file>[:<n>]` the named worker SIGKILLs itself 20 ms
/// into its `n`-th slot (default 1), i.e. while it solves, once: the marker file records that
/// it happened, so its restarted self solves normally.
fn fault_kill_once(name: &str, seq: u64) {
    let Ok(spec) = std::env::var("VLM_TAMP_FAULT_KILL") else {
        return;
    };
    let Some((who, rest)) = spec.split_once(':') else {
        return;
    };
    let (marker, nth) = match rest.rsplit_once(':') {
        Some((m, n)) if n.parse::<u64>().is_ok() => (m, n.parse::<u64>().unwrap_or(1)),
        _ => (rest, 1),
    };
    if who != name || seq != nth || std::path::Path::new(marker).exists() {
        return;
    }
    if std::fs::write(marker, format!("{name} slot {seq}")).is_ok() {
        tracing::warn!("{name}: VLM_TAMP_FAULT_KILL: killing myself mid-solve");
        std::thread::spawn(|| {
            std::thread::sleep(Duration::from_millis(20));
            let _ =
                nix::sys::signal::kill(nix::unistd::Pid::this(), nix::sys::signal::Signal::SIGKILL);
        });
    }
}

fn runtime() -> Result<tokio::runtime::Runtime, WorkerError> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .map_err(WorkerError::Runtime)
}

/// Runs a worker until `stop` is set (by a signal handler) or the bus fails.
pub fn run_worker(
    scene: &Scene,
    kitchen: &Kitchen,
    opts: &WorkerOptions,
    stop: &AtomicBool,
) -> Result<(), WorkerError> {
    let rt = runtime()?;
    let shared = Shared {
        queue: Mutex::new(Queue::new()),
        wake: Condvar::new(),
    };
    let name = opts.name.as_str();
    let zenoh_config = match &opts.transport {
        Transport::Local { remote, .. } => remote,
        Transport::Remote(remote) => remote,
    };
    let session = rt.block_on(RemoteBus::open(zenoh_config))?;
    let result = std::thread::scope(|scope| -> Result<(), WorkerError> {
        let (beats, beat_rx) = mpsc::channel::<schema::Heartbeat>();
        let (solver, status) = match &opts.transport {
            Transport::Local { local, .. } => {
                let shared = &shared;
                let status_config = local.clone();
                let status = scope.spawn(move || -> Result<(), BusError> {
                    let bus = LocalBus::new(&status_config, &format!("{name}-status"))?;
                    let topic = bus.topic(STATUS_TOPIC)?;
                    let p = bus.publisher_on(&topic, bus::local::Qos::of::<schema::Heartbeat>())?;
                    publish_beats(&beat_rx, |b| tolerate_dead(p.send(b)))
                });
                let local = local.clone();
                let solver = scope.spawn(move || -> Result<(), BusError> {
                    let mut out = LocalOutbox::new(&local, name)?;
                    solve_loop(scene, kitchen, name, shared, stop, &mut out, beats)
                });
                (solver, status)
            }
            Transport::Remote(_) => {
                let p = rt.block_on(
                    session.publisher_on::<schema::Heartbeat>(
                        &TopicName::new(&zenoh_config.pipeline, STATUS_TOPIC)
                            .map_err(BusError::from)?,
                    ),
                )?;
                let handle = rt.handle().clone();
                let status = scope.spawn(move || -> Result<(), BusError> {
                    publish_beats(&beat_rx, |b| handle.block_on(p.send(b)))
                });
                let mut out = RemoteOutbox {
                    rt: rt.handle().clone(),
                    solutions: rt.block_on(session.publisher())?,
                    failures: rt.block_on(session.publisher())?,
                };
                let shared = &shared;
                let solver = scope
                    .spawn(move || solve_loop(scene, kitchen, name, shared, stop, &mut out, beats));
                (solver, status)
            }
        };
        // Subscribers first, then the token: the manager sends as soon as it sees the token.
        let received = match &opts.transport {
            Transport::Local { local, .. } => {
                receive_local(local, name, &shared, stop, &rt, &session)
            }
            Transport::Remote(_) => receive_remote(&rt, &session, name, &shared, stop),
        };
        stop.store(true, Ordering::Relaxed);
        shared.wake.notify_all();
        if let Some(r) = shared
            .queue
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .running()
        {
            r.cancel.store(true, Ordering::Relaxed);
        }
        let solved = solver
            .join()
            .map_err(|_| WorkerError::Panicked(name.to_string()))?;
        // The solving thread's end closed the beat queue, so the status thread ends too.
        let beaten = status
            .join()
            .map_err(|_| WorkerError::Panicked(name.to_string()))?;
        received?;
        solved?;
        beaten?;
        Ok(())
    });
    let _ = rt.block_on(session.close());
    result
}

fn receive_local(
    config: &LocalConfig,
    name: &str,
    shared: &Shared,
    stop: &AtomicBool,
    rt: &tokio::runtime::Runtime,
    session: &RemoteBus,
) -> Result<(), WorkerError> {
    let bus = LocalBus::new(config, name)?;
    let jobs = bus.subscriber::<schema::Subproblem>()?;
    let cancels = bus.subscriber::<schema::Cancel>()?;
    let _token = rt.block_on(session.announce(name))?;
    let waiter = Waiter::new()?;
    let _a = waiter.attach(&jobs)?;
    let _b = waiter.attach(&cancels)?;
    while !stop.load(Ordering::Relaxed) {
        // Cancels first: a cancel and the next job may arrive together.
        cancels.drain_events()?;
        // A message that does not decode is a sender's bug: say so, keep serving.
        while let Some(c) = cancels.try_recv()? {
            match c.decode() {
                Ok(c) => shared.cancel(&c),
                Err(e) => tracing::error!("{name}: {e}"),
            }
        }
        jobs.drain_events()?;
        while let Some(j) = jobs.try_recv()? {
            match j.decode() {
                Ok(j) => shared.offer(name, j),
                Err(e) => tracing::error!("{name}: {e}"),
            }
        }
        waiter.wait(Duration::from_millis(200), |_| {})?;
    }
    Ok(())
}

enum Inbound {
    Job(Box<schema::Subproblem>),
    Cancel(schema::Cancel),
}

fn receive_remote(
    rt: &tokio::runtime::Runtime,
    session: &RemoteBus,
    name: &str,
    shared: &Shared,
    stop: &AtomicBool,
) -> Result<(), WorkerError> {
    let jobs = rt.block_on(session.subscriber::<schema::Subproblem>())?;
    let cancels = rt.block_on(session.subscriber::<schema::Cancel>())?;
    let _token = rt.block_on(session.announce(name))?;
    let (tx, rx) = mpsc::channel();
    let tx2 = tx.clone();
    rt.spawn(async move {
        while let Some(s) = jobs.recv().await {
            match s.decode() {
                Ok(j) => {
                    if tx.send(Inbound::Job(Box::new(j))).is_err() {
                        break;
                    }
                }
                Err(e) => tracing::warn!("{e}"),
            }
        }
    });
    rt.spawn(async move {
        while let Some(s) = cancels.recv().await {
            match s.decode() {
                Ok(c) => {
                    if tx2.send(Inbound::Cancel(c)).is_err() {
                        break;
                    }
                }
                Err(e) => tracing::warn!("{e}"),
            }
        }
    });
    while !stop.load(Ordering::Relaxed) {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(Inbound::Job(j)) => shared.offer(name, *j),
            Ok(Inbound::Cancel(c)) => shared.cancel(&c),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
    }
    Ok(())
}
