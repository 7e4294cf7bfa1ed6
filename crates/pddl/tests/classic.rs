//! Classic domains written for this repository: every plan is checked by the validator,
//! optimal costs and top-12 cost sequences are those SymK reports for the same files.

use std::collections::HashSet;
use std::path::PathBuf;

use pddl::{
    GroundTask, HeuristicKind, Outcome, Plan, PlanStep, SearchOptions, Strategy, Task, TopKMode,
    TopKOptions, Validation,
};

fn dir(domain: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/domains")
        .join(domain)
}

fn load(domain: &str, problem: &str) -> Task {
    let d = dir(domain);
    match Task::from_files(&d.join("domain.pddl"), &d.join(problem)) {
        Ok(t) => t,
        Err(e) => panic!("{domain}/{problem}: {e}"),
    }
}

fn ground(t: &Task) -> GroundTask {
    match t.ground() {
        Ok(g) => g,
        Err(e) => panic!("grounding failed: {e}"),
    }
}

fn steps(g: &GroundTask, p: &Plan) -> Vec<PlanStep> {
    let text = p.steps(g).join("\n");
    pddl::parse_plan("<plan>", &text).unwrap_or_default()
}

fn check_valid(t: &Task, g: &GroundTask, p: &Plan) {
    let v = pddl::validate(t, &steps(g, p));
    assert_eq!(
        v,
        Ok(Validation::Valid { cost: p.cost }),
        "plan {:?}",
        p.steps(g)
    );
}

fn solve(g: &GroundTask, opts: &SearchOptions) -> Plan {
    match pddl::search(g, opts).outcome {
        Outcome::Plan(p) => p,
        other => panic!("no plan: {other:?}"),
    }
}

/// (domain, problem, optimal cost, SymK's top-12 costs)
const CASES: &[(&str, &str, u64, [u64; 12])] = &[
    (
        "blocksworld",
        "p01.pddl",
        6,
        [6, 8, 8, 8, 8, 8, 8, 8, 10, 10, 10, 10],
    ),
    (
        "blocksworld",
        "p02.pddl",
        12,
        [12, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14, 14],
    ),
    ("gripper", "p01.pddl", 11, [11; 12]),
    ("logistics", "p01.pddl", 18, [18; 12]),
    (
        "towers-axioms",
        "p01.pddl",
        6,
        [6, 8, 8, 8, 8, 8, 8, 8, 10, 10, 10, 10],
    ),
    (
        "briefcase",
        "p01.pddl",
        6,
        [6, 6, 6, 6, 8, 8, 8, 8, 8, 8, 8, 8],
    ),
    (
        "keys-rooms",
        "p01.pddl",
        8,
        [8, 8, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10],
    ),
    (
        "adl-mix",
        "p01.pddl",
        5,
        [5, 5, 5, 6, 6, 6, 7, 7, 7, 8, 8, 8],
    ),
    (
        "roads-costs",
        "p01.pddl",
        6,
        [6, 10, 10, 10, 10, 14, 14, 14, 14, 14, 14, 14],
    ),
];

fn configs() -> Vec<(&'static str, SearchOptions)> {
    let d = SearchOptions::default();
    vec![
        ("lazy-greedy-ff", d.clone()),
        (
            "eager-greedy-ff",
            SearchOptions {
                lazy: false,
                ..d.clone()
            },
        ),
        (
            "eager-greedy-add",
            SearchOptions {
                lazy: false,
                heuristic: HeuristicKind::Add,
                preferred: false,
                ..d.clone()
            },
        ),
        (
            "lazy-wastar-ff",
            SearchOptions {
                strategy: Strategy::Weighted(3),
                ..d.clone()
            },
        ),
        ("ff-astar", SearchOptions::ff_astar()),
    ]
}

#[test]
fn every_configuration_finds_valid_plans() {
    for (domain, problem, _, _) in CASES {
        let t = load(domain, problem);
        let g = ground(&t);
        for (name, opts) in configs() {
            let p = solve(&g, &opts);
            assert!(!p.ops.is_empty(), "{domain}/{problem} {name}");
            check_valid(&t, &g, &p);
        }
    }
}

#[test]
fn optimal_search_matches_known_optimum() {
    for (domain, problem, optimum, _) in CASES {
        let t = load(domain, problem);
        let g = ground(&t);
        let p = solve(&g, &SearchOptions::optimal());
        assert_eq!(p.cost, *optimum, "{domain}/{problem}");
        check_valid(&t, &g, &p);
        let blind = SearchOptions {
            heuristic: HeuristicKind::Blind,
            ..SearchOptions::optimal()
        };
        assert_eq!(solve(&g, &blind).cost, *optimum, "{domain}/{problem} blind");
    }
}

