//! Satisficing and budgeted top-k: plans are valid, distinct, loop-free and in non-decreasing
//! cost; the budgeted exact mode keeps its proven prefix; a stopped exact run returns plans.

use std::collections::HashSet;
use std::path::PathBuf;

use pddl::{GroundTask, Plan, Task, TopKMode, TopKOptions, TopKResult, Validation};

fn load(domain: &str, problem: &str) -> Task {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/domains")
        .join(domain);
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

/// Valid, pairwise distinct, non-decreasing; with `loop_free` also no state twice and no
/// plan going on past a goal.
fn check(t: &Task, g: &GroundTask, r: &TopKResult, loop_free: bool, what: &str) {
    let mut seen = HashSet::new();
    let mut last = 0;
    for p in &r.plans {
        let text = p.steps(g).join("\n");
        let steps = pddl::parse_plan("<plan>", &text).unwrap_or_default();
        assert_eq!(
            pddl::validate(t, &steps),
            Ok(Validation::Valid { cost: p.cost }),
            "{what}: {:?}",
            p.steps(g)
        );
        assert!(seen.insert(p.steps(g)), "{what}: duplicate plan");
        assert!(p.cost >= last, "{what}: costs decrease");
        last = p.cost;
        if loop_free {
            let states = g.replay(&p.ops).unwrap_or_default();
            let distinct: HashSet<_> = states.iter().collect();
            assert_eq!(
                distinct.len(),
                states.len(),
                "{what}: a state is visited twice"
            );
            let early = states[..states.len() - 1].iter().any(|s| g.is_goal(s));
            assert!(!early, "{what}: the plan goes on past a goal");
        }
    }
}

fn opts(k: usize, mode: TopKMode) -> TopKOptions {
    TopKOptions {
        k,
        mode,
        ..TopKOptions::default()
    }
}

/// A tray-loading task of `n` blocks: two arms, each block on its own table spot reached
/// from its own base configuration, every block to go onto the tray (the shape of the TAMP
/// tabletop benchmark, with plans of about 3.5 steps per block).
fn tray(n: usize) -> Task {
    let domain = "(define (domain tray)
      (:predicates (at ?q) (on ?b ?s) (empty ?a) (holding ?a ?b) (reach ?q ?s) (arm ?a)
                   (block ?b) (conf ?q))
      (:action move :parameters (?from ?to)
        :precondition (and (at ?from) (conf ?to))
        :effect (and (at ?to) (not (at ?from))))
      (:action pick :parameters (?a ?b ?s ?q)
        :precondition (and (arm ?a) (block ?b) (empty ?a) (on ?b ?s) (at ?q) (reach ?q ?s))
        :effect (and (holding ?a ?b) (not (empty ?a)) (not (on ?b ?s))))
      (:action place :parameters (?a ?b ?s ?q)
        :precondition (and (holding ?a ?b) (at ?q) (reach ?q ?s))
        :effect (and (on ?b ?s) (empty ?a) (not (holding ?a ?b)))))";
    let d = pddl::parse_domain("tray.pddl", domain).unwrap_or_else(|e| panic!("{e}"));
    let mut t = Task::new(d);
    for o in ["left", "right", "tray", "q-start", "q-tray"] {
        t.add_object(o, "object");
    }
    for a in ["left", "right"] {
        t.add_fact("arm", &[a]);
        t.add_fact("empty", &[a]);
    }
    t.add_fact("at", &["q-start"]);
    t.add_fact("conf", &["q-tray"]);
    t.add_fact("reach", &["q-tray", "tray"]);
    let mut goal = String::from("(and");
    for i in 0..n {
        let (b, s, q) = (format!("b{i}"), format!("s{i}"), format!("q{i}"));
        for o in [&b, &s, &q] {
            t.add_object(o, "object");
        }
        t.add_fact("block", &[&b]);
        t.add_fact("conf", &[&q]);
        t.add_fact("on", &[&b, &s]);
        t.add_fact("reach", &[&q, &s]);
        goal += &format!(" (on {b} tray)");
    }
    goal += ")";
    t.set_goal_str(&goal).unwrap_or_else(|e| panic!("{e}"));
    t
}

