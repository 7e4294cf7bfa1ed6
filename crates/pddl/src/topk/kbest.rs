//! The exact K cheapest plans: explore once, then read the K cheapest paths off the explored
//! graph.
//!
//! 1. A* with an admissible heuristic and reopening expands every state with `g + h ≤ B`.
//!    The heuristic is computed when a state is taken from the open list; until then the
//!    parent's value minus the edge cost bounds it from below, so states left in the open
//!    list at the end are never evaluated. Every state of a plan of cost `c` is pushed with
//!    a key at most `c` (induction along the plan), so once no key below `T` is left in the
//!    open list, every plan cheaper than `T` lies wholly among the expanded states.
//!    LM-cut is incremental: a state starts from the cuts of the state that gave it its g,
//!    kept for every expanded state ([`crate::lmcut::LmCut::eval_from`]), a few cut rounds
//!    instead of one per cut (rovers p05 top-12: 3.6 s CPU before, 0.6 s after).
//! 2. A backward Dijkstra from the goal states over the explored edges gives exact distances
//!    to a goal *within the explored graph*; best-first search over paths with that perfect
//!    heuristic then yields the explored graph's cheapest paths in order, each taken path
//!    leading straight on to a plan. Those cheaper than `T` are the task's cheapest plans.
//!
//! `B` starts at the optimal cost (the first goal taken). If fewer than K plans are below
//! `T`, `B` is raised to the cost of the explored graph's K-th cheapest path (an upper bound
//! on the true K-th cost) and step 1 resumes; the next round then settles all K. Each state
//! is expanded about once, where K-shortest-paths search over paths expands it up to K times.
//! Edges are deduplicated by printed action name (operators split from one action by
//! disjunctive preconditions print alike), so plans are distinct as printed sequences.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use rustc_hash::FxHashSet;

use super::lmcache::CutStore;
use super::{TopKOptions, TopKResult};
use crate::axioms::AxiomLayers;
use crate::ground::GroundTask;
use crate::heuristic::{CostType, HeuristicKind, INF, Relaxed};
use crate::search::{Limits, Outcome, Plan, Stats};
use crate::state::StateRegistry;
use crate::successor::{Successors, apply};
use crate::symmetry::Symmetry;

const NO_EDGES: u64 = u64::MAX;
const UNREACHED: u64 = u64::MAX;

/// A path of the explored graph: (operator, state reached) per step, and its cost.
pub(super) struct GraphPath {
    pub(super) steps: Vec<(u32, u32)>,
    pub(super) cost: u64,
}

/// Why [`Explorer::explore`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Pause {
    /// Every key up to the bound is done.
    Bound,
    /// Time for a check whether the explored graph already holds K certain plans.
    Check,
    /// The open list is empty: the explored graph is the whole reachable one.
    Empty,
}

pub(super) struct Explorer<'t> {
    pub(super) task: &'t GroundTask,
    pub(super) h: Relaxed,
    pub(super) succ: Successors,
    pub(super) axioms: AxiomLayers,
    pub(super) sym: Option<Symmetry>,
    pub(super) reg: StateRegistry,
    /// Per state: best g so far.
    pub(super) g: Vec<u64>,
    /// Per state: heuristic value once evaluated, a lower bound before.
    pub(super) hv: Vec<u32>,
    pub(super) evaluated: Vec<bool>,
    pub(super) goal: Vec<bool>,
    /// Per state: g of its last expansion (`u64::MAX`: never; 0 for dead ends).
    pub(super) closed_g: Vec<u64>,
    /// Per state: its first edge in `edges`, or `NO_EDGES` before its first expansion.
    pub(super) edge_start: Vec<u64>,
    pub(super) edge_len: Vec<u32>,
    /// (operator, successor state), grouped by source state.
    pub(super) edges: Vec<(u32, u32)>,
    /// Per edge: the successor is the operator's result itself, not a renaming of it (so the
    /// source's LM-cut cuts apply to it).
    plain: Vec<bool>,
    /// Per state: (source state, operator, plain) of the edge that gave it its g
    /// (`u32::MAX` source: none).
    via: Vec<(u32, u32, bool)>,
    /// (f, u64::MAX - g, state): deeper first among equal f.
    pub(super) open: BinaryHeap<Reverse<(u64, u64, u32)>>,
    pub(super) stats: Stats,
    pub(super) apps: Vec<u32>,
    pub(super) names: FxHashSet<u32>,
    /// The state whose LM-cut landmarks the heuristic holds (`u32::MAX`: none), and its
    /// estimate.
    lm_state: u32,
    lm_h: u32,
    cuts: CutStore,
}

