//! Refining one plan skeleton: calling the real samplers in order, with backtracking over the
//! sampled values, simulating the world along the skeleton so fluent streams see the right state.
//!
//! - `agenda`: what to bind and test before each step of a skeleton, in which order;
//! - `search`: the depth-first walk of that agenda with conflict-directed backjumping;
//! - `samples`: the sampler calls behind each binding, cached across skeletons;
//! - `structural`: giving a skeleton up when a step is blocked by what it never moves;
//! - `arms`: whether a blocker of one arm's step blocks the other arm's too.
//!
//! Samples are cached per (stream, input values, state digest) across skeletons, so skeletons
//! sharing a prefix do not pay for it twice, and an instance that ran dry stays dry. The cache
//! also lets a skeleton be refined in two goes: a probe with a small budget, stopped
//! (`SkeletonFailure::paused`), then a resumed search that re-walks the cached samples for free
//! (see the solve loop in `solver.rs`).

mod agenda;
mod arms;
mod conflicts;
mod samples;
mod search;
mod structural;

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::time::Instant;

use pddl::GroundTask;
use pddl::ast::Domain;

use crate::optimistic::{CompiledStream, ObjId, Optimistic, Origin};
use crate::samplers::{Input, Samplers, TestOutcome};
use crate::{Settings, Step};

use samples::Samples;
use search::Search;

/// A value argument: a discrete object or an index into the value arena.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Ref {
    Object(ObjId),
    Value(u32),
}

/// Why a skeleton could not be refined.
#[derive(Debug, Clone, Default)]
pub(crate) struct SkeletonFailure {
    /// The deepest skeleton step the search got stuck at.
    pub step: usize,
    /// The stream or test that ran dry there.
    pub stream: String,
    /// What its sampler said.
    pub reason: String,
    /// Named objects in the way at that step.
    pub collided: BTreeMap<String, u32>,
    /// Those of them a failed collision test named (certain, unlike what samplers touched).
    pub tested: BTreeSet<String>,
    /// Budget, deadline or cancel flag stopped the search.
    pub aborted: bool,
    /// A probe's sample budget stopped the search: the skeleton may be resumed.
    pub paused: bool,
    /// Sampler calls the refinement made.
    pub samples: u64,
}

/// Counters of the refinement work.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RefineStats {
    /// Sampler calls made (cached answers not counted).
    pub samples: u64,
    /// Test calls made.
    pub tests: u64,
    /// Of the sampler calls, those re-run with an object out of the way to confirm that it
    /// blocked a failed step.
    pub confirm_samples: u64,
}

/// A sampler call that ran dry with objects in the way, kept to confirm them as blockers.
#[derive(Debug, Clone)]
pub(crate) struct FailedCall<St> {
    /// The skeleton step it was made for.
    pub step: usize,
    /// The stream.
    pub stream: usize,
    /// Its inputs.
    pub args: Vec<Ref>,
    /// The state it saw.
    pub state: St,
    /// Calls made before it ran dry.
    pub calls: u32,
}

/// What the give-up probe of `refine/structural.rs` saw unblock a step.
#[derive(Debug, Clone)]
pub(crate) enum ProbeUnblocked<St> {
    /// These objects, out of the way together.
    Set(Vec<String>),
    /// All of `candidates` out of the way together, with `calls` re-run. Which one alone
    /// does (the first in order; all of them when none does) is asked only if the blame test
    /// needs it (see [`Refiner::probe_set`]).
    Together {
        calls: Vec<FailedCall<St>>,
        candidates: Vec<String>,
    },
}

/// What a re-run of a failed call is remembered by (see [`Refiner::reruns`]).
pub(crate) type RerunKey = (usize, Vec<Ref>, u64, u32, Vec<String>);

/// Failed calls kept per skeleton, at its deepest failing step.
pub(crate) const FAILED_CALLS_KEPT: usize = 3;

/// The refinement engine of one solve; its caches persist across skeletons.
pub(crate) struct Refiner<'a, S: Samplers> {
    pub samplers: &'a mut S,
    pub streams: &'a [CompiledStream],
    pub opt: &'a Optimistic,
    pub domain: &'a Domain,
    pub settings: &'a Settings,
    pub values: Vec<S::Value>,
    pub initial: S::State,
    pub obj_to_ground: Vec<Option<u32>>,
    pub atoms_by_pred: HashMap<String, Vec<u32>>,
    pub certified_preds: BTreeSet<String>,
    pub test_preds: BTreeSet<String>,
    pub deadline: Option<Instant>,
    pub stats: RefineStats,
    /// Every collision reported by any sampler or test, with counts.
    pub collided: BTreeMap<String, u32>,
    /// Sampler calls that ran dry at the current skeleton's deepest failing step.
    pub(crate) failed_calls: Vec<FailedCall<S::State>>,
    /// The step of the current skeleton that `refine/structural.rs` found blocked, and the
    /// objects whose removal (together) unblocked it.
    pub(crate) probe_unblocked: Option<(usize, ProbeUnblocked<S::State>)>,
    pub(crate) cache: HashMap<(usize, Vec<Ref>, u64), Samples>,
    /// Outcomes of the blame re-runs of a failed call, per (stream, inputs, state digest,
    /// re-runs, objects out of the way): see `blame.rs`.
    pub(crate) reruns: HashMap<RerunKey, bool>,
    /// Per (fluent stream, state digest), the inputs of instances that ran dry with objects in
    /// their way (see `samples.rs`).
    blocked_dry: HashMap<(usize, u64), Vec<Vec<Ref>>>,
    /// The current skeleton is being probed (a brief first try).
    probing: bool,
    test_cache: HashMap<(usize, Vec<Ref>, u64), TestOutcome>,
}

