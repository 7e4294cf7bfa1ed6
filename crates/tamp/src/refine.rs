//! Refining one plan skeleton: calling the real samplers in order, with backtracking over the
//! sampled values, simulating the world along the skeleton so fluent streams see the right state.
//!
//! Samples are cached per (stream, input values, state digest) across skeletons, so skeletons
//! sharing a prefix do not pay for it twice, and an instance that ran dry stays dry.

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::hash::{Hash, Hasher};
use std::time::Instant;

use pddl::GroundTask;
use pddl::ast::Domain;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::optimistic::{CompiledStream, ObjId, Optimistic, Origin};
use crate::samplers::{Input, Samplers, StreamFailure};
use crate::support::{StateView, Support};
use crate::{Settings, Step};

/// Agenda positions a failure rests on.
type Conflict = BTreeSet<usize>;

/// A value argument: a discrete object or an index into the value arena.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Ref {
    Object(ObjId),
    Value(u32),
}

/// One entry of the refinement agenda.
#[derive(Debug, Clone, Copy)]
enum Task {
    /// Bind the outputs of an instance, evaluated in the state before step `at`, on behalf of
    /// step `owner` (the next step when bound ahead of a motion step).
    Bind {
        instance: u32,
        at: usize,
        owner: usize,
    },
    /// Run a test instance in the state before step `at`.
    Test { instance: u32, at: usize },
    /// Advance the world by step `step`.
    Apply { step: usize },
}

#[derive(Debug)]
pub(crate) struct Samples {
    rng: ChaCha8Rng,
    outputs: Vec<Vec<u32>>,
    calls: u32,
    exhausted: bool,
    failures: Vec<StreamFailure>,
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
    pub(crate) cache: HashMap<(usize, Vec<Ref>, u64), Samples>,
    test_cache: HashMap<(usize, Vec<Ref>, u64), crate::samplers::TestOutcome>,
}

/// The mutable state of one skeleton's search.
struct Search<'p, V, St> {
    plan: &'p [u32],
    agenda: Vec<Task>,
    /// Agenda positions of the Bind tasks.
    binds: Vec<usize>,
    binding: HashMap<ObjId, u32>,
    /// The agenda position that bound each optimistic object.
    bound_at: HashMap<ObjId, usize>,
    start_samples: u64,
    budget_spent: bool,
    states: Vec<Option<St>>,
    deepest: SkeletonFailure,
    _v: std::marker::PhantomData<V>,
}

