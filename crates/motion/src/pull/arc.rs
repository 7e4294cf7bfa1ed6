//! The arc of a pull: the hand on the handle while the joint turns from `from` to `to`, the
//! base following a share of a door's rotation, then off the handle and back to carry.

use rand_chacha::ChaCha8Rng;
use world::{Pose, Scene};

use super::{PULL_STEP, cancelled, tool_at};
use crate::config::{BaseConf, base_dofs};
use crate::env::Env;
use crate::failure::{Collided, PlanFailure, SampleFailure};
use crate::grasp::{Grasp, world_from_handle};
use crate::ik::{IkOptions, IkSolver};
use crate::manip::{ManipOptions, set_arm, set_gripper, with_gripper};
use crate::plan::{attachments, plan_arm};
use crate::trajectory::{DrivenJoint, Step, Trajectory, TrajectoryKind};

/// Shares of the door's rotation the base follows, in the order tried: a door's arc is
/// followed mostly by the base, a knob or the faucet (whose axis is not vertical, and whose
/// arc is a few centimetres) by the arm alone.
pub(super) fn follow_shares(
    scene: &Scene,
    st: &world::WorldState,
    joint: &str,
    from: f64,
    to: f64,
) -> Result<&'static [f64], SampleFailure> {
    let m = door_motion(scene, st, joint, from, to, 1.0)?;
    let vertical = m
        .rotation
        .axis()
        .is_some_and(|axis| axis.z.abs() > 1.0 - 1e-6);
    Ok(if vertical {
        &[0.75, 1.0, 0.5, 0.25, 0.0]
    } else {
        &[0.0]
    })
}

/// The rigid motion of the door from `from` to `share` of the way to `to`: a rotation about
/// its hinge (world frame, applied to world poses).
fn door_motion(
    scene: &Scene,
    st: &world::WorldState,
    joint: &str,
    from: f64,
    to: f64,
    share: f64,
) -> Result<Pose, SampleFailure> {
    let h0 = world_from_handle(scene, st, joint, from)?;
    let h = world_from_handle(scene, st, joint, from + share * (to - from))?;
    Ok(h * h0.inverse())
}

/// One pull arc to follow.
pub(super) struct Arc<'a> {
    pub(super) arm: usize,
    pub(super) joint: &'a str,
    pub(super) joint_dof: usize,
    pub(super) from: f64,
    pub(super) to: f64,
    pub(super) grasp: &'a Grasp,
    /// Share of the door's rotation the base follows.
    pub(super) share: f64,
}

