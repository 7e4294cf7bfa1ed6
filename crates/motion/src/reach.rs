//! Collision-aware IK and inverse reachability (where to stand to reach a grasp).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use world::collision::exact::{Placed, body_shapes, overlap};
use world::{LinkId, Pose};

use crate::config::BaseConf;
use crate::env::Env;
use crate::failure::{Collided, IkFailure, MotionError, SampleFailure};
use crate::grasp::{Grasp, hand_shapes};
use crate::ik::{IkOptions, IkSolver};

/// Inner and outer radius of the annulus the shoulder is placed in, around the grasp, metres
/// (horizontally). The outer radius is about the arm's reach: the furniture keeps the base
/// 0.35 m and more from what it reaches into, so the shoulder usually stands far out.
pub const REACH_ANNULUS: (f64, f64) = (0.25, 0.9);
/// Largest deviation of the base's heading from facing the target, radians.
pub const HEADING_NOISE: f64 = 0.3;
/// Base poses given to IK by one inverse-reachability call.
pub const REACH_ATTEMPTS: usize = 25;
/// Base poses drawn (most fail the cheap collision and reach tests before any IK).
pub const BASE_DRAWS: usize = 600;
/// Directions around the target probed for room for the base before drawing.
const OPEN_DIRECTIONS: usize = 16;
/// Distance of the shoulder from the target at which those directions are probed, metres.
const OPEN_RADIUS: f64 = 0.7;
/// Share of the draws made in those directions (the rest anywhere around the target).
pub(crate) const OPEN_BIAS: f64 = 0.8;

/// IK for arm `arm` to `world_from_tool` from the env's current robot configuration, rejecting
/// solutions in collision when `opts.check_collisions`. Returns the whole robot configuration.
pub fn ik(
    env: &mut Env,
    arm: usize,
    world_from_tool: &Pose,
    opts: &IkOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<f64>, IkFailure> {
    let solver = IkSolver::new(&env.scene.robot, arm, opts.use_torso)?;
    let mut q = env.state().robot.clone();
    ik_from(env, &solver, &mut q, world_from_tool, opts, rng)?;
    Ok(q)
}

/// [`ik`] with a given solver, seeded from (and writing into) `q`.
pub fn ik_from(
    env: &mut Env,
    solver: &IkSolver,
    q: &mut [f64],
    world_from_tool: &Pose,
    opts: &IkOptions,
    rng: &mut ChaCha8Rng,
) -> Result<(), IkFailure> {
    let check = opts.check_collisions;
    solver.solve(q, world_from_tool, opts, rng, |x| {
        if !check || env.robot_valid(x) {
            Ok(())
        } else {
            Err(env.collided(x))
        }
    })
}

/// A base conf from which an arm reaches a pre-grasp and a grasp, with both IK solutions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reach {
    /// Where the robot stands.
    pub base: BaseConf,
    /// Arm joint values at the pre-grasp.
    pub pregrasp: Vec<f64>,
    /// Arm joint values at the grasp.
    pub grasp: Vec<f64>,
}

/// Inverse reachability for `grasp` of an object (or handle) at `world_from_object`: see
/// [`sample_base_for`]. A movable object is left out of the check at the grasp itself
/// (the open hand closes around it); a handle is not.
pub fn sample_base_for_grasp(
    env: &mut Env,
    arm: usize,
    world_from_object: &Pose,
    grasp: &Grasp,
    rng: &mut ChaCha8Rng,
) -> Result<Reach, SampleFailure> {
    let o = env.scene.object(&grasp.object)?;
    let ignore = o.roles.movable.then_some(o.body);
    sample_base_for(
        env,
        arm,
        &grasp.world_from_pregrasp(world_from_object),
        &grasp.world_from_tool(world_from_object),
        ignore,
        rng,
    )
}