impl<'a, S: Samplers> Refiner<'a, S> {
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
            cache: HashMap::new(),
            test_cache: HashMap::new(),
        }
    }

    pub(crate) fn out_of_budget(&self) -> bool {
        self.stats.samples >= self.settings.max_samples
            || self.deadline.is_some_and(|d| Instant::now() >= d)
            || self
                .settings
                .cancel
                .as_ref()
                .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }

    fn schema(&self, ground: &GroundTask, op: u32) -> Option<&'a pddl::ast::Action> {
        let schema = ground.ops.get(op as usize)?.schema as usize;
        let name = ground.schema_names.get(schema)?;
        self.domain.actions.iter().find(|a| &a.name == name)
    }

    fn op_env(&self, ground: &GroundTask, op: u32) -> Option<HashMap<String, ObjId>> {
        let action = self.schema(ground, op)?;
        let o = &ground.ops[op as usize];
        action
            .params
            .iter()
            .zip(&o.args)
            .map(|(p, &g)| Some((p.name.clone(), self.opt.id(&ground.objects[g as usize])?)))
            .collect()
    }

    /// The agenda of a skeleton: which instances to bind and test before each step.
    fn agenda(
        &self,
        ground: &GroundTask,
        plan: &[u32],
        symbolic: &[Vec<u64>],
    ) -> Option<Vec<Task>> {
        let support = Support {
            domain: self.domain,
            certified_preds: &self.certified_preds,
            test_preds: &self.test_preds,
        };
        let mut needs: Vec<Vec<u32>> = Vec::with_capacity(plan.len());
        let mut tests: Vec<Vec<u32>> = Vec::with_capacity(plan.len());
        for (i, &op) in plan.iter().enumerate() {
            let action = self.schema(ground, op)?;
            let env = self.op_env(ground, op)?;
            let view = StateView {
                opt: self.opt,
                ground,
                obj_to_ground: &self.obj_to_ground,
                atoms_by_pred: &self.atoms_by_pred,
                state: &symbolic[i],
            };
            let mut facts = Vec::new();
            if !support.certified(&action.precondition, &env, &view, &mut facts) {
                return None;
            }
            let mut test_facts = Vec::new();
            support.tests(&action.precondition, &env, &view, &mut test_facts);
            let mut inst: Vec<u32> = facts
                .iter()
                .filter_map(|f| self.opt.certified_by.get(f).copied())
                .collect();
            let test_inst: Vec<u32> = test_facts
                .iter()
                .filter_map(|f| self.opt.certified_by.get(f).copied())
                .collect();
            // Tests need their optimistic inputs bound too.
            for &t in &test_inst {
                inst.extend(self.producers(t));
            }
            needs.push(self.closure(&inst));
            tests.push(test_inst);
        }
        let mut agenda = Vec::new();
        let mut bound: HashSet<u32> = HashSet::new();
        for i in 0..plan.len() {
            let is_motion = self.is_motion(ground, plan[i]);
            let mut group: Vec<(bool, u32, usize)> = Vec::new();
            let next: HashSet<u32> = if is_motion && i + 1 < plan.len() {
                needs[i + 1].iter().copied().collect()
            } else {
                HashSet::new()
            };
            for &n in needs[i].iter().chain(next.iter()) {
                if bound.insert(n) {
                    // Instances only the motion step needs (its trajectory) go last, once the
                    // next step's configuration is known to work.
                    let ahead = next.contains(&n);
                    let defer = is_motion && !ahead;
                    group.push((defer, n, if ahead { i + 1 } else { i }));
                }
            }
            group.sort_unstable();
            for (_, n, owner) in group {
                if !self.streams[self.opt.instances[n as usize].stream].is_test {
                    agenda.push(Task::Bind {
                        instance: n,
                        at: i,
                        owner,
                    });
                }
            }
            for &t in &tests[i] {
                agenda.push(Task::Test { instance: t, at: i });
            }
            agenda.push(Task::Apply { step: i });
        }
        Some(agenda)
    }

    fn is_motion(&self, ground: &GroundTask, op: u32) -> bool {
        let schema = ground.ops[op as usize].schema as usize;
        let name = &ground.schema_names[schema];
        self.settings
            .motion_actions
            .iter()
            .any(|m| m.eq_ignore_ascii_case(name))
    }

    /// Instances producing the optimistic inputs of `inst` (not `inst` itself).
    fn producers(&self, inst: u32) -> Vec<u32> {
        self.opt.instances[inst as usize]
            .inputs
            .iter()
            .filter_map(|&o| match self.opt.origin[o as usize] {
                Origin::Optimistic { instance } => Some(instance),
                _ => None,
            })
            .collect()
    }

    /// `insts` and everything they transitively need, in topological (creation) order.
    fn closure(&self, insts: &[u32]) -> Vec<u32> {
        let mut seen: BTreeSet<u32> = BTreeSet::new();
        let mut stack: Vec<u32> = insts.to_vec();
        while let Some(i) = stack.pop() {
            if seen.insert(i) {
                stack.extend(self.producers(i));
            }
        }
        seen.into_iter().collect()
    }

    /// Refines one skeleton (operator indices of `ground`).
    pub fn refine(
        &mut self,
        ground: &GroundTask,
        plan: &[u32],
    ) -> Result<Vec<Step<S::Value>>, SkeletonFailure> {
        let symbolic = ground.replay(plan).map_err(|i| SkeletonFailure {
            step: i,
            reason: "the skeleton is not applicable in the symbolic task".into(),
            ..Default::default()
        })?;
        let agenda = self
            .agenda(ground, plan, &symbolic)
            .ok_or_else(|| SkeletonFailure {
                reason: "a step rests on facts no stream certifies".into(),
                ..Default::default()
            })?;
        if tracing::enabled!(tracing::Level::TRACE) {
            for t in &agenda {
                match t {
                    Task::Bind {
                        instance,
                        at,
                        owner,
                    } => {
                        let inst = &self.opt.instances[*instance as usize];
                        let ins: Vec<&str> = inst
                            .inputs
                            .iter()
                            .map(|&o| self.opt.names[o as usize].as_str())
                            .collect();
                        tracing::trace!(
                            "bind {} {:?} at {at} for {owner}",
                            self.streams[inst.stream].name,
                            ins
                        );
                    }
                    Task::Test { instance, at } => tracing::trace!("test {instance} at {at}"),
                    Task::Apply { step } => tracing::trace!("apply {step}"),
                }
            }
        }
        self.failed_calls.clear();
        let mut states = vec![None; plan.len() + 1];
        states[0] = Some(self.initial.clone());
        let binds = agenda
            .iter()
            .enumerate()
            .filter(|(_, t)| matches!(t, Task::Bind { .. }))
            .map(|(i, _)| i)
            .collect();
        let mut search = Search {
            plan,
            agenda,
            binds,
            binding: HashMap::new(),
            bound_at: HashMap::new(),
            start_samples: self.stats.samples,
            budget_spent: false,
            states,
            deepest: SkeletonFailure::default(),
            _v: std::marker::PhantomData,
        };
        if self.dfs(ground, &mut search, 0).is_ok() {
            return Ok(self.steps(ground, &search));
        }
        if self.out_of_budget() {
            search.deepest.aborted = true;
        }
        Err(search.deepest)
    }

    fn inputs(&self, objs: &[ObjId], binding: &HashMap<ObjId, u32>) -> Option<Vec<Ref>> {
        objs.iter()
            .map(|&o| match self.opt.origin[o as usize] {
                Origin::Discrete => Some(Ref::Object(o)),
                Origin::Real(i) => Some(Ref::Value(i as u32)),
                Origin::Optimistic { .. } => binding.get(&o).map(|&v| Ref::Value(v)),
            })
            .collect()
    }

    fn note_failure(
        &mut self,
        search: &mut Search<'_, S::Value, S::State>,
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
        search: &Search<'_, S::Value, S::State>,
        objs: &[ObjId],
        fluent: bool,
        k: usize,
    ) -> Conflict {
        let mut c: Conflict = objs
            .iter()
            .filter_map(|o| search.bound_at.get(o).copied())
            .collect();
        if fluent {
            c.extend(search.binds.iter().copied().filter(|&b| b < k));
        }
        c
    }

    fn skeleton_budget_spent(&self, search: &Search<'_, S::Value, S::State>) -> bool {
        self.stats.samples - search.start_samples >= self.settings.max_samples_per_skeleton
    }

    /// Depth-first refinement of the agenda from position `k`, with conflict-directed
    /// backjumping: a failure returns the agenda positions whose choices it rests on, and a
    /// binding not among them is not re-sampled (another of its samples cannot help).
    fn dfs(
        &mut self,
        ground: &GroundTask,
        search: &mut Search<'_, S::Value, S::State>,
        k: usize,
    ) -> Result<(), Conflict> {
        let Some(&task) = search.agenda.get(k) else {
            return Ok(());
        };
        let everything = || -> Conflict { (0..k).collect() };
        match task {
            Task::Apply { step } => {
                let Some(mut state) = search.states[step].clone() else {
                    return Err(everything());
                };
                let op = search.plan[step];
                let objs = self.op_objects(ground, op);
                let Some(args) = self.inputs(&objs, &search.binding) else {
                    let f = StreamFailure::new("a step uses a value no stream produced");
                    self.note_failure(search, step, "apply", &f, false);
                    return Err(everything());
                };
                let name = ground.schema_names[ground.ops[op as usize].schema as usize].clone();
                let result = {
                    let inputs = materialise(self.opt, &self.values, &args);
                    self.samplers.apply(&name, &inputs, &mut state)
                };
                if let Err(e) = result {
                    self.note_failure(search, step, "apply", &StreamFailure::new(e), false);
                    return Err(everything());
                }
                search.states[step + 1] = Some(state);
                let r = self.dfs(ground, search, k + 1);
                if r.is_err() {
                    search.states[step + 1] = None;
                }
                r
            }
            Task::Test { instance, at } => {
                let inst = &self.opt.instances[instance as usize];
                let stream = inst.stream;
                let inputs_objs = inst.inputs.clone();
                let Some(args) = self.inputs(&inputs_objs, &search.binding) else {
                    return Err(everything());
                };
                let Some(state) = search.states[at].clone() else {
                    return Err(everything());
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
                let mut f =
                    StreamFailure::new(format!("test {} failed", self.streams[stream].name));
                for c in outcome.collided {
                    *f.collided.entry(c).or_insert(0) += 1;
                }
                let name = self.streams[stream].name.clone();
                self.note_failure(search, at, &name, &f, true);
                Err(self.deps(search, &inputs_objs, fluent, k))
            }
            Task::Bind {
                instance,
                at,
                owner,
            } => {
                let inst = self.opt.instances[instance as usize].clone();
                let Some(args) = self.inputs(&inst.inputs, &search.binding) else {
                    return Err(everything());
                };
                let Some(state) = search.states[at].clone() else {
                    return Err(everything());
                };
                let fluent = self.streams[inst.stream].fluent;
                let digest = if fluent {
                    self.samplers.digest(&state)
                } else {
                    0
                };
                let key = (inst.stream, args, digest);
                let name = self.streams[inst.stream].name.clone();
                let mut conflict = self.deps(search, &inst.inputs, fluent, k);
                let mut c = 0usize;
                loop {
                    if self.skeleton_budget_spent(search) {
                        search.budget_spent = true;
                        return Err(everything());
                    }
                    let Some(outputs) = self.candidate(&key, c, &state) else {
                        break;
                    };
                    for (&o, &v) in inst.outputs.iter().zip(&outputs) {
                        search.binding.insert(o, v);
                        search.bound_at.insert(o, k);
                    }
                    let below = self.dfs(ground, search, k + 1);
                    match below {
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
                        }
                    }
                    if self.out_of_budget() {
                        return Err(everything());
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
                if c == 0 || !failures.is_empty() {
                    self.note_failure(search, owner, &name, &merged, false);
                    if fluent && !merged.collided.is_empty() && owner == search.deepest.step {
                        let calls = self.cache.get(&key).map_or(0, |s| s.calls);
                        self.keep_failed_call(FailedCall {
                            step: owner,
                            stream: key.0,
                            args: key.1.clone(),
                            state: state.clone(),
                            calls,
                        });
                    }
                }
                Err(conflict)
            }
        }
    }

    /// The `c`-th candidate output of an instance, sampling more if needed.
    fn candidate(
        &mut self,
        key: &(usize, Vec<Ref>, u64),
        c: usize,
        state: &S::State,
    ) -> Option<Vec<u32>> {
        if !self.cache.contains_key(key) {
            let mut h = std::collections::hash_map::DefaultHasher::new();
            key.hash(&mut h);
            self.settings.seed.hash(&mut h);
            self.cache.insert(
                key.clone(),
                Samples {
                    rng: ChaCha8Rng::seed_from_u64(h.finish()),
                    outputs: Vec::new(),
                    calls: 0,
                    exhausted: false,
                    failures: Vec::new(),
                },
            );
        }
        let stream = key.0;
        let name = self.streams[stream].name.clone();
        let max = self.settings.samples_for(&name);
        loop {
            let entry = self.cache.get(key)?;
            if let Some(o) = entry.outputs.get(c) {
                return Some(o.clone());
            }
            if entry.exhausted || entry.calls >= max || self.out_of_budget() {
                return None;
            }
            let mut rng = entry.rng.clone();
            let attempt = entry.calls;
            self.stats.samples += 1;
            let began = Instant::now();
            let result = {
                let inputs = materialise(self.opt, &self.values, &key.1);
                self.samplers
                    .sample(&name, &inputs, state, attempt, &mut rng)
            };
            tracing::trace!(
                stream = %name,
                attempt,
                ms = began.elapsed().as_secs_f64() * 1e3,
                ok = result.is_ok(),
                reason = result.as_ref().err().map_or("", |f| f.reason.as_str()),
                "sample"
            );
            let entry = self.cache.get_mut(key)?;
            entry.rng = rng;
            entry.calls += 1;
            match result {
                Ok(values) => {
                    let mut ids = Vec::with_capacity(values.len());
                    for v in values {
                        ids.push(self.values.len() as u32);
                        self.values.push(v);
                    }
                    if let Some(e) = self.cache.get_mut(key) {
                        e.outputs.push(ids);
                    }
                }
                Err(f) => {
                    for (n, v) in &f.collided {
                        *self.collided.entry(n.clone()).or_insert(0) += v;
                    }
                    if f.exhausted {
                        entry.exhausted = true;
                    }
                    entry.failures.push(f);
                }
            }
        }
    }

    fn op_objects(&self, ground: &GroundTask, op: u32) -> Vec<ObjId> {
        ground.ops[op as usize]
            .args
            .iter()
            .filter_map(|&g| self.opt.id(&ground.objects[g as usize]))
            .collect()
    }

    fn steps(
        &self,
        ground: &GroundTask,
        search: &Search<'_, S::Value, S::State>,
    ) -> Vec<Step<S::Value>> {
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