#[test]
fn top_k_is_distinct_ordered_valid_and_matches_symk() {
    for (domain, problem, _, symk) in CASES {
        let t = load(domain, problem);
        let g = ground(&t);
        for heuristic in [
            HeuristicKind::LmCut,
            HeuristicKind::Max,
            HeuristicKind::Blind,
        ] {
            let r = pddl::top_k(
                &g,
                &TopKOptions {
                    k: 12,
                    heuristic,
                    mode: TopKMode::Exact,
                    ..TopKOptions::default()
                },
            );
            let costs: Vec<u64> = r.plans.iter().map(|p| p.cost).collect();
            assert_eq!(costs, symk.to_vec(), "{domain}/{problem} {heuristic:?}");
            let seqs: HashSet<Vec<String>> = r.plans.iter().map(|p| p.steps(&g)).collect();
            assert_eq!(
                seqs.len(),
                r.plans.len(),
                "{domain}/{problem}: duplicate plans"
            );
            for p in &r.plans {
                check_valid(&t, &g, p);
            }
        }
    }
}

#[test]
fn forbid_superset_rule_holds() {
    for (domain, problem, optimum, _) in CASES {
        let t = load(domain, problem);
        let g = ground(&t);
        let r = pddl::top_k(
            &g,
            &TopKOptions {
                k: 6,
                forbid_superset: true,
                ..TopKOptions::default()
            },
        );
        assert!(!r.plans.is_empty(), "{domain}/{problem}");
        assert_eq!(r.plans[0].cost, *optimum, "{domain}/{problem}");
        let sets: Vec<HashSet<String>> = r
            .plans
            .iter()
            .map(|p| p.steps(&g).into_iter().collect())
            .collect();
        for (i, p) in r.plans.iter().enumerate() {
            check_valid(&t, &g, p);
            if i > 0 {
                assert!(
                    p.cost >= r.plans[i - 1].cost,
                    "{domain}/{problem}: costs decrease"
                );
            }
            for earlier in &sets[..i] {
                assert!(
                    !earlier.is_subset(&sets[i]),
                    "{domain}/{problem}: plan {i} covers an earlier plan"
                );
            }
        }
    }
}

#[test]
fn forbid_superset_enumerates_all_when_few_exist() {
    // Roads: the action-set-minimal routes a->d are {a-d} and {a-b, b-c, c-d}; every other
    // route uses a superset of one of them.
    let t = load("roads-costs", "p01.pddl");
    let g = ground(&t);
    let r = pddl::top_k(
        &g,
        &TopKOptions {
            k: 12,
            forbid_superset: true,
            ..TopKOptions::default()
        },
    );
    let costs: Vec<u64> = r.plans.iter().map(|p| p.cost).collect();
    assert_eq!(costs, vec![6, 10]);
    assert!(r.exhausted);
}

#[test]
fn validator_reports_the_first_failing_literal() {
    let t = load("blocksworld", "p01.pddl");
    let plan = pddl::parse_plan("p", "(unstack a b)\n(stack a c)\n").unwrap_or_default();
    let v = pddl::validate(&t, &plan);
    assert_eq!(
        v,
        Ok(Validation::StepFailed {
            step: 2,
            action: "(stack a c)".into(),
            reason: "precondition (clear c) is false".into()
        })
    );
    let plan = pddl::parse_plan("p", "(unstack a b) ; comment\n(put-down a)").unwrap_or_default();
    assert_eq!(
        pddl::validate(&t, &plan),
        Ok(Validation::GoalNotReached {
            unmet: vec!["(on c b)".into(), "(on b a)".into()]
        })
    );
    let plan = pddl::parse_plan("p", "(fly a)").unwrap_or_default();
    assert!(matches!(
        pddl::validate(&t, &plan),
        Ok(Validation::StepFailed { step: 1, .. })
    ));
    let plan = pddl::parse_plan("p", "(pick-up z)").unwrap_or_default();
    let Ok(Validation::StepFailed { reason, .. }) = pddl::validate(&t, &plan) else {
        panic!("expected failure")
    };
    assert!(reason.contains("not an object"), "{reason}");
}

#[test]
fn validator_checks_types_and_conditional_effects() {
    let t = load("briefcase", "p01.pddl");
    let plan = pddl::parse_plan(
        "p",
        "(put-in paper home)\n(move home office)\n(take-out paper)\n(put-in home home)",
    )
    .unwrap_or_default();
    let Ok(Validation::StepFailed { step, reason, .. }) = pddl::validate(&t, &plan) else {
        panic!("expected failure")
    };
    assert_eq!(step, 4);
    assert!(reason.contains("not of type `portable`"), "{reason}");
    // The paper moved with the briefcase (conditional effect), the pen did not.
    let plan = pddl::parse_plan(
        "p",
        "(put-in paper home)\n(move home office)\n(take-out paper)\n(move office home)",
    )
    .unwrap_or_default();
    assert_eq!(
        pddl::validate(&t, &plan),
        Ok(Validation::GoalNotReached {
            unmet: vec!["(at pen office)".into()]
        })
    );
}

