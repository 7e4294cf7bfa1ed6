//! LM-cut bounds and the exact h_max resumption against full recomputation.
use super::*;
use crate::Task;
use crate::ground::GroundTask;
use crate::successor::{Successors, apply};

fn ground(domain: &str, problem: &str) -> GroundTask {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/domains");
    let t = Task::from_files(
        &dir.join(domain).join("domain.pddl"),
        &dir.join(domain).join(problem),
    );
    t.and_then(|t| t.ground())
        .unwrap_or_else(|e| panic!("{domain}: {e}"))
}

/// The tasks the random-walk tests walk on (each with a known optimum per state).
const WALK_TASKS: [(&str, &str); 4] = [
    ("gripper", "p01.pddl"),
    ("logistics", "p01.pddl"),
    ("blocksworld", "p02.pddl"),
    ("roads-costs", "p01.pddl"),
];

/// The next operator of a walk: a fixed linear congruential step over `x` (deterministic
/// without a rand dependency), then one of the `apps` applicable ones.
fn walk_step(x: &mut u64, apps: &[u32]) -> u32 {
    *x = x
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    apps[(*x >> 33) as usize % apps.len()]
}

/// The optimal cost from `state` (blind A*); `None` when no plan is found (relaxations need not
/// see every dead end, so only plans are compared).
fn optimum_from(task: &GroundTask, state: &crate::state::State) -> Option<u64> {
    use crate::heuristic::HeuristicKind;
    use crate::search::{Outcome, SearchOptions, Strategy, search};
    let mut from_here = task.clone();
    from_here.init = state.clone();
    let opts = SearchOptions {
        strategy: Strategy::AStar,
        heuristic: HeuristicKind::Blind,
        ..SearchOptions::optimal()
    };
    match search(&from_here, &opts).outcome {
        Outcome::Plan(p) => Some(p.cost),
        _ => None,
    }
}

/// On states of a random walk, h_max <= LM-cut <= the optimal cost to a goal, and the
/// parent's landmarks that do not hold the step taken still bound the child's cost.
#[test]
fn lmcut_lies_between_hmax_and_the_optimum() {
    use crate::heuristic::{CostType, HeuristicKind, Relaxed};
    let mut discounted = 0;
    for (domain, problem) in WALK_TASKS {
        let task = ground(domain, problem);
        let mut lm = LmCut::new(&task, |o| task.ops[o as usize].cost).expect("STRIPS task");
        let mut hmax = Relaxed::new(&task, HeuristicKind::Max, CostType::Normal);
        let succ = Successors::new(&task);
        let mut axioms = task.axiom_eval.clone();
        let (mut state, mut next, mut apps) = (task.init.clone(), Vec::new(), Vec::new());
        let mut x: u64 = 12345;
        let mut positive = 0;
        // The previous state's estimate minus the discount of the step taken: a lower
        // bound on this state's cost to a goal.
        let mut child_bound = 0u32;
        for _ in 0..30 {
            let h = lm.eval(&state);
            assert!(
                h >= hmax.eval(&task, &state, None),
                "{domain}: LM-cut below h_max"
            );
            if let Some(opt) = optimum_from(&task, &state) {
                assert!(u64::from(h) <= opt, "{domain}: LM-cut {h} > h* {opt}");
                assert!(
                    u64::from(child_bound) <= opt,
                    "{domain}: parent's landmarks bound {child_bound} > h* {opt}"
                );
            }
            positive += usize::from(h > 0 && h != INF);
            succ.applicable(&task, &state, &mut apps);
            if apps.is_empty() {
                break;
            }
            let o = walk_step(&mut x, &apps);
            child_bound = if h == INF { 0 } else { h - lm.discount(o) };
            let cost = task.ops[o as usize].cost;
            discounted += usize::from(h != INF && lm.discount(o) < cost);
            apply(&task, o, &state, &mut next, &mut axioms);
            std::mem::swap(&mut state, &mut next);
        }
        assert!(positive > 0, "{domain}: the walk met no informative state");
    }
    assert!(
        discounted > 0,
        "no step kept more than pathmax of its parent's estimate"
    );
}

