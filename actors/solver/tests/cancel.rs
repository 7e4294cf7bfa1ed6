//! A Cancel reaches a solving worker: the solve stops and the Failure says it was cancelled.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use tamp::kitchen::{Kitchen, default_settings};
use world::Scene;

fn setup() -> (Scene, Kitchen, schema::Subproblem) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let scene = Scene::load(root.join("chicken-soup.toml")).expect("scene");
    let kitchen = Kitchen::load(
        &root.join("kitchen/domain.pddl"),
        &root.join("kitchen/stream.pddl"),
        default_settings(),
    )
    .expect("kitchen");
    let st = scene.state("obstacles-dual", Some(0)).expect("variant");
    let job = schema::Subproblem {
        job_id: 1,
        seed: 7,
        world: scene_actor::wire::to_wire(&scene, &st),
        objects: vec![
            "chicken-leg".into(),
            "pot-body".into(),
            "fridge-door".into(),
        ],
        goals: vec!["(In chicken-leg pot-body)".into()],
        item: "In(chicken-leg, pot-body)".into(),
        assignee: "solver-0".into(),
        ..Default::default()
    };
    (scene, kitchen, job)
}

#[test]
fn a_cancelled_slot_stops_and_reports_the_cancel() {
    let (scene, kitchen, job) = setup();
    let flag = Arc::new(AtomicBool::new(false));
    let setter = flag.clone();
    // Cancel while it solves (the test's time shows how fast it stops; nothing asserts it).
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        setter.store(true, Ordering::Relaxed);
    });
    let r = solver::solve(&scene, &kitchen, "solver-0", &job, flag, None);
    t.join().expect("setter");
    let f = r.expect_err("a cancelled solve gives no solution");
    assert!(f.cancelled, "{f:?}");
    assert_eq!((f.job_id, f.slot), (1, 0));
}
