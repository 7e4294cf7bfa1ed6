//! The depth-first walk of a skeleton's agenda, with conflict-directed backjumping.

use std::collections::{BTreeSet, HashMap};

use pddl::GroundTask;

use super::agenda::Task;
use super::{FailedCall, Refiner, SkeletonFailure, materialise};
use crate::optimistic::ObjId;
use crate::samplers::{Samplers, StreamFailure};

/// Agenda positions a failure rests on.
pub(super) type Conflict = BTreeSet<usize>;

/// The mutable state of one skeleton's search.
pub(super) struct Search<'p, St> {
    pub plan: &'p [u32],
    agenda: Vec<Task>,
    /// Agenda positions of the Bind tasks.
    binds: Vec<usize>,
    pub binding: HashMap<ObjId, u32>,
    /// The agenda position that bound each optimistic object.
    pub(super) bound_at: HashMap<ObjId, usize>,
    start_samples: u64,
    /// Sampler calls this search may make.
    budget: u64,
    /// The budget stopped the search (rather than every choice failing).
    pub(super) budget_hit: bool,
    /// The world before each step, as far as the search got.
    states: Vec<Option<St>>,
    pub deepest: SkeletonFailure,
    /// Per step, the digests of the states its fluent samplers ran dry in.
    pub(super) dry_states: HashMap<usize, Vec<u64>>,
    /// Steps already probed for a blocker the skeleton never moves.
    pub(super) probed: BTreeSet<usize>,
    /// Such a blocker was found: the skeleton is given up.
    pub(super) given_up: bool,
    /// In a probe, the step whose fluent sampler ran dry with objects in its way: choices of
    /// earlier steps are not re-sampled, the probe pauses (`Settings::probe_pause_dry`).
    pub(super) dry_at: Option<usize>,
    /// An earlier step's next value was refused for that: the probe paused, not failed.
    pub(super) dry_paused: bool,
}

impl<'p, St: Clone> Search<'p, St> {
    /// A search of `agenda` for `plan` from `initial`, `samples` drawn by the solve so far,
    /// `budget` more allowed.
    pub fn new(plan: &'p [u32], agenda: Vec<Task>, initial: St, samples: u64, budget: u64) -> Self {
        let mut states = vec![None; plan.len() + 1];
        states[0] = Some(initial);
        let binds = agenda
            .iter()
            .enumerate()
            .filter(|(_, t)| matches!(t, Task::Bind { .. }))
            .map(|(i, _)| i)
            .collect();
        Search {
            plan,
            agenda,
            binds,
            binding: HashMap::new(),
            bound_at: HashMap::new(),
            start_samples: samples,
            budget,
            budget_hit: false,
            states,
            deepest: SkeletonFailure::default(),
            dry_states: HashMap::new(),
            probed: BTreeSet::new(),
            given_up: false,
            dry_at: None,
            dry_paused: false,
        }
    }
}

impl<St> Search<'_, St> {
    /// The agenda positions of the bindings before `k`.
    pub(super) fn binds_before(&self, k: usize) -> Conflict {
        self.binds.iter().copied().filter(|&b| b < k).collect()
    }
}

