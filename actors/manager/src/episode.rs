//! One episode: the paper's Algorithm 1.

use std::collections::{BTreeMap, VecDeque};
use std::time::Instant;

use prompter::{Failed, Item, Mode, Objects, PromptError, Query, Vlm};
use serde::{Deserialize, Serialize};
use world::WorldState;
use world::relations::Relation;

use crate::ahead::{AHEAD_DEPTH, Ahead, Checkpoint, Progress, Settled};
use crate::goal::{EpisodeFacts, Target, achieved, direct_actions, target};
use crate::reduce::{planning_objects, significant};
use crate::report::{EpisodeReport, SubproblemRecord};

/// What the scene looks like: relations, their sentences, the labelled image.
#[derive(Debug, Clone, Default)]
pub struct Observation {
    /// Relations read off the geometry.
    pub relations: Vec<Relation>,
    /// The same as prompt sentences.
    pub text: Vec<String>,
    /// The labelled image (PNG), when rendered.
    pub image_png: Option<Vec<u8>>,
}

/// One TAMP call the manager makes.
#[derive(Debug, Clone)]
pub struct Job<'a> {
    /// The world now.
    pub state: &'a WorldState,
    /// Symbolic facts of the episode (what was sprinkled).
    pub facts: &'a EpisodeFacts,
    /// The reduced planning objects.
    pub objects: &'a [String],
    /// The item to achieve.
    pub target: &'a Target,
    /// Attempt number, 1..=N_TAMP.
    pub attempt: u32,
    /// The seed of this call.
    pub seed: u64,
}

/// A solved subproblem.
#[derive(Debug, Clone)]
pub struct Solved<S> {
    /// The solution, as the executor needs it.
    pub solution: S,
    /// Its actions in order, discrete arguments only (`(pick left chicken-leg)`).
    pub actions: Vec<String>,
    /// How many of them are base motions.
    pub motions: usize,
    /// Skeletons tried.
    pub skeletons: usize,
    /// Seconds spent planning.
    pub planning_s: f64,
}

/// A subproblem the solver could not solve.
#[derive(Debug, Clone, Default)]
pub struct JobFailure {
    /// Why.
    pub reason: String,
    /// Objects in the way, with counts.
    pub collided: BTreeMap<String, u32>,
    /// Seconds spent planning.
    pub planning_s: f64,
}

/// The geometric side of an episode: observing, checking, solving, executing. In process this
/// is the kitchen's TAMP solver and executor; in the pipeline, messages to other actors.
pub trait Engine {
    /// What a solved subproblem carries to the executor.
    type Solution;
    /// Reads relations (and an image) off the world.
    fn observe(&mut self, state: &WorldState, render: bool) -> Observation;
    /// The symbolic check: can the target be reached in the discrete-only domain?
    fn check(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        target: &Target,
    ) -> Result<(), String>;
    /// Solves one subproblem.
    fn solve(&mut self, job: &Job<'_>) -> Result<Solved<Self::Solution>, JobFailure>;
    /// An item's first attempt: [`Engine::check`], then (if the target passes, after calling
    /// `checked`) [`Engine::solve`]; `Err` is the check's reason. An engine whose solver runs
    /// elsewhere may start the solve first and check while it runs, cancelling the solve when
    /// the check fails: the outcome is the same, and the check is off the critical path.
    #[allow(clippy::type_complexity)]
    fn check_and_solve(
        &mut self,
        job: &Job<'_>,
        checked: &mut dyn FnMut(),
    ) -> Result<Result<Solved<Self::Solution>, JobFailure>, String> {
        self.check(job.state, job.facts, job.target)?;
        checked();
        Ok(self.solve(job))
    }
    /// Plays a solution on the world (checking it densely) and returns the new world.
    fn execute(
        &mut self,
        state: &WorldState,
        facts: &mut EpisodeFacts,
        solution: &Self::Solution,
    ) -> Result<WorldState, String>;
    /// Starts playing `solution` without waiting for its dense check and returns the world
    /// and facts it leads to if the check passes; the episode goes on from them while the
    /// check runs and asks [`Engine::settle`] before anything depends on it (`crate::ahead`).
    /// Up to [`crate::ahead::AHEAD_DEPTH`] executions stay unsettled while the next item is
    /// solved, each from the world the one before is predicted to lead to (one more for a
    /// moment: a solved item's execution is started before the oldest is settled). `None` (the default): this engine plays
    /// only synchronously, through `execute`.
    fn execute_ahead(
        &mut self,
        _state: &WorldState,
        _facts: &EpisodeFacts,
        _solution: &Self::Solution,
    ) -> Option<Result<(WorldState, EpisodeFacts), String>> {
        None
    }
    /// Waits for the oldest unsettled execution `execute_ahead` started: the world and facts
    /// after it, or why the executor rejected it.
    fn settle(&mut self) -> Result<(WorldState, EpisodeFacts), String> {
        Err("no execution is pending".into())
    }
    /// Whether the oldest unsettled execution's answer is in, so that [`Engine::settle`] would
    /// not wait; never blocks. The default (false) settles only when the episode must.
    fn ahead_answered(&mut self) -> bool {
        false
    }
    /// Drops every unsettled execution: the oldest was rejected or led elsewhere than
    /// predicted, so the later ones were planned from a world that does not come.
    fn discard_ahead(&mut self) {}
}

/// Settings of an episode.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EpisodeConfig {
    /// The natural-language goal.
    pub goal: String,
    /// Subgoals (the paper's method) or actions (its baseline).
    pub mode: Mode,
    /// N_reprompt: queries after the first.
    pub max_reprompts: u32,
    /// N_TAMP: attempts per subproblem with growing object sets.
    pub n_tamp: u32,
    /// Seed of the solver calls.
    pub seed: u64,
    /// Render the labelled image for each query (off in benchmarks).
    pub render: bool,
}

