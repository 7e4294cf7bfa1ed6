//! The compiled checker against the kitchen: free and colliding configurations, names of
//! what is hit, held objects, self-collision, cheap updates, and agreement with parry.

use std::path::PathBuf;

use nalgebra::{Translation3, UnitQuaternion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use world::collision::exact;
use world::{CollisionWorld, Pose, Scene, WorldState};

fn kitchen() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    Scene::load(p).expect("scene")
}

fn arm_q(scene: &Scene, st: &WorldState, arm: usize, values: [f64; 7]) -> Vec<f64> {
    let mut q = st.robot.clone();
    for (d, v) in scene.robot.arms[arm].dofs.iter().zip(values) {
        q[*d] = v;
    }
    q
}

#[test]
fn start_pose_is_free_and_walls_are_hit() {
    let s = kitchen();
    let st = s.state("obstacles-dual", None).expect("state");
    let cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    assert!(
        !cw.robot_collides(&st.robot, &mut sc),
        "{:?}",
        cw.robot_collisions(&st.robot, &mut sc)
    );
    assert!(
        !cw.self_collides(&st.robot, &mut sc),
        "{:?}",
        cw.self_collisions(&st.robot, &mut sc)
    );
    // Drive the base into the sink cabinet.
    let mut q = st.robot.clone();
    s.robot.set_base(&mut q, 0.6, 5.6, std::f64::consts::PI);
    assert!(cw.robot_collides(&q, &mut sc));
    let hits = cw.robot_collisions(&q, &mut sc);
    assert!(
        hits.iter().any(|h| h.name == "sink" && !h.planning_object),
        "{hits:?}"
    );
}

