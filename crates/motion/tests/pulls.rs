//! Door pulls by the one-armed robot: the left-arm fridge pull of the obstacles-single variant
//! (the weakest pull before the base followed the door) succeeds for every seed, ends at the
//! asked angle, and passes the executor's dense check.

use std::path::PathBuf;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use motion::{
    Env, ManipOptions, PlanFailure, SampleFailure, handle_grasps, joint_open_target, plan_pull,
    plan_pull_with,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use world::Scene;

fn kitchen() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    Scene::load(p).expect("chicken-soup loads")
}

/// Opens `joint` in `variant` with arm `arm_name` for each seed (one target angle per seed,
/// the handle grasps tried in turn) and checks each plan end to end.
fn pulls_end_at_the_asked_angle(variant: &str, joint: &str, arm_name: &str, seeds: u64) {
    let scene = kitchen();
    let st = scene.state(variant, None).expect("state");
    let arm = scene
        .robot
        .arms
        .iter()
        .position(|a| a.name == arm_name)
        .expect("arm");
    let mut env = Env::new(&scene, &st).expect("env");
    let from = scene.joint_value(&st, joint).expect("joint");
    let grasps = handle_grasps(&scene, joint).expect("grasps");
    for seed in 0..seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let to = joint_open_target(&scene, joint, from, &mut rng).expect("target");
        let plan = grasps
            .iter()
            .find_map(|g| plan_pull(&mut env, arm, joint, from, to, g, &mut rng).ok())
            .unwrap_or_else(|| panic!("seed {seed}: no pull of {joint} to {to}"));
        assert_eq!(plan.arm, arm_name);
        let got = scene.joint_value(&plan.end, joint).expect("value");
        assert!((got - to).abs() < 1e-9, "seed {seed}: {got} vs {to}");
        assert!(motion::pull::is_open(&scene, joint, got).expect("open"));
        let mut at_base = st.clone();
        at_base.robot.clone_from(&plan.start);
        let end = motion::validate(&scene, &at_base, &plan.sequence)
            .unwrap_or_else(|v| panic!("seed {seed}: dense check: {v}"));
        assert!((scene.joint_value(&end, joint).expect("v") - to).abs() < 1e-9);
        // The arc drives the door to the asked angle and ends where the plan says.
        let arc = plan
            .sequence
            .trajectories()
            .find(|t| t.driven.is_some())
            .expect("arc");
        let values = &arc.driven.as_ref().expect("driven").values;
        assert_eq!(values.first().copied(), Some(from));
        assert_eq!(values.last().copied(), Some(to));
        // The env is left in the state it was given.
        assert_eq!(env.state(), &st);
    }
}

#[test]
fn the_one_armed_robot_opens_the_fridge_for_every_seed() {
    pulls_end_at_the_asked_angle("obstacles-single", "fridge-door", "left", 6);
}

#[test]
fn the_one_armed_robot_opens_both_cabinet_doors_for_every_seed() {
    pulls_end_at_the_asked_angle("obstacles-single", "cabinet-left-door", "left", 3);
    pulls_end_at_the_asked_angle("obstacles-single", "cabinet-right-door", "left", 3);
}

#[test]
fn a_pull_is_the_same_for_the_same_seed() {
    let scene = kitchen();
    let st = scene.state("obstacles-single", None).expect("state");
    let mut env = Env::new(&scene, &st).expect("env");
    let g = handle_grasps(&scene, "fridge-door").expect("grasps");
    let from = scene.joint_value(&st, "fridge-door").expect("joint");
    let run = |env: &mut Env| {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let to = joint_open_target(&scene, "fridge-door", from, &mut rng).expect("target");
        g.iter()
            .find_map(|g| plan_pull(env, 0, "fridge-door", from, to, g, &mut rng).ok())
            .expect("pull")
    };
    let a = run(&mut env);
    let b = run(&mut env);
    assert_eq!(a, b);
}

/// A raised cancel flag (of the motions or of the IK) stops a pull before it samples a stance
/// and leaves the env as it was; lowered, the pull is the one `plan_pull` makes.
#[test]
fn a_raised_flag_cancels_a_pull() {
    let scene = kitchen();
    let st = scene.state("obstacles-single", None).expect("state");
    let joint = "fridge-door";
    let mut env = Env::new(&scene, &st).expect("env");
    let from = scene.joint_value(&st, joint).expect("joint");
    let grasps = handle_grasps(&scene, joint).expect("grasps");
    let flag = Arc::new(AtomicBool::new(true));
    let mut by_rrt = ManipOptions::default();
    by_rrt.rrt.cancel = Some(flag.clone());
    let mut by_ik = ManipOptions::default();
    by_ik.ik.cancel = Some(flag.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let to = joint_open_target(&scene, joint, from, &mut rng).expect("target");
    for opts in [&by_rrt, &by_ik] {
        let r = plan_pull_with(&mut env, 0, joint, from, to, &grasps[0], opts, &mut rng);
        assert!(
            matches!(r, Err(SampleFailure::Plan(PlanFailure::Cancelled))),
            "{:?}",
            r.err()
        );
        assert_eq!(env.state(), &st);
    }
    flag.store(false, Ordering::Relaxed);
    let run = |opts: Option<&ManipOptions>| {
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        grasps.iter().find_map(|g| {
            match opts {
                Some(o) => plan_pull_with(&mut env, 0, joint, from, to, g, o, &mut rng),
                None => plan_pull(&mut env, 0, joint, from, to, g, &mut rng),
            }
            .ok()
        })
    };
    let plain = run(None).expect("a pull");
    let with = run(Some(&by_rrt)).expect("a pull");
    assert_eq!(plain.sequence, with.sequence);
    assert_eq!(plain.end, with.end);
}