/// Something the episode did, for progress output.
#[derive(Debug, Clone)]
pub enum Event<'a> {
    /// A VLM query was answered.
    Plan {
        /// Query number (1 = first).
        query: u32,
        /// The accepted items.
        items: &'a [Item],
    },
    /// A subproblem attempt begins.
    Attempt {
        /// The item.
        item: &'a Item,
        /// Attempt number.
        attempt: u32,
        /// Its planning objects.
        objects: &'a [String],
    },
    /// An item was achieved and executed.
    Executed {
        /// The item.
        item: &'a Item,
        /// Its actions.
        actions: &'a [String],
        /// The world after it.
        state: &'a WorldState,
    },
    /// An item was skipped because it already held.
    Skipped {
        /// The item.
        item: &'a Item,
    },
    /// An item could not be achieved.
    Failed {
        /// The item.
        item: &'a Item,
        /// Why.
        reason: &'a str,
    },
}

/// Why an episode could not run at all (as opposed to failing its task).
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// The VLM backend failed (network, key, recording).
    #[error(transparent)]
    Vlm(#[from] prompter::backend::VlmError),
}

/// Runs one episode.
#[allow(clippy::too_many_arguments)]
pub fn run_episode<E: Engine>(
    config: &EpisodeConfig,
    objects: &Objects,
    arms: &[String],
    is_surface: &dyn Fn(&str) -> bool,
    is_space: &dyn Fn(&str) -> bool,
    scene: &world::Scene,
    initial: WorldState,
    prompter: &mut dyn Vlm,
    engine: &mut E,
    on_event: &mut dyn FnMut(Event<'_>),
) -> Result<(EpisodeReport, WorldState), EpisodeError> {
    let started = Instant::now();
    let mut report = EpisodeReport::new(config, &*prompter);
    let mut state = initial;
    let mut facts = EpisodeFacts::default();
    let mut history: Vec<Item> = Vec::new();
    let mut failed: Option<Failed> = None;
    let mut collided: Vec<String> = Vec::new();
    let mut job_index = 0u64;
    'queries: loop {
        let obs = engine.observe(&state, config.render);
        let query = Query {
            goal: config.goal.clone(),
            mode: config.mode,
            objects: objects.clone(),
            relations: obs.text.clone(),
            arms: arms.to_vec(),
            image_png: obs.image_png.clone(),
            history: history.clone(),
            holding: holding(arms, &obs.relations),
            failed: failed.take(),
            collided: std::mem::take(&mut collided),
        };
        report.queries += 1;
        let answer = match prompter.query(&query) {
            Ok(a) => a,
            Err(PromptError::Vlm(e)) => return Err(e.into()),
            Err(PromptError::NoPlan { answer, .. }) => {
                report.last_plan_unfinished = 1;
                if report.reprompts >= config.max_reprompts {
                    report.failure = Some(format!(
                        "the VLM gave no valid {} (last answer: {answer})",
                        config.mode.noun()
                    ));
                    break 'queries;
                }
                report.reprompts += 1;
                failed = None;
                continue 'queries;
            }
        };
        report.rejected_items += answer.rejected.len();
        on_event(Event::Plan {
            query: report.queries,
            items: &answer.items,
        });
        let items = answer.items;
        let mut progress = Progress::new(&mut *on_event);
        // Items whose solutions are still being checked by the executor, oldest first (see
        // `crate::ahead`).
        let mut aheads: VecDeque<Ahead> = VecDeque::new();
        let mut k = 0;
        // Why an item could not be achieved: recorded, and the plan ends there.
        let give_up = |k: usize,
                       reason: String,
                       attempts: u32,
                       hits: BTreeMap<String, u32>,
                       report: &mut EpisodeReport,
                       progress: &mut Progress<'_>| {
            let item = &items[k];
            progress.emit(Event::Failed {
                item,
                reason: &reason,
            });
            report.record(SubproblemRecord::failed(item, &reason, attempts, hits));
            report.last_plan_unfinished = items.len() - k;
            Failed {
                item: item.clone(),
                reason,
            }
        };
        'items: loop {
            if k < items.len() {
                let item = &items[k];
                let obs = engine.observe(&state, false);
                if achieved(item, config.mode, &obs.relations, &facts) {
                    progress.emit(Event::Skipped { item });
                    report.record(SubproblemRecord::skipped(item));
                    k += 1;
                    continue;
                }
            }
            let outcome = (k < items.len()).then(|| {
                solve_item(
                    config,
                    arms,
                    is_surface,
                    is_space,
                    scene,
                    &state,
                    &facts,
                    &items[k],
                    engine,
                    &mut report,
                    &mut job_index,
                    &mut |e| progress.emit(e),
                )
            });
            // Whatever came of this item, the ones executed ahead of it must stand first: all
            // of them before a failure or the plan's end, the oldest when no more may be
            // unsettled, and any whose answer is already in.
            // A solved item's execution is predicted (and queued behind the older ones) first.
            let predicted = match &outcome {
                Some(Ok((solution, _))) => engine.execute_ahead(&state, &facts, solution),
                _ => None,
            };
            let solved = matches!(predicted, Some(Ok(_)));
            while !aheads.is_empty() {
                if solved && aheads.len() < AHEAD_DEPTH && !engine.ahead_answered() {
                    break;
                }
                let Some(a) = aheads.pop_front() else { break };
                match Settled::of(engine.settle(), &a.after) {
                    Settled::Confirmed => progress.release(Event::Executed {
                        item: &items[a.k],
                        actions: &a.record.actions,
                        state: &a.after.0,
                    }),
                    Settled::Differs(next, next_facts) => {
                        tracing::warn!(
                            "the executor's world after {} differs from the predicted one: \
                             going on from the executor's",
                            items[a.k]
                        );
                        engine.discard_ahead();
                        aheads.clear();
                        progress.discard();
                        (state, facts, report, job_index) =
                            (next, next_facts, a.before.report, a.before.job_index);
                        history.truncate(a.before.history);
                        progress.emit(Event::Executed {
                            item: &items[a.k],
                            actions: &a.record.actions,
                            state: &state,
                        });
                        history.push(items[a.k].clone());
                        report.record(a.record);
                        k = a.k + 1;
                        continue 'items;
                    }
                    Settled::Rejected(e) => {
                        engine.discard_ahead();
                        aheads.clear();
                        progress.discard();
                        (state, facts, report, job_index) = (
                            a.before.state,
                            a.before.facts,
                            a.before.report,
                            a.before.job_index,
                        );
                        history.truncate(a.before.history);
                        let reason = format!("the executor rejected the solution: {e}");
                        let attempts = a.record.attempts;
                        failed = Some(give_up(
                            a.k,
                            reason,
                            attempts,
                            BTreeMap::new(),
                            &mut report,
                            &mut progress,
                        ));
                        break 'items;
                    }
                }
            }
            let Some(outcome) = outcome else { break };
            let item = &items[k];
            match outcome {
                Ok((solution, record)) => {
                    let executed = match predicted {
                        Some(Ok(after)) => {
                            let before = Checkpoint {
                                state: state.clone(),
                                facts: facts.clone(),
                                report: report.clone(),
                                job_index,
                                history: history.len(),
                            };
                            (state, facts) = after.clone();
                            history.push(item.clone());
                            report.record(record.clone());
                            aheads.push_back(Ahead {
                                k,
                                record,
                                after,
                                before,
                            });
                            progress.hold();
                            k += 1;
                            continue;
                        }
                        Some(Err(e)) => Err(e),
                        None => engine.execute(&state, &mut facts, &solution),
                    };
                    match executed {
                        Ok(next) => {
                            state = next;
                            progress.emit(Event::Executed {
                                item,
                                actions: &record.actions,
                                state: &state,
                            });
                            history.push(item.clone());
                            report.record(record);
                            k += 1;
                        }
                        Err(e) => {
                            let reason = format!("the executor rejected the solution: {e}");
                            failed = Some(give_up(
                                k,
                                reason,
                                record.attempts,
                                BTreeMap::new(),
                                &mut report,
                                &mut progress,
                            ));
                            break;
                        }
                    }
                }
                Err((reason, hits, attempts)) => {
                    collided = significant(&hits);
                    failed = Some(give_up(
                        k,
                        reason,
                        attempts,
                        hits,
                        &mut report,
                        &mut progress,
                    ));
                    break;
                }
            }
        }
        if failed.is_none() {
            report.last_plan_unfinished = 0;
            report.success = true;
            break 'queries;
        }
        if report.reprompts >= config.max_reprompts {
            report.failure = failed
                .as_ref()
                .map(|f| format!("{} could not be achieved: {}", f.item, f.reason));
            break 'queries;
        }
        report.reprompts += 1;
    }
    report.vlm_s = prompter.vlm_seconds();
    report.finish(started.elapsed().as_secs_f64());
    Ok((report, state))
}

