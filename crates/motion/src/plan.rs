//! Collision-free joint-space motions: one arm, the base (with the torso), or base and arm,
//! by RRT-Connect against the [`Env`]'s checker, held objects moving with their hands.
//!
//! Tree edges are checked every 2° of any revolute joint and every 1 cm of base translation or
//! torso lift (see [`crate::space`]), whichever comes first; the returned path again every
//! 1° / 5 mm, as the executor's validator does.

use rand_chacha::ChaCha8Rng;

use crate::config::{BaseConf, arm_space, base_arm_space, base_dofs, base_space};
use crate::env::Env;
use crate::failure::{Collided, MotionError, PlanFailure};
use crate::rrt::{RrtOptions, RrtStats};
use crate::space::JointSpace;
use crate::trajectory::{Attachment, Trajectory, TrajectoryKind};

/// What the hands of the env's state hold, as trajectory attachments.
pub fn attachments(env: &Env) -> Vec<Attachment> {
    let scene = env.scene;
    env.state()
        .held
        .iter()
        .enumerate()
        .filter_map(|(arm, h)| {
            let h = h.as_ref()?;
            Some(Attachment {
                arm: scene.robot.arms[arm].name.clone(),
                object: scene
                    .movable_of_body(h.body)
                    .map_or_else(|| scene.bodies[h.body].name.clone(), |o| o.name.clone()),
                hand_from_object: h.hand_from_object,
            })
        })
        .collect()
}

