//! Where plan skeletons come from: top-k first, a greedy search when it has nothing new.
//!
//! The paper's solver wants up to 12 skeletons in increasing length, which exact top-k gives
//! cheaply on short horizons. On long ones (a dozen objects to move, 40+ steps) proving the
//! shortest plans is hopeless within a TAMP budget, so top-k runs in its `Auto` mode: exact
//! within an expansion budget, then satisficing plans. When every plan it returns was tried
//! already, a lazy greedy h_FF search (also within an expansion budget) supplies the next
//! skeleton; learned blockers change the task between rounds, so repeated greedy calls still
//! yield different skeletons.
//!
//! Every budget here counts work, not time: which skeleton comes next depends on the task and
//! the budgets only, so a seed gives the same skeletons on a loaded machine as on a quiet one.
//! The solve's remaining wall-clock time is passed down as a safety net only.

use std::collections::HashSet;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use pddl::{GroundTask, Outcome, Plan, SearchOptions, TopKMode, TopKOptions, search, top_k};

/// What one round of skeleton generation produced.
#[derive(Debug)]
pub struct Round {
    /// Skeletons not tried before, shortest first.
    pub plans: Vec<Plan>,
    /// Why no plan came, when `plans` is empty.
    pub why_none: String,
    /// Some plans are not proven the cheapest (the exact budget ran out, or the greedy
    /// search supplied them).
    pub satisficing: bool,
    /// States the task planner expanded in this round.
    pub expanded: u64,
}

/// Limits of one round.
#[derive(Debug, Clone)]
pub struct RoundLimits {
    /// Plans wanted.
    pub k: usize,
    /// Time left in the whole solve (a safety net, not a budget).
    pub remaining: Option<Duration>,
    /// States exact top-k may expand before satisficing plans fill the rest.
    pub exact_expansions: u64,
    /// States the greedy search may expand.
    pub greedy_expansions: u64,
    /// Stop flag of the solve.
    pub cancel: Option<Arc<AtomicBool>>,
}

fn none(why: &str, satisficing: bool, expanded: u64) -> Round {
    Round {
        plans: Vec::new(),
        why_none: why.into(),
        satisficing,
        expanded,
    }
}