/// Inverse reachability: base confs in an annulus around the grasp, facing it, inside the base
/// limits and collision-free with the arms as they are, that admit collision-free IK for the
/// pre-grasp and the grasp (`ignore` is left out of the grasp check: the body being grasped).
pub fn sample_base_for(
    env: &mut Env,
    arm: usize,
    world_from_pregrasp: &Pose,
    world_from_grasp: &Pose,
    ignore: Option<usize>,
    rng: &mut ChaCha8Rng,
) -> Result<Reach, SampleFailure> {
    if let Some(collided) = hand_blocked(env, arm, world_from_pregrasp, world_from_grasp, ignore) {
        return Err(SampleFailure::Exhausted {
            what: "base pose reaching the grasp (the open hand alone is in collision)".into(),
            attempts: 0,
            collided,
        });
    }
    sample_base(
        env,
        arm,
        world_from_pregrasp,
        world_from_grasp,
        ignore,
        OPEN_BIAS,
        rng,
    )
}

/// What the open hand of `arm` alone touches at the pre-grasp or the grasp (`ignore` left
/// out at the grasp, as in [`sample_base_for`]), or `None` when it touches nothing.
///
/// The arm's IK checks the whole robot there with the same open hand, so a hand in
/// collision at either pose fails every base draw: a grasp approaching from a wall, or
/// through a neighbour, is then answered at once instead of after a full stance search.
/// What is touched is named as a stance search would name it (planning objects only).
fn hand_blocked(
    env: &Env,
    arm: usize,
    world_from_pregrasp: &Pose,
    world_from_grasp: &Pose,
    ignore: Option<usize>,
) -> Option<Collided> {
    hand_hits(env, arm, world_from_pregrasp, world_from_grasp, ignore).map(|(c, _)| c)
}

/// [`hand_blocked`], and whether a part of the scene that never moves (neither movable nor
/// articulated: a wall, a shelf, a cabinet's carcass) is among what the hand touches.
fn hand_hits(
    env: &Env,
    arm: usize,
    world_from_pregrasp: &Pose,
    world_from_grasp: &Pose,
    ignore: Option<usize>,
) -> Option<(Collided, bool)> {
    let scene = env.scene;
    let st = env.state();
    let hand = hand_shapes(scene, arm);
    if hand.is_empty() {
        return None;
    }
    let carried = scene.carried_bodies(st);
    let mut collided = Collided::new();
    let mut hit = false;
    let mut fixed = false;
    // What rides on the grasped object (a leg in the pot) is not tested at the grasp: the
    // planners decide about it with the whole arm.
    let riders: Vec<usize> = ignore
        .map(|b| scene.riders_of(st, b).into_iter().map(|r| r.body).collect())
        .unwrap_or_default();
    for (pose, skip) in [(world_from_pregrasp, None), (world_from_grasp, ignore)] {
        let placed: Vec<Placed> = hand.iter().map(|(l, s, p)| (*l, *s, pose * p)).collect();
        let mut bound = world::Aabb::empty();
        for (_, s, p) in &placed {
            bound = bound.merged(&s.aabb(p));
        }
        for body in 0..scene.bodies.len() {
            if Some(body) == skip
                || (skip.is_some() && riders.contains(&body))
                || carried.contains(&body)
                || !scene.body_aabb(st, body).intersects(&bound)
            {
                continue;
            }
            let shapes = body_shapes(scene, st, body);
            let mut links: Vec<LinkId> = overlap(&placed, &shapes)
                .into_iter()
                .map(|(_, l)| l)
                .collect();
            links.sort();
            links.dedup();
            for l in links {
                hit = true;
                let name = scene.collision_name(body, l);
                let planning = scene
                    .objects
                    .iter()
                    .any(|o| o.name == name && (o.roles.movable || o.joint.is_some()));
                if planning {
                    collided.add(name);
                } else {
                    fixed = true;
                }
            }
        }
    }
    hit.then_some((collided, fixed))
}

