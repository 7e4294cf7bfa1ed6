//! Satisficing plan quality: the anytime restarts after the first greedy plan
//! (`SearchOptions::improve_effort`) shorten plans that action elimination cannot, and every
//! plan they return is checked by the validator.

use std::path::PathBuf;

use pddl::{GroundTask, Outcome, Plan, PlanStep, SearchOptions, Task, Validation};

fn load(domain: &str, problem: &str) -> (Task, GroundTask) {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/domains")
        .join(domain);
    let t = Task::from_files(&d.join("domain.pddl"), &d.join(problem))
        .unwrap_or_else(|e| panic!("{domain}/{problem}: {e}"));
    let g = t
        .ground()
        .unwrap_or_else(|e| panic!("{domain}/{problem}: {e}"));
    (t, g)
}

fn valid_plan(t: &Task, g: &GroundTask, opts: &SearchOptions) -> Plan {
    let p = match pddl::search(g, opts).outcome {
        Outcome::Plan(p) => p,
        other => panic!("no plan: {other:?}"),
    };
    let steps: Vec<PlanStep> =
        pddl::parse_plan("<plan>", &p.steps(g).join("\n")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        pddl::validate(t, &steps),
        Ok(Validation::Valid { cost: p.cost }),
        "plan {:?}",
        p.steps(g)
    );
    p
}

/// Gripper with eight balls, on h_FF alone: the greedy plan carries one ball on some trips
/// (29 steps; Fast Downward's lama-first finds 23, and so does ours with the landmark count);
/// the restarts must bring it down to at most 27.
#[test]
fn anytime_restarts_shorten_gripper_plans() {
    let (t, g) = load("gripper", "p02.pddl");
    let ff_only = SearchOptions {
        landmarks: false,
        ..SearchOptions::default()
    };
    let first = valid_plan(
        &t,
        &g,
        &SearchOptions {
            improve_effort: 0,
            ..ff_only.clone()
        },
    );
    let improved = valid_plan(&t, &g, &ff_only);
    assert!(
        improved.cost <= 27 && improved.cost < first.cost,
        "greedy {} steps, after the restarts {}",
        first.cost,
        improved.cost
    );
    assert!(improved.cost >= 23, "below the optimum: {}", improved.cost);
}

/// The restarts never make a plan worse, on every classic domain of the repository.
#[test]
fn anytime_restarts_never_lengthen_a_plan() {
    for (domain, problem) in [
        ("blocksworld", "p02.pddl"),
        ("gripper", "p01.pddl"),
        ("logistics", "p01.pddl"),
        ("roads-costs", "p01.pddl"),
    ] {
        let (t, g) = load(domain, problem);
        let off = SearchOptions {
            improve_effort: 0,
            ..SearchOptions::default()
        };
        let first = valid_plan(&t, &g, &off);
        let improved = valid_plan(&t, &g, &SearchOptions::default());
        assert!(
            improved.cost <= first.cost,
            "{domain}: {} > {}",
            improved.cost,
            first.cost
        );
    }
}
