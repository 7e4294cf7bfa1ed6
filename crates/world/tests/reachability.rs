//! Every planning object is reachable by the PR2 with its real joint limits from some base
//! pose in front of it, without touching the kitchen: a damped-least-squares IK over the arm
//! and torso (position + approach axis) from a grid of base poses, checked by the compiled
//! checker. This guards the layout: heights and distances that a motion planner relies on.

use std::path::PathBuf;

use nalgebra::{DVector, Vector3};
use world::kinematics::{CompiledFk, Rt, jacobian};
use world::{CollisionWorld, Scene, Vec3, WorldState};

fn kitchen() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    Scene::load(p).expect("scene")
}

struct Target {
    what: &'static str,
    point: Vec3,
    /// Tool x axis (the approach direction of the gripper).
    approach: Vec3,
    /// Tool z axis (the fingers open along tool y, perpendicular to both).
    normal: Vec3,
    ignore: Option<&'static str>,
}

fn side() -> (Vec3, Vec3) {
    (Vector3::new(-1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 1.0))
}

fn top() -> (Vec3, Vec3) {
    (Vector3::new(0.0, 0.0, -1.0), Vector3::new(1.0, 0.0, 0.0))
}

fn top_turned() -> (Vec3, Vec3) {
    (Vector3::new(0.0, 0.0, -1.0), Vector3::new(0.0, 1.0, 0.0))
}

fn target(
    what: &'static str,
    point: Vec3,
    (approach, normal): (Vec3, Vec3),
    ignore: Option<&'static str>,
) -> Target {
    Target {
        what,
        point,
        approach,
        normal,
        ignore,
    }
}

/// A grasp from the side (tool pointing -x, 4 cm short of the object's centre) or from the
/// top (tool pointing down, 3 cm above the object's top): either will do.
fn grasps(what: &'static str, scene: &Scene, st: &WorldState, body: &'static str) -> Vec<Target> {
    let b = scene.body_aabb(st, scene.body_index(body).expect("body"));
    let c = b.center().coords;
    let above = Vector3::new(c.x, c.y, b.max.z + 0.03);
    vec![
        target(what, c + Vector3::new(0.04, 0.0, 0.0), side(), Some(body)),
        target(what, above, top(), Some(body)),
        target(what, above, top_turned(), Some(body)),
    ]
}

/// Solves for tool position = `point` and tool x axis = `approach` over `dofs`.
fn ik(scene: &Scene, fk: &CompiledFk, q0: &[f64], arm: usize, t: &Target) -> Option<Vec<f64>> {
    let robot = &scene.robot;
    let a = &robot.arms[arm];
    let mut dofs = a.dofs.clone();
    dofs.push(robot.torso_dof);
    let mut q = q0.to_vec();
    let mut scratch = Vec::new();
    let mut links = vec![Rt::identity(); fk.link_count()];
    for _ in 0..300 {
        fk.compute(&q, &Rt::identity(), &mut links);
        let tool = links[a.tool.0];
        let x = tool.r.column(0).into_owned();
        let z = tool.r.column(2).into_owned();
        let ep = t.point - tool.t;
        let ea = x.cross(&t.approach) + z.cross(&t.normal);
        if ep.norm() < 0.005 && ea.norm() < 0.03 {
            return Some(q);
        }
        let j = jacobian(
            &robot.model,
            fk,
            &q,
            &Rt::identity(),
            a.tool,
            &dofs,
            &mut scratch,
        );
        let mut e = DVector::zeros(6);
        e.fixed_rows_mut::<3>(0).copy_from(&ep);
        e.fixed_rows_mut::<3>(3).copy_from(&(ea * 0.5));
        let jt = j.transpose();
        let damp = 0.02;
        let m = &j * &jt + nalgebra::DMatrix::identity(6, 6) * damp;
        let dq = jt * m.lu().solve(&e)?;
        let step = dq.norm().min(0.3) / dq.norm().max(1e-12);
        for (k, &d) in dofs.iter().enumerate() {
            let jn = robot.model.joint(robot.model.dofs[d]);
            q[d] = (q[d] + dq[k] * step).clamp(jn.lower, jn.upper);
        }
    }
    None
}

