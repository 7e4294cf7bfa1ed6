//! Heuristic search: greedy best-first, weighted A* and A*, eager or lazy, with preferred
//! operators in a second open list (alternation with boosting, as in Fast Downward).
//! A time limit and a cancel flag are checked in the loop.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::ground::GroundTask;
use crate::heuristic::{CostType, HeuristicKind, INF, Relaxed};
use crate::landmarks::Landmarks;
use crate::state::StateRegistry;
use crate::successor::{Successors, apply};
use crate::typed::TypeBuckets;

/// How nodes are ordered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Strategy {
    /// By h only.
    Greedy,
    /// By g + w·h.
    Weighted(u32),
    /// By g + h (optimal with an admissible heuristic and eager search).
    AStar,
}

/// Search settings. [`SearchOptions::default`] is the satisficing configuration
/// (lazy greedy, h_FF alternating with a landmark count, preferred operators, unit costs:
/// close to Fast Downward's lama-first).
#[derive(Debug, Clone)]
pub struct SearchOptions {
    /// Node ordering.
    pub strategy: Strategy,
    /// Heuristic.
    pub heuristic: HeuristicKind,
    /// Lazy (evaluate when expanded) rather than eager (evaluate when generated).
    pub lazy: bool,
    /// Use the relaxed plan's preferred operators (h_FF only).
    pub preferred: bool,
    /// Expansions the preferred list gets ahead on each heuristic improvement.
    pub boost: i64,
    /// Costs as seen by the search and heuristic.
    pub cost_type: CostType,
    /// Stop after this long.
    pub time_limit: Option<Duration>,
    /// Stop when this becomes true (set from another thread).
    pub cancel: Option<Arc<AtomicBool>>,
    /// Stop after this many expansions.
    pub max_expansions: Option<u64>,
    /// Lazy greedy only: alternate h_FF with a landmark count (as LAMA does).
    pub landmarks: bool,
    /// Remove steps the plan does not need ([`crate::improve::eliminate_redundant`]).
    pub eliminate_redundant: bool,
    /// Greedy only: after the first plan, look for cheaper ones as LAMA does (lazy weighted
    /// A* restarts, w = 5, 3, 2, 1, each pruned at the best cost so far), within
    /// `improve_effort` times ([`crate::improve::ANYTIME_MIN_EXPANSIONS`] + a quarter of the
    /// first search's expansions); 0 turns it off. The time limit and cancel flag still
    /// apply; the best plan found by then is returned.
    pub improve_effort: u64,
    /// Lazy greedy only: once the greedy lists stall, restart with a type-based exploration
    /// list ([`crate::typed`]: a random entry of a random (h_FF, g) type) taking every other
    /// pop, so plateaus are left by sampling.
    pub type_based: bool,
    /// Seed of the type-based list's random choices (same seed, same search).
    pub seed: u64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            strategy: Strategy::Greedy,
            heuristic: HeuristicKind::Ff,
            lazy: true,
            preferred: true,
            boost: 1000,
            cost_type: CostType::One,
            time_limit: None,
            cancel: None,
            max_expansions: None,
            landmarks: true,
            eliminate_redundant: true,
            improve_effort: 1,
            type_based: true,
            seed: 0,
        }
    }
}

impl SearchOptions {
    /// Optimal: eager A* with LM-cut (h_max where LM-cut does not apply) and the task's costs.
    pub fn optimal() -> Self {
        SearchOptions {
            strategy: Strategy::AStar,
            heuristic: HeuristicKind::LmCut,
            lazy: false,
            preferred: false,
            cost_type: CostType::Normal,
            ..Self::default()
        }
    }

    /// PDDLStream's `ff-astar`: eager A* on h_FF with preferred operators, costs + 1.
    pub fn ff_astar() -> Self {
        SearchOptions {
            strategy: Strategy::AStar,
            heuristic: HeuristicKind::Ff,
            lazy: false,
            preferred: true,
            cost_type: CostType::PlusOne,
            ..Self::default()
        }
    }
}

/// A plan: ground operators in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// Operator indices into [`GroundTask::ops`].
    pub ops: Vec<u32>,
    /// Sum of the task's operator costs.
    pub cost: u64,
}

impl Plan {
    /// The plan's steps as IPC lines, `(pick a b)`.
    pub fn steps(&self, task: &GroundTask) -> Vec<String> {
        self.ops
            .iter()
            .map(|&o| task.op_name(o).to_string())
            .collect()
    }
}

