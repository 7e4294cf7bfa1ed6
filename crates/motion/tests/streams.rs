//! Every stream kind on the chicken-soup variants produces outputs that really do what they
//! claim: grasps put the gripper on the object, placements rest on their surface, pulls end at
//! the asked angle; failures name what blocked them; seeds reproduce.

use std::path::PathBuf;

use motion::{
    BaseConf, Env, ManipOptions, PlaceKind, SampleFailure, grasps, handle_grasps,
    joint_open_target, pick, plan_pull, sample_base_for_grasp, sample_placement,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use world::{Scene, WorldState};

fn kitchen() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    Scene::load(p).expect("chicken-soup loads")
}

/// Draws grasps and base poses until a pick of `object` by `arm` succeeds.
fn try_pick(
    env: &mut Env,
    arm: usize,
    object: &str,
    seed: u64,
) -> Result<(motion::Manipulation, motion::Grasp, motion::Reach), SampleFailure> {
    let scene = env.scene;
    let body = scene.body_index(object).expect("body");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut last = None;
    for g in grasps(scene, object)? {
        let wo = scene.body_pose(env.state(), body);
        match sample_base_for_grasp(env, arm, &wo, &g, &mut rng) {
            Ok(reach) => match pick(
                env,
                arm,
                &g,
                &reach.base,
                &ManipOptions::default(),
                &mut rng,
            ) {
                Ok(m) => return Ok((m, g, reach)),
                Err(e) => last = Some(e),
            },
            Err(e) => last = Some(e),
        }
    }
    Err(last.expect("some attempt"))
}

fn state(scene: &Scene, variant: &str) -> WorldState {
    scene.state(variant, Some(1)).expect("state")
}

#[test]
fn picking_the_lid_from_the_counter_puts_the_gripper_on_it() {
    let scene = kitchen();
    let st = state(&scene, "easy-dual");
    let mut env = Env::new(&scene, &st).expect("env");
    let arm = 0;
    let (m, g, reach) = try_pick(&mut env, arm, "pot-lid", 1).expect("pick");
    // FK of the grasp IK solution against the grasp target.
    let body = scene.body_index("pot-lid").expect("body");
    let mut q = st.robot.clone();
    reach.base.write(&scene, &mut q);
    for (&d, &v) in scene.robot.arms[arm].dofs.iter().zip(&reach.grasp) {
        q[d] = v;
    }
    let mut s2 = st.clone();
    s2.robot = q;
    let tool = scene.tool_pose(&s2, arm);
    let target = g.world_from_tool(&st.poses[body]);
    assert!(
        (tool.translation.vector - target.translation.vector).norm() < 1e-3,
        "gripper {:?} vs target {:?}",
        tool.translation.vector,
        target.translation.vector
    );
    assert!(tool.rotation.angle_to(&target.rotation) < 1e-2);
    // After the pick the lid is in the left hand, the arm back at carry.
    assert_eq!(scene.held_by(&m.end, arm), Some("pot-lid"));
    let carry = env.carry_holding(arm).to_vec();
    for (&d, &v) in scene.robot.arms[arm].dofs.iter().zip(&carry) {
        assert!((m.end.robot[d] - v).abs() < 1e-9);
    }
    assert_eq!(BaseConf::of(&scene, &m.end), reach.base);
    // The executor's dense check passes, and the motion runs into a salt shaker put in its way.
    let mut at_base = st.clone();
    at_base.robot.clone_from(&m.start);
    let end = motion::validate(&scene, &at_base, &m.sequence).expect("dense check");
    assert_eq!(scene.held_by(&end, arm), Some("pot-lid"));
    let mut env2 = Env::new(&scene, &st).expect("env");
    let hand = m.sequence.trajectories().nth(1).expect("approach");
    let mid = hand.configuration_at(&st.robot, hand.waypoints.len() / 2);
    let mut s_mid = st.clone();
    s_mid.robot = mid;
    let in_the_way = scene.tool_pose(&s_mid, arm) * world::Pose::translation(0.0, 0.0, -0.04);
    let blocked = motion::test_traj_pose(&mut env2, &m.sequence, "salt-shaker", &in_the_way)
        .expect_err("shaker in the way");
    assert!(blocked.contains("salt-shaker"));
    let shaker = scene.body_index("salt-shaker").expect("shaker");
    assert!(
        motion::test_traj_pose(&mut env2, &m.sequence, "salt-shaker", &st.poses[shaker]).is_ok()
    );
    // Playing the sequence gives the same end state.
    let mut played = at_base.clone();
    m.sequence.apply(&scene, &mut played).expect("apply");
    assert_eq!(scene.held_by(&played, arm), Some("pot-lid"));
}