impl<'a, S: Samplers> Refiner<'a, S> {
    /// A refiner with empty caches.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        samplers: &'a mut S,
        streams: &'a [CompiledStream],
        opt: &'a Optimistic,
        domain: &'a Domain,
        settings: &'a Settings,
        values: Vec<S::Value>,
        initial: S::State,
        ground: &GroundTask,
        deadline: Option<Instant>,
    ) -> Self {
        let mut obj_to_ground = vec![None; opt.names.len()];
        for (g, name) in ground.objects.iter().enumerate() {
            if let Some(id) = opt.id(name) {
                obj_to_ground[id as usize] = Some(g as u32);
            }
        }
        let mut atoms_by_pred: HashMap<String, Vec<u32>> = HashMap::new();
        for (i, a) in ground.atoms.iter().enumerate() {
            atoms_by_pred
                .entry(a.pred.clone())
                .or_default()
                .push(i as u32);
        }
        let certified_preds = streams
            .iter()
            .filter(|s| !s.is_test)
            .flat_map(|s| s.certified.iter().map(|(p, _)| p.clone()))
            .collect();
        let test_preds = streams
            .iter()
            .filter(|s| s.is_test)
            .flat_map(|s| s.certified.iter().map(|(p, _)| p.clone()))
            .collect();
        Refiner {
            samplers,
            streams,
            opt,
            domain,
            settings,
            values,
            initial,
            obj_to_ground,
            atoms_by_pred,
            certified_preds,
            test_preds,
            deadline,
            stats: RefineStats::default(),
            collided: BTreeMap::new(),
            failed_calls: Vec::new(),
            probe_unblocked: None,
            cache: HashMap::new(),
            reruns: HashMap::new(),
            blocked_dry: HashMap::new(),
            probing: false,
            test_cache: HashMap::new(),
        }
    }

    /// The solve's sample budget, deadline or cancel flag says stop.
    pub(crate) fn out_of_budget(&self) -> bool {
        self.stats.samples >= self.settings.max_samples
            || self.deadline.is_some_and(|d| Instant::now() >= d)
            || self
                .settings
                .cancel
                .as_ref()
                .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }

    /// Refines one skeleton (operator indices of `ground`, passing through the symbolic
    /// states `symbolic`) with at most `budget` sampler calls; in a `probe`, a search the
    /// budget stops is `paused` (to be resumed), not failed.
    pub fn refine(
        &mut self,
        ground: &GroundTask,
        plan: &[u32],
        symbolic: &[Vec<u64>],
        budget: u64,
        probe: bool,
    ) -> Result<Vec<Step<S::Value>>, SkeletonFailure> {
        let agenda = self
            .agenda(ground, plan, symbolic)
            .ok_or_else(|| SkeletonFailure {
                reason: "a step rests on facts no stream certifies".into(),
                ..Default::default()
            })?;
        self.trace_agenda(&agenda);
        self.failed_calls.clear();
        self.probing = probe;
        self.probe_unblocked = None;
        let start = self.stats.samples;
        let mut search = Search::new(plan, agenda, self.initial.clone(), start, budget);
        if self.dfs(ground, &mut search, 0).is_ok() {
            return Ok(self.steps(ground, &search));
        }
        if self.out_of_budget() {
            search.deepest.aborted = true;
        }
        search.deepest.paused =
            probe && (search.budget_hit || search.dry_paused) && !search.deepest.aborted;
        search.deepest.samples = self.stats.samples - start;
        Err(search.deepest)
    }

    /// The value references of `objs` under `binding`; `None` while one is still unbound.
    fn inputs(&self, objs: &[ObjId], binding: &HashMap<ObjId, u32>) -> Option<Vec<Ref>> {
        objs.iter()
            .map(|&o| match self.opt.origin[o as usize] {
                Origin::Discrete => Some(Ref::Object(o)),
                Origin::Real(i) => Some(Ref::Value(i as u32)),
                Origin::Optimistic { .. } => binding.get(&o).map(|&v| Ref::Value(v)),
            })
            .collect()
    }

    /// The optimistic-universe objects of an operator's arguments.
    fn op_objects(&self, ground: &GroundTask, op: u32) -> Vec<ObjId> {
        ground.ops[op as usize]
            .args
            .iter()
            .filter_map(|&g| self.opt.id(&ground.objects[g as usize]))
            .collect()
    }

    /// The solution of a fully bound search.
    fn steps(&self, ground: &GroundTask, search: &Search<'_, S::State>) -> Vec<Step<S::Value>> {
        search
            .plan
            .iter()
            .map(|&op| {
                let objs = self.op_objects(ground, op);
                let values = objs
                    .iter()
                    .map(|&o| match self.opt.origin[o as usize] {
                        Origin::Discrete => None,
                        Origin::Real(i) => self.values.get(i).cloned(),
                        Origin::Optimistic { .. } => search
                            .binding
                            .get(&o)
                            .and_then(|&v| self.values.get(v as usize).cloned()),
                    })
                    .collect();
                Step {
                    action: ground.schema_names[ground.ops[op as usize].schema as usize].clone(),
                    args: objs
                        .iter()
                        .map(|&o| self.opt.names[o as usize].clone())
                        .collect(),
                    values,
                }
            })
            .collect()
    }
}

/// The sampler-facing view of value references.
pub(crate) fn materialise<'v, V>(
    opt: &'v Optimistic,
    values: &'v [V],
    refs: &[Ref],
) -> Vec<Input<'v, V>> {
    refs.iter()
        .map(|r| match *r {
            Ref::Object(o) => Input::Object(opt.names[o as usize].as_str()),
            Ref::Value(v) => Input::Value(&values[v as usize]),
        })
        .collect()
}