/// The arc from the grasp in `grasped` (hand on the handle at `from`), then off the handle and
/// back to carry: the steps and the world after them.
pub(super) fn finish_pull(
    env: &mut Env,
    arc: &Arc,
    (solver, whole): (&IkSolver, &IkSolver),
    grasped: &world::WorldState,
    opts: &ManipOptions,
    rng: &mut ChaCha8Rng,
) -> Result<(Vec<Step>, world::WorldState), SampleFailure> {
    let scene = env.scene;
    let robot = &scene.robot;
    let Arc {
        arm,
        joint,
        joint_dof,
        from,
        to,
        grasp,
        share,
    } = *arc;
    let bdofs = base_dofs(scene);
    let dofs = robot.arms[arm].dofs.clone();
    let mut st = grasped.clone();
    let base0 = BaseConf::of(scene, &st);
    let n = (((to - from).abs() / PULL_STEP).ceil() as usize).max(8);
    let mut arc_dofs: Vec<usize> = bdofs.to_vec();
    arc_dofs.extend(&dofs);
    let snapshot = |q: &[f64]| arc_dofs.iter().map(|&d| q[d]).collect::<Vec<f64>>();
    let mut waypoints = vec![snapshot(&st.robot)];
    let mut values = vec![from];
    let local = IkOptions {
        use_torso: false,
        restarts: 0,
        iterations: 150,
        check_collisions: false,
        cancel: opts.ik.cancel.clone(),
        ..IkOptions::default()
    };
    let limits = *env.base_limits();
    let arc_start = st.clone();
    let yaw_sign = door_motion(scene, &st, joint, from, to, 1.0)?
        .rotation
        .axis()
        .map_or(0.0, |a| a.z.signum());
    for k in 1..=n {
        if cancelled(opts) {
            return Err(PlanFailure::Cancelled.into());
        }
        // Exactly `to` at the end (the interpolation may miss it by a rounding step).
        let f = k as f64 / n as f64;
        let v = if k == n { to } else { from + (to - from) * f };
        // The base where the share of the door's rotation so far takes it.
        if share > 0.0 {
            let m = door_motion(scene, &arc_start, joint, from, v, share)?;
            let p = m * Pose::translation(base0.x, base0.y, 0.0);
            let angle = m.rotation.angle();
            let b = BaseConf {
                x: p.translation.x,
                y: p.translation.y,
                yaw: base0.yaw + yaw_sign * angle,
                torso: base0.torso,
            };
            b.write(scene, &mut st.robot);
        }
        st.joints[joint_dof] = v;
        env.set_state(&st);
        let target = tool_at(scene, &st, joint, grasp, v)?;
        let mut next = st.robot.clone();
        let arm_only = solver.solve(&mut next, &target, &local, rng, |x| {
            if env.robot_valid(x) {
                Ok(())
            } else {
                Err(Collided::new())
            }
        });
        if arm_only.is_err() {
            next.clone_from(&st.robot);
            let body_opts = IkOptions {
                iterations: 400,
                ..local.clone()
            };
            if let Err(e) = whole.solve(&mut next, &target, &body_opts, rng, |_| Ok(())) {
                tracing::debug!("pull arc step {k}/{n} at {v}: {e}");
                return Err(e.into());
            }
            let b = BaseConf::of(
                scene,
                &world::WorldState {
                    robot: next.clone(),
                    ..st.clone()
                },
            );
            if !limits.contains(b.x, b.y) || !env.robot_valid(&next) {
                tracing::debug!(
                    "pull arc step {k}/{n}: base {b:?} in limits {} hits {:?}",
                    limits.contains(b.x, b.y),
                    env.obstacles(&next)
                );
                return Err(PlanFailure::NoPath {
                    iterations: k,
                    restarts: 0,
                    collided: env.collided(&next),
                }
                .into());
            }
        }
        st.robot = next;
        waypoints.push(snapshot(&st.robot));
        values.push(v);
    }
    let kind = if waypoints.iter().all(|w| {
        w[..4]
            .iter()
            .zip(&waypoints[0][..4])
            .all(|(a, b)| (a - b).abs() < 1e-9)
    }) {
        TrajectoryKind::Arm
    } else {
        TrajectoryKind::BaseArm
    };
    let mut t = Trajectory::new(scene, kind, &arc_dofs, waypoints, attachments(env));
    t.driven = Some(DrivenJoint {
        object: joint.to_string(),
        values,
    });
    let t = with_gripper(env, t, arm, &arc_start.robot);
    // Between waypoints both the robot and the door move: check the arc as the executor will.
    if let Err(v) = crate::validate::check_trajectory(env, &arc_start, &t, 0, &[]) {
        tracing::debug!("pull: dense check of the arc: {v}");
        let mut collided = Collided::new();
        if let crate::validate::Violation::Collision { names, .. } = &v {
            for n in names {
                if scene
                    .objects
                    .iter()
                    .any(|o| &o.name == n && (o.roles.movable || o.joint.is_some()))
                {
                    collided.add(n);
                }
            }
        }
        return Err(PlanFailure::NoPath {
            iterations: n,
            restarts: 0,
            collided,
        }
        .into());
    }
    let mut steps = vec![Step::Move(t)];

    // Release: back off along the approach, close the hand, back to carry.
    env.set_state(&st);
    let end_grasp = tool_at(scene, &st, joint, grasp, to)?;
    let back = end_grasp * Pose::translation(-grasp.pregrasp_offset, 0.0, 0.0);
    let mut q = st.robot.clone();
    let path = crate::manip::cartesian(env, solver, arm, &mut q, &back, opts.cartesian_step, rng)
        .inspect_err(|e| tracing::debug!("pull: off the handle: {e}"))?;
    let t = Trajectory::new(scene, TrajectoryKind::Arm, &dofs, path, attachments(env));
    steps.push(Step::Move(with_gripper(env, t, arm, &st.robot)));
    st.robot = q;
    set_gripper(env, &mut st.robot, arm, false);
    env.set_state(&st);
    let carry = env.carry(arm).to_vec();
    let t = plan_arm(env, arm, &carry, &opts.rrt, rng)
        .inspect_err(|e| tracing::debug!("pull: back to carry: {e}"))?;
    steps.push(Step::Move(with_gripper(env, t, arm, &st.robot)));
    set_arm(env, &mut st.robot, arm, &carry);
    Ok((steps, st))
}