impl<'t> Explorer<'t> {
    pub(super) fn new(task: &'t GroundTask, kind: HeuristicKind, symmetry: bool) -> Self {
        Explorer {
            task,
            h: Relaxed::new(task, kind, CostType::Normal),
            succ: Successors::new(task),
            axioms: task.axiom_eval.clone(),
            sym: if symmetry {
                Symmetry::detect(task)
            } else {
                None
            },
            reg: StateRegistry::new(task.words()),
            g: Vec::new(),
            hv: Vec::new(),
            evaluated: Vec::new(),
            goal: Vec::new(),
            closed_g: Vec::new(),
            edge_start: Vec::new(),
            edge_len: Vec::new(),
            edges: Vec::new(),
            plain: Vec::new(),
            via: Vec::new(),
            open: BinaryHeap::new(),
            stats: Stats::default(),
            apps: Vec::new(),
            names: FxHashSet::default(),
            lm_state: u32::MAX,
            lm_h: 0,
            cuts: CutStore::default(),
        }
    }

    /// The id of (the representative of) `state`, registering it if new.
    pub(super) fn register(&mut self, state: &mut [u64]) -> u32 {
        if let Some(sym) = self.sym.as_mut() {
            sym.canonicalize(self.task, state, None);
        }
        let (id, new) = self.reg.insert(state);
        if new {
            self.g.push(UNREACHED);
            self.hv.push(0);
            self.evaluated.push(false);
            self.goal.push(self.task.is_goal(state));
            self.closed_g.push(u64::MAX);
            self.edge_start.push(NO_EDGES);
            self.edge_len.push(0);
            self.via.push((u32::MAX, 0, false));
        }
        id
    }

    /// The heuristic estimate of state `id`: with LM-cut, incremental from the cuts of the
    /// state whose edge gave it its g, when those are kept and the edge is plain.
    fn estimate(&mut self, id: u32) -> u32 {
        let (p, o, plain) = self.via[id as usize];
        let state = self.reg.get(id);
        match self.cuts.get(p).filter(|_| plain) {
            Some(cuts) => self.h.eval_from(self.task, state, cuts, o),
            None => self.h.eval(self.task, state, None),
        }
    }

    /// Smallest key in the open list (`u64::MAX` when empty): every plan cheaper than this
    /// lies among the expanded states.
    pub(super) fn threshold(&self) -> u64 {
        self.open.peek().map_or(u64::MAX, |Reverse((f, _, _))| *f)
    }

    fn edges_of(&self, id: u32) -> &[(u32, u32)] {
        let start = self.edge_start[id as usize];
        if start == NO_EDGES {
            return &[];
        }
        let start = start as usize;
        &self.edges[start..start + self.edge_len[id as usize] as usize]
    }

    /// Generates the successors of `id` once, one per distinct printed action name.
    pub(super) fn generate(&mut self, id: u32) {
        let task = self.task;
        let state = self.reg.get(id).to_vec();
        let mut apps = std::mem::take(&mut self.apps);
        self.succ.applicable(task, &state, &mut apps);
        self.names.clear();
        let start = self.edges.len();
        let (mut buf, mut before) = (Vec::new(), Vec::new());
        for &o in &apps {
            if !self.names.insert(task.ops[o as usize].name) {
                continue;
            }
            apply(task, o, &state, &mut buf, &mut self.axioms);
            self.stats.generated += 1;
            if self.sym.is_some() {
                before.clone_from(&buf);
            }
            let child = self.register(&mut buf);
            self.edges.push((o, child));
            self.plain.push(self.sym.is_none() || before == buf);
        }
        self.apps = apps;
        self.edge_start[id as usize] = start as u64;
        self.edge_len[id as usize] = (self.edges.len() - start) as u32;
    }

