//! Where plan skeletons come from: optimal top-k first, a satisficing search when that is too slow.
//!
//! The paper's solver wants up to 12 skeletons in increasing length, which optimal top-k gives
//! cheaply on short horizons. On long ones (a dozen objects to move, 40+ steps) proving the
//! shortest plan is hopeless within a TAMP budget while a greedy search finds *a* plan in
//! milliseconds; so optimal enumeration gets a time slice and, if it returns nothing, a lazy
//! greedy h_FF search supplies the next skeleton. Learned blockers change the task between rounds,
//! so repeated satisficing calls still yield different skeletons.

use std::collections::HashSet;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use pddl::{GroundTask, Outcome, Plan, SearchOptions, TopKOptions, search, top_k};

/// What one round of skeleton generation produced.
#[derive(Debug)]
pub struct Round {
    /// Skeletons not tried before, shortest first.
    pub plans: Vec<Plan>,
    /// Why no plan came, when `plans` is empty.
    pub why_none: String,
    /// The satisficing search supplied the plans (optimal enumeration ran out of time).
    pub satisficing: bool,
}

/// Limits of one round.
#[derive(Debug, Clone)]
pub struct RoundLimits {
    /// Plans wanted.
    pub k: usize,
    /// Time left in the whole solve.
    pub remaining: Option<Duration>,
    /// Time optimal top-k may take before the satisficing search takes over.
    pub optimal_slice: Duration,
    /// Stop flag of the solve.
    pub cancel: Option<Arc<AtomicBool>>,
}

/// Fresh skeletons for `ground`, skipping those in `tried` (as IPC step lines).
pub fn next_round(
    ground: &GroundTask,
    tried: &HashSet<Vec<String>>,
    limits: &RoundLimits,
    optimal_timed_out_before: bool,
) -> Round {
    // Once optimal enumeration has run out of time on this task it will again (learned
    // constraints only make the task harder), so later rounds go straight to the greedy search.
    if !optimal_timed_out_before {
        let slice = limits
            .remaining
            .map_or(limits.optimal_slice, |r| r.min(limits.optimal_slice));
        let result = top_k(
            ground,
            &TopKOptions {
                k: limits.k.max(1),
                forbid_superset: false,
                time_limit: Some(slice),
                cancel: limits.cancel.clone(),
                ..TopKOptions::default()
            },
        );
        let fresh: Vec<Plan> = result
            .plans
            .into_iter()
            .filter(|p| !tried.contains(&p.steps(ground)))
            .collect();
        if !fresh.is_empty() {
            return Round {
                plans: fresh,
                why_none: String::new(),
                satisficing: false,
            };
        }
        if result.exhausted {
            return Round {
                plans: Vec::new(),
                why_none: "no further plan skeleton exists".into(),
                satisficing: false,
            };
        }
        if matches!(result.stopped, Some(Outcome::Cancelled)) {
            return Round {
                plans: Vec::new(),
                why_none: "cancelled".into(),
                satisficing: false,
            };
        }
    }
    let spent = if optimal_timed_out_before {
        Duration::ZERO
    } else {
        limits.optimal_slice
    };
    let left = limits.remaining.map(|r| r.saturating_sub(spent));
    if left.is_some_and(|l| l.is_zero()) {
        return Round {
            plans: Vec::new(),
            why_none: "no further plan skeleton was found in time".into(),
            satisficing: true,
        };
    }
    let found = search(
        ground,
        &SearchOptions {
            time_limit: left,
            cancel: limits.cancel.clone(),
            ..SearchOptions::default()
        },
    );
    match found.outcome {
        Outcome::Plan(plan) if !tried.contains(&plan.steps(ground)) => Round {
            plans: vec![plan],
            why_none: String::new(),
            satisficing: true,
        },
        Outcome::Plan(_) => Round {
            plans: Vec::new(),
            why_none: "the greedy search found only a skeleton already tried".into(),
            satisficing: true,
        },
        Outcome::Unsolvable => Round {
            plans: Vec::new(),
            why_none: "no further plan skeleton exists".into(),
            satisficing: true,
        },
        Outcome::TimedOut => Round {
            plans: Vec::new(),
            why_none: "no further plan skeleton was found in time".into(),
            satisficing: true,
        },
        Outcome::Cancelled => Round {
            plans: Vec::new(),
            why_none: "cancelled".into(),
            satisficing: true,
        },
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

    fn line(n: usize) -> GroundTask {
        let mut task = Task::new(pddl::parse_domain("line.pddl", DOMAIN).expect("domain"));
        for i in 0..n {
            task.add_object(&format!("c{i}"), "object");
        }
        task.add_fact("at", &["c0"]);
        for i in 0..n - 1 {
            let (a, b) = (format!("c{i}"), format!("c{}", i + 1));
            task.add_fact("next", &[a.as_str(), b.as_str()]);
        }
        task.set_goal_str(&format!("(at c{})", n - 1))
            .expect("goal");
        task.ground().expect("ground")
    }

    #[test]
    fn optimal_rounds_give_the_shortest_plan_first() {
        let ground = line(6);
        let round = next_round(
            &ground,
            &HashSet::new(),
            &RoundLimits {
                k: 3,
                remaining: Some(Duration::from_secs(10)),
                optimal_slice: Duration::from_secs(5),
                cancel: None,
            },
            false,
        );
        assert!(!round.satisficing);
        assert_eq!(round.plans.len(), 1, "a line has one plan");
        assert_eq!(round.plans[0].ops.len(), 5);
    }

    #[test]
    fn after_an_optimal_time_out_the_greedy_search_supplies_a_plan() {
        let ground = line(6);
        let round = next_round(
            &ground,
            &HashSet::new(),
            &RoundLimits {
                k: 3,
                remaining: Some(Duration::from_secs(10)),
                optimal_slice: Duration::from_secs(5),
                cancel: None,
            },
            true,
        );
        assert!(round.satisficing);
        assert_eq!(round.plans.len(), 1);
        assert!(ground.replay(&round.plans[0].ops).is_ok());
    }

    #[test]
    fn a_tried_skeleton_is_not_offered_again() {
        let ground = line(4);
        let limits = RoundLimits {
            k: 3,
            remaining: Some(Duration::from_secs(10)),
            optimal_slice: Duration::from_secs(5),
            cancel: None,
        };
        let first = next_round(&ground, &HashSet::new(), &limits, true);
        let tried: HashSet<Vec<String>> = [first.plans[0].steps(&ground)].into_iter().collect();
        let again = next_round(&ground, &tried, &limits, true);
        assert!(again.plans.is_empty());
        assert!(
            again.why_none.contains("already tried"),
            "{}",
            again.why_none
        );
        let optimal = next_round(&ground, &tried, &limits, false);
        assert!(optimal.plans.is_empty());
        assert!(
            optimal.why_none.contains("no further"),
            "{}",
            optimal.why_none
        );
    }
}