/// The order in which to try `grasps` of the object at `world_from_object`: first those
/// whose open hand (of arm 0; the hands are alike) touches nothing fixed at the pre-grasp or
/// the grasp, then the rest, each group in the given order.
///
/// A grasp approaching from a wall stays impossible whatever the plan moves, while a
/// grasp stopped by a door or a neighbour may work once that is out of the way. A
/// stream that tries the first few grasps then spends them on grasps that can work (the
/// diagonal side grasp through one open cabinet door, not the two that come through the
/// cabinet's back wall).
pub fn grasp_order(env: &Env, grasps: &[Grasp], world_from_object: &Pose) -> Vec<usize> {
    let ignore = grasps
        .first()
        .and_then(|g| env.scene.object(&g.object).ok())
        .filter(|o| o.roles.movable)
        .map(|o| o.body);
    let fixed: Vec<bool> = grasps
        .iter()
        .map(|g| {
            let (pre, at) = (
                g.world_from_pregrasp(world_from_object),
                g.world_from_tool(world_from_object),
            );
            hand_hits(env, 0, &pre, &at, ignore).is_some_and(|(_, f)| f)
        })
        .collect();
    let mut order: Vec<usize> = (0..grasps.len()).filter(|&i| !fixed[i]).collect();
    order.extend((0..grasps.len()).filter(|&i| fixed[i]));
    order
}