/// Plans `dofs` from their values in the env's state to `goal` within `space`.
pub fn plan_dofs(
    env: &mut Env,
    kind: TrajectoryKind,
    dofs: &[usize],
    space: &JointSpace,
    goal: &[f64],
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<(Trajectory, RrtStats), PlanFailure> {
    if goal.len() != dofs.len() || space.dim() != dofs.len() {
        return Err(MotionError::Input(format!(
            "goal has {} values for {} joints",
            goal.len(),
            dofs.len()
        ))
        .into());
    }
    let full = env.state().robot.clone();
    let start: Vec<f64> = dofs.iter().map(|&d| full[d]).collect();
    env.set_buffer(&full);
    if !space.within_limits(goal) {
        return Err(PlanFailure::InvalidGoal {
            collided: Collided::new(),
        });
    }
    if !env.sub_valid(dofs, &start) {
        let q = with(&full, dofs, &start);
        return Err(PlanFailure::InvalidStart {
            collided: env.collided(&q),
        });
    }
    if !env.sub_valid(dofs, goal) {
        let q = with(&full, dofs, goal);
        tracing::debug!("motion goal hits {:?}", env.obstacles(&q));
        return Err(PlanFailure::InvalidGoal {
            collided: env.collided(&q),
        });
    }
    let mut rrt = std::mem::take(&mut env.rrt);
    let mut blocked = Collided::new();
    let mut result = None;
    // The executor's validator checks every edge at j / 2n (n = the edge's coarse intervals).
    // Tree edges were checked at k / n, but shortcutting splits edges, and a piece of an old
    // edge was checked on the old edge's lattice, not its own: so the returned path gets the
    // validator's own check (its points include k / n), and a path that fails is planned
    // again.
    for _ in 0..FINE_RETRIES {
        // The start was checked in full: the tree tests only the parts that move.
        match rrt.plan(space, &start, goal, opts, rng, &mut |x| {
            env.sub_moving_valid(dofs, x)
        }) {
            Ok((path, stats)) => {
                let t = Trajectory::new(env.scene, kind, dofs, path.clone(), attachments(env));
                let state = env.state().clone();
                let r = crate::validate::check_trajectory(env, &state, &t, 0, None);
                if env.state() != &state {
                    env.set_state(&state);
                }
                env.set_buffer(&full);
                match r {
                    Ok(()) => {
                        result = Some(Ok((path, stats)));
                        break;
                    }
                    Err(crate::validate::Violation::Collision { names, .. }) => {
                        for n in &names {
                            if env
                                .scene
                                .objects
                                .iter()
                                .any(|o| &o.name == n && (o.roles.movable || o.joint.is_some()))
                            {
                                blocked.add(n);
                            }
                        }
                    }
                    Err(v) => {
                        tracing::debug!("planned path fails the dense check: {v}");
                    }
                }
            }
            Err(f) => {
                result = Some(Err(f));
                break;
            }
        }
    }
    env.rrt = rrt;
    match result {
        Some(Ok((path, stats))) => {
            tracing::trace!("planned {stats:?}, {} waypoints", path.len());
            let attached = attachments(env);
            Ok((
                Trajectory::new(env.scene, kind, dofs, path, attached),
                stats,
            ))
        }
        Some(Err(f)) => {
            let mut collided = blocked;
            for x in &f.invalid {
                collided.merge(&env.collided(&with(&full, dofs, x)));
            }
            Err(PlanFailure::NoPath {
                iterations: f.stats.iterations,
                restarts: f.stats.restarts,
                collided,
            })
        }
        None => Err(PlanFailure::NoPath {
            iterations: 0,
            restarts: FINE_RETRIES,
            collided: blocked,
        }),
    }
}

/// Plans tried when returned paths keep failing the fine check.
const FINE_RETRIES: usize = 3;

/// `q` with `dofs` set to `values`.
pub(crate) fn with(q: &[f64], dofs: &[usize], values: &[f64]) -> Vec<f64> {
    let mut out = q.to_vec();
    for (&d, &v) in dofs.iter().zip(values) {
        out[d] = v;
    }
    out
}

/// Moves arm `arm` to `goal` (its joint values), the rest of the robot still.
pub fn plan_arm(
    env: &mut Env,
    arm: usize,
    goal: &[f64],
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Trajectory, PlanFailure> {
    let a = env
        .scene
        .robot
        .arms
        .get(arm)
        .ok_or_else(|| MotionError::Input(format!("arm index {arm} does not exist")))?;
    let dofs = a.dofs.clone();
    let space = arm_space(env.scene, arm);
    plan_dofs(env, TrajectoryKind::Arm, &dofs, &space, goal, opts, rng).map(|r| r.0)
}

/// Moves the base (and torso) to `goal`, the arms still.
pub fn plan_base(
    env: &mut Env,
    goal: &BaseConf,
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Trajectory, PlanFailure> {
    let dofs = base_dofs(env.scene);
    let space = base_space(env.scene, env.base_limits());
    let mut g = goal.values();
    // Yaw: the equivalent angle nearest the start, so the base turns the short way.
    let yaw0 = env.state().robot[dofs[2]];
    g[2] = crate::ik::nearest_angle(g[2], yaw0);
    plan_dofs(env, TrajectoryKind::Base, &dofs, &space, &g, opts, rng).map(|r| r.0)
}

/// Moves base, torso and arm `arm` together to (`goal_base`, `goal_arm`).
pub fn plan_base_arm(
    env: &mut Env,
    arm: usize,
    goal_base: &BaseConf,
    goal_arm: &[f64],
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Trajectory, PlanFailure> {
    let a = env
        .scene
        .robot
        .arms
        .get(arm)
        .ok_or_else(|| MotionError::Input(format!("arm index {arm} does not exist")))?;
    let mut dofs = base_dofs(env.scene).to_vec();
    dofs.extend(&a.dofs);
    let space = base_arm_space(env.scene, arm, env.base_limits());
    let mut goal = goal_base.values().to_vec();
    goal[2] = crate::ik::nearest_angle(goal[2], env.state().robot[dofs[2]]);
    goal.extend_from_slice(goal_arm);
    plan_dofs(
        env,
        TrajectoryKind::BaseArm,
        &dofs,
        &space,
        &goal,
        opts,
        rng,
    )
    .map(|r| r.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;
    use rand::SeedableRng;

    #[test]
    fn base_moves_from_the_sink_to_the_stove_and_back() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let start = BaseConf::of(&scene, &st);
        let goal = BaseConf {
            x: 1.3,
            y: 8.2,
            yaw: std::f64::consts::PI,
            torso: 0.25,
        };
        let t = plan_base(&mut env, &goal, &RrtOptions::default(), &mut rng).expect("plan");
        assert_eq!(t.start(), start.values().as_slice());
        assert!((t.end()[1] - 8.2).abs() < 1e-12);
        let mut st2 = st.clone();
        t.apply(&scene, &mut st2).expect("apply");
        assert!((BaseConf::of(&scene, &st2).y - 8.2).abs() < 1e-12);
    }

    #[test]
    fn base_into_the_counter_is_an_invalid_goal_naming_nothing_movable() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let goal = BaseConf {
            x: 0.4,
            y: 6.4,
            yaw: 0.0,
            torso: 0.2,
        };
        match plan_base(&mut env, &goal, &RrtOptions::default(), &mut rng) {
            Err(PlanFailure::InvalidGoal { collided }) => assert!(collided.is_empty()),
            other => panic!("expected InvalidGoal, got {other:?}"),
        }
    }

    #[test]
    fn arm_reaches_carry_from_tucked() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let carry = env.carry(0).to_vec();
        let t = plan_arm(&mut env, 0, &carry, &RrtOptions::default(), &mut rng).expect("plan");
        assert_eq!(t.end(), carry.as_slice());
        assert_eq!(t.kind, TrajectoryKind::Arm);
    }
}
