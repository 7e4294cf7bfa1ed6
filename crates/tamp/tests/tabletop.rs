//! Whole-goal TAMP: a conjunction over many objects in one call (the tabletop scenes).

mod common;

use common::{setup_scene, solve};
use tamp::kitchen::execute;
use world::relations::{Relation, relations};

#[test]
fn three_blocks_onto_the_tray_in_one_call_on_several_seeds() {
    let (scene, state, k) = setup_scene("tabletop-3", None);
    let objects: Vec<String> = scene.objects.iter().map(|o| o.name.clone()).collect();
    let objects: Vec<&str> = objects.iter().map(String::as_str).collect();
    let goal = "(and (On block-1 tray) (On block-2 tray) (On block-3 tray))";
    for seed in 0..3 {
        let plan = solve(&scene, &state, &k, &objects, goal, seed)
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
