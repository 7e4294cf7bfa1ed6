//! The kitchen domain (PDDLStream style) and its stream file: parse, ground an optimistic
//! subproblem, plan, validate, enumerate skeletons, and the prompter's reachability check.

use std::path::PathBuf;
use std::time::Duration;

use pddl::{ContinuousSpec, SearchOptions, Task, TopKOptions, Validation};

fn kitchen_dir() -> PathBuf {
    // The lead's domain lives in scenes/kitchen once it has landed; until then the draft here.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scene = root.join("../../scenes/kitchen");
    if scene.join("domain.pddl").exists() && scene.join("stream.pddl").exists() {
        scene
    } else {
        root.join("tests/domains/kitchen")
    }
}

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn draft() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/domains/kitchen")
}

#[test]
fn kitchen_domain_and_streams_parse() {
    let d = kitchen_dir();
    let domain = pddl::parse_domain("domain.pddl", &read(d.join("domain.pddl")))
        .unwrap_or_else(|e| panic!("{e}"));
    let streams = pddl::parse_stream_file("stream.pddl", &read(d.join("stream.pddl")))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        domain.actions.len() >= 5,
        "{} actions",
        domain.actions.len()
    );
    assert!(!domain.axioms.is_empty());
    assert!(streams.streams.iter().any(|s| s.is_test()));
    assert!(streams.streams.iter().any(|s| !s.outputs.is_empty()));
    // Grounds over the domain with an empty problem (no objects): no error.
    let t = Task::new(domain);
    assert!(t.ground().is_ok());
}

#[test]
fn optimistic_kitchen_subproblem_plans_and_validates() {
    let d = draft();
    let t = Task::from_files(&d.join("domain.pddl"), &d.join("p01.pddl"))
        .unwrap_or_else(|e| panic!("{e}"));
    let g = t.ground().unwrap_or_else(|e| panic!("{e}"));
    for opts in [
        SearchOptions::default(),
        SearchOptions::ff_astar(),
        SearchOptions::optimal(),
    ] {
        let pddl::Outcome::Plan(p) = pddl::search(&g, &opts).outcome else {
            panic!("no plan")
        };
        let steps = p.steps(&g);
        assert_eq!(steps.len(), 5, "{steps:?}");
        // A base move separates the pick from the place (pick sets CanMove, place needs not).
        let pick = steps
            .iter()
            .position(|s| s.starts_with("(pick "))
            .unwrap_or(usize::MAX);
        let place = steps
            .iter()
            .position(|s| s.starts_with("(place "))
            .unwrap_or(0);
        assert!(
            pick < place
                && steps[pick + 1..place]
                    .iter()
                    .any(|s| s.starts_with("(move_base"))
        );
        let plan = pddl::parse_plan("<plan>", &steps.join("\n")).unwrap_or_default();
        assert_eq!(pddl::validate(&t, &plan), Ok(Validation::Valid { cost: 5 }));
    }
    let r = pddl::top_k(
        &g,
        &TopKOptions {
            k: 12,
            forbid_superset: true,
            ..TopKOptions::default()
        },
    );
    assert!(!r.plans.is_empty());
    assert!(r.plans.windows(2).all(|w| w[0].cost <= w[1].cost));
}

#[test]
fn continuous_positions_come_from_stream_outputs() {
    let d = draft();
    let domain = pddl::parse_domain("domain.pddl", &read(d.join("domain.pddl")))
        .unwrap_or_else(|e| panic!("{e}"));
    let streams = pddl::parse_stream_file("stream.pddl", &read(d.join("stream.pddl")))
        .unwrap_or_else(|e| panic!("{e}"));
    let spec = ContinuousSpec::from_streams(&domain, &streams);
    let flags = |p: &str| spec.positions.get(p).cloned().unwrap_or_default();
    assert_eq!(flags("atpose"), vec![false, true]);
    assert_eq!(flags("kin"), vec![false, false, true, true, true, true]);
    assert_eq!(flags("atbconf"), vec![true]);
    assert_eq!(flags("supported"), vec![false, true, false]);
    assert!(flags("on").is_empty() || flags("on") == vec![false, false]);
    let discrete = pddl::discrete_domain(&domain, &spec);
    let pick = discrete
        .actions
        .iter()
        .find(|a| a.name == "pick")
        .map(|a| a.params.len());
    assert_eq!(
        pick,
        Some(2),
        "pick(?a ?o) once continuous parameters are dropped"
    );
}