#[test]
fn placements_satisfy_the_on_and_in_relations_and_touch_nothing() {
    let scene = kitchen();
    let st = state(&scene, "easy-dual");
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (obj, target, kind) in [
        ("salt-shaker", "left-counter", PlaceKind::On),
        ("pot-lid", "left-stove", PlaceKind::On),
        ("chicken-leg", "pot-body", PlaceKind::In),
        ("pepper-shaker", "cabinet", PlaceKind::In),
    ] {
        let p = sample_placement(&scene, &st, obj, target, kind, &mut rng).expect(obj);
        let mut s2 = st.clone();
        scene
            .set_pose(&mut s2, obj, p.world_from_object)
            .expect("set");
        let (o, t) = (
            scene.object(obj).expect("o"),
            scene.object(target).expect("t"),
        );
        let holds = match kind {
            PlaceKind::On => world::relations::is_on(&scene, &s2, o, t),
            PlaceKind::In => world::relations::is_in(&scene, &s2, o, t),
        };
        assert!(holds, "{obj} {kind:?} {target}");
        assert!(
            world::collision::exact::body_collisions(&scene, &s2, o.body).is_empty(),
            "{obj} touches something"
        );
    }
}

#[test]
fn same_seed_same_samples() {
    let scene = kitchen();
    let st = state(&scene, "easy-dual");
    let run = |seed: u64| {
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let p = sample_placement(
            &scene,
            &st,
            "salt-shaker",
            "left-counter",
            PlaceKind::On,
            &mut rng,
        )
        .expect("placement");
        let g = &grasps(&scene, "pot-lid").expect("grasps")[0];
        let body = scene.body_index("pot-lid").expect("lid");
        let wo = st.poses[body];
        let r = sample_base_for_grasp(&mut env, 0, &wo, g, &mut rng).expect("base");
        let m = pick(&mut env, 0, g, &r.base, &ManipOptions::default(), &mut rng).ok();
        (p, r, m)
    };
    assert_eq!(run(8), run(8));
}

#[test]
fn picking_from_the_closed_fridge_is_blocked_by_its_door() {
    let scene = kitchen();
    let st = state(&scene, "obstacles-dual");
    let mut env = Env::new(&scene, &st).expect("env");
    let err = try_pick(&mut env, 1, "chicken-leg", 1).expect_err("closed fridge");
    assert!(
        err.collided().contains("fridge-door"),
        "{err} / {}",
        err.collided()
    );
}

/// Pulls `joint` open from its state's value with either arm, trying handle grasps and seeds.
fn try_pull(env: &mut Env, joint: &str) -> Result<(motion::PullPlan, f64), SampleFailure> {
    let scene = env.scene;
    let from = scene.joint_value(env.state(), joint).expect("joint");
    let mut last = None;
    for seed in 0..8 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let to = joint_open_target(scene, joint, from, &mut rng)?;
        for g in handle_grasps(scene, joint)? {
            for arm in 0..2 {
                match plan_pull(env, arm, joint, from, to, &g, &mut rng) {
                    Ok(p) => return Ok((p, to)),
                    Err(e) => last = Some(e),
                }
            }
        }
    }
    Err(last.expect("some attempt"))
}

/// Pulls `joint` open in the obstacles variant and checks the result end to end.
fn pull_ends_at_the_asked_angle(joint: &str) {
    let scene = kitchen();
    let st = state(&scene, "obstacles-dual");
    let mut env = Env::new(&scene, &st).expect("env");
    let (plan, to) = try_pull(&mut env, joint).expect("pull");
    let got = scene.joint_value(&plan.end, joint).expect("value");
    assert!((got - to).abs() < 1e-9, "{got} vs {to}");
    assert!(motion::pull::is_open(&scene, joint, got).expect("open"));
    // The executor's dense check passes and ends with the door there; the arc drives it.
    let mut at_base = st.clone();
    at_base.robot.clone_from(&plan.start);
    let end = motion::validate(&scene, &at_base, &plan.sequence).expect("dense check");
    assert!((scene.joint_value(&end, joint).expect("v") - to).abs() < 1e-9);
    let o = scene.object(joint).expect("joint");
    assert_eq!(
        world::relations::open_fraction(&end, o).map(|f| f >= 0.25),
        Some(true)
    );
    let arc = plan
        .sequence
        .trajectories()
        .find(|t| t.driven.is_some())
        .expect("arc");
    assert_eq!(
        arc.driven.as_ref().map(|d| d.values.last().copied()),
        Some(Some(to))
    );
}

#[test]
fn pulling_the_fridge_door_ends_at_the_asked_angle() {
    pull_ends_at_the_asked_angle("fridge-door");
}

#[test]
fn pulling_a_cabinet_door_ends_at_the_asked_angle() {
    pull_ends_at_the_asked_angle("cabinet-right-door");
}

#[test]
fn turning_a_knob_on_ends_at_the_asked_angle() {
    pull_ends_at_the_asked_angle("left-knob");
}

