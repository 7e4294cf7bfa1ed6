//! What the kitchen tests share: a scene at a variant's start (arms at carry), the kitchen
//! files, and solve-then-play helpers.

#![allow(dead_code)]

use std::collections::BTreeSet;
use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tamp::kitchen::scenarios::{Scenario, steps_text};
use tamp::kitchen::{Kitchen, KitchenPlan, default_settings, execute};
use world::{Scene, WorldState};

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The chicken-soup scene, `variant`'s start with the arms at carry, and the kitchen solver.
pub fn setup(variant: &str) -> (Scene, WorldState, Kitchen) {
    setup_scene("chicken-soup", Some(variant))
}

/// `scenes/{scene}.toml`, `variant`'s start (the scene's default when `None`) with the arms at
/// carry, and the kitchen solver.
pub fn setup_scene(scene: &str, variant: Option<&str>) -> (Scene, WorldState, Kitchen) {
    let _ = tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_env("TAMP_LOG"))
        .with_test_writer()
        .try_init();
    let scene = Scene::load(repo().join(format!("scenes/{scene}.toml"))).expect("scene");
    let variant = variant.unwrap_or(&scene.default_variant).to_string();
    let state = scene.state(&variant, None).expect("variant");
    let mut env = motion::Env::new(&scene, &state).expect("env");
    let seq = motion::ready(&mut env, &mut ChaCha8Rng::seed_from_u64(0)).expect("arms to carry");
    let state = motion::validate(&scene, &state, &seq).expect("ready motion valid");
    let dir = repo().join("scenes/kitchen");
    // No wall-clock safety net: the work budgets alone bound every solve, so a test's outcome
    // does not depend on how busy the machine (or how slow a debug build) is.
    let mut settings = default_settings();
    settings.time_limit = None;
    let k = Kitchen::load(&dir.join("domain.pddl"), &dir.join("stream.pddl"), settings)
        .expect("kitchen files");
    (scene, state, k)
}

/// Solves `goal` acting on `objects` with `seed`.
pub fn solve(
    scene: &Scene,
    state: &WorldState,
    k: &Kitchen,
    objects: &[&str],
    goal: &str,
    seed: u64,
) -> Result<KitchenPlan, tamp::Failure> {
    let objects: Vec<String> = objects.iter().map(|s| s.to_string()).collect();
    k.solve(
        scene,
        state,
        &BTreeSet::new(),
        &objects,
        goal,
        None,
        seed,
        None,
    )
    .expect("valid input")
}

/// Solves `goal`, plays the plan through the dense check, returns the state reached.
pub fn step(
    scene: &Scene,
    state: &WorldState,
    k: &Kitchen,
    objects: &[&str],
    goal: &str,
) -> WorldState {
    let plan = solve(scene, state, k, objects, goal, 3)
        .unwrap_or_else(|f| panic!("{goal}: {} {:?}", f.reason, f.collided));
    eprintln!("{goal}: {}", steps_text(&plan));
    execute(scene, state, &plan).unwrap_or_else(|e| panic!("{goal}: dense check: {e}"))
}

/// Solves a scenario with `seed` and checks its solution (dense check, needed steps, goal).
pub fn solve_scenario(scene: &Scene, k: &Kitchen, s: &Scenario, seed: u64) -> KitchenPlan {
    let plan = s
        .solve(k, scene, seed)
        .expect("valid input")
        .unwrap_or_else(|f| {
            panic!(
                "{} (seed {seed}): {} {:?} {:?}",
                s.name, f.reason, f.collided, f.stats
            )
        });
    eprintln!(
        "{} (seed {seed}): {} [{} skeletons, {} samples]",
        s.name,
        steps_text(&plan),
        plan.stats.skeletons,
        plan.stats.refine.samples
    );
    s.check(scene, &plan).unwrap_or_else(|e| panic!("{e}"));
    plan
}

/// [`solve_scenario`] as the manager tries a subgoal (Algorithm 1's N_TAMP = 3 attempts, each
/// with its own seed; the objects do not grow here, the scenario has them all): the seeds
/// `seed, seed + 1, seed + 2` until one solves. For kinds whose samplers fail often on some
/// seeds (a one-armed pull along the fridge door's arc).
pub fn solve_scenario_attempts(scene: &Scene, k: &Kitchen, s: &Scenario, seed: u64) -> KitchenPlan {
    let mut reasons = Vec::new();
    for a in 0..3 {
        match s.solve(k, scene, seed + a).expect("valid input") {
            Ok(plan) => {
                eprintln!("{} (seed {}): {}", s.name, seed + a, steps_text(&plan));
                s.check(scene, &plan).unwrap_or_else(|e| panic!("{e}"));
                return plan;
            }
            Err(f) => reasons.push(format!("seed {}: {}", seed + a, f.reason)),
        }
    }
    panic!("{}: not solved in 3 attempts: {reasons:#?}", s.name)
}
