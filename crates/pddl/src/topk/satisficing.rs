//! Satisficing top-k: K distinct loop-free plans in non-decreasing cost, fast, without a
//! proof that they are the cheapest (for tasks where the exact enumeration cannot finish,
//! such as TAMP skeletons of 40–50 steps).
//!
//! 1. A first plan by lazy greedy search (h_FF, landmark count, preferred operators: the
//!    default [`SearchOptions`]), which scales to long plans.
//! 2. The states of that plan are expanded into the explored graph of [`Explorer`], then
//!    exploration goes on in A* order on h_FF (not admissible: it only orders). Expanding the
//!    neighbours of a plan closes "diamonds" (independent steps in the other order, another
//!    object for one step), and the explored graph's cheapest goal paths are read off with
//!    exact in-graph distances, as in exact mode. This also shortcuts the first plan when the
//!    graph holds a cheaper way.
//!
//! Exploration pauses on a doubling schedule to read the graph and stops one doubling after
//! it holds K loop-free plans, at the time limit, or after an effort budget (a task may have fewer than
//! K plans within a huge space; the plans found are returned then, marked as stopped).

use std::cmp::Reverse;

use rustc_hash::FxHashSet;

use super::TopKResult;
use super::kbest::{Explorer, Pause};
use crate::ground::GroundTask;
use crate::heuristic::{HeuristicKind, INF};
use crate::search::{Limits, Outcome, Plan, SearchOptions, Stats, search};
use crate::successor::apply;

/// Expansions the exploration around the first plan may take at least...
const MIN_EFFORT: u64 = 5_000;
/// ...and per expansion of the first search, if that is more.
const EFFORT_PER_FIRST: u64 = 20;

/// Up to `k - avoid.len()` plans, none equal (as printed) to a plan of `avoid`.
pub(super) fn satisficing(
    task: &GroundTask,
    k: usize,
    avoid: &[Plan],
    limits: &Limits,
) -> TopKResult {
    let need = k.saturating_sub(avoid.len());
    let empty = |stats, exhausted, stopped| TopKResult {
        plans: Vec::new(),
        proven: 0,
        exhausted,
        stopped,
        stats,
    };
    if need == 0 {
        return empty(Stats::default(), false, None);
    }
    if task.goal_unreachable {
        return empty(Stats::default(), true, None);
    }
    let first = search(
        task,
        &SearchOptions {
            time_limit: limits.remaining(),
            cancel: limits.cancel_flag(),
            // The exploration around the plan shortcuts it anyway, at less cost.
            improve_effort: 0,
            // Random exploration may find a longer first plan, and the skeletons grow around
            // it: the greedy lists alone keep TAMP's skeletons as they were.
            type_based: false,
            ..SearchOptions::default()
        },
    );
    let plan = match first.outcome {
        Outcome::Plan(p) => p,
        Outcome::Unsolvable => return empty(first.stats, true, None),
        o => return empty(first.stats, false, Some(o)),
    };
    let mut ex = Explorer::new(task, HeuristicKind::Ff, false);
    ex.stats.expanded += first.stats.expanded;
    ex.stats.generated += first.stats.generated;
    ex.stats.evaluated += first.stats.evaluated;
    let (root, seeded) = seed(&mut ex, &plan);
    let budget = ex.stats.expanded + MIN_EFFORT.max(EFFORT_PER_FIRST * first.stats.expanded);
    let names =
        |ops: &[u32]| -> Vec<u32> { ops.iter().map(|&o| task.ops[o as usize].name).collect() };
    let avoid: FxHashSet<Vec<u32>> = avoid.iter().map(|p| names(&p.ops)).collect();
    // After a time-out the graph is still read off (the paths are already there); a cancel
    // is obeyed throughout.
    let after_stop = Limits::new(None, limits.cancel_flag(), None);
    let mut bound = Some(u64::MAX);
    let mut check_at = ex.stats.expanded + seeded + 1;
    let mut polished = false;
    loop {
        let paused = ex.explore(&mut bound, check_at.min(budget), limits);
        let reading = if paused.is_err() { &after_stop } else { limits };
        let (paths, read_stop) = ex.enumerate(root, k, true, reading);
        let mut plans = Vec::with_capacity(need);
        for p in &paths {
            if let Some(plan) = ex.concretize(p)
                && !avoid.contains(&names(&plan.ops))
            {
                plans.push(plan);
                if plans.len() == need {
                    break;
                }
            }
        }
        let over = ex.stats.expanded >= budget;
        let stopped = match (&paused, read_stop) {
            (Err(o), _) => Some(o.clone()),
            (Ok(_), Some(o)) => Some(o),
            (Ok(_), None) if over && plans.len() < need => Some(Outcome::TimedOut),
            (Ok(_), None) => None,
        };
        // Once K plans are there, the explored part doubles once more: cheaper ones often
        // turn up, for a bounded cost.
        let done = plans.len() == need && (polished || over);
        polished |= plans.len() == need;
        if done || stopped.is_some() || paused == Ok(Pause::Empty) {
            return TopKResult {
                proven: 0,
                exhausted: paused == Ok(Pause::Empty) && plans.len() < need,
                plans,
                stopped,
                stats: ex.stats,
            };
        }
        check_at = ex.stats.expanded.saturating_mul(2);
    }
}

/// Registers the states of `plan` and expands them (their h_FF evaluated), so the
/// exploration starts from the plan's neighbourhood; returns the root's id and the number of
/// states queued.
fn seed(ex: &mut Explorer, plan: &Plan) -> (u32, u64) {
    let task = ex.task;
    let mut state = task.init.clone();
    let root = ex.register(&mut state);
    let mut ids = vec![root];
    let mut next = Vec::new();
    for &o in &plan.ops {
        apply(task, o, &state, &mut next, &mut ex.axioms);
        std::mem::swap(&mut state, &mut next);
        let mut s = state.clone();
        ids.push(ex.register(&mut s));
    }
    let mut g = 0u64;
    for (step, &id) in ids.iter().enumerate() {
        let i = id as usize;
        if ex.g[i] > g {
            ex.g[i] = g;
        }
        if !ex.evaluated[i] {
            ex.evaluated[i] = true;
            ex.stats.evaluated += 1;
            let h = ex.h.eval(task, ex.reg.get(id), None);
            // h_FF says dead end only when the relaxation does: never on a plan state.
            ex.hv[i] = if h == INF { 0 } else { h };
        }
        // Key 0 makes the plan's states expand first (each is pushed once, deepest first).
        ex.open.push(Reverse((0, u64::MAX - ex.g[i], id)));
        if let Some(&o) = plan.ops.get(step) {
            g += u64::from(task.ops[o as usize].cost);
        }
    }
    (root, ids.len() as u64)
}