#[test]
fn the_lid_picked_from_the_counter_is_placed_on_the_left_stove() {
    let scene = kitchen();
    let st = state(&scene, "easy-dual");
    let mut env = Env::new(&scene, &st).expect("env");
    let (m, g, _) = try_pick(&mut env, 0, "pot-lid", 1).expect("pick");
    let mut held = m.end.clone();
    env.set_state(&held);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut placed = None;
    for _ in 0..6 {
        let Ok(p) = motion::sample_placement(
            &scene,
            &held,
            "pot-lid",
            "left-stove",
            PlaceKind::On,
            &mut rng,
        ) else {
            continue;
        };
        let Ok(reach) = sample_base_for_grasp(&mut env, 0, &p.world_from_object, &g, &mut rng)
        else {
            continue;
        };
        if let Ok(pm) = motion::place(
            &mut env,
            0,
            &p.world_from_object,
            &reach.base,
            &ManipOptions::default(),
            &mut rng,
        ) {
            placed = Some(pm);
            break;
        }
    }
    let pm = placed.expect("a placement the robot can reach");
    held.robot.clone_from(&pm.start);
    let end = motion::validate(&scene, &held, &pm.sequence).expect("dense check");
    let lid = scene.object("pot-lid").expect("lid");
    let stove = scene.object("left-stove").expect("stove");
    assert!(world::relations::is_on(&scene, &end, lid, stove));
    assert_eq!(scene.held_by(&end, 0), None);
}

#[test]
fn a_held_shaker_is_sprinkled_over_the_pot() {
    let scene = kitchen();
    let base = state(&scene, "easy-dual");
    let mut env = Env::new(&scene, &base).expect("env");
    // The robot holds the salt shaker in its left hand at carry (put there, not picked).
    let g = grasps(&scene, "salt-shaker")
        .expect("grasps")
        .into_iter()
        .find(|g| g.kind == motion::GraspKind::Side)
        .expect("side grasp");
    let mut st = base.clone();
    st.robot = env.canonical(&st.robot);
    let shaker = scene.body_index("salt-shaker").expect("shaker");
    st.held[0] = Some(world::Held::new(shaker, g.hand_from_object));
    env.set_state(&st);
    st.robot = env.canonical(&st.robot);
    env.set_state(&st);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut done = None;
    for _ in 0..8 {
        let Ok(pose) =
            motion::sample_sprinkle_pose(&scene, &st, "salt-shaker", "pot-body", &mut rng)
        else {
            continue;
        };
        let Ok(reach) = sample_base_for_grasp(&mut env, 0, &pose, &g, &mut rng) else {
            continue;
        };
        if let Ok(m) = motion::sprinkle(
            &mut env,
            0,
            &pose,
            &reach.base,
            &ManipOptions::default(),
            &mut rng,
        ) {
            done = Some(m);
            break;
        }
    }
    let m = done.expect("a sprinkle the robot can reach");
    let mut start = st.clone();
    start.robot.clone_from(&m.start);
    let end = motion::validate(&scene, &start, &m.sequence).expect("dense check");
    assert_eq!(scene.held_by(&end, 0), Some("salt-shaker"));
    // Somewhere along the way the shaker was over the pot and upside down.
    let pot = scene.body_aabb(&base, scene.body_index("pot-body").expect("pot"));
    let poured = m.sequence.trajectories().any(|t| {
        (0..t.waypoints.len()).any(|i| {
            let mut s = start.clone();
            s.robot = t.configuration_at(&start.robot, i);
            let p = scene.body_pose(&s, shaker);
            let c = p.translation.vector;
            (p.rotation * world::Vec3::z()).z < -0.3
                && c.x > pot.min.x
                && c.x < pot.max.x
                && c.y > pot.min.y
                && c.y < pot.max.y
        })
    });
    assert!(poured);
}

#[test]
fn every_movable_can_be_picked_in_the_easy_variant_and_the_pick_validates() {
    let scene = kitchen();
    let st = state(&scene, "easy-dual");
    for o in [
        "salt-shaker",
        "pepper-shaker",
        "chicken-leg",
        "pot-lid",
        "pot-body",
    ] {
        let mut env = Env::new(&scene, &st).expect("env");
        let picked = (0..2).find_map(|arm| try_pick(&mut env, arm, o, 1).ok().map(|m| (arm, m)));
        let (arm, (m, _, _)) = picked.unwrap_or_else(|| panic!("no arm picks {o}"));
        let mut start = st.clone();
        start.robot.clone_from(&m.start);
        let end = motion::validate(&scene, &start, &m.sequence).expect("dense check");
        assert_eq!(scene.held_by(&end, arm), Some(o));
    }
}

#[test]
fn ready_brings_the_tucked_arms_to_carry_and_validates() {
    let scene = kitchen();
    for variant in ["obstacles-dual", "obstacles-single"] {
        let st = state(&scene, variant);
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let seq = motion::ready(&mut env, &mut rng).expect("ready");
        let end = motion::validate(&scene, &st, &seq).expect("dense check");
        let want = env.canonical(&st.robot);
        let off = end
            .robot
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(off < 1e-9, "{variant}: {:?} vs {want:?}", end.robot);
    }
}
