//! Whole-goal TAMP: a conjunction over many objects in one call (the tabletop scenes).

use std::collections::BTreeSet;
use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tamp::kitchen::{Kitchen, default_settings, execute};
use world::Scene;
use world::relations::{Relation, relations};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn three_blocks_onto_the_tray_in_one_call_on_several_seeds() {
    let scene = Scene::load(repo().join("scenes/tabletop-3.toml")).expect("scene");
    let state = scene.state(&scene.default_variant, None).expect("variant");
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
    let objects: Vec<String> = scene.objects.iter().map(|o| o.name.clone()).collect();
    let goal = "(and (On block-1 tray) (On block-2 tray) (On block-3 tray))";
    for seed in 0..3 {
        let plan = k
            .solve(
                &scene,
                &state,
                &BTreeSet::new(),
                &objects,
                goal,
                None,
                seed,
                None,
            )
            .expect("valid input")
            .unwrap_or_else(|f| panic!("seed {seed}: {}", f.reason));
        // Every motion passes the executor's dense check, and the goal holds at the end.
        let end = execute(&scene, &state, &plan)
            .unwrap_or_else(|e| panic!("seed {seed}: executor rejected the plan: {e}"));
        let rel = relations(&scene, &end);
        for b in ["block-1", "block-2", "block-3"] {
            assert!(
                rel.iter()
                    .any(|r| matches!(r, Relation::On(o, s) if o == b && s == "tray")),
                "seed {seed}: {b} is not on the tray: {rel:?}"
            );
        }
        let picks = plan.steps.iter().filter(|s| s.action == "pick").count();
        assert_eq!(picks, 3, "seed {seed}: one pick per block");
    }
}
