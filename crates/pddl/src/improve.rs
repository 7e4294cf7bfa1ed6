//! Plan improvement after a first plan.
//!
//! - Greedy action elimination (Nakhost & Müller 2010). Greedy search plans often carry
//!   steps nothing needs (a truck driven away and never used); each step is tried out,
//!   together with the later steps that then no longer apply, and the removal is kept when
//!   what is left still reaches the goal. Cost never rises, and the result is a valid plan by
//!   construction (every candidate is replayed).
//! - Anytime restarts, as LAMA's later iterations: lazy weighted A* with falling weights,
//!   pruned at the best cost so far, within an expansion budget tied to the first search's
//!   effort. Elimination cannot merge steps (gripper: carrying two balls per trip instead of
//!   one); a search that weighs g can.

use crate::ground::GroundTask;
use crate::search::{Limits, Outcome, Plan, SearchOptions, Stats, Strategy, lazy};
use crate::successor::{apply, is_applicable};

/// Weights of the anytime restarts, as LAMA's (after its greedy first iteration).
const ANYTIME_WEIGHTS: [u32; 4] = [5, 3, 2, 1];

/// Expansions the anytime restarts may take on top of a quarter of the first search's (per
/// unit of [`SearchOptions::improve_effort`]): small tasks find their first plan in a few
/// dozen, and the restarts need a few thousand.
pub const ANYTIME_MIN_EXPANSIONS: u64 = 3_000;

/// Restarts lazy weighted A* (h and preferred operators as in `opts`) with falling weights,
/// each pruned at the cost of the best plan so far, until the budget, the limits or a proof
/// that no cheaper plan exists (an exhausted pruned search) ends it. Returns the best plan.
pub(crate) fn anytime(
    task: &GroundTask,
    opts: &SearchOptions,
    limits: &Limits,
    stats: &mut Stats,
    first: Plan,
) -> Plan {
    // A quarter of the first search's effort: on hard tasks (depot) the restarts rarely
    // beat the eliminated greedy plan, and a full share doubled the time for nothing.
    let budget = (ANYTIME_MIN_EXPANSIONS + stats.expanded / 4).saturating_mul(opts.improve_effort);
    let mut left = budget;
    let mut best = first;
    for w in ANYTIME_WEIGHTS {
        if best.cost == 0 || left == 0 {
            break;
        }
        let sub_opts = SearchOptions {
            strategy: Strategy::Weighted(w),
            improve_effort: 0,
            ..opts.clone()
        };
        let sub = Limits::new(limits.remaining(), limits.cancel_flag(), Some(left));
        let mut s = Stats::default();
        let found = lazy(task, &sub_opts, &sub, &mut s, Some(best.cost));
        left = left.saturating_sub(s.expanded);
        stats.expanded += s.expanded;
        stats.generated += s.generated;
        stats.evaluated += s.evaluated;
        match found {
            Outcome::Plan(p) => {
                let p = if opts.eliminate_redundant {
                    eliminate_redundant(task, &p)
                } else {
                    p
                };
                if p.cost < best.cost {
                    best = p;
                }
            }
            // Nothing cheaper exists: the pruned search was exhaustive.
            Outcome::Unsolvable => break,
            Outcome::TimedOut | Outcome::Cancelled => break,
        }
    }
    best
}

/// `plan` with redundant steps removed (`plan` itself if none is).
pub fn eliminate_redundant(task: &GroundTask, plan: &Plan) -> Plan {
    let mut ops = plan.ops.clone();
    let mut axioms = task.axiom_eval.clone();
    let (mut state, mut next) = (Vec::new(), Vec::new());
    let cost = |o: u32| u64::from(task.ops[o as usize].cost);
    let mut i = 0;
    while i < ops.len() {
        // Replay without step i, skipping steps that no longer apply.
        state.clone_from(&task.init);
        let mut kept = Vec::with_capacity(ops.len());
        for (j, &o) in ops.iter().enumerate() {
            if j == i || (j > i && !is_applicable(task, o, &state)) {
                continue;
            }
            apply(task, o, &state, &mut next, &mut axioms);
            std::mem::swap(&mut state, &mut next);
            kept.push(o);
        }
        // A subsequence never costs more (costs are non-negative).
        if task.is_goal(&state) {
            ops = kept;
        } else {
            i += 1;
        }
    }
    let cost = ops.iter().map(|&o| cost(o)).sum();
    Plan { ops, cost }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Task;

    fn ground(domain: &str, problem: &str) -> GroundTask {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/domains");
        let d = dir.join(domain);
        Task::from_files(&d.join("domain.pddl"), &d.join(problem))
            .and_then(|t| t.ground())
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// A detour (a step and its undoing) inserted into an optimal plan is removed again.
    #[test]
    fn detours_are_removed_and_the_plan_stays_valid() {
        let task = ground("gripper", "p01.pddl");
        let opt = match crate::search(&task, &crate::SearchOptions::optimal()).outcome {
            crate::Outcome::Plan(p) => p,
            o => panic!("{o:?}"),
        };
        let states = task.replay(&opt.ops).unwrap_or_else(|i| panic!("step {i}"));
        // A move and the move back, at the start: find two ops that undo each other.
        let mut succ = Vec::new();
        crate::successor::Successors::new(&task).applicable(&task, &states[0], &mut succ);
        let mut detour = None;
        let mut axioms = task.axiom_eval.clone();
        let mut s1 = Vec::new();
        let mut back = Vec::new();
        'outer: for &a in &succ {
            apply(&task, a, &states[0], &mut s1, &mut axioms);
            crate::successor::Successors::new(&task).applicable(&task, &s1, &mut back);
            for &b in &back {
                let mut s2 = Vec::new();
                apply(&task, b, &s1, &mut s2, &mut axioms);
                if s2 == states[0] {
                    detour = Some((a, b));
                    break 'outer;
                }
            }
        }
        let (a, b) = detour.expect("gripper has reversible moves");
        let mut ops = vec![a, b];
        ops.extend(&opt.ops);
        let long = Plan {
            cost: opt.cost + 2,
            ops,
        };
        let short = eliminate_redundant(&task, &long);
        assert_eq!(short.cost, opt.cost);
        let end = task
            .replay(&short.ops)
            .unwrap_or_else(|i| panic!("step {i}"));
        assert!(end.last().is_some_and(|s| task.is_goal(s)));
        // An optimal plan has nothing to remove.
        assert_eq!(eliminate_redundant(&task, &opt), opt);
    }
}
