//! The pot carried to the stove with the chicken leg in it: backing off after the release,
//! the opened gripper may graze what rides in the pot, and the planner and the validator must
//! leave it out of the checks as they leave out the pot (main 5705dea). Before that fix every
//! stance and grasp of this place failed on the chicken leg and the operator was disabled.

mod common;

use common::{setup, solve};
use tamp::kitchen::execute;
use world::relations::{Relation, relations};
use world::{Pose, Vec3};

/// The obstacles-single state of `bench subgoals` seed 5 before its 7th subgoal (the pot to
/// the stove): the chicken leg where that seed's place put it in the pot in the sink, the lid
/// on the left counter, the fridge door open, the robot in front of the sink.
fn pot_with_the_chicken_leg_in_the_sink()
-> (world::Scene, world::WorldState, tamp::kitchen::Kitchen) {
    let (scene, mut st, k) = setup("obstacles-single");
    let at = |x: f64, y: f64, z: f64, yaw: f64| Pose::new(Vec3::new(x, y, z), Vec3::z() * yaw);
    scene
        .set_pose(&mut st, "pot-lid", at(0.2317, 6.3493, 0.9001, -1.6765))
        .expect("lid");
    scene
        .set_pose(&mut st, "chicken-leg", at(0.4374, 5.6136, 0.7502, 0.8576))
        .expect("chicken leg");
    scene
        .set_joint(&mut st, "fridge-door", 1.018)
        .expect("fridge door");
    scene.robot.set_base(&mut st.robot, 1.1674, 5.7344, 2.9173);
    (scene, st, k)
}

#[test]
fn the_pot_goes_to_the_stove_with_the_chicken_leg_in_it() {
    let (scene, st, k) = pot_with_the_chicken_leg_in_the_sink();
    let inside = Relation::In("chicken-leg".into(), "pot-body".into());
    assert!(
        relations(&scene, &st).contains(&inside),
        "the leg is in the pot"
    );
    let objects = ["pot-body", "left-stove", "chicken-leg", "sink-bottom"];
    let plan = solve(&scene, &st, &k, &objects, "(On pot-body left-stove)", 5)
        .unwrap_or_else(|f| panic!("{} {:?} {:?}", f.reason, f.collided, f.stats));
    let text = tamp::kitchen::scenarios::steps_text(&plan);
    eprintln!(
        "{text} [{} skeletons, {} samples]",
        plan.stats.skeletons, plan.stats.refine.samples
    );
    // Without the fix the place fails on the leg and the planner takes the leg out first.
    assert!(
        !plan
            .steps
            .iter()
            .any(|s| s.args.iter().any(|a| a == "chicken-leg")),
        "the leg stays in the pot: {text}"
    );
    assert!(
        plan.steps
            .iter()
            .any(|s| s.action == "place" && s.args.iter().any(|a| a == "pot-body")),
        "the pot is placed: {text}"
    );
    let end = execute(&scene, &st, &plan).unwrap_or_else(|e| panic!("dense check: {e}"));
    let now = relations(&scene, &end);
    assert!(now.contains(&Relation::On("pot-body".into(), "left-stove".into())));
    assert!(now.contains(&inside), "the leg rode along in the pot");
}
