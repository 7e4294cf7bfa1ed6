//! The kitchen solver on the chicken-soup scene.

mod common;

use common::{setup, solve};
use tamp::kitchen::execute;
use world::relations::{Relation, relations};

#[test]
fn picks_the_chicken_from_the_open_fridge() {
    let (scene, state, k) = setup("easy-dual");
    let t = std::time::Instant::now();
    let plan = solve(
        &scene,
        &state,
        &k,
        &["chicken-leg", "fridge-shelf"],
        "(or (Holding left chicken-leg) (Holding right chicken-leg))",
        1,
    );
    eprintln!(
        "{:?} {:?}",
        t.elapsed(),
        plan.as_ref()
            .map(|p| p.steps.iter().map(|s| s.text()).collect::<Vec<_>>())
    );
    let plan = plan.expect("solvable");
    let end = execute(&scene, &state, &plan).expect("the plan passes the dense check");
    assert!(
        relations(&scene, &end)
            .iter()
            .any(|r| matches!(r, Relation::Holding(_, o) if o == "chicken-leg"))
    );
}

#[test]
fn a_closed_fridge_blocks_the_pick_and_is_named_then_opened_when_allowed() {
    let (scene, state, k) = setup("obstacles-dual");
    let goal = "(or (Holding left chicken-leg) (Holding right chicken-leg))";
    let t = std::time::Instant::now();
    let f = solve(
        &scene,
        &state,
        &k,
        &["chicken-leg", "fridge-shelf"],
        goal,
        1,
    )
    .expect_err("the door is closed and not a planning object");
    eprintln!("fail in {:?}: {} {:?}", t.elapsed(), f.reason, f.collided);
    assert!(f.collided.contains_key("fridge-door"), "{:?}", f.collided);
    let t = std::time::Instant::now();
    let plan = solve(
        &scene,
        &state,
        &k,
        &["chicken-leg", "fridge-shelf", "fridge-door"],
        goal,
        1,
    );
    eprintln!(
        "{:?} {:?}",
        t.elapsed(),
        plan.as_ref()
            .map(|p| p.steps.iter().map(|s| s.text()).collect::<Vec<_>>())
            .map_err(|f| (&f.reason, &f.collided, f.stats))
    );
    let plan = plan.expect("solvable by opening the door first");
    assert!(
        plan.steps
            .iter()
            .any(|s| s.action == "pull" && s.args.contains(&"fridge-door".to_string()))
    );
    let end = execute(&scene, &state, &plan).expect("dense check");
    assert!(
        relations(&scene, &end)
            .iter()
            .any(|r| matches!(r, Relation::Holding(_, o) if o == "chicken-leg"))
    );
}