#[test]
fn satisficing_plans_are_valid_distinct_loop_free_and_ordered() {
    for (domain, problem) in [
        ("gripper", "p01.pddl"),
        ("logistics", "p01.pddl"),
        ("blocksworld", "p02.pddl"),
        ("roads-costs", "p01.pddl"),
        ("briefcase", "p01.pddl"),
    ] {
        let t = load(domain, problem);
        let g = ground(&t);
        let r = pddl::top_k(&g, &opts(12, TopKMode::Satisficing));
        let what = format!("{domain}/{problem}");
        assert!(r.stopped.is_none(), "{what}: {:?}", r.stopped);
        assert!(
            r.plans.len() == 12 || r.exhausted,
            "{what}: {} plans",
            r.plans.len()
        );
        assert_eq!(r.proven, 0, "{what}");
        check(&t, &g, &r, true, &what);
    }
}

#[test]
fn satisficing_finds_twelve_plans_where_the_exact_proof_is_out_of_reach() {
    let t = tray(8);
    let g = ground(&t);
    let r = pddl::top_k(&g, &opts(12, TopKMode::Satisficing));
    assert!(r.stopped.is_none(), "{:?}", r.stopped);
    assert_eq!(r.plans.len(), 12);
    check(&t, &g, &r, true, "tray-8");
    // The exact way, given the same kind of effort, proves nothing.
    let exact = pddl::top_k(
        &g,
        &opts(
            12,
            TopKMode::Auto {
                exact_expansions: 2_000,
            },
        ),
    );
    assert_eq!(exact.plans.len(), 12);
    assert!(exact.proven < 12, "proven {}", exact.proven);
    check(&t, &g, &exact, false, "tray-8 auto");
}

#[test]
fn auto_keeps_the_proven_prefix_and_stays_ordered() {
    // A budget that runs out mid-way leaves some plans proven, the rest satisficing.
    let mut mixed = false;
    for (domain, problem) in [("roads-costs", "p01.pddl"), ("blocksworld", "p02.pddl")] {
        let t = load(domain, problem);
        let g = ground(&t);
        let exact = pddl::top_k(&g, &opts(12, TopKMode::Exact));
        assert_eq!(exact.proven, 12);
        for budget in [5, 10, 20, 40, 640] {
            let r = pddl::top_k(
                &g,
                &opts(
                    12,
                    TopKMode::Auto {
                        exact_expansions: budget,
                    },
                ),
            );
            let what = format!("{domain}/{problem} budget {budget}");
            check(&t, &g, &r, false, &what);
            let costs = |ps: &[Plan]| ps.iter().map(|p| p.cost).collect::<Vec<_>>();
            assert_eq!(
                costs(&r.plans[..r.proven]),
                costs(&exact.plans[..r.proven]),
                "{what}: the proven plans are not the cheapest"
            );
            if budget == 640 {
                assert_eq!(r.plans, exact.plans, "{what}: a large budget is exact");
            }
            mixed |= r.proven > 0 && r.proven < r.plans.len();
        }
    }
    assert!(
        mixed,
        "no budget gave a proven prefix followed by satisficing plans"
    );
}

#[test]
fn satisficing_obeys_the_cancel_flag() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let g = ground(&tray(8));
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    // A million plans: far more work than the moment before the cancel.
    let handle = std::thread::spawn(move || {
        let r = pddl::top_k(
            &g,
            &TopKOptions {
                cancel: Some(flag),
                ..opts(1_000_000, TopKMode::Satisficing)
            },
        );
        r.stopped
    });
    std::thread::sleep(std::time::Duration::from_millis(50));
    cancel.store(true, Ordering::Relaxed);
    assert_eq!(handle.join().ok().flatten(), Some(pddl::Outcome::Cancelled));
}