/// What each usable arm holds, from the relations.
fn holding(arms: &[String], relations: &[Relation]) -> Vec<(String, Option<String>)> {
    arms.iter()
        .map(|a| {
            let held = relations.iter().find_map(|r| match r {
                Relation::Holding(arm, o) if arm == a => Some(o.clone()),
                _ => None,
            });
            (a.clone(), held)
        })
        .collect()
}

/// Checks and solves one item with N_TAMP attempts over growing object sets.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn solve_item<E: Engine>(
    config: &EpisodeConfig,
    arms: &[String],
    is_surface: &dyn Fn(&str) -> bool,
    is_space: &dyn Fn(&str) -> bool,
    scene: &world::Scene,
    state: &WorldState,
    facts: &EpisodeFacts,
    item: &Item,
    engine: &mut E,
    report: &mut EpisodeReport,
    job_index: &mut u64,
    on_event: &mut dyn FnMut(Event<'_>),
) -> Result<(E::Solution, SubproblemRecord), (String, BTreeMap<String, u32>, u32)> {
    let target = target(item, config.mode, arms, is_surface, is_space)
        .map_err(|e| (e.0, BTreeMap::new(), 0))?;
    let obs = engine.observe(state, false);
    let held: Vec<String> = obs
        .relations
        .iter()
        .filter_map(|r| match r {
            Relation::Holding(_, o) => Some(o.clone()),
            _ => None,
        })
        .collect();
    let mut hits: BTreeMap<String, u32> = BTreeMap::new();
    let mut last_reason = String::new();
    for attempt in 1..=config.n_tamp.max(1) {
        let objects = planning_objects(scene, &obs.relations, &target.objects, attempt, &hits);
        // The job's index counts only jobs that are solved: a target the symbolic check
        // rejects takes none, whichever engine checks it when.
        let seed = config
            .seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(job_index.wrapping_add(1));
        let job = Job {
            state,
            facts,
            objects: &objects,
            target: &target,
            attempt,
            seed,
        };
        let mut started = || {
            on_event(Event::Attempt {
                item,
                attempt,
                objects: &objects,
            })
        };
        let solved = if attempt == 1 {
            engine
                .check_and_solve(&job, &mut started)
                .map_err(|reason| {
                    (
                        format!("not reachable in the symbolic domain: {reason}"),
                        BTreeMap::new(),
                        0,
                    )
                })?
        } else {
            started();
            engine.solve(&job)
        };
        *job_index += 1;
        match solved {
            Ok(s) => {
                report.planning_s += s.planning_s;
                let manipulations = s.actions.len().saturating_sub(s.motions);
                let inserted = match config.mode {
                    Mode::Subgoals => manipulations.saturating_sub(direct_actions(item, &held)),
                    Mode::Actions => 0,
                };
                let record = SubproblemRecord::solved(
                    item,
                    attempt,
                    s.actions.clone(),
                    inserted,
                    s.skeletons,
                    s.planning_s,
                );
                return Ok((s.solution, record));
            }
            Err(f) => {
                report.planning_s += f.planning_s;
                for (k, v) in f.collided {
                    *hits.entry(k).or_insert(0) += v;
                }
                last_reason = f.reason;
            }
        }
    }
    Err((last_reason, hits, config.n_tamp))
}
