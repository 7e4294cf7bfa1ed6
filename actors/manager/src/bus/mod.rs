//! The manager's [`Engine`] over the bus (the pipeline's seam): observe asks the scene actor,
//! solve runs a deterministic portfolio over the solver workers, execute asks the executor;
//! the symbolic check runs here, in the manager (it is a fast discrete-only search).
//!
//! Workers are seen through their zenoh liveliness tokens (joined, left or died); a job whose
//! worker vanished is re-sent to another worker with the same slot and seed
//! (`solver::portfolio`), so the outcome does not depend on timing.

use std::cell::Cell;
use std::collections::{BTreeMap, BTreeSet};
use std::rc::Rc;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use bus::BusError;
use bus::local::{LocalBus, LocalConfig, LocalPublisher, LocalSubscriber, Qos};
use bus::remote::{Presence, RemoteBus, RemoteConfig};
use scene_actor::wire::{parse_relation, sprinkled_to_wire, to_wire};
use solver::convert::{collided_from_wire, patterns_to_wire, plan_from_wire};
use solver::portfolio::Decision;
use tamp::kitchen::Kitchen;
use world::{Scene, WorldState};

mod execute;
mod jobs;

use jobs::{Run, apply_presence};

use crate::episode::{Engine, Job, JobFailure, Observation, Solved};
use crate::goal::{EpisodeFacts, Target};

/// How the bus engine is set up.
#[derive(Debug, Clone)]
pub struct BusOptions {
    /// The iceoryx2 side.
    pub local: LocalConfig,
    /// The zenoh side (liveliness of the workers).
    pub remote: RemoteConfig,
    /// Portfolio slots per subproblem attempt (the pipeline's number of workers).
    pub slots: u32,
    /// Split mode: the slots also share the first round of skeletons (`tamp::Share`).
    pub split: bool,
    /// Hedging: slots above 0 start only after this delay, or once slot 0 is off track
    /// (`solver::portfolio`, hedged mode); zero: every slot starts at once.
    pub hedge: Duration,
    /// How long to wait for the scene or the executor before giving up.
    pub timeout: Duration,
    /// How long a job may wait without any live worker before it fails.
    pub no_worker_timeout: Duration,
    /// Send jobs to the workers over zenoh (workers on other machines) instead of iceoryx2.
    /// Every job and result is still published on the local bus, so the recorder has it.
    pub jobs_over_zenoh: bool,
    /// Execute ahead: the executor's check of a solution runs while the next item is solved
    /// (`crate::ahead`); false: each check is waited for.
    pub overlap: bool,
}

/// A worker's message that came over zenoh, to be mirrored onto the local bus.
enum Inbound {
    Solution(Box<schema::Solution>),
    Failure(Box<schema::Failure>),
    Status(schema::Heartbeat),
}

/// The zenoh side of the jobs (distributed pipeline).
struct RemoteJobs {
    jobs: bus::remote::RemotePublisher<schema::Subproblem>,
    cancels: bus::remote::RemotePublisher<schema::Cancel>,
    inbox: mpsc::Receiver<Inbound>,
    mirror_solutions: LocalPublisher<schema::Solution>,
    mirror_failures: LocalPublisher<schema::Failure>,
    mirror_status: LocalPublisher<schema::Heartbeat>,
}

/// Why the bus engine could not start.
#[derive(Debug, thiserror::Error)]
pub enum BusEngineError {
    /// A port or session could not be made.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// The runtime for zenoh could not start.
    #[error("cannot start the runtime for zenoh: {0}")]
    Runtime(std::io::Error),
}

/// The pipeline's engine.
pub struct BusEngine<'s> {
    scene: &'s Scene,
    kitchen: &'s Kitchen,
    opts: BusOptions,
    _bus: LocalBus,
    state_requests: LocalPublisher<schema::StateRequest>,
    states: LocalSubscriber<schema::WorldState>,
    images: LocalSubscriber<schema::SceneImage>,
    jobs: LocalPublisher<schema::Subproblem>,
    cancels: LocalPublisher<schema::Cancel>,
    solutions: LocalSubscriber<schema::Solution>,
    failures: LocalSubscriber<schema::Failure>,
    exec: execute::Executions<'s>,
    status: LocalSubscriber<schema::Heartbeat>,
    presence: mpsc::Receiver<Presence>,
    workers: BTreeSet<String>,
    next_request: u64,
    next_job: u64,
    /// Where the last labelled image's id goes for the prompter client.
    pub image: Rc<Cell<Option<schema::ImageRef>>>,
    /// Seconds from each Subproblem's publication to the first worker starting on it.
    pub dispatch_s: Vec<f64>,
    /// Seconds from a Cancel to the cancelled slot's report that it stopped (slots that were
    /// still solving when cancelled).
    pub cancel_s: Vec<f64>,
    /// The budget every Subproblem carries (zero: the workers' own settings; the pure-TAMP
    /// baseline sets its long time limit here).
    pub budget: schema::Budget,
    /// When each job's cancel went out (Unix ns: compared with the workers' beat clocks).
    cancelled_at: std::cell::RefCell<BTreeMap<u64, u64>>,
    rt: tokio::runtime::Runtime,
    session: Option<RemoteBus>,
    remote_jobs: Option<RemoteJobs>,
    /// The last observation without image and the state it was asked for: the episode looks at
    /// one state several times between executions (is the item achieved, then which objects to
    /// plan with), and the scene answers a state request for a given state, so asking again
    /// only costs a round trip.
    last_observed: Option<(WorldState, Observation)>,
}