/// Evaluates LM-cut as used (relevant part only, resumed h_max, cut search on masks for
/// small tasks) and plainly (whole task, h_max recomputed after every cut, the general cut
/// search) on the states of a few seeded random walks from the
/// initial state; returns how many evaluations needed more than one cut.
fn resume_agrees_on_walks(task: &GroundTask, name: &str, walks: u64, steps: usize) -> usize {
    let mut fast = LmCut::new(task, |o| task.ops[o as usize].cost).expect("STRIPS task");
    let mut full = LmCut::build(task, |o| task.ops[o as usize].cost, false).expect("STRIPS task");
    full.resume = false;
    full.eff_mask.clear();
    // The general cut search on the pruned task, resumed (the path of large tasks).
    let mut general = fast.clone();
    general.eff_mask.clear();
    let succ = Successors::new(task);
    let mut axioms = task.axiom_eval.clone();
    let mut multi = 0;
    for walk in 0..walks {
        let (mut state, mut next, mut apps) = (task.init.clone(), Vec::new(), Vec::new());
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15 ^ walk;
        for step in 0..steps {
            let (a, b, c) = (fast.eval(&state), full.eval(&state), general.eval(&state));
            assert_eq!(
                (a, c),
                (b, b),
                "{name}: walk {walk} step {step}: resumed {a}, general {c}, full {b}"
            );
            for o in 0..task.ops.len() as u32 {
                let d = full.discount(o);
                assert_eq!(
                    (fast.discount(o), general.discount(o)),
                    (d, d),
                    "{name}: walk {walk} step {step}: discount of op {o}"
                );
            }
            multi += usize::from(a != INF && a > 1);
            succ.applicable(task, &state, &mut apps);
            if apps.is_empty() {
                break;
            }
            let o = walk_step(&mut x, &apps);
            apply(task, o, &state, &mut next, &mut axioms);
            std::mem::swap(&mut state, &mut next);
        }
    }
    eprintln!(
        "{name}: {} of {} propositions and {} of {} operators relevant; resumed explorations \
         kept {} of {} settled propositions",
        fast.hmax.len(),
        full.hmax.len(),
        fast.base.len(),
        full.base.len(),
        fast.settled_kept,
        fast.settled_total
    );
    multi
}

/// Resuming h_max after each cut and dropping what is irrelevant to the goal give the
/// estimates and discounts of recomputing h_max on the whole task.
#[test]
fn resumed_hmax_matches_full_recomputation() {
    for (domain, problem) in [
        ("gripper", "p01.pddl"),
        ("logistics", "p01.pddl"),
        ("blocksworld", "p02.pddl"),
        ("roads-costs", "p01.pddl"),
        ("keys-rooms", "p01.pddl"),
    ] {
        let task = ground(domain, problem);
        if LmCut::new(&task, |_| 1).is_none() {
            continue;
        }
        let multi = resume_agrees_on_walks(&task, domain, 8, 40);
        assert!(multi > 0, "{domain}: no evaluation took two cuts");
    }
}

/// The same on outside tasks: `PDDL_LMCUT_TASKS="dom.pddl:prob.pddl,..."` (run with
/// `--ignored`, e.g. on IPC instances).
#[test]
#[ignore]
fn resumed_hmax_matches_full_recomputation_on_given_tasks() {
    let list = std::env::var("PDDL_LMCUT_TASKS").expect("set PDDL_LMCUT_TASKS");
    for pair in list.split(',') {
        let (d, p) = pair.split_once(':').expect("DOMAIN:PROBLEM");
        let task = Task::from_files(std::path::Path::new(d), std::path::Path::new(p))
            .and_then(|t| t.ground())
            .unwrap_or_else(|e| panic!("{pair}: {e}"));
        let multi = resume_agrees_on_walks(&task, pair, 20, 60);
        assert!(multi > 0, "{pair}: no evaluation took two cuts");
    }
}

/// The total cost of the cuts an evaluation records is its estimate.
fn cut_sum(cuts: &[u32]) -> u32 {
    let (mut sum, mut i) = (0, 0);
    while i < cuts.len() {
        sum += cuts[i];
        i += 2 + cuts[i + 1] as usize;
    }
    sum
}

/// Along random walks, the incremental estimate (each state from its predecessor's cuts,
/// chained from the initial state) is at least what the kept cuts sum to and at most the
/// optimal cost to a goal; the recorded cuts sum to the estimate.
#[test]
fn incremental_lmcut_is_admissible_and_keeps_the_parents_cuts() {
    let mut kept_some = 0;
    for (domain, problem) in WALK_TASKS {
        let task = ground(domain, problem);
        let mut lm = LmCut::new(&task, |o| task.ops[o as usize].cost).expect("STRIPS task");
        let succ = Successors::new(&task);
        let mut axioms = task.axiom_eval.clone();
        for walk in 0..3u64 {
            let (mut state, mut next, mut apps) = (task.init.clone(), Vec::new(), Vec::new());
            let mut x: u64 = 0x2545_f491_4f6c_dd1d ^ walk;
            let mut h = lm.eval(&state);
            for step in 0..25 {
                if h == INF {
                    break;
                }
                assert_eq!(cut_sum(lm.cuts()), h, "{domain}: cuts do not sum to h");
                succ.applicable(&task, &state, &mut apps);
                if apps.is_empty() {
                    break;
                }
                let o = walk_step(&mut x, &apps);
                let bound = h - lm.discount(o);
                let parent_cuts = lm.cuts().to_vec();
                apply(&task, o, &state, &mut next, &mut axioms);
                std::mem::swap(&mut state, &mut next);
                h = lm.eval_from(&state, &parent_cuts, o);
                if h == INF {
                    break;
                }
                assert!(
                    h >= bound,
                    "{domain}: walk {walk} step {step}: {h} < kept {bound}"
                );
                kept_some += usize::from(bound > 0);
                if let Some(opt) = optimum_from(&task, &state) {
                    assert!(
                        u64::from(h) <= opt,
                        "{domain}: walk {walk} step {step}: incremental {h} > h* {opt}"
                    );
                }
            }
        }
    }
    assert!(kept_some > 0, "no step kept a cut of its parent");
}
