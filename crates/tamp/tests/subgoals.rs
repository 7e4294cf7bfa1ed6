//! Issue 5: the recipe's subgoals solved by TAMP from the states an episode reaches, every
//! solution played through the executor's dense check; a hopeless subgoal fails with a reason
//! within its budget. Debug builds, small budgets: the 20-seed statistics are
//! `vlm-tamp bench subgoals` (release). Each subgoal kind on each variant: `kinds.rs`.

mod common;

use common::{setup, solve, step};
use world::relations::{Relation, relations};
use world::{Scene, WorldState};

fn holds(scene: &Scene, st: &WorldState, r: &Relation) -> bool {
    relations(scene, st).contains(r)
}

fn rel(kind: &str, a: &str, b: &str) -> Relation {
    match kind {
        "In" => Relation::In(a.into(), b.into()),
        _ => Relation::On(a.into(), b.into()),
    }
}

/// The critical path of every episode, in the Obstacles kitchen: the closed fridge opened, the
/// chicken leg picked, the lid off the pot, the chicken into the pot in the sink, the faucet
/// on and off with the pot there, then the pot (chicken in it) to the left burner.
#[test]
fn chicken_into_the_pot_in_the_sink_then_the_pot_to_the_stove() {
    let (scene, st, k) = setup("obstacles-dual");
    let either = |o: &str| format!("(or (Holding left {o}) (Holding right {o}))");
    let st = step(
        &scene,
        &st,
        &k,
        &["fridge-door"],
        "(OpenedJoint fridge-door)",
    );
    let st = step(
        &scene,
        &st,
        &k,
        &["chicken-leg", "fridge-shelf"],
        &either("chicken-leg"),
    );
    let st = step(
        &scene,
        &st,
        &k,
        &["pot-lid", "left-counter", "pot-body", "chicken-leg"],
        "(On pot-lid left-counter)",
    );
    let st = step(
        &scene,
        &st,
        &k,
        &["chicken-leg", "pot-body", "sink-bottom"],
        "(In chicken-leg pot-body)",
    );
    assert!(holds(&scene, &st, &rel("In", "chicken-leg", "pot-body")));
    let st = step(
        &scene,
        &st,
        &k,
        &["faucet-handle"],
        "(TurnedOn faucet-handle)",
    );
    let st = step(
        &scene,
        &st,
        &k,
        &["faucet-handle"],
        "(TurnedOff faucet-handle)",
    );
    let st = step(
        &scene,
        &st,
        &k,
        &["pot-body", "left-stove", "chicken-leg", "sink-bottom"],
        "(On pot-body left-stove)",
    );
    // The chicken leg rode along in the pot.
    assert!(holds(&scene, &st, &rel("On", "pot-body", "left-stove")));
    assert!(holds(&scene, &st, &rel("In", "chicken-leg", "pot-body")));
}

/// A subgoal that cannot be reached with the objects given (the fridge is closed and its door
/// is not among them) fails by reasoning, not by running out of budget, and says why: every
/// skeleton must pick the chicken leg first, and no stance reaches it through the door. The
/// assertions hold whichever of the equally short skeletons (either arm) comes first.
#[test]
fn a_hopeless_subgoal_fails_within_its_budget_with_a_reason() {
    let (scene, st, k) = setup("obstacles-dual");
    let objects = ["chicken-leg", "pot-body", "sink-bottom"];
    let goal = "(In chicken-leg pot-body)";
    let f = solve(&scene, &st, &k, &objects, goal, 3).expect_err("the closed fridge is in the way");
    eprintln!("{} {:?} {:?}", f.reason, f.collided, f.stats);
    assert!(!f.aborted, "ran out of budget: {}", f.reason);
    let settings = tamp::kitchen::default_settings();
    assert!(f.stats.skeletons >= 1 && f.stats.skeletons <= settings.max_skeletons);
    assert!(f.stats.refine.samples < settings.max_samples);
    assert!(
        f.reason.contains("(pick ") && f.reason.contains("chicken-leg"),
        "the failure is the pick of the chicken leg: {}",
        f.reason
    );
    let most = f
        .collided
        .iter()
        .max_by_key(|(_, n)| **n)
        .map(|(o, _)| o.as_str());
    assert_eq!(most, Some("fridge-door"), "{:?}", f.collided);
}