    /// A* up to `bound` (until the first goal when `None`, which then sets it), pausing
    /// for a check once `check_at` states are expanded after a goal was found.
    pub(super) fn explore(
        &mut self,
        bound: &mut Option<u64>,
        check_at: u64,
        limits: &Limits,
    ) -> Result<Pause, Outcome> {
        let task = self.task;
        while let Some(&Reverse((f, neg_g, id))) = self.open.peek() {
            if bound.is_some_and(|b| f > b) {
                return Ok(Pause::Bound);
            }
            if bound.is_some() && self.stats.expanded >= check_at {
                return Ok(Pause::Check);
            }
            if let Some(o) = limits.check(self.stats.expanded) {
                return Err(o);
            }
            self.open.pop();
            let g = u64::MAX - neg_g;
            let i = id as usize;
            if g > self.g[i] || self.closed_g[i] <= g {
                continue;
            }
            if !self.evaluated[i] {
                self.evaluated[i] = true;
                self.stats.evaluated += 1;
                let h = self.estimate(id);
                self.lm_state = id;
                self.lm_h = h;
                if h == INF {
                    self.hv[i] = INF;
                    self.closed_g[i] = 0;
                    continue;
                }
                self.hv[i] = self.hv[i].max(h);
                let nf = g + u64::from(self.hv[i]);
                if nf > f {
                    self.open.push(Reverse((nf, neg_g, id)));
                    continue;
                }
            }
            if self.goal[i] && bound.is_none() {
                *bound = Some(g);
            }
            self.closed_g[i] = g;
            self.stats.expanded += 1;
            if self.edge_start[i] == NO_EDGES {
                self.generate(id);
            }
            let lmcut = self.h.kind() == HeuristicKind::LmCut;
            if lmcut {
                if self.lm_state != id {
                    // Its cuts were overwritten since it was evaluated; an incremental
                    // estimate costs a few cut rounds and spares many of its children.
                    self.lm_h = self.estimate(id);
                    self.lm_state = id;
                    self.stats.evaluated += 1;
                }
                if let Some(cuts) = self.h.lmcut_cuts() {
                    self.cuts.insert(id, cuts);
                }
            }
            let lm_h = self.lm_h;
            let start = self.edge_start[i] as usize;
            let hp = self.hv[i];
            for e in start..start + self.edge_len[i] as usize {
                let (o, c) = self.edges[e];
                let cost = task.ops[o as usize].cost;
                let c = c as usize;
                if !self.evaluated[c] {
                    // Pathmax, or better: the landmarks that do not hold `o` (their cost
                    // partition stays admissible for the child).
                    let mut lb = hp.saturating_sub(cost);
                    if let Some(d) = self.h.lmcut_discount(o).filter(|_| lmcut) {
                        lb = lb.max(lm_h.saturating_sub(d));
                    }
                    self.hv[c] = self.hv[c].max(lb);
                }
                let cg = g + u64::from(cost);
                if cg < self.g[c] && self.hv[c] != INF {
                    self.g[c] = cg;
                    self.via[c] = (id, o, self.plain[e]);
                    self.open.push(Reverse((
                        cg + u64::from(self.hv[c]),
                        u64::MAX - cg,
                        c as u32,
                    )));
                }
            }
        }
        Ok(Pause::Empty)
    }