fn reachable(scene: &Scene, st: &WorldState, t: &Target) -> Option<(usize, Vec<f64>)> {
    let mut cw = CollisionWorld::new(scene, st).expect("checker");
    if let Some(name) = t.ignore {
        cw.set_ignored(scene.body_index(name).expect("body"), true);
    }
    let mut sc = cw.scratch();
    let fk = CompiledFk::new(&scene.robot.model);
    let robot = &scene.robot;
    let seeds: Vec<Vec<f64>> = {
        let tucked = st.robot.clone();
        let mut forward = st.robot.clone();
        for arm in &robot.arms {
            for (d, v) in arm.dofs.iter().zip([0.0, 0.3, 0.0, -1.2, 0.0, -0.6, 0.0]) {
                forward[*d] =
                    if arm.name == "right" && [0usize, 2, 4, 6].contains(&(d - arm.dofs[0])) {
                        -v
                    } else {
                        v
                    };
            }
        }
        let mut all = vec![forward, tucked];
        let mut state = 0x9e3779b97f4a7c15u64;
        for _ in 0..4 {
            let mut q = st.robot.clone();
            for arm in &robot.arms {
                for &d in &arm.dofs {
                    let j = robot.model.joint(robot.model.dofs[d]);
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                    let (lo, hi) = if j.lower.is_finite() {
                        (j.lower, j.upper)
                    } else {
                        (-3.1, 3.1)
                    };
                    q[d] = lo + (hi - lo) * u;
                }
            }
            all.push(q);
        }
        all
    };
    for arm in 0..robot.arms.len() {
        for dx in [1.0, 1.1, 1.2, 1.3, 1.4, 1.5] {
            for dy in [-0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4] {
                for seed in &seeds {
                    let mut q0 = seed.clone();
                    // Face the wall (-x); base centre dx in front of the wall.
                    robot.set_base(&mut q0, dx, t.point.y + dy, std::f64::consts::PI);
                    if cw.robot_collides(&q0, &mut sc) {
                        continue;
                    }
                    if let Some(q) = ik(scene, &fk, &q0, arm, t) {
                        let env = cw.robot_collides(&q, &mut sc);
                        let own = cw.self_collides(&q, &mut sc);
                        if !env && !own {
                            return Some((arm, q));
                        }
                        if std::env::var_os("REACH_DEBUG").is_some() {
                            let hits: Vec<String> = cw
                                .robot_collisions(&q, &mut sc)
                                .iter()
                                .map(|h| {
                                    format!(
                                        "{}:{}/{}",
                                        robot.model.link(h.robot_link).name,
                                        h.name,
                                        scene.bodies[h.body].model.link(h.link).name
                                    )
                                })
                                .collect();
                            let own: Vec<String> = cw
                                .self_collisions(&q, &mut sc)
                                .iter()
                                .map(|(a, b)| {
                                    format!(
                                        "{}-{}",
                                        robot.model.link(*a).name,
                                        robot.model.link(*b).name
                                    )
                                })
                                .collect();
                            eprintln!(
                                "{} arm {arm} base ({dx},{dy}): env {hits:?} self {own:?}",
                                t.what
                            );
                        }
                    }
                }
            }
        }
    }
    None
}

fn centre(scene: &Scene, st: &WorldState, body: &str) -> Vec3 {
    scene
        .body_aabb(st, scene.body_index(body).expect("body"))
        .center()
        .coords
}

fn link_centre(scene: &Scene, st: &WorldState, object: &str) -> Vec3 {
    let o = scene.object(object).expect("object");
    let m = &scene.bodies[o.body].model;
    let poses = scene.link_poses(st, o.body);
    let l = match o.joint {
        Some(j) => j.handle,
        None => o.link,
    };
    let b = m
        .link(l)
        .collisions
        .iter()
        .fold(world::Aabb::empty(), |acc, s| {
            acc.merged(&s.shape.aabb(&(poses[l.0] * s.link_from_shape)))
        });
    b.center().coords
}