/// How a search ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// A plan was found.
    Plan(Plan),
    /// The whole reachable space was searched: no plan exists.
    Unsolvable,
    /// The time or expansion limit was hit.
    TimedOut,
    /// The cancel flag was set.
    Cancelled,
}

/// Counters of one search.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    /// States expanded.
    pub expanded: u64,
    /// Successors generated.
    pub generated: u64,
    /// Heuristic evaluations.
    pub evaluated: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// Result of [`search`].
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// Plan or reason for none.
    pub outcome: Outcome,
    /// Counters.
    pub stats: Stats,
}

/// Checks time, expansion limit and cancel flag.
pub(crate) struct Limits {
    calls: std::cell::Cell<u64>,
    start: Instant,
    deadline: Option<Instant>,
    cancel: Option<Arc<AtomicBool>>,
    max_expansions: Option<u64>,
}

impl Limits {
    pub(crate) fn new(
        time: Option<Duration>,
        cancel: Option<Arc<AtomicBool>>,
        max_expansions: Option<u64>,
    ) -> Self {
        let start = Instant::now();
        Limits {
            calls: std::cell::Cell::new(0),
            start,
            deadline: time.map(|t| start + t),
            cancel,
            max_expansions,
        }
    }

    /// `Some(outcome)` when the search must stop.
    pub(crate) fn check(&self, expanded: u64) -> Option<Outcome> {
        if self
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
        {
            return Some(Outcome::Cancelled);
        }
        if self.max_expansions.is_some_and(|m| expanded >= m) {
            return Some(Outcome::TimedOut);
        }
        // The clock is read every 64 calls (not expansions: dead ends expand nothing).
        let calls = self.calls.get() + 1;
        self.calls.set(calls);
        if calls.is_multiple_of(64) && self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Some(Outcome::TimedOut);
        }
        None
    }

    /// Time left before the deadline (`None`: no deadline).
    pub(crate) fn remaining(&self) -> Option<Duration> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()))
    }

    /// True once the deadline has passed.
    pub(crate) fn past_deadline(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// The cancel flag.
    pub(crate) fn cancel_flag(&self) -> Option<Arc<AtomicBool>> {
        self.cancel.clone()
    }

    pub(crate) fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

#[derive(Clone, Copy)]
struct Node {
    g: u32,
    real_g: u64,
    h: u32,
    parent: u32,
    op: u32,
    closed: bool,
}

const NONE: u32 = u32::MAX;

/// Open-list entry: (key 1, key 2, insertion order, state or parent, g or operator).
type Entry = (u64, u64, u64, u32, u32);

/// Two open lists (all successors, preferred successors) per heuristic, and optionally a
/// type-based list, with Fast Downward's alternation.
struct Open {
    /// Heuristic `j` has a regular list `j` and a preferred-only list `n + j`.
    lists: Vec<BinaryHeap<Reverse<Entry>>>,
    /// Takes every other pop (as in Xie et al.'s GBFS + type-based 1:1 alternation), the
    /// other pops go to `lists` by priority; never boosted.
    typed: Option<TypeBuckets>,
    priority: Vec<i64>,
    n: usize,
    seq: u64,
    /// Whether the type-based list has the next pop.
    typed_turn: bool,
}

impl Open {
    fn new() -> Self {
        Open::with_heuristics(1)
    }

    fn with_heuristics(n: usize) -> Self {
        Open {
            lists: (0..2 * n).map(|_| BinaryHeap::new()).collect(),
            typed: None,
            priority: vec![0; 2 * n],
            n,
            seq: 0,
            // Toggled before each pop: the first pop goes to the greedy lists.
            typed_turn: true,
        }
    }

    /// Inserts an entry (`state` or lazy `(parent, op)` pair) with key (k1, k2).
    fn push(&mut self, k1: u64, k2: u64, a: u32, b: u32, preferred: bool) {
        self.push_keys(&[(k1, k2)], a, b, preferred);
    }

    /// Inserts an entry with one key per heuristic.
    fn push_keys(&mut self, keys: &[(u64, u64)], a: u32, b: u32, preferred: bool) {
        self.seq += 1;
        for (j, &(k1, k2)) in keys.iter().enumerate().take(self.n) {
            self.lists[j].push(Reverse((k1, k2, self.seq, a, b)));
            if preferred {
                self.lists[self.n + j].push(Reverse((k1, k2, self.seq, a, b)));
            }
        }
    }

    /// Inserts an entry into the type-based list, if there is one.
    fn push_typed(&mut self, ty: (u32, u32), a: u32, b: u32) {
        if let Some(t) = &mut self.typed {
            t.push(ty, a, b);
        }
    }

    /// Takes from the type-based list every other time, otherwise from the non-empty list
    /// with the lowest priority (first on ties). Entries from the type-based list carry key 0.
    fn pop(&mut self) -> Option<(u32, u32, u64)> {
        let n = self.lists.len();
        let typed_open = self.typed.as_ref().is_some_and(|t| !t.is_empty());
        self.typed_turn = !self.typed_turn;
        let pick = if typed_open && self.typed_turn {
            n
        } else {
            (0..n)
                .filter(|&i| !self.lists[i].is_empty())
                .min_by_key(|&i| (self.priority[i], i))
                .or(typed_open.then_some(n))?
        };
        if pick == n {
            return self
                .typed
                .as_mut()
                .and_then(TypeBuckets::pop)
                .map(|(a, b)| (a, b, 0));
        }
        self.priority[pick] += 1;
        self.lists[pick]
            .pop()
            .map(|Reverse((k1, _, _, a, b))| (a, b, k1))
    }

    fn boost(&mut self, amount: i64) {
        let preferred = self.n..2 * self.n;
        for p in &mut self.priority[preferred] {
            *p -= amount;
        }
    }
}

fn key(strategy: Strategy, g: u32, h: u32) -> (u64, u64) {
    let (g, h) = (u64::from(g), u64::from(h));
    match strategy {
        Strategy::Greedy => (h, 0),
        Strategy::Weighted(w) => (g + u64::from(w) * h, h),
        Strategy::AStar => (g + h, h),
    }
}

/// Searches `task` for a plan.
pub fn search(task: &GroundTask, opts: &SearchOptions) -> SearchResult {
    let limits = Limits::new(opts.time_limit, opts.cancel.clone(), opts.max_expansions);
    let mut stats = Stats::default();
    let mut outcome = if !opts.lazy {
        eager(task, opts, &limits, &mut stats)
    } else if opts.type_based && opts.strategy == Strategy::Greedy {
        // The greedy lists alone first, as LAMA: most tasks are solved so, and the
        // type-based list can slow a search that is making progress (depot p12 4.5 s -> over
        // 60 s CPU with it from the start). When they stall, a fresh search with it.
        let plain = SearchOptions {
            type_based: false,
            ..opts.clone()
        };
        lazy_run(task, &plain, &limits, &mut stats, None, true)
            .unwrap_or_else(|| lazy(task, opts, &limits, &mut stats, None))
    } else {
        lazy(task, opts, &limits, &mut stats, None)
    };
    if let (Outcome::Plan(p), true) = (&mut outcome, opts.eliminate_redundant) {
        *p = crate::improve::eliminate_redundant(task, p);
    }
    if let Outcome::Plan(p) = &mut outcome
        && opts.strategy == Strategy::Greedy
        && opts.improve_effort > 0
    {
        *p = crate::improve::anytime(task, opts, &limits, &mut stats, p.clone());
    }
    stats.wall_s = limits.elapsed();
    SearchResult { outcome, stats }
}

fn extract(nodes: &[Node], mut id: u32) -> Vec<u32> {
    let mut ops = Vec::new();
    while nodes[id as usize].parent != NONE {
        ops.push(nodes[id as usize].op);
        id = nodes[id as usize].parent;
    }
    ops.reverse();
    ops
}

fn plan_of(task: &GroundTask, ops: Vec<u32>) -> Outcome {
    let cost = ops
        .iter()
        .map(|&o| u64::from(task.ops[o as usize].cost))
        .sum();
    Outcome::Plan(Plan { ops, cost })
}

fn eager(task: &GroundTask, opts: &SearchOptions, limits: &Limits, stats: &mut Stats) -> Outcome {
    let mut h = Relaxed::new(task, opts.heuristic, opts.cost_type);
    let use_pref = opts.preferred && opts.heuristic == HeuristicKind::Ff;
    let succ = Successors::new(task);
    let mut axioms = task.axiom_eval.clone();
    let mut reg = StateRegistry::new(task.words());
    let mut nodes: Vec<Node> = Vec::new();
    let mut open = Open::new();
    let (init, _) = reg.insert(&task.init);
    stats.evaluated += 1;
    let h0 = h.eval(task, &task.init, None);
    if h0 == INF {
        return Outcome::Unsolvable;
    }
    nodes.push(Node {
        g: 0,
        real_g: 0,
        h: h0,
        parent: NONE,
        op: NONE,
        closed: false,
    });
    let (k1, k2) = key(opts.strategy, 0, h0);
    open.push(k1, k2, init, 0, false);
    let mut best_h = h0;
    let reopen = opts.strategy != Strategy::Greedy;
    let (mut apps, mut pref, mut buf) = (Vec::new(), Vec::new(), Vec::new());
    while let Some((id, g_at_push, _)) = open.pop() {
        let node = nodes[id as usize];
        if node.closed || u64::from(node.g) != u64::from(g_at_push) {
            continue;
        }
        if let Some(o) = limits.check(stats.expanded) {
            return o;
        }
        let state = reg.get(id).to_vec();
        if task.is_goal(&state) {
            return plan_of(task, extract(&nodes, id));
        }
        nodes[id as usize].closed = true;
        stats.expanded += 1;
        succ.applicable(task, &state, &mut apps);
        if use_pref {
            h.eval(task, &state, Some(&mut pref));
            pref.sort_unstable();
        }
        for &o in &apps {
            apply(task, o, &state, &mut buf, &mut axioms);
            stats.generated += 1;
            let cost = opts.cost_type.adjust(task.ops[o as usize].cost);
            let g = node.g.saturating_add(cost);
            let real_g = node.real_g + u64::from(task.ops[o as usize].cost);
            let (sid, new) = reg.insert(&buf);
            let is_pref = use_pref && pref.binary_search(&o).is_ok();
            if new {
                stats.evaluated += 1;
                let hv = h.eval(task, &buf, None);
                nodes.push(Node {
                    g,
                    real_g,
                    h: hv,
                    parent: id,
                    op: o,
                    closed: false,
                });
                if hv == INF {
                    nodes[sid as usize].closed = true;
                    continue;
                }
                if hv < best_h {
                    best_h = hv;
                    open.boost(opts.boost);
                }
                let (k1, k2) = key(opts.strategy, g, hv);
                open.push(k1, k2, sid, g, is_pref);
            } else {
                let n = &mut nodes[sid as usize];
                if n.h == INF || g >= n.g || (n.closed && !reopen) {
                    continue;
                }
                n.g = g;
                n.real_g = real_g;
                n.parent = id;
                n.op = o;
                n.closed = false;
                let (k1, k2) = key(opts.strategy, g, n.h);
                open.push(k1, k2, sid, g, is_pref);
            }
        }
    }
    Outcome::Unsolvable
}

/// Expansions without a new best h_FF or landmark count after which the greedy lists count as
/// stalled (at least; also at least as many as it took to reach the last best).
const STALL_MIN: u64 = 50_000;

/// Lazy search: open entries are (parent, operator) pairs keyed by the parent's value; a
/// successor is generated and evaluated only when taken from the open list.
/// With `bound`, successors reached at a cost of `bound` or more are pruned.
pub(crate) fn lazy(
    task: &GroundTask,
    opts: &SearchOptions,
    limits: &Limits,
    stats: &mut Stats,
    bound: Option<u64>,
) -> Outcome {
    lazy_run(task, opts, limits, stats, bound, false).unwrap_or(Outcome::TimedOut)
}

/// [`lazy`]; with `stall`, `None` once the search has stalled (see [`STALL_MIN`]).
fn lazy_run(
    task: &GroundTask,
    opts: &SearchOptions,
    limits: &Limits,
    stats: &mut Stats,
    bound: Option<u64>,
    stall: bool,
) -> Option<Outcome> {
    let start = stats.expanded;
    let mut last_progress = 0;
    let mut h = Relaxed::new(task, opts.heuristic, opts.cost_type);
    let use_pref = opts.preferred && opts.heuristic == HeuristicKind::Ff;
    let succ = Successors::new(task);
    let mut axioms = task.axiom_eval.clone();
    let mut reg = StateRegistry::new(task.words());
    let mut nodes: Vec<Node> = Vec::new();
    let lms = (opts.landmarks && opts.strategy == Strategy::Greedy)
        .then(|| Landmarks::new(task))
        .filter(|l| !l.is_empty());
    let lw = lms.as_ref().map_or(0, Landmarks::words);
    // Landmark status (past, future) of each node, `lw` words per node.
    let mut reached: Vec<u64> = vec![0; lw];
    if let Some(l) = &lms {
        l.init(&task.init, &mut reached);
    }
    let mut open = Open::with_heuristics(if lms.is_some() { 2 } else { 1 });
    if opts.type_based && opts.strategy == Strategy::Greedy {
        open.typed = Some(TypeBuckets::new(opts.seed));
    }
    let mut best_lm = INF;
    let (init, _) = reg.insert(&task.init);
    nodes.push(Node {
        g: 0,
        real_g: 0,
        h: 0,
        parent: NONE,
        op: NONE,
        closed: false,
    });
    // (state to expand, operator that led to it from its parent), starting with the root.
    let mut current = Some((init, NONE, NONE));
    let mut best_h = INF;
    let reopen = opts.strategy != Strategy::Greedy;
    let (mut apps, mut pref, mut buf) = (Vec::new(), Vec::new(), Vec::new());
    while let Some((id, _, _)) = current {
        if let Some(o) = limits.check(stats.expanded) {
            return Some(o);
        }
        let state = reg.get(id).to_vec();
        stats.evaluated += 1;
        let hv = h.eval(task, &state, use_pref.then_some(&mut pref));
        nodes[id as usize].h = hv;
        let hl = lms.as_ref().map_or(0, |l| {
            l.count(&reached[id as usize * lw..(id as usize + 1) * lw])
        });
        if hv != INF {
            if task.is_goal(&state) {
                return Some(plan_of(task, extract(&nodes, id)));
            }
            if hv < best_h || (lms.is_some() && hl < best_lm) {
                best_h = best_h.min(hv);
                best_lm = best_lm.min(hl);
                open.boost(opts.boost);
                last_progress = stats.expanded - start;
            } else if stall
                && stats.expanded - start - last_progress >= STALL_MIN.max(last_progress)
            {
                return None;
            }
            stats.expanded += 1;
            succ.applicable(task, &state, &mut apps);
            pref.sort_unstable();
            let g = nodes[id as usize].g;
            let (k1, k2) = key(opts.strategy, g, hv);
            for &o in &apps {
                let is_pref = use_pref && pref.binary_search(&o).is_ok();
                let step = opts.cost_type.adjust(task.ops[o as usize].cost);
                let cost = u64::from(step);
                // Successor g enters the key for (weighted) A*; greedy ignores it.
                let k1 = if opts.strategy == Strategy::Greedy {
                    k1
                } else {
                    k1 + cost
                };
                open.push_keys(&[(k1, k2), (u64::from(hl), 0)], id, o, is_pref);
                open.push_typed((hv, g.saturating_add(step)), id, o);
            }
        }
        current = None;
        while let Some((parent, o, _)) = open.pop() {
            let pstate = reg.get(parent).to_vec();
            apply(task, o, &pstate, &mut buf, &mut axioms);
            stats.generated += 1;
            let pn = nodes[parent as usize];
            let g =
                pn.g.saturating_add(opts.cost_type.adjust(task.ops[o as usize].cost));
            let real_g = pn.real_g + u64::from(task.ops[o as usize].cost);
            if bound.is_some_and(|b| real_g >= b) {
                continue;
            }
            let (sid, new) = reg.insert(&buf);
            if new {
                if let Some(l) = &lms {
                    let start = parent as usize * lw;
                    let n = reached.len();
                    reached.resize(n + lw, 0);
                    let (old, new) = reached.split_at_mut(n);
                    l.progress(&old[start..start + lw], &pstate, &buf, new);
                }
                nodes.push(Node {
                    g,
                    real_g,
                    h: 0,
                    parent,
                    op: o,
                    closed: true,
                });
                current = Some((sid, parent, o));
                break;
            }
            let n = &mut nodes[sid as usize];
            if reopen && g < n.g && n.h != INF {
                n.g = g;
                n.real_g = real_g;
                n.parent = parent;
                n.op = o;
                current = Some((sid, parent, o));
                break;
            }
        }
    }
    Some(Outcome::Unsolvable)
}
