//! Issue 5: the recipe's subgoals solved by TAMP from the states an episode reaches, every
//! solution played through the executor's dense check; a hopeless subgoal fails with a reason
//! before its budget. Debug builds, small budgets: the 20-seed statistics are
//! `vlm-tamp bench subgoals` (release).

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::Duration;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tamp::kitchen::{Kitchen, default_settings, execute};
use world::relations::{Relation, relations};
use world::{Scene, WorldState};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn setup(variant: &str) -> (Scene, WorldState, Kitchen) {
    let _ = tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_env("TAMP_LOG"))
        .with_test_writer()
        .try_init();
    let scene = Scene::load(repo().join("scenes/chicken-soup.toml")).expect("scene");
    let state = scene.state(variant, None).expect("variant");
    let mut env = motion::Env::new(&scene, &state).expect("env");
    let seq = motion::ready(&mut env, &mut ChaCha8Rng::seed_from_u64(0)).expect("arms to carry");
    let state = motion::validate(&scene, &state, &seq).expect("ready motion valid");
    let dir = repo().join("scenes/kitchen");
    let mut settings = default_settings();
    settings.time_limit = Some(Duration::from_secs(60));
    let k = Kitchen::load(&dir.join("domain.pddl"), &dir.join("stream.pddl"), settings)
        .expect("kitchen files");
    (scene, state, k)
}

/// Solves `goal` acting on `objects`, plays it densely, returns the state reached.
fn step(
    scene: &Scene,
    state: &WorldState,
    k: &Kitchen,
    objects: &[&str],
    goal: &str,
) -> WorldState {
    let objects: Vec<String> = objects.iter().map(|s| s.to_string()).collect();
    let plan = k
        .solve(
            scene,
            state,
            &BTreeSet::new(),
            &objects,
            goal,
            None,
            3,
            None,
        )
        .expect("valid input")
        .unwrap_or_else(|f| panic!("{goal}: {} {:?}", f.reason, f.collided));
    eprintln!(
        "{goal}: {:?}",
        plan.steps.iter().map(|s| s.text()).collect::<Vec<_>>()
    );
    execute(scene, state, &plan).unwrap_or_else(|e| panic!("{goal}: dense check: {e}"))
}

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

/// Single arm: a knob turned on and a cabinet door opened and closed again.
#[test]
fn knob_on_and_a_cabinet_door_opened_and_closed_with_one_arm() {
    let (scene, st, k) = setup("obstacles-single");
    let st = step(&scene, &st, &k, &["left-knob"], "(TurnedOn left-knob)");
    let st = step(
        &scene,
        &st,
        &k,
        &["cabinet-right-door"],
        "(OpenedJoint cabinet-right-door)",
    );
    let st = step(
        &scene,
        &st,
        &k,
        &["cabinet-right-door"],
        "(ClosedJoint cabinet-right-door)",
    );
    let r = relations(&scene, &st);
    assert!(r.contains(&Relation::TurnedOn("left-knob".into())), "{r:?}");
    assert!(
        r.contains(&Relation::ClosedJoint("cabinet-right-door".into())),
        "{r:?}"
    );
}

/// A subgoal that cannot be reached with the objects given (the fridge is closed and its door
/// is not among them) fails by reasoning, not by running out of time, and names the door.
#[test]
fn a_hopeless_subgoal_fails_within_its_budget_with_a_reason() {
    let (scene, st, k) = setup("obstacles-dual");
    let f = k
        .solve(
            &scene,
            &st,
            &BTreeSet::new(),
            &[
                "chicken-leg".into(),
                "pot-body".into(),
                "sink-bottom".into(),
            ],
            "(In chicken-leg pot-body)",
            None,
            3,
            None,
        )
        .expect("valid input")
        .expect_err("the closed fridge is in the way");
    eprintln!("{} {:?} {:?}", f.reason, f.collided, f.stats);
    assert!(!f.aborted, "ran out of budget: {}", f.reason);
    assert!(f.reason.contains("chicken-leg"), "{}", f.reason);
    assert!(f.collided.contains_key("fridge-door"), "{:?}", f.collided);
}