impl<'s> BusEngine<'s> {
    /// Opens every port (subscribers first) and starts watching the workers' tokens.
    pub fn new(
        scene: &'s Scene,
        kitchen: &'s Kitchen,
        opts: BusOptions,
    ) -> Result<Self, BusEngineError> {
        let bus = LocalBus::new(&opts.local, "manager")?;
        let states = bus.subscriber::<schema::WorldState>()?;
        let images = bus.subscriber::<schema::SceneImage>()?;
        let solutions = bus.subscriber::<schema::Solution>()?;
        let failures = bus.subscriber::<schema::Failure>()?;
        let executed = bus.subscriber::<schema::Executed>()?;
        let status = bus.subscriber_on::<schema::Heartbeat>(
            &bus.topic(solver::process::STATUS_TOPIC)?,
            Qos::of::<schema::Heartbeat>(),
        )?;
        let state_requests = bus.publisher::<schema::StateRequest>()?;
        let jobs = bus.publisher::<schema::Subproblem>()?;
        let cancels = bus.publisher::<schema::Cancel>()?;
        let executes = bus.publisher::<schema::Execute>()?;
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .map_err(BusEngineError::Runtime)?;
        let session = rt.block_on(RemoteBus::open(&opts.remote))?;
        let watcher = rt.block_on(session.watch_presence())?;
        let (tx, presence) = mpsc::channel();
        rt.spawn(async move {
            while let Some(p) = watcher.recv().await {
                if tx.send(p).is_err() {
                    break;
                }
            }
        });
        let remote_jobs = if opts.jobs_over_zenoh {
            let status_topic = session.topic(solver::process::STATUS_TOPIC)?;
            let solutions_in = rt.block_on(session.subscriber::<schema::Solution>())?;
            let failures_in = rt.block_on(session.subscriber::<schema::Failure>())?;
            let status_in =
                rt.block_on(session.subscriber_on::<schema::Heartbeat>(status_topic.as_str()))?;
            let (tx, inbox) = mpsc::channel();
            let (tx2, tx3) = (tx.clone(), tx.clone());
            rt.spawn(async move {
                while let Some(m) = solutions_in.recv().await {
                    match m.decode() {
                        Ok(s) => {
                            if tx.send(Inbound::Solution(Box::new(s))).is_err() {
                                break;
                            }
                        }
                        Err(e) => tracing::error!("{e}"),
                    }
                }
            });
            rt.spawn(async move {
                while let Some(m) = failures_in.recv().await {
                    match m.decode() {
                        Ok(f) => {
                            if tx2.send(Inbound::Failure(Box::new(f))).is_err() {
                                break;
                            }
                        }
                        Err(e) => tracing::error!("{e}"),
                    }
                }
            });
            rt.spawn(async move {
                while let Some(m) = status_in.recv().await {
                    match m.decode() {
                        Ok(b) => {
                            if tx3.send(Inbound::Status(b)).is_err() {
                                break;
                            }
                        }
                        Err(e) => tracing::error!("{e}"),
                    }
                }
            });
            Some(RemoteJobs {
                jobs: rt.block_on(session.publisher())?,
                cancels: rt.block_on(session.publisher())?,
                inbox,
                mirror_solutions: bus.publisher()?,
                mirror_failures: bus.publisher()?,
                mirror_status: bus.publisher_on(
                    &bus.topic(solver::process::STATUS_TOPIC)?,
                    Qos::of::<schema::Heartbeat>(),
                )?,
            })
        } else {
            None
        };
        Ok(Self {
            remote_jobs,
            last_observed: None,
            scene,
            kitchen,
            opts,
            _bus: bus,
            state_requests,
            states,
            images,
            jobs,
            cancels,
            solutions,
            failures,
            exec: execute::Executions::new(scene, executes, executed),
            status,
            presence,
            workers: BTreeSet::new(),
            next_request: 0,
            next_job: 0,
            image: Rc::new(Cell::new(None)),
            dispatch_s: Vec::new(),
            cancel_s: Vec::new(),
            budget: schema::Budget::default(),
            cancelled_at: std::cell::RefCell::new(BTreeMap::new()),
            rt,
            session: Some(session),
        })
    }

