//! The worker process: a receiving thread (subproblems, cancels) and a solving thread, with a
//! zenoh liveliness token so the manager sees the worker join and die.
//!
//! Two transports. `Local`: subproblems and results on iceoryx2 (zero copy; the pipeline's
//! default), zenoh for the liveliness token only. `Remote`: everything over zenoh, for a worker
//! on another machine (`vlm-tamp worker --connect tcp/HOST:PORT`). The solving thread publishes
//! its own results (iceoryx2 ports are not `Send`, so it makes its own node), which keeps the
//! receiving thread free to take a Cancel while a solve runs.

use std::cell::RefCell;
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
        tracing::debug!(
            "job {}: cancel from slot {} received",
            c.job_id,
            c.from_slot
        );
        let dropped = q.cancel(c);
        if !dropped.is_empty() {
            tracing::debug!("job {}: dropped {} queued slots", c.job_id, dropped.len());
        }
    }
}

/// Where the solving thread sends results and status beats.
trait Outbox {
    fn beat(&mut self, beat: &schema::Heartbeat) -> Result<(), BusError>;
    fn solved(&mut self, s: &schema::Solution) -> Result<(), BusError>;
    fn failed(&mut self, f: &schema::Failure) -> Result<(), BusError>;
}

struct LocalOutbox {
    _bus: LocalBus,
    status: bus::local::LocalPublisher<schema::Heartbeat>,
    solutions: bus::local::LocalPublisher<schema::Solution>,
    failures: bus::local::LocalPublisher<schema::Failure>,
}

impl LocalOutbox {
    fn new(config: &LocalConfig, name: &str) -> Result<Self, BusError> {
        let bus = LocalBus::new(config, &format!("{name}-out"))?;
        let topic = bus.topic(STATUS_TOPIC)?;
        Ok(LocalOutbox {
            status: bus.publisher_on(&topic, bus::local::Qos::of::<schema::Heartbeat>())?,
            solutions: bus.publisher()?,
            failures: bus.publisher()?,
            _bus: bus,
        })
    }
}

thread_local! {
    /// The solving thread's outbox. A split solve reports its share's progress from deep inside
    /// the solve through a `Send + Sync` sink, while iceoryx2 ports are not `Send`; the sink
    /// finds the outbox here (it runs on the solving thread) and publishes at once. A beat
    /// handed to another thread would wait for a free core: milliseconds when both are busy.
    static OUTBOX: RefCell<Option<Box<dyn Outbox>>> = const { RefCell::new(None) };
}

/// Runs `f` on this thread's outbox; `None` when the thread has none.
fn with_outbox<R>(
    f: impl FnOnce(&mut dyn Outbox) -> Result<R, BusError>,
) -> Option<Result<R, BusError>> {
    OUTBOX.with(|o| o.borrow_mut().as_mut().map(|out| f(out.as_mut())))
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
    fn beat(&mut self, beat: &schema::Heartbeat) -> Result<(), BusError> {
        tolerate_dead(self.status.send(beat))
    }
    fn solved(&mut self, s: &schema::Solution) -> Result<(), BusError> {
        tolerate_dead(self.solutions.send(s))
    }
    fn failed(&mut self, f: &schema::Failure) -> Result<(), BusError> {
        tolerate_dead(self.failures.send(f))
    }
}

struct RemoteOutbox {
    rt: tokio::runtime::Handle,
    status: bus::remote::RemotePublisher<schema::Heartbeat>,
    solutions: bus::remote::RemotePublisher<schema::Solution>,
    failures: bus::remote::RemotePublisher<schema::Failure>,
}

impl Outbox for RemoteOutbox {
    fn beat(&mut self, beat: &schema::Heartbeat) -> Result<(), BusError> {
        self.rt.block_on(self.status.send(beat))
    }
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
    out: Box<dyn Outbox>,
) -> Result<(), BusError> {
    OUTBOX.with(|o| *o.borrow_mut() = Some(out));
    let result = solve_jobs(scene, kitchen, name, shared, stop);
    OUTBOX.with(|o| o.borrow_mut().take());
    result
}

fn solve_jobs(
    scene: &Scene,
    kitchen: &Kitchen,
    name: &str,
    shared: &Shared,
    stop: &AtomicBool,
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
        with_outbox(|o| o.beat(&beat)).unwrap_or(Ok(()))?;
        tracing::info!(
            "{name}: job {} slot {} ({}) started",
            job.job_id,
            job.slot,
            job.item
        );
        fault_kill_once(name, seq);
        let share = (job.split_slots > 1).then(|| share_sink(&beat));
        let result = solve(scene, kitchen, name, &job, cancel, share);
        shared
            .queue
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .finish();
        if let Err(f) = &result
            && f.cancelled
        {
            tracing::debug!("job {} slot {}: stopped (cancelled)", job.job_id, job.slot);
            // When the slot really stopped, for the manager's cancel latency: the Failure is
            // read only when the manager next looks (maybe after executing the winner's plan).
            let stopped = schema::Heartbeat {
                state: "cancelled".into(),
                unix_ns: unix_ns(),
                ..beat.clone()
            };
            if let Some(Err(e)) = with_outbox(|o| o.beat(&stopped)) {
                tracing::warn!("cancelled beat of job {}: {e}", job.job_id);
            }
        }
        match result {
            Ok(s) => with_outbox(|o| o.solved(&s)),
            Err(f) => with_outbox(|o| o.failed(&f)),
        }
        .unwrap_or(Ok(()))?;
    }
}

/// Split mode: the solve's share events as status beats of its job and slot.
fn share_sink(started: &schema::Heartbeat) -> tamp::ShareSink {
    let template = started.clone();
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
        // A beat that cannot be sent only makes the manager wait for the slot's result.
        if let Some(Err(e)) = with_outbox(|o| o.beat(&beat)) {
            tracing::warn!("share beat of job {}: {e}", beat.job_id);
        }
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
        let solver = match &opts.transport {
            Transport::Local { local, .. } => {
                let local = local.clone();
                let shared = &shared;
                scope.spawn(move || -> Result<(), BusError> {
                    let out = LocalOutbox::new(&local, name)?;
                    solve_loop(scene, kitchen, name, shared, stop, Box::new(out))
                })
            }
            Transport::Remote(_) => {
                let out = RemoteOutbox {
                    rt: rt.handle().clone(),
                    status: rt.block_on(
                        session.publisher_on(
                            &TopicName::new(&zenoh_config.pipeline, STATUS_TOPIC)
                                .map_err(BusError::from)?,
                        ),
                    )?,
                    solutions: rt.block_on(session.publisher())?,
                    failures: rt.block_on(session.publisher())?,
                };
                let shared = &shared;
                scope.spawn(move || solve_loop(scene, kitchen, name, shared, stop, Box::new(out)))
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
        received?;
        solved?;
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
                Ok(j) => {
                    tracing::debug!("{name}: job {} slot {}: received", j.job_id, j.slot);
                    shared.offer(name, j)
                }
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