#[test]
fn unsolvable_and_statically_unreachable_goals_are_proven() {
    let t = load("keys-rooms", "p01.pddl");
    let mut t2 = t.clone();
    // k2 starts behind the r3/r4 door it opens is fine; removing k1 makes r3 unreachable.
    t2.init
        .retain(|a| !(a.pred == "key-at" && a.args[0].name() == "k1"));
    let g = ground(&t2);
    for opts in [
        SearchOptions::default(),
        SearchOptions::optimal(),
        SearchOptions {
            lazy: false,
            ..SearchOptions::default()
        },
    ] {
        assert_eq!(pddl::search(&g, &opts).outcome, Outcome::Unsolvable);
    }
    let r = pddl::top_k(&g, &TopKOptions::default());
    assert!(r.plans.is_empty() && r.exhausted);
}

#[test]
fn programmatic_task_matches_file_task() {
    let d = dir("gripper");
    let text = std::fs::read_to_string(d.join("domain.pddl")).unwrap_or_default();
    let domain = pddl::parse_domain("gripper/domain.pddl", &text).unwrap_or_else(|e| panic!("{e}"));
    let mut t = Task::new(domain);
    for r in ["rooma", "roomb"] {
        t.add_object(r, "room");
    }
    for b in ["ball1", "ball2"] {
        t.add_object(b, "ball");
        t.add_fact("at", &[b, "rooma"]);
    }
    t.add_fact("at-robby", &["rooma"]);
    t.add_fact("free", &["left"]);
    t.add_fact("free", &["right"]);
    assert!(
        t.set_goal_str("(and (at ball1 roomb) (at ball2 roomb))")
            .is_ok()
    );
    let g = ground(&t);
    let p = solve(&g, &SearchOptions::optimal());
    assert_eq!(p.cost, 5);
    check_valid(&t, &g, &p);
}

#[test]
fn cancel_flag_stops_a_search_from_another_thread() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    // A big-enough blind search: 6 blocks, blind A*, from another thread after a moment.
    let t = load("blocksworld", "p02.pddl");
    let g = ground(&t);
    let cancel = Arc::new(AtomicBool::new(true));
    let opts = SearchOptions {
        heuristic: HeuristicKind::Blind,
        cancel: Some(cancel.clone()),
        ..SearchOptions::optimal()
    };
    assert_eq!(pddl::search(&g, &opts).outcome, Outcome::Cancelled);
    cancel.store(false, Ordering::Relaxed);
    let flag = cancel.clone();
    let handle = std::thread::spawn(move || {
        let r = pddl::top_k(
            &g,
            &TopKOptions {
                k: 1_000_000,
                heuristic: HeuristicKind::Blind,
                mode: TopKMode::Exact,
                cancel: Some(flag),
                ..TopKOptions::default()
            },
        );
        r.stopped
    });
    std::thread::sleep(std::time::Duration::from_millis(50));
    cancel.store(true, Ordering::Relaxed);
    assert_eq!(handle.join().ok().flatten(), Some(Outcome::Cancelled));
}

#[test]
fn symmetry_reduction_keeps_every_plan() {
    // Gripper's balls and grippers are interchangeable, so the merged search differs most
    // there; k = 60 reaches past the optimal cost.
    let mut cases: Vec<(&str, &str, usize)> = CASES.iter().map(|c| (c.0, c.1, 12)).collect();
    cases.push(("gripper", "p01.pddl", 60));
    for (domain, problem, k) in cases {
        let t = load(domain, problem);
        let g = ground(&t);
        let run = |symmetry| {
            pddl::top_k(
                &g,
                &TopKOptions {
                    k,
                    symmetry,
                    mode: TopKMode::Exact,
                    ..TopKOptions::default()
                },
            )
        };
        let (with, without) = (run(true), run(false));
        let costs = |r: &pddl::TopKResult| r.plans.iter().map(|p| p.cost).collect::<Vec<_>>();
        assert_eq!(costs(&with), costs(&without), "{domain}/{problem}");
        assert_eq!(with.plans.len(), k, "{domain}/{problem}");
        let seqs: HashSet<Vec<String>> = with.plans.iter().map(|p| p.steps(&g)).collect();
        assert_eq!(seqs.len(), k, "{domain}/{problem}: duplicate plans");
        for p in &with.plans {
            check_valid(&t, &g, p);
        }
        if domain == "gripper" {
            assert!(
                with.stats.expanded < without.stats.expanded,
                "symmetric states were not merged: {:?} vs {:?}",
                with.stats,
                without.stats
            );
        }
    }
}