    /// Waits until `n` workers are alive or `timeout` passes; returns how many are.
    pub fn wait_for_workers(&mut self, n: usize, timeout: Duration) -> usize {
        let deadline = Instant::now() + timeout;
        while self.workers.len() < n && Instant::now() < deadline {
            if let Ok(p) = self.presence.recv_timeout(Duration::from_millis(20)) {
                apply_presence(&mut self.workers, p);
            }
        }
        self.workers.len()
    }

    /// Waits until the scene's and the executor's topics have `n` subscribers each (the
    /// actor, and the recorder when one runs), so the manager may start alongside them and
    /// still lose no request; `also` checks more topics (the prompter's). Returns whether they
    /// came within `timeout`.
    pub fn wait_for_actors(&self, n: usize, also: &dyn Fn() -> bool, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            if self.state_requests.subscribers() >= n && self.exec.subscribers() >= n && also() {
                return true;
            }
            if Instant::now() > deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// The live workers.
    pub fn workers(&self) -> &BTreeSet<String> {
        &self.workers
    }

    /// Asks the scene for its state (and image); `expect` is the state the manager believes
    /// in: an answer from before the last execution reached the scene is asked for again.
    pub fn request_state(
        &mut self,
        render: bool,
        expect: Option<&WorldState>,
    ) -> Result<schema::WorldState, String> {
        self.exec.pump()?;
        let want = expect.map(|s| to_wire(self.scene, s));
        for _round in 0..50 {
            self.next_request += 1;
            let id = self.next_request;
            self.state_requests
                .send(&schema::StateRequest {
                    request_id: id,
                    with_image: render,
                    annotation: "objects".into(),
                })
                .map_err(|e| e.to_string())?;
            let w = self.wait_state(id)?;
            if render {
                while let Some(img) = self.images.try_recv().map_err(|e| e.to_string())? {
                    let img = img.view().map_err(|e| e.to_string())?;
                    if img.request_id() == id {
                        self.image.set(Some(schema::ImageRef {
                            request_id: id,
                            width: img.width(),
                            height: img.height(),
                        }));
                    }
                }
            }
            let mut bare = w.clone();
            bare.relations.clear();
            bare.facts.clear();
            bare.request_id = 0;
            if want.as_ref().is_none_or(|want| *want == bare) {
                return Ok(w);
            }
            tracing::debug!(
                "state request {id}: the scene is behind the executed plans, asking again"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        Err("the scene actor's state does not follow the executed solutions".into())
    }

    fn wait_state(&mut self, id: u64) -> Result<schema::WorldState, String> {
        let deadline = Instant::now() + self.opts.timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(format!(
                    "the scene actor did not answer state request {id} within {:?}",
                    self.opts.timeout
                ));
            }
            if let Some(s) = self.states.recv_timeout(left).map_err(|e| e.to_string())? {
                let w = s.decode().map_err(|e| e.to_string())?;
                if w.request_id == id {
                    return Ok(w);
                }
            }
        }
    }

    /// Closes the zenoh session (the workers see the manager leave).
    pub fn close(mut self) {
        if let Some(s) = self.session.take() {
            let _ = self.rt.block_on(s.close());
        }
    }
}

impl BusEngine<'_> {
    /// Solves `job` on the workers; `veto` runs once it is out, and its `Err` withdraws it.
    fn solve_vetoed(
        &mut self,
        job: &Job<'_>,
        veto: &mut dyn FnMut() -> Result<(), String>,
    ) -> Result<Result<Solved<schema::Solution>, JobFailure>, String> {
        let started = Instant::now();
        self.next_job += 1;
        let base = schema::Subproblem {
            job_id: self.next_job,
            attempt: job.attempt,
            seed: job.seed,
            world: to_wire(self.scene, job.state),
            objects: job.objects.to_vec(),
            goals: vec![job.target.goal.clone()],
            action: None,
            budget: self.budget,
            slot: 0,
            assignee: String::new(),
            sprinkled: sprinkled_to_wire(&job.facts.sprinkled),
            only: patterns_to_wire(&job.target.only),
            item: job.target.item.to_string(),
            sent_unix_ns: 0,
            split_slots: if self.opts.split { self.opts.slots } else { 0 },
        };
        let decision = match self.portfolio(&base, veto) {
            Ok(Run::Vetoed(reason)) => return Err(reason),
            Ok(Run::Decided(d)) => Ok(d),
            Err(e) => Err(e),
        };
        let planning_s = started.elapsed().as_secs_f64();
        tracing::debug!("job {}: planned in {:.1} ms", base.job_id, 1e3 * planning_s);
        Ok(match decision {
            Ok(Decision::Solved(_, s)) => match plan_from_wire(&s) {
                Ok(plan) => Ok(Solved {
                    actions: plan.steps.iter().map(|s| s.text()).collect(),
                    motions: plan.motions(),
                    skeletons: plan.stats.skeletons,
                    planning_s,
                    solution: s,
                }),
                Err(e) => Err(JobFailure {
                    reason: e.to_string(),
                    collided: BTreeMap::new(),
                    planning_s,
                }),
            },
            Ok(Decision::Failed(fs)) => {
                let mut collided = BTreeMap::new();
                for f in &fs {
                    for (k, v) in collided_from_wire(&f.collided) {
                        *collided.entry(k).or_insert(0) += v;
                    }
                }
                Err(JobFailure {
                    reason: fs.first().map(|f| f.reason.clone()).unwrap_or_default(),
                    collided,
                    planning_s,
                })
            }
            Err(reason) => Err(JobFailure {
                reason,
                collided: BTreeMap::new(),
                planning_s,
            }),
        })
    }
}