/// [`sample_base_for`] with the share of draws made in the open directions (`open_bias`, 0
/// for none): pulls want stances out of the way of what they move, which the directions open
/// at the start do not know about.
pub(crate) fn sample_base(
    env: &mut Env,
    arm: usize,
    world_from_pregrasp: &Pose,
    world_from_grasp: &Pose,
    ignore: Option<usize>,
    open_bias: f64,
    rng: &mut ChaCha8Rng,
) -> Result<Reach, SampleFailure> {
    let scene = env.scene;
    let robot = &scene.robot;
    if arm >= robot.arms.len() {
        return Err(MotionError::Input(format!("arm index {arm} does not exist")).into());
    }
    let solver = IkSolver::new(robot, arm, false)?;
    let torso_solver = IkSolver::new(robot, arm, true)?;
    let torso = robot.model.joint(robot.model.dofs[robot.torso_dof]);
    let target = world_from_grasp.translation.vector;
    let limits = *env.base_limits();
    let opts = IkOptions {
        use_torso: false,
        restarts: 6,
        ..IkOptions::default()
    };
    let mut collided = Collided::new();
    let start = env.state().robot.clone();
    let arm_dofs = robot.arms[arm].dofs.clone();
    // The shoulder in the base frame (x, y), at the base origin.
    let shoulder_offset = {
        let m = &robot.model;
        let mut q0 = start.clone();
        robot.set_base(&mut q0, 0.0, 0.0, 0.0);
        let j = m.joint(m.dofs[arm_dofs[1.min(arm_dofs.len() - 1)]]);
        let poses = m.forward_kinematics(&q0, &Pose::identity());
        (poses[j.parent.0] * j.parent_from_joint).translation.vector
    };
    let stance = |r: f64, a: f64, noise: f64| {
        let sx = target.x + r * a.cos();
        let sy = target.y + r * a.sin();
        let yaw = (target.y - sy).atan2(target.x - sx) + noise;
        let (s, c) = yaw.sin_cos();
        let x = sx - (c * shoulder_offset.x - s * shoulder_offset.y);
        let y = sy - (s * shoulder_offset.x + c * shoulder_offset.y);
        (x, y, yaw)
    };
    // Directions around the target where the base fits at all (furniture fills the others):
    // most draws go there, a few anywhere.
    let open: Vec<f64> = (0..if open_bias > 0.0 { OPEN_DIRECTIONS } else { 0 })
        .map(|k| k as f64 * std::f64::consts::TAU / OPEN_DIRECTIONS as f64)
        .filter(|&a| {
            let (x, y, yaw) = stance(OPEN_RADIUS, a, 0.0);
            if !limits.contains(x, y) {
                return false;
            }
            let mut q = start.clone();
            BaseConf {
                x,
                y,
                yaw,
                torso: torso.lower,
            }
            .write(scene, &mut q);
            let q = env.canonical(&q);
            env.robot_valid(&q)
        })
        .collect();
    let half_step = std::f64::consts::PI / OPEN_DIRECTIONS as f64;
    let mut tried = 0;
    for _ in 0..BASE_DRAWS {
        if tried >= REACH_ATTEMPTS {
            break;
        }
        // The annulus is around the arm's shoulder, not the base centre: the base stands back
        // and to the side so that the shoulder faces the target.
        // Uniform over the annulus' area: most free stances are near its outer edge.
        let (r0, r1) = REACH_ANNULUS;
        let r = (rng.random_range(0.0..1.0) * (r1 * r1 - r0 * r0) + r0 * r0).sqrt();
        let a = if !open.is_empty() && rng.random_range(0.0..1.0) < open_bias {
            open[rng.random_range(0..open.len())] + rng.random_range(-half_step..half_step)
        } else {
            rng.random_range(0.0..std::f64::consts::TAU)
        };
        let (x, y, yaw) = stance(r, a, rng.random_range(-HEADING_NOISE..HEADING_NOISE));
        if !limits.contains(x, y) {
            continue;
        }
        let base = BaseConf {
            x,
            y,
            yaw,
            torso: rng.random_range(torso.lower..=torso.upper),
        };
        let mut q = start.clone();
        base.write(scene, &mut q);
        // The manipulation starts with the arms at carry (or tucked when not used).
        let q = env.canonical(&q);
        if !env.robot_valid(&q) {
            collided.merge(&env.collided(&q));
            continue;
        }
        // A pick ends with the holding carry: with an empty hand the stance must fit both
        // carries (with a full one the empty carry comes after the release, planned then).
        if env.state().held.get(arm).is_some_and(|h| h.is_none()) {
            let mut other = q.clone();
            for (&d, &v) in arm_dofs.iter().zip(env.carry_holding(arm)) {
                other[d] = v;
            }
            if !env.robot_valid(&other) {
                collided.merge(&env.collided(&other));
                continue;
            }
        }
        // Reach filter before any IK: the tool must be within the arm's span of the shoulder.
        let shoulder = {
            let m = &robot.model;
            let j = m.joint(m.dofs[arm_dofs[0]]);
            let poses = m.forward_kinematics(&q, &Pose::identity());
            (poses[j.parent.0] * j.parent_from_joint).translation.vector
        };
        if (shoulder - target).norm() > 0.92 {
            continue;
        }
        tried += 1;
        let mut qp = q.clone();
        let a = &robot.arms[arm];
        for (&d, &v) in a.gripper_dofs.iter().zip(&a.gripper_open) {
            qp[d] = v;
        }
        // The torso joins the pre-grasp IK; the stance keeps the height it finds.
        if let Err(e) = ik_from(env, &torso_solver, &mut qp, world_from_pregrasp, &opts, rng) {
            tracing::trace!("pre-grasp IK from {base:?}: {e}");
            collided.merge(&e.collided());
            continue;
        }
        let mut qg = qp.clone();
        let local = IkOptions {
            restarts: 2,
            ..opts.clone()
        };
        if let Some(b) = ignore {
            env.set_ignored(b, true);
        }
        let g = ik_from(env, &solver, &mut qg, world_from_grasp, &local, rng);
        if let Some(b) = ignore {
            env.set_ignored(b, false);
        }
        if let Err(e) = g {
            tracing::trace!("grasp IK from {base:?}: {e}");
            collided.merge(&e.collided());
            continue;
        }
        let base = BaseConf {
            torso: qg[robot.torso_dof],
            ..base
        };
        return Ok(Reach {
            base,
            pregrasp: arm_dofs.iter().map(|&d| qp[d]).collect(),
            grasp: arm_dofs.iter().map(|&d| qg[d]).collect(),
        });
    }
    Err(SampleFailure::Exhausted {
        what: "base pose reaching the grasp".into(),
        attempts: tried,
        collided,
    })
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;
    use crate::grasp::grasps;
    use crate::testutil::kitchen;

    #[test]
    fn a_hand_in_collision_fails_at_once_and_no_stance_would_have_reached() {
        let scene = kitchen();
        let st = scene.state("easy-single", Some(1)).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let shaker = scene.body_index("salt-shaker").expect("shaker");
        let w = scene.body_pose(&st, shaker);
        let mut blocked = 0;
        let mut clear = 0;
        for (i, g) in grasps(&scene, "salt-shaker")
            .expect("grasps")
            .iter()
            .enumerate()
        {
            let (pre, at) = (g.world_from_pregrasp(&w), g.world_from_tool(&w));
            if hand_blocked(&env, 0, &pre, &at, Some(shaker)).is_none() {
                clear += 1;
                continue;
            }
            blocked += 1;
            let mut rng = ChaCha8Rng::seed_from_u64(i as u64);
            let r = sample_base_for_grasp(&mut env, 0, &w, g, &mut rng);
            assert!(
                matches!(r, Err(SampleFailure::Exhausted { attempts: 0, .. })),
                "{r:?}"
            );
            // The full search (without the hand check) finds no stance either.
            let full = sample_base(&mut env, 0, &pre, &at, Some(shaker), OPEN_BIAS, &mut rng);
            assert!(
                full.is_err(),
                "grasp {i}: the hand check rejected a reachable grasp"
            );
        }
        // The shaker stands in the cabinet: grasps from the back wall or through the pepper
        // shaker beside it are blocked, grasps from the open front are not.
        assert!(blocked > 0 && clear > 0, "{blocked} blocked, {clear} clear");
    }

    #[test]
    fn grasps_through_a_fixed_wall_come_last_and_reach_nothing_even_with_the_doors_open() {
        let scene = kitchen();
        let mut st = scene.state("easy-single", Some(1)).expect("state");
        // Both cabinet doors fully open: only the fixed scene can still stop a grasp.
        for door in ["cabinet-left-door", "cabinet-right-door"] {
            let j = scene.object(door).expect("door").joint.expect("joint");
            st.joints[j.dof] = j.open;
        }
        let mut env = Env::new(&scene, &st).expect("env");
        let shaker = scene.body_index("salt-shaker").expect("shaker");
        let w = scene.body_pose(&st, shaker);
        let all = grasps(&scene, "salt-shaker").expect("grasps");
        let order = grasp_order(&env, &all, &w);
        let mut sorted = order.clone();
        sorted.sort();
        assert_eq!(
            sorted,
            (0..all.len()).collect::<Vec<_>>(),
            "not a permutation"
        );
        let fixed: Vec<bool> = order
            .iter()
            .map(|&i| {
                let g = &all[i];
                let (pre, at) = (g.world_from_pregrasp(&w), g.world_from_tool(&w));
                hand_hits(&env, 0, &pre, &at, Some(shaker)).is_some_and(|(_, f)| f)
            })
            .collect();
        let first_fixed = fixed
            .iter()
            .position(|&f| f)
            .expect("the back wall stops some");
        assert!(first_fixed > 0, "every grasp is stopped by the fixed scene");
        assert!(fixed[first_fixed..].iter().all(|&f| f), "{fixed:?}");
        for &i in &order[first_fixed..] {
            let mut rng = ChaCha8Rng::seed_from_u64(i as u64);
            let (pre, at) = (all[i].world_from_pregrasp(&w), all[i].world_from_tool(&w));
            let full = sample_base(&mut env, 0, &pre, &at, Some(shaker), OPEN_BIAS, &mut rng);
            assert!(
                full.is_err(),
                "grasp {i} was put last but reaches the shaker"
            );
        }
    }
}