impl<S: Samplers> Refiner<'_, S> {
    /// Records a failure at `step` if it is the deepest so far (its collisions add up when
    /// it is as deep); `tested`: a collision test named the objects.
    fn note_failure(
        &mut self,
        search: &mut Search<'_, S::State>,
        step: usize,
        stream: &str,
        f: &StreamFailure,
        tested: bool,
    ) {
        let d = &mut search.deepest;
        if step > d.step || d.stream.is_empty() {
            *d = SkeletonFailure {
                step,
                stream: stream.to_string(),
                reason: f.reason.clone(),
                ..Default::default()
            };
        }
        if step == d.step {
            for (k, v) in &f.collided {
                *d.collided.entry(k.clone()).or_insert(0) += v;
                if tested {
                    d.tested.insert(k.clone());
                }
            }
        }
    }

    /// Agenda positions of the bindings that `objs` (and, for fluent work, the state) rest on.
    fn deps(
        &self,
        search: &Search<'_, S::State>,
        objs: &[ObjId],
        fluent: bool,
        k: usize,
    ) -> Conflict {
        let mut c: Conflict = objs
            .iter()
            .filter_map(|o| search.bound_at.get(o).copied())
            .collect();
        if fluent {
            c.extend(search.binds_before(k));
        }
        c
    }

    /// This skeleton has drawn its share of samples.
    fn skeleton_budget_spent(&self, search: &mut Search<'_, S::State>) -> bool {
        let spent = self.stats.samples - search.start_samples >= search.budget;
        search.budget_hit |= spent;
        spent
    }

    /// Depth-first refinement of the agenda from position `k`, with conflict-directed
    /// backjumping: a failure returns the agenda positions whose choices it rests on, and a
    /// binding not among them is not re-sampled (another of its samples cannot help).
    pub(super) fn dfs(
        &mut self,
        ground: &GroundTask,
        search: &mut Search<'_, S::State>,
        k: usize,
    ) -> Result<(), Conflict> {
        match search.agenda.get(k) {
            None => Ok(()),
            Some(&Task::Apply { step }) => self.apply_step(ground, search, k, step),
            Some(&Task::Test { instance, at }) => self.run_test(ground, search, k, instance, at),
            Some(&Task::Bind {
                instance,
                at,
                owner,
            }) => self.bind(ground, search, k, instance, at, owner),
        }
    }

    /// Advances the world by skeleton step `step`, then goes on.
    fn apply_step(
        &mut self,
        ground: &GroundTask,
        search: &mut Search<'_, S::State>,
        k: usize,
        step: usize,
    ) -> Result<(), Conflict> {
        let Some(mut state) = search.states[step].clone() else {
            return Err(everything(k));
        };
        let op = search.plan[step];
        let objs = self.op_objects(ground, op);
        let Some(args) = self.inputs(&objs, &search.binding) else {
            let f = StreamFailure::new("a step uses a value no stream produced");
            self.note_failure(search, step, "apply", &f, false);
            return Err(everything(k));
        };
        let name = ground.schema_names[ground.ops[op as usize].schema as usize].clone();
        let result = {
            let inputs = materialise(self.opt, &self.values, &args);
            self.samplers.apply(&name, &inputs, &mut state)
        };
        if let Err(e) = result {
            self.note_failure(search, step, "apply", &StreamFailure::new(e), false);
            return Err(everything(k));
        }
        search.states[step + 1] = Some(state);
        let r = self.dfs(ground, search, k + 1);
        if r.is_err() {
            search.states[step + 1] = None;
        }
        r
    }

    /// Runs a test instance in the state before step `at` (cached), and goes on if it passes.
    fn run_test(
        &mut self,
        ground: &GroundTask,
        search: &mut Search<'_, S::State>,
        k: usize,
        instance: u32,
        at: usize,
    ) -> Result<(), Conflict> {
        let inst = &self.opt.instances[instance as usize];
        let stream = inst.stream;
        let inputs_objs = inst.inputs.clone();
        let Some(args) = self.inputs(&inputs_objs, &search.binding) else {
            return Err(everything(k));
        };
        let Some(state) = search.states[at].clone() else {
            return Err(everything(k));
        };
        let fluent = self.streams[stream].fluent;
        let digest = if fluent {
            self.samplers.digest(&state)
        } else {
            0
        };
        let key = (stream, args.clone(), digest);
        let outcome = match self.test_cache.get(&key) {
            Some(o) => o.clone(),
            None => {
                self.stats.tests += 1;
                let name = self.streams[stream].name.clone();
                let o = {
                    let inputs = materialise(self.opt, &self.values, &args);
                    self.samplers.test(&name, &inputs, &state)
                };
                for c in &o.collided {
                    *self.collided.entry(c.clone()).or_insert(0) += 1;
                }
                self.test_cache.insert(key, o.clone());
                o
            }
        };
        if outcome.pass {
            return self.dfs(ground, search, k + 1);
        }
        let name = self.streams[stream].name.clone();
        let mut f = StreamFailure::new(format!("test {name} failed"));
        for c in &outcome.collided {
            *f.collided.entry(c.clone()).or_insert(0) += 1;
        }
        self.note_failure(search, at, &name, &f, true);
        let mut conflict = self.deps(search, &inputs_objs, false, k);
        if fluent {
            conflict.extend(self.test_conflict(ground, search, &outcome.collided, at, k));
        }
        Err(conflict)
    }

    /// Binds the outputs of an instance to its candidates in turn (sampled in the state before
    /// step `at`, on behalf of step `owner`), going on with each until one works below.
    #[allow(clippy::too_many_arguments)]
    fn bind(
        &mut self,
        ground: &GroundTask,
        search: &mut Search<'_, S::State>,
        k: usize,
        instance: u32,
        at: usize,
        owner: usize,
    ) -> Result<(), Conflict> {
        let inst = self.opt.instances[instance as usize].clone();
        let Some(args) = self.inputs(&inst.inputs, &search.binding) else {
            return Err(everything(k));
        };
        let Some(state) = search.states[at].clone() else {
            return Err(everything(k));
        };
        let fluent = self.streams[inst.stream].fluent;
        let digest = if fluent {
            self.samplers.digest(&state)
        } else {
            0
        };
        let key = (inst.stream, args, digest);
        let name = self.streams[inst.stream].name.clone();
        // The state's part of the conflict is added once the candidates are spent.
        let mut conflict = self.deps(search, &inst.inputs, false, k);
        let mut c = 0usize;
        loop {
            if self.skeleton_budget_spent(search) || search.given_up {
                return Err(everything(k));
            }
            let Some(outputs) = self.candidate(&key, c, &state) else {
                break;
            };
            for (&o, &v) in inst.outputs.iter().zip(&outputs) {
                search.binding.insert(o, v);
                search.bound_at.insert(o, k);
            }
            match self.dfs(ground, search, k + 1) {
                Ok(()) => return Ok(()),
                Err(conf) => {
                    for o in &inst.outputs {
                        search.binding.remove(o);
                        search.bound_at.remove(o);
                    }
                    if !conf.contains(&k) {
                        // This binding is not to blame: jump back over it.
                        return Err(conf);
                    }
                    conflict.extend(conf.into_iter().filter(|&p| p != k));
                    // Other grasps and stances of the dry step are still tried; an earlier
                    // step's next value waits for the resumed search.
                    if search.dry_at.is_some_and(|s| owner < s) {
                        search.dry_paused = true;
                        return Err(everything(k));
                    }
                }
            }
            if self.out_of_budget() {
                return Err(everything(k));
            }
            c += 1;
        }
        let failures: Vec<StreamFailure> = self
            .cache
            .get(&key)
            .map(|s| s.failures.clone())
            .unwrap_or_default();
        let mut merged = StreamFailure::new(
            failures
                .last()
                .map(|f| f.reason.clone())
                .unwrap_or_else(|| format!("{name}: no (more) samples")),
        );
        for f in &failures {
            for (n, v) in &f.collided {
                *merged.collided.entry(n.clone()).or_insert(0) += v;
            }
        }
        if fluent {
            conflict.extend(self.state_conflict(ground, search, &failures, c > 0, at, k));
        }
        if c == 0 || !failures.is_empty() {
            self.note_failure(search, owner, &name, &merged, false);
            if fluent && !merged.collided.is_empty() && owner == search.deepest.step {
                // A call capped after a blocked sibling (see `samples.rs`) is re-tested
                // with the stream's usual effort, so whether a blocker is confirmed does not
                // depend on the cap.
                let nominal = self.settings.samples_for(&name);
                let calls = self
                    .cache
                    .get(&key)
                    .map_or(0, |s| if s.max < nominal { nominal } else { s.calls });
                self.keep_failed_call(FailedCall {
                    step: owner,
                    stream: key.0,
                    args: key.1.clone(),
                    state: state.clone(),
                    calls,
                });
            }
            if fluent
                && self.probing
                && self.settings.probe_pause_dry
                && !merged.collided.is_empty()
                && search.dry_at.is_none()
            {
                search.dry_at = Some(owner);
            }
            if fluent && self.blocked_for_good(ground, search, owner, digest, &merged) {
                search.given_up = true;
                return Err(everything(k));
            }
        }
        Err(conflict)
    }
}

/// Every agenda position before `k`: a failure that rests on anything.
fn everything(k: usize) -> Conflict {
    (0..k).collect()
}