impl Engine for BusEngine<'_> {
    type Solution = schema::Solution;

    fn observe(&mut self, state: &WorldState, render: bool) -> Observation {
        if !render
            && let Some((seen, obs)) = &self.last_observed
            && seen == state
        {
            tracing::debug!("observed (image: false): the same state as last time");
            return obs.clone();
        }
        if !render && self.exec.predicts(state) {
            let (relations, text) = scene_actor::observe(self.scene, state);
            tracing::debug!("observed (image: false): the world predicted ahead, read here");
            let obs = Observation {
                relations,
                text,
                image_png: None,
            };
            self.last_observed = Some((state.clone(), obs.clone()));
            return obs;
        }
        let started = Instant::now();
        let r = self.request_state(render, Some(state));
        tracing::debug!(
            "observed (image: {render}) in {:.1} ms",
            1e3 * started.elapsed().as_secs_f64()
        );
        match r {
            Ok(w) => {
                let obs = Observation {
                    relations: w.facts.iter().filter_map(|f| parse_relation(f)).collect(),
                    text: w.relations,
                    image_png: None,
                };
                self.last_observed = Some((state.clone(), obs.clone()));
                Observation {
                    // The prompter gets the image from the scene; the query only names it.
                    image_png: render.then(Vec::new),
                    ..obs
                }
            }
            Err(e) => {
                // The Engine seam has no error path for observing; the episode then sees an
                // empty world and fails its items, and the log says why.
                tracing::error!("observe: {e}");
                Observation::default()
            }
        }
    }

    fn check(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        target: &Target,
    ) -> Result<(), String> {
        crate::goal::symbolic_check(self.kitchen, self.scene, state, facts, target)
    }

    fn solve(&mut self, job: &Job<'_>) -> Result<Solved<schema::Solution>, JobFailure> {
        self.solve_vetoed(job, &mut || Ok(()))
            .unwrap_or_else(|reason| {
                Err(JobFailure {
                    reason,
                    ..JobFailure::default()
                })
            })
    }

    /// The job goes out first and the check runs while the workers solve (3 ms of grounding
    /// a subgoal, on the manager's critical path otherwise); a target the check rejects has its
    /// job cancelled, so the episode goes as if it had been checked first.
    fn check_and_solve(
        &mut self,
        job: &Job<'_>,
        checked: &mut dyn FnMut(),
    ) -> Result<Result<Solved<schema::Solution>, JobFailure>, String> {
        let (kitchen, scene) = (self.kitchen, self.scene);
        self.solve_vetoed(job, &mut || {
            crate::goal::symbolic_check(kitchen, scene, job.state, job.facts, job.target)?;
            checked();
            Ok(())
        })
    }

    fn execute(
        &mut self,
        state: &WorldState,
        facts: &mut EpisodeFacts,
        solution: &schema::Solution,
    ) -> Result<WorldState, String> {
        let (next, next_facts) = self.execute_now(state, facts, solution)?;
        *facts = next_facts;
        Ok(next)
    }

    fn execute_ahead(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        solution: &schema::Solution,
    ) -> Option<Result<(WorldState, EpisodeFacts), String>> {
        if !self.opts.overlap {
            return None;
        }
        Some(self.start_ahead(state, facts, solution))
    }

    fn settle(&mut self) -> Result<(WorldState, EpisodeFacts), String> {
        self.exec.settle(self.opts.timeout)
    }

    fn ahead_answered(&mut self) -> bool {
        self.exec.oldest_answered()
    }

    fn discard_ahead(&mut self) {
        self.exec.discard();
    }
}