/// Just in front of the faucet handle's lever tip.
fn lever_tip(scene: &Scene, st: &WorldState) -> Vec3 {
    let o = scene.object("faucet-handle").expect("faucet");
    let m = &scene.bodies[o.body].model;
    let poses = scene.link_poses(st, o.body);
    let l = o.joint.expect("joint").handle;
    let b = m
        .link(l)
        .collisions
        .iter()
        .fold(world::Aabb::empty(), |acc, s| {
            acc.merged(&s.shape.aabb(&(poses[l.0] * s.link_from_shape)))
        });
    Vector3::new(b.max.x + 0.02, b.center().y, b.max.z - 0.0075)
}

#[test]
fn every_planning_object_is_reachable() {
    let s = kitchen();
    let easy = s.state("easy-dual", None).expect("easy");
    let hard = s.state("obstacles-dual", None).expect("obstacles");
    let back = |p: Vec3, d: f64| p + Vector3::new(d, 0.0, 0.0);
    let up = |p: Vec3, d: f64| p + Vector3::new(0.0, 0.0, d);
    let pot = centre(&s, &easy, "pot-body");
    let mut cases: Vec<(&WorldState, Vec<Target>)> = vec![
        (
            &easy,
            grasps("chicken-leg on the fridge shelf", &s, &easy, "chicken-leg"),
        ),
        (
            &easy,
            grasps("salt-shaker in the cabinet", &s, &easy, "salt-shaker"),
        ),
        (
            &easy,
            grasps("pepper-shaker in the cabinet", &s, &easy, "pepper-shaker"),
        ),
    ];
    let single: Vec<(&WorldState, Target)> = vec![
        (
            &easy,
            target(
                "pot-body rim in the sink (top)",
                up(pot + Vector3::new(0.0, 0.12, 0.0), 0.12),
                top(),
                Some("pot-body"),
            ),
        ),
        (
            &hard,
            target(
                "pot-lid on the pot (top)",
                up(centre(&s, &hard, "pot-lid"), 0.08),
                top(),
                Some("pot-lid"),
            ),
        ),
        (
            &easy,
            target(
                "pot-lid on the left counter (top)",
                up(centre(&s, &easy, "pot-lid"), 0.08),
                top(),
                Some("pot-lid"),
            ),
        ),
        (
            &easy,
            target("into the pot (top)", up(pot, 0.2), top(), None),
        ),
        (
            &hard,
            target(
                "fridge-door handle",
                back(link_centre(&s, &hard, "fridge-door"), 0.04),
                side(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "cabinet-left-door handle",
                back(link_centre(&s, &hard, "cabinet-left-door"), 0.04),
                side(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "cabinet-right-door handle",
                back(link_centre(&s, &hard, "cabinet-right-door"), 0.04),
                side(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "left-knob",
                back(link_centre(&s, &hard, "left-knob"), 0.05),
                side(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "right-knob",
                back(link_centre(&s, &hard, "right-knob"), 0.05),
                side(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "faucet-handle lever (side)",
                lever_tip(&s, &hard),
                side(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "above the left-stove",
                up(link_centre(&s, &hard, "left-stove"), 0.25),
                top(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "above the right-stove",
                up(link_centre(&s, &hard, "right-stove"), 0.25),
                top(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "above the left-counter",
                up(link_centre(&s, &hard, "left-counter"), 0.15),
                top(),
                None,
            ),
        ),
        (
            &hard,
            target(
                "above the right-counter",
                up(link_centre(&s, &hard, "right-counter"), 0.15),
                top(),
                None,
            ),
        ),
    ];
    cases.extend(single.into_iter().map(|(st, t)| (st, vec![t])));
    let mut failed = Vec::new();
    for (st, options) in &cases {
        match options
            .iter()
            .find_map(|t| reachable(&s, st, t).map(|r| (t, r)))
        {
            Some((t, (arm, q))) => {
                let b = s.robot.base_dofs;
                println!(
                    "{:40} {} arm, approach {:?}, base ({:.2}, {:.2}), torso {:.2}",
                    t.what,
                    s.robot.arms[arm].name,
                    t.approach.as_slice(),
                    q[b[0]],
                    q[b[1]],
                    q[s.robot.torso_dof]
                );
            }
            None => failed.push(options[0].what),
        }
    }
    assert!(failed.is_empty(), "not reachable: {failed:?}");
}