/// Fresh skeletons for `ground`, skipping those in `tried` (as IPC step lines).
pub fn next_round(
    ground: &GroundTask,
    tried: &HashSet<Vec<String>>,
    limits: &RoundLimits,
) -> Round {
    let result = top_k(
        ground,
        &TopKOptions {
            k: limits.k.max(1),
            mode: TopKMode::Auto {
                exact_expansions: limits.exact_expansions,
            },
            forbid_superset: false,
            time_limit: limits.remaining,
            cancel: limits.cancel.clone(),
            ..TopKOptions::default()
        },
    );
    let mut expanded = result.stats.expanded;
    let unproven = result.proven < result.plans.len();
    let fresh: Vec<Plan> = result
        .plans
        .into_iter()
        .filter(|p| !tried.contains(&p.steps(ground)))
        .collect();
    if !fresh.is_empty() {
        return Round {
            plans: fresh,
            why_none: String::new(),
            satisficing: unproven,
            expanded,
        };
    }
    if result.exhausted {
        return none("no further plan skeleton exists", false, expanded);
    }
    if matches!(result.stopped, Some(Outcome::Cancelled)) {
        return none("cancelled", false, expanded);
    }
    let left = limits
        .remaining
        .map(|r| r.saturating_sub(Duration::from_secs_f64(result.stats.wall_s)));
    if left.is_some_and(|l| l.is_zero()) {
        return none("no further plan skeleton was found in time", true, expanded);
    }
    let found = search(
        ground,
        &SearchOptions {
            time_limit: left,
            max_expansions: Some(limits.greedy_expansions),
            cancel: limits.cancel.clone(),
            ..SearchOptions::default()
        },
    );
    expanded += found.stats.expanded;
    match found.outcome {
        Outcome::Plan(plan) if !tried.contains(&plan.steps(ground)) => Round {
            plans: vec![plan],
            why_none: String::new(),
            satisficing: true,
            expanded,
        },
        Outcome::Plan(_) => none(
            "the greedy search found only a skeleton already tried",
            true,
            expanded,
        ),
        Outcome::Unsolvable => none("no further plan skeleton exists", true, expanded),
        Outcome::TimedOut if found.stats.expanded >= limits.greedy_expansions => none(
            &format!(
                "the greedy search found no further skeleton within {} expansions",
                limits.greedy_expansions
            ),
            true,
            expanded,
        ),
        Outcome::TimedOut => none("no further plan skeleton was found in time", true, expanded),
        Outcome::Cancelled => none("cancelled", true, expanded),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pddl::Task;

    const DOMAIN: &str = "(define (domain line) (:requirements :strips)
      (:predicates (at ?x) (next ?x ?y))
      (:action step :parameters (?x ?y) :precondition (and (at ?x) (next ?x ?y))
        :effect (and (at ?y) (not (at ?x)))))";

    /// A graph of cells `c0 ..` with the given edges, from `c0` to `c{goal}`.
    fn graph(n: usize, edges: &[(usize, usize)], goal: usize) -> GroundTask {
        let mut task = Task::new(pddl::parse_domain("line.pddl", DOMAIN).expect("domain"));
        for i in 0..n {
            task.add_object(&format!("c{i}"), "object");
        }
        task.add_fact("at", &["c0"]);
        for &(a, b) in edges {
            let (a, b) = (format!("c{a}"), format!("c{b}"));
            task.add_fact("next", &[a.as_str(), b.as_str()]);
        }
        task.set_goal_str(&format!("(at c{goal})")).expect("goal");
        task.ground().expect("ground")
    }

    fn line(n: usize) -> GroundTask {
        let edges: Vec<(usize, usize)> = (0..n - 1).map(|i| (i, i + 1)).collect();
        graph(n, &edges, n - 1)
    }

    fn limits(k: usize, exact: u64, greedy: u64) -> RoundLimits {
        RoundLimits {
            k,
            remaining: Some(Duration::from_secs(60)),
            exact_expansions: exact,
            greedy_expansions: greedy,
            cancel: None,
        }
    }

    #[test]
    fn optimal_rounds_give_the_shortest_plan_first() {
        let ground = graph(4, &[(0, 1), (1, 3), (0, 2), (2, 1), (0, 3)], 3);
        let round = next_round(&ground, &HashSet::new(), &limits(3, 1_000, 1_000));
        assert!(!round.satisficing);
        assert!(round.expanded > 0);
        let lengths: Vec<usize> = round.plans.iter().map(|p| p.ops.len()).collect();
        assert_eq!(lengths, vec![1, 2, 3], "three routes, shortest first");
    }

    #[test]
    fn the_same_budgets_give_the_same_round_whatever_the_time_left() {
        let ground = graph(5, &[(0, 1), (1, 4), (0, 2), (2, 4), (0, 3), (3, 4)], 4);
        let steps =
            |r: &Round| -> Vec<Vec<String>> { r.plans.iter().map(|p| p.steps(&ground)).collect() };
        let a = next_round(&ground, &HashSet::new(), &limits(2, 1, 1_000));
        let mut l = limits(2, 1, 1_000);
        l.remaining = None;
        let b = next_round(&ground, &HashSet::new(), &l);
        assert!(!a.plans.is_empty());
        assert_eq!(steps(&a), steps(&b));
        assert_eq!(a.expanded, b.expanded);
    }

    #[test]
    fn a_tried_skeleton_is_not_offered_again() {
        let ground = line(4);
        let first = next_round(&ground, &HashSet::new(), &limits(3, 1_000, 1_000));
        assert_eq!(first.plans.len(), 1, "a line has one plan");
        let tried: HashSet<Vec<String>> = [first.plans[0].steps(&ground)].into_iter().collect();
        for exact in [0, 1_000] {
            let again = next_round(&ground, &tried, &limits(3, exact, 1_000));
            assert!(again.plans.is_empty(), "exact budget {exact}");
            assert!(
                again.why_none.contains("no further") || again.why_none.contains("already tried"),
                "{}",
                again.why_none
            );
        }
    }
}