#[test]
fn reachability_check_for_the_prompter() {
    let d = draft();
    let t = Task::from_files(&d.join("domain.pddl"), &d.join("p01.pddl"))
        .unwrap_or_else(|e| panic!("{e}"));
    let streams = pddl::parse_stream_file("stream.pddl", &read(d.join("stream.pddl")))
        .unwrap_or_else(|e| panic!("{e}"));
    let check = |goal: &str| {
        let g = pddl::parse_formula("<goal>", goal).unwrap_or_else(|e| panic!("{e}"));
        pddl::check_reachable(&t, Some(&streams), None, &g, Duration::from_secs(5))
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let r = check("(on chicken pot-bottom)");
    assert!(r.reachable, "{r:?}");
    assert!(
        r.plan.iter().any(|s| s.starts_with("(pick left chicken)")),
        "{:?}",
        r.plan
    );
    assert!(check("(openedjoint fridge-door)").reachable);
    assert!(check("(holding left salt)").reachable);
    let r = check("(on chicken salt)");
    assert!(!r.reachable);
    assert!(r.reason.is_some_and(|m| m.contains("on chicken salt")));
    let r = check("(holding left shelf)");
    assert!(!r.reachable, "{r:?}");
    let r = check("(sprinkledto salt chicken)");
    assert!(!r.reachable, "chicken is no region: {r:?}");
    // Unknown objects are input errors, with the place.
    let g =
        pddl::parse_formula("<goal>", "(on chiken pot-bottom)").unwrap_or_else(|e| panic!("{e}"));
    let e = pddl::check_reachable(&t, Some(&streams), None, &g, Duration::from_secs(5))
        .err()
        .map(|e| e.to_string());
    assert!(e.is_some_and(|m| m.contains("unknown object `chiken`")));
}

#[test]
fn scene_kitchen_domain_grounds_and_solves_its_optimistic_problem() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/kitchen");
    let problem = root.join("problems/optimistic-chicken-in-pot.pddl");
    if !problem.exists() {
        // Before scenes/kitchen landed, the draft above stands in.
        return;
    }
    let t = Task::from_files(&root.join("domain.pddl"), &problem).unwrap_or_else(|e| panic!("{e}"));
    let streams = pddl::parse_stream_file("stream.pddl", &read(root.join("stream.pddl")))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(streams.streams.iter().any(|s| s.is_test()));
    let g = t.ground().unwrap_or_else(|e| panic!("{e}"));
    assert!(!g.ops.is_empty());
    let pddl::Outcome::Plan(p) = pddl::search(&g, &SearchOptions::default()).outcome else {
        panic!("no plan")
    };
    let plan = pddl::parse_plan("<plan>", &p.steps(&g).join("\n")).unwrap_or_default();
    assert!(
        matches!(pddl::validate(&t, &plan), Ok(Validation::Valid { .. })),
        "{:?}",
        p.steps(&g)
    );
    let r = pddl::top_k(
        &g,
        &TopKOptions {
            k: 12,
            forbid_superset: true,
            ..TopKOptions::default()
        },
    );
    assert!(!r.plans.is_empty() && r.plans.windows(2).all(|w| w[0].cost <= w[1].cost));
    let spec = ContinuousSpec::from_streams(&t.domain, &streams);
    assert!(spec.positions.values().any(|v| v.iter().any(|&c| c)));
}