    /// Exact goal distance (and, among equally cheap ways, fewest steps) of every state
    /// within the explored graph.
    fn distances(&self) -> (Vec<u64>, Vec<u32>) {
        let n = self.reg.len();
        let mut count = vec![0u64; n + 1];
        for u in 0..n as u32 {
            for &(_, v) in self.edges_of(u) {
                count[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut rev = vec![(0u32, 0u32); count[n] as usize];
        for u in 0..n as u32 {
            for &(o, v) in self.edges_of(u) {
                rev[fill[v as usize] as usize] = (u, self.task.ops[o as usize].cost);
                fill[v as usize] += 1;
            }
        }
        let mut d = vec![UNREACHED; n];
        let mut hops = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        for (i, &is_goal) in self.goal.iter().enumerate() {
            if is_goal {
                d[i] = 0;
                hops[i] = 0;
                heap.push(Reverse((0u64, 0u32, i as u32)));
            }
        }
        while let Some(Reverse((dv, hv, v))) = heap.pop() {
            if (dv, hv) > (d[v as usize], hops[v as usize]) {
                continue;
            }
            let (a, b) = (count[v as usize] as usize, count[v as usize + 1] as usize);
            for &(u, cost) in &rev[a..b] {
                let nd = (dv + u64::from(cost), hv.saturating_add(1));
                if nd < (d[u as usize], hops[u as usize]) {
                    d[u as usize] = nd.0;
                    hops[u as usize] = nd.1;
                    heap.push(Reverse((nd.0, nd.1, u)));
                }
            }
        }
        (d, hops)
    }

    /// The explored graph's (up to) `k` cheapest paths from `root` to a goal, cheapest first.
    /// With `simple`, paths that visit a state twice or go on past a goal are left out.
    pub(super) fn enumerate(
        &self,
        root: u32,
        k: usize,
        simple: bool,
        limits: &Limits,
    ) -> (Vec<GraphPath>, Option<Outcome>) {
        struct Node {
            state: u32,
            parent: u32,
            op: u32,
            g: u64,
        }
        let (d, hops) = self.distances();
        let mut paths = Vec::new();
        if d[root as usize] == UNREACHED {
            return (paths, None);
        }
        let mut nodes = vec![Node {
            state: root,
            parent: u32::MAX,
            op: u32::MAX,
            g: 0,
        }];
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((
            d[root as usize],
            hops[root as usize],
            u64::MAX,
            0u32,
        )));
        while let Some(Reverse((_, _, _, ni))) = heap.pop() {
            if let Some(o) = limits.check(self.stats.expanded) {
                return (paths, Some(o));
            }
            let (s, g) = (nodes[ni as usize].state, nodes[ni as usize].g);
            if self.goal[s as usize] {
                let mut steps = Vec::new();
                let mut i = ni;
                while nodes[i as usize].parent != u32::MAX {
                    steps.push((nodes[i as usize].op, nodes[i as usize].state));
                    i = nodes[i as usize].parent;
                }
                steps.reverse();
                paths.push(GraphPath { steps, cost: g });
                if paths.len() >= k {
                    break;
                }
                if simple {
                    continue;
                }
            }
            for &(o, c) in self.edges_of(s) {
                if d[c as usize] == UNREACHED {
                    continue;
                }
                if simple && {
                    let mut i = ni;
                    loop {
                        if nodes[i as usize].state == c {
                            break true;
                        }
                        i = nodes[i as usize].parent;
                        if i == u32::MAX {
                            break false;
                        }
                    }
                } {
                    continue;
                }
                let cg = g + u64::from(self.task.ops[o as usize].cost);
                let id = nodes.len() as u32;
                nodes.push(Node {
                    state: c,
                    parent: ni,
                    op: o,
                    g: cg,
                });
                // Oldest first among equal (f, steps left): equally cheap plans come in operator
                // order (the order the TAMP tests were written against).
                heap.push(Reverse((
                    cg + d[c as usize],
                    hops[c as usize],
                    u64::from(id),
                    id,
                )));
            }
        }
        (paths, None)
    }

    /// The concrete plan of a path among representatives (see [`crate::symmetry`]).
    pub(super) fn concretize(&mut self, path: &GraphPath) -> Option<Plan> {
        let task = self.task;
        let Some(sym) = self.sym.as_mut() else {
            return Some(Plan {
                ops: path.steps.iter().map(|&(o, _)| o).collect(),
                cost: path.cost,
            });
        };
        let mut concrete = task.init.clone();
        let mut rep = task.init.clone();
        let mut pi = Vec::new();
        sym.canonicalize(task, &mut rep, Some(&mut pi));
        let (mut sigma, mut next, mut buf) = (Vec::new(), Vec::new(), Vec::new());
        let mut ops = Vec::with_capacity(path.steps.len());
        for &(o, _) in &path.steps {
            let p = sym.map_op(task, &pi, o, &concrete)?;
            apply(task, p, &concrete, &mut buf, &mut self.axioms);
            std::mem::swap(&mut concrete, &mut buf);
            apply(task, o, &rep, &mut next, &mut self.axioms);
            sym.canonicalize(task, &mut next, Some(&mut sigma));
            std::mem::swap(&mut rep, &mut next);
            pi = sigma.iter().map(|&x| pi[x as usize]).collect();
            ops.push(p);
        }
        task.is_goal(&concrete).then_some(Plan {
            ops,
            cost: path.cost,
        })
    }
}

/// Up to `opts.k` cheapest plans, exactly.
pub(super) fn kbest(
    task: &GroundTask,
    opts: &TopKOptions,
    limits: &Limits,
    kind: HeuristicKind,
) -> TopKResult {
    let k = opts.k;
    let mut ex = Explorer::new(task, kind, opts.symmetry);
    let mut init = task.init.clone();
    let root = ex.register(&mut init);
    let done = |ex: Explorer, plans, exhausted, stopped, proven| TopKResult {
        plans,
        exhausted,
        stopped,
        proven,
        stats: ex.stats,
    };
    if k == 0 {
        return done(ex, Vec::new(), false, None, 0);
    }
    if task.goal_unreachable {
        return done(ex, Vec::new(), true, None, 0);
    }
    ex.g[root as usize] = 0;
    ex.open.push(Reverse((0, u64::MAX, root)));
    let mut bound = None;
    // Checks run on a doubling schedule, so they cost at most about twice one last check.
    let mut check_at = 0;
    loop {
        let paused = ex.explore(&mut bound, check_at, limits);
        let threshold = ex.threshold();
        let stopped = paused.as_ref().err().cloned();
        if stopped.is_none() && bound.is_none() {
            // No goal taken and nothing left: no plan exists.
            return done(ex, Vec::new(), true, None, 0);
        }
        // After a stop the graph is still read off (cheap with exact distances), so the
        // plans found are returned rather than nothing.
        let after_stop = Limits::new(None, limits.cancel_flag(), None);
        let reading = if stopped.is_some() {
            &after_stop
        } else {
            limits
        };
        let (paths, enum_stopped) = ex.enumerate(root, k, false, reading);
        let stopped = stopped.or(enum_stopped);
        // Plans up to the threshold are certain: all cheaper ones are among them. (Which of
        // several plans costing exactly the threshold come out depends on what the heuristic
        // expanded; requiring all of that cost, for an order independent of the heuristic,
        // cost rovers p05 168k instead of 29k expansions.)
        let certain = paths.iter().take_while(|p| p.cost <= threshold).count();
        let finished = certain >= k || paused == Ok(Pause::Empty);
        if stopped.is_some() || finished {
            let take = if paused == Ok(Pause::Empty) || stopped.is_some() {
                paths.len().min(k)
            } else {
                certain.min(k)
            };
            let proven = if paused == Ok(Pause::Empty) && stopped.is_none() {
                take
            } else {
                certain.min(take)
            };
            let exhausted = stopped.is_none() && take < k;
            let mut plans = Vec::with_capacity(take);
            for p in &paths[..take] {
                // A path that does not map back would be a bug in the symmetry code; it is
                // left out rather than returned wrong.
                if let Some(plan) = ex.concretize(p) {
                    plans.push(plan);
                }
            }
            debug_assert_eq!(plans.len(), take, "every path maps to a concrete plan");
            return done(ex, plans, exhausted, stopped, proven);
        }
        if paused == Ok(Pause::Bound) {
            // The K-th cheapest explored path bounds the K-th cost from above.
            bound = Some(if paths.len() >= k {
                paths[k - 1].cost
            } else {
                threshold
            });
        }
        check_at = ex.stats.expanded.saturating_mul(2).max(64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Task;

    /// An exact run stopped by its budget still returns the plans it found, the proven
    /// ones first.
    #[test]
    fn a_stopped_run_returns_the_plans_found() {
        let dir =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/domains/blocksworld");
        let task = Task::from_files(&dir.join("domain.pddl"), &dir.join("p02.pddl"))
            .and_then(|t| t.ground())
            .unwrap_or_else(|e| panic!("{e}"));
        let opts = TopKOptions::default();
        let full = kbest(
            &task,
            &opts,
            &Limits::new(None, None, None),
            HeuristicKind::LmCut,
        );
        let mut partial = false;
        for budget in [5, 10, 20, 30, 40] {
            let r = kbest(
                &task,
                &opts,
                &Limits::new(None, None, Some(budget)),
                HeuristicKind::LmCut,
            );
            assert!(r.proven <= r.plans.len());
            for (p, q) in r.plans.iter().zip(&full.plans).take(r.proven) {
                assert_eq!(
                    p.cost, q.cost,
                    "budget {budget}: a proven plan is not the cheapest"
                );
            }
            for p in &r.plans {
                let states = task
                    .replay(&p.ops)
                    .unwrap_or_else(|i| panic!("step {i} fails"));
                assert!(states.last().is_some_and(|s| task.is_goal(s)));
            }
            partial |= r.stopped.is_some() && r.plans.len() > r.proven;
        }
        assert!(
            partial,
            "no budget stopped the run with unproven plans in hand"
        );
    }
}
