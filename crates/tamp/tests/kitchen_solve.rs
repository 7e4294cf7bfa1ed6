//! The kitchen solver on the chicken-soup scene.

use std::collections::BTreeSet;
use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tamp::kitchen::{Kitchen, KitchenPlan, default_settings, execute};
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
    let k = Kitchen::load(
        &dir.join("domain.pddl"),
        &dir.join("stream.pddl"),
        default_settings(),
    )
    .expect("kitchen files");
    (scene, state, k)
}

fn solve(
    scene: &Scene,
    state: &WorldState,
    k: &Kitchen,
    objects: &[&str],
    goal: &str,
) -> Result<KitchenPlan, tamp::Failure> {
    let objects: Vec<String> = objects.iter().map(|s| s.to_string()).collect();
    k.solve(
        scene,
        state,
        &BTreeSet::new(),
        &objects,
        goal,
        None,
        1,
        None,
    )
    .expect("valid input")
}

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
    let f = solve(&scene, &state, &k, &["chicken-leg", "fridge-shelf"], goal)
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