#[test]
fn reaching_into_the_closed_fridge_hits_its_door_until_it_opens() {
    let s = kitchen();
    let mut st = s.state("obstacles-dual", None).expect("state");
    let mut cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    let mut q = arm_q(&s, &st, 0, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // In front of the fridge, arm straight ahead at shelf height.
    s.robot.set_base(&mut q, 1.45, 4.75, std::f64::consts::PI);
    q[s.robot.torso_dof] = 0.3;
    let hits = cw.robot_collisions(&q, &mut sc);
    let names: Vec<&str> = hits.iter().map(|h| h.name.as_str()).collect();
    assert!(names.contains(&"fridge-door"), "{names:?}");
    assert!(
        hits.iter()
            .filter(|h| h.name == "fridge-door")
            .all(|h| h.planning_object)
    );
    s.set_joint(&mut st, "fridge-door", 1.7).expect("open");
    let fridge = s.body_index("fridge").expect("fridge");
    cw.update_body(&s, &st, fridge);
    let names: Vec<String> = cw
        .robot_collisions(&q, &mut sc)
        .into_iter()
        .map(|h| h.name)
        .collect();
    assert!(!names.iter().any(|n| n == "fridge-door"), "{names:?}");
}

#[test]
fn moving_an_object_updates_only_its_body() {
    let s = kitchen();
    let mut st = s.state("easy-dual", None).expect("state");
    let mut cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    // Arm straight out over the right counter: free, until the salt shaker is put under the hand.
    let mut q = arm_q(&s, &st, 0, [0.0; 7]);
    s.robot.set_base(&mut q, 1.55, 8.9, std::f64::consts::PI);
    q[s.robot.torso_dof] = 0.15;
    assert!(
        !cw.robot_collides(&q, &mut sc),
        "{:?}",
        cw.robot_collisions(&q, &mut sc)
    );
    let links = s.robot_link_poses(&WorldState {
        robot: q.clone(),
        ..st.clone()
    });
    let tool = links[s.robot.arms[0].tool.0].translation.vector;
    let under = Pose::from_parts(
        Translation3::new(tool.x, tool.y, 0.9 + 1e-4),
        UnitQuaternion::identity(),
    );
    s.set_pose(&mut st, "salt-shaker", under).expect("move");
    cw.update_body(&s, &st, s.body_index("salt-shaker").expect("salt"));
    let hits = cw.robot_collisions(&q, &mut sc);
    assert!(
        hits.iter()
            .any(|h| h.name == "salt-shaker" && h.planning_object),
        "{hits:?}"
    );
}

#[test]
fn held_object_moves_with_the_hand() {
    let s = kitchen();
    let mut st = s.state("easy-dual", None).expect("state");
    // Hold the salt shaker 10 cm under the left tool frame.
    let grasp = Pose::from_parts(
        Translation3::new(0.0, 0.0, -0.1),
        UnitQuaternion::identity(),
    );
    s.attach_with(&mut st, "left", "salt-shaker", grasp)
        .expect("attach");
    let mut cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    // Arm straight out over the left counter: the tool is at ~0.9 m + torso, above the top.
    let mut q = arm_q(&s, &st, 0, [0.0; 7]);
    s.robot.set_base(&mut q, 1.55, 6.6, std::f64::consts::PI);
    q[s.robot.torso_dof] = 0.3;
    assert!(
        !cw.robot_collides(&q, &mut sc),
        "{:?}",
        cw.robot_collisions(&q, &mut sc)
    );
    // Lower the torso: the hand stays above the counter (tool z ~0.99) but the shaker dips in.
    q[s.robot.torso_dof] = 0.2;
    let hits = cw.robot_collisions(&q, &mut sc);
    assert!(
        hits.iter()
            .any(|h| h.by_held_object && h.name == "left-counter"),
        "{hits:?}"
    );
    assert!(hits.iter().all(|h| h.by_held_object), "{hits:?}");
    // Released, the shaker stays on the world side and the hand alone is free.
    st.robot = q.clone();
    s.detach(&mut st, "left").expect("detach");
    cw.sync(&s, &st);
    let hits = cw.robot_collisions(&q, &mut sc);
    assert!(hits.iter().all(|h| !h.by_held_object), "{hits:?}");
}

#[test]
fn self_collision_respects_allowed_pairs() {
    let s = kitchen();
    let st = s.state("obstacles-dual", None).expect("state");
    let cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    assert!(!cw.allowed_pairs().is_empty());
    // Both arms swung inwards as far as they go: the upper arms cross in front of the torso.
    let mut q = arm_q(&s, &st, 0, [-0.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let right = &s.robot.arms[1];
    for (d, v) in right.dofs.iter().zip([0.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]) {
        q[*d] = v;
    }
    assert!(cw.self_collides(&q, &mut sc), "arm across the torso");
    let pairs = cw.self_collisions(&q, &mut sc);
    assert!(!pairs.is_empty());
}

#[test]
fn compiled_checker_never_misses_an_exact_contact() {
    let s = kitchen();
    let st = s.state("easy-dual", Some(3)).expect("state");
    let cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    let m = &s.robot.model;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut exact_hits, mut compiled_hits) = (0, 0);
    for _ in 0..400 {
        let mut q = st.robot.clone();
        for (d, &jid) in m.dofs.iter().enumerate() {
            let j = m.joint(jid);
            if j.lower.is_finite() && d != s.robot.base_dofs[0] && d != s.robot.base_dofs[1] {
                q[d] = rng.random_range(j.lower..=j.upper);
            }
        }
        s.robot.set_base(
            &mut q,
            rng.random_range(0.9..1.8),
            rng.random_range(4.2..9.2),
            rng.random_range(-3.2..3.2),
        );
        let exact = !exact::robot_collisions(&s, &st, &q).is_empty();
        let compiled = cw.robot_collides(&q, &mut sc);
        assert!(!exact || compiled, "missed a contact at {q:?}");
        exact_hits += exact as usize;
        compiled_hits += compiled as usize;
        // The full query agrees with the boolean one.
        assert_eq!(compiled, !cw.robot_collisions(&q, &mut sc).is_empty());
    }
    println!(
        "400 random configurations: exact (parry) {exact_hits} in collision, compiled {compiled_hits}"
    );
    assert!(exact_hits > 40, "the sample should hit often: {exact_hits}");
    // Conservative but close: few extra positives.
    assert!(
        compiled_hits <= exact_hits + exact_hits / 4 + 5,
        "{compiled_hits} vs {exact_hits}"
    );
}

#[test]
fn exact_queries_distance_ray_and_object_pairs() {
    let s = kitchen();
    let st = s.state("obstacles-dual", None).expect("state");
    let lid = s.body_index("pot-lid").expect("lid");
    let pot = s.body_index("pot-body").expect("pot");
    let salt = s.body_index("salt-shaker").expect("salt");
    let pepper = s.body_index("pepper-shaker").expect("pepper");
    assert!(exact::body_distance(&s, &st, salt, pepper) > 0.1);
    assert!(exact::body_distance(&s, &st, lid, pot) < 0.01);
    assert!(!exact::body_collisions(&s, &st, salt).contains(&pepper));
    // Straight down onto the left counter top at z = 0.9.
    let hit = exact::cast_ray(
        &s,
        &st,
        &world::Point::new(0.3, 6.4, 2.0),
        &world::Vec3::new(0.0, 0.0, -1.0),
        5.0,
        None,
    )
    .expect("hit");
    assert_eq!(
        hit.body,
        Some(s.body_index("left-counter").expect("counter"))
    );
    assert!((hit.distance - 1.1).abs() < 1e-6, "{hit:?}");
    assert!(exact::robot_distance(&s, &st, &st.robot, lid) > 0.3);
}

#[test]
fn rummy_fits_the_same_kitchen() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let rummy = root.join("robots/rummy.toml");
    let s = Scene::load_with_robot(root.join("chicken-soup.toml"), Some(&rummy)).expect("scene");
    assert_eq!(s.robot.model.name, "rummy");
    let st = s.state("obstacles-dual", None).expect("state");
    let cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    assert!(
        !cw.robot_collides(&st.robot, &mut sc),
        "{:?}",
        cw.robot_collisions(&st.robot, &mut sc)
    );
    assert!(
        !cw.self_collides(&st.robot, &mut sc),
        "{:?}",
        cw.self_collisions(&st.robot, &mut sc)
    );
}

#[test]
fn compiled_self_check_never_misses_an_exact_self_contact() {
    let s = kitchen();
    let st = s.state("obstacles-dual", None).expect("state");
    let cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    let m = &s.robot.model;
    let allowed = cw.allowed_pairs().to_vec();
    let is_allowed = |a: world::LinkId, b: world::LinkId| {
        allowed
            .iter()
            .any(|&(x, y)| (x, y) == (a, b) || (y, x) == (a, b))
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut exact_hits = 0;
    for _ in 0..300 {
        let mut q = st.robot.clone();
        for arm in &s.robot.arms {
            for &d in &arm.dofs {
                let j = m.joint(m.dofs[d]);
                let (lo, hi) = if j.lower.is_finite() {
                    (j.lower, j.upper)
                } else {
                    (-3.2, 3.2)
                };
                q[d] = rng.random_range(lo..=hi);
            }
        }
        let shapes = exact::robot_shapes(&s, &q);
        let mut exact = false;
        for (i, (la, sa, pa)) in shapes.iter().enumerate() {
            for (lb, sb, pb) in &shapes[i + 1..] {
                if la != lb
                    && !is_allowed(*la, *lb)
                    && sa.aabb(pa).intersects(&sb.aabb(pb))
                    && exact::shapes_touch(sa, pa, sb, pb)
                {
                    exact = true;
                }
            }
        }
        exact_hits += exact as usize;
        assert!(
            !exact || cw.self_collides(&q, &mut sc),
            "missed a self contact at {q:?}"
        );
    }
    assert!(
        exact_hits > 20,
        "the sample should self-collide often: {exact_hits}"
    );
}

#[test]
fn object_held_inside_the_pot_does_not_touch_its_walls() {
    let s = kitchen();
    let mut st = s.state("easy-dual", None).expect("state");
    let pot = s.body_index("pot-body").expect("pot");
    // The chicken leg 2 cm above the pot's bottom, near its round wall (its box's corner 4 mm
    // from the wall), as a hand lowers it in: the capsule's fitted balls must not bulge out.
    let inside = st.poses[pot]
        * Pose::from_parts(
            Translation3::new(-0.015, -0.007, 0.03),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.7),
        );
    let hand_from_object = s.tool_pose(&st, 0).inverse() * inside;
    s.attach_with(&mut st, "left", "chicken-leg", hand_from_object)
        .expect("attach");
    let cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    let hits = cw.robot_collisions(&st.robot, &mut sc);
    assert!(hits.iter().all(|h| !h.by_held_object), "{hits:?}");
}

#[test]
fn what_rests_in_a_carried_pot_rides_along_and_is_set_down_with_it() {
    let s = kitchen();
    let mut st = s.state("obstacles-dual", None).expect("state");
    let pot = s.body_index("pot-body").expect("pot");
    let lid = s.body_index("pot-lid").expect("lid");
    let chicken = s.body_index("chicken-leg").expect("chicken");
    // The chicken leg into the pot (the lid is on it in this variant).
    st.poses[chicken] = st.poses[pot]
        * Pose::from_parts(
            Translation3::new(0.0, 0.0, 0.0101),
            UnitQuaternion::identity(),
        );
    let rel = |st: &WorldState, b: usize| s.body_pose(st, pot).inverse() * s.body_pose(st, b);
    let (lid_rel, chicken_rel) = (rel(&st, lid), rel(&st, chicken));
    let hand_from_pot = s.tool_pose(&st, 0).inverse() * st.poses[pot];
    s.attach_with(&mut st, "left", "pot-body", hand_from_pot)
        .expect("attach");
    let riders: Vec<usize> = st.held[0]
        .as_ref()
        .map(|h| h.riders.iter().map(|r| r.body).collect())
        .unwrap_or_default();
    assert!(
        riders.contains(&lid) && riders.contains(&chicken),
        "{riders:?}"
    );
    // The robot drives 1.5 m along the wall: pot, lid and chicken go with the hand.
    let b = s.robot.base_dofs;
    st.robot[b[1]] += 1.5;
    let moved = s.body_pose(&st, chicken).translation.vector;
    assert!((moved - st.poses[chicken].translation.vector).norm() > 1.4);
    let cw = CollisionWorld::new(&s, &st).expect("compile");
    let mut sc = cw.scratch();
    // Carried, the riders are part of the hand's load, never obstacles of their own.
    assert!(
        cw.robot_collisions(&st.robot, &mut sc)
            .iter()
            .all(|h| h.body != lid && h.body != chicken)
    );
    s.detach(&mut st, "left").expect("detach");
    for (b, before) in [(lid, lid_rel), (chicken, chicken_rel)] {
        let after = rel(&st, b);
        assert!((after.translation.vector - before.translation.vector).norm() < 1e-9);
    }
    assert!(
        (st.poses[pot].translation.y - 7.1).abs() < 0.2,
        "{:?}",
        st.poses[pot]
    );
}
