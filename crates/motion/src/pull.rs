//! Articulated motions: target positions for opening and closing joints, and the pull that
//! moves a door, knob or faucet handle with the hand on its handle (the domain's one
//! grasp–pull–release action). The base follows a share of a door's rotation about its hinge
//! (the arm alone cannot follow a wide door's arc and still let go of the handle at the end);
//! knobs and the faucet handle are turned by the arm alone.
//!
//! The hand stays open around the handle while it pulls (a hook grasp): closing the fingers
//! on a bar would only put them inside it in this geometric world.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use world::{JointSemantic, Pose, Scene};

use crate::config::{BaseConf, base_dofs};
use crate::env::Env;
use crate::failure::{Collided, MotionError, PlanFailure, SampleFailure};
use crate::grasp::{Grasp, world_from_handle};
use crate::ik::{IkOptions, IkSolver};
use crate::manip::{ManipOptions, arm_of, set_arm, set_gripper, with_gripper};
use crate::plan::{attachments, plan_arm};
use crate::reach::{ik_from, sample_base};
use crate::trajectory::{DrivenJoint, Sequence, Step, Trajectory, TrajectoryKind};

/// Fraction of a joint's range from closed from which it counts as open (turned on): world's
/// threshold, so `IsOpenedPosition` and world's `OpenedJoint` relation agree.
pub const OPEN_FRACTION: f64 = world::relations::OPEN_FRACTION;
/// Stances a pull tries.
const PULL_STANCES: usize = 3;
/// Largest joint change between two waypoints of a pull: 1.5°.
pub const PULL_STEP: f64 = 1.5 * std::f64::consts::PI / 180.0;

/// (closed, open) positions and the kind of an articulated object.
fn joint_range(scene: &Scene, joint: &str) -> Result<(f64, f64, JointSemantic), SampleFailure> {
    let o = scene.object(joint)?;
    let r = o.joint.ok_or_else(|| {
        SampleFailure::NotApplicable(format!("`{joint}` is not an articulated object"))
    })?;
    Ok((r.closed, r.open, r.kind))
}

/// True when `value` counts as open (at least a quarter of the way from closed), as world's
/// `OpenedJoint` / `TurnedOn` relations read it.
pub fn is_open(scene: &Scene, joint: &str, value: f64) -> Result<bool, SampleFailure> {
    let (closed, open, _) = joint_range(scene, joint)?;
    Ok((value - closed) / (open - closed) >= OPEN_FRACTION)
}

/// True when `value` counts as closed (less than a quarter of the way open), as world's
/// `ClosedJoint` / `TurnedOff` relations read it.
pub fn is_closed(scene: &Scene, joint: &str, value: f64) -> Result<bool, SampleFailure> {
    Ok(!is_open(scene, joint, value)?)
}

/// An open position for `joint` reached from `from` (the `sample-joint-open` stream).
///
/// Doors open wide (70–100 % of their range) so the robot can reach past them. Knobs and the
/// faucet handle turn just past the on threshold (26–30 % of the range): a handle turned far
/// cannot be turned back by the same pull (the faucet pitfall of the published system).
pub fn joint_open_target(
    scene: &Scene,
    joint: &str,
    from: f64,
    rng: &mut ChaCha8Rng,
) -> Result<f64, SampleFailure> {
    let (closed, open, kind) = joint_range(scene, joint)?;
    let (lo, hi): (f64, f64) = match kind {
        // A wide door (the fridge's) half open and more: enough to reach in, and the shorter
        // arc keeps the base and the arm out of its way far more often than a full swing does.
        // A narrow one (the cabinet's) opens wide: half open, it is in the way of the reach,
        // and at 70 % it still left no stance for a one-armed reach to the salt shaker behind
        // it (obstacles-single seed 11 of `bench subgoals`).
        JointSemantic::Door if handle_radius(scene, joint) > WIDE_DOOR => (0.5, 0.85),
        JointSemantic::Door => (0.85, 1.0),
        JointSemantic::Knob | JointSemantic::Faucet => (0.26, 0.3),
    };
    let f0 = (from - closed) / (open - closed);
    // Opening moves away from closed: at least a little past where it is.
    let lo = lo.max(f0 + 0.05).min(1.0);
    let hi = hi.max(lo);
    let f = if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    };
    Ok(closed + f * (open - closed))
}

/// Handle-to-hinge distance above which a door counts as wide, metres.
const WIDE_DOOR: f64 = 0.5;

/// Horizontal distance of `joint`'s handle from its axis (0 when unknown).
fn handle_radius(scene: &Scene, joint: &str) -> f64 {
    let Ok(o) = scene.object(joint) else {
        return 0.0;
    };
    let Some(role) = o.joint else {
        return 0.0;
    };
    let m = &scene.bodies[o.body].model;
    let child = m.joint(role.joint).child;
    let Some(p) = m.relative_pose(&m.zero_configuration(), child, role.handle) else {
        return 0.0;
    };
    // The handle link may sit at the door's origin with its shape offset: use the shape.
    let shape = m
        .link(role.handle)
        .collisions
        .first()
        .map_or_else(Pose::identity, |c| c.link_from_shape);
    (p * shape).translation.vector.xy().norm()
}

/// The closed position of `joint` (the `sample-joint-closed` stream).
pub fn joint_closed_target(scene: &Scene, joint: &str) -> Result<f64, SampleFailure> {
    Ok(joint_range(scene, joint)?.0)
}

/// A planned pull.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PullPlan {
    /// The arm used.
    pub arm: String,
    /// Where the robot stands when it grasps the handle.
    pub base_start: BaseConf,
    /// Where it stands when it lets go.
    pub base_end: BaseConf,
    /// The robot configuration it starts from (at `base_start`, arms canonical).
    pub start: Vec<f64>,
    /// Carry → pre-grasp → grasp → along the arc → release → carry.
    pub sequence: Sequence,
    /// The world after it.
    pub end: world::WorldState,
}

/// Pulls (or turns) `joint` from `from` to `to` with arm `arm` holding `grasp` (a handle
/// grasp); samples where to stand.
pub fn plan_pull(
    env: &mut Env,
    arm: usize,
    joint: &str,
    from: f64,
    to: f64,
    grasp: &Grasp,
    rng: &mut ChaCha8Rng,
) -> Result<PullPlan, SampleFailure> {
    let opts = ManipOptions::default();
    plan_pull_with(env, arm, joint, from, to, grasp, &opts, rng)
}

/// [`plan_pull`] with the settings of its IK and motions: their cancel flags
/// ([`crate::RrtOptions::cancel`], [`crate::IkOptions::cancel`]) also stop the pull, looked
/// at before each stance, each share of the door's rotation the base follows and each step of
/// the arc (it then fails with [`PlanFailure::Cancelled`]).
#[allow(clippy::too_many_arguments)] // plan_pull's arguments and the settings
pub fn plan_pull_with(
    env: &mut Env,
    arm: usize,
    joint: &str,
    from: f64,
    to: f64,
    grasp: &Grasp,
    opts: &ManipOptions,
    rng: &mut ChaCha8Rng,
) -> Result<PullPlan, SampleFailure> {
    let scene = env.scene;
    let o = scene.object(joint)?;
    let role = o.joint.ok_or_else(|| {
        SampleFailure::NotApplicable(format!("`{joint}` is not an articulated object"))
    })?;
    if grasp.object != joint {
        return Err(MotionError::Input(format!(
            "grasp is of `{}`, not of `{joint}`",
            grasp.object
        ))
        .into());
    }
    if env.state().held.get(arm).is_some_and(|h| h.is_some()) {
        return Err(SampleFailure::NotApplicable("the hand is not empty".into()));
    }
    let saved = env.state().clone();
    let mut st = saved.clone();
    scene.set_joint(&mut st, joint, from)?;
    scene.set_joint(&mut st, joint, to)?;
    scene.set_joint(&mut st, joint, from)?;
    env.set_state(&st);
    let tool_at = |st: &world::WorldState, v: f64| -> Result<Pose, SampleFailure> {
        Ok(world_from_handle(scene, st, joint, v)? * grasp.hand_from_object.inverse())
    };
    let grasp_pose = tool_at(&st, from)?;
    let pre_pose = grasp_pose * Pose::translation(-grasp.pregrasp_offset, 0.0, 0.0);
    // A stance from which the grasp is reachable may still lose the handle along the arc:
    // a few stances are tried.
    let mut result = Err(SampleFailure::NotApplicable("no stance tried".into()));
    let mut collided = Collided::new();
    // A door sweeps through the room that is open in front of it while closed: its stances
    // are drawn all around; knobs and the faucet stay put, so the open directions help.
    let bias = if role.kind == JointSemantic::Door {
        0.0
    } else {
        crate::reach::OPEN_BIAS
    };
    for _ in 0..PULL_STANCES {
        if cancelled(opts) {
            result = Err(PlanFailure::Cancelled.into());
            break;
        }
        env.set_state(&st);
        result = sample_base(env, arm, &pre_pose, &grasp_pose, None, bias, rng).and_then(|reach| {
            let at = Stance {
                joint,
                joint_dof: role.dof,
                from,
                to,
                grasp,
                base: &reach.base,
            };
            pull_from(env, arm, &at, opts, rng)
        });
        if let Err(e) = &result {
            tracing::debug!("pull of {joint} by arm {arm}: {e}");
        }
        match &result {
            Ok(_) | Err(SampleFailure::Plan(PlanFailure::Cancelled)) => break,
            Err(e) => collided.merge(&e.collided()),
        }
    }
    let result = result.map_err(|e| match e {
        SampleFailure::Exhausted { what, attempts, .. } => SampleFailure::Exhausted {
            what,
            attempts,
            collided,
        },
        other => other,
    });
    env.set_state(&saved);
    result
}

/// True when a cancel flag of the settings is raised.
fn cancelled(opts: &ManipOptions) -> bool {
    opts.rrt.cancelled() || opts.ik.cancelled()
}

/// What a pull from one stance needs to know.
struct Stance<'a> {
    joint: &'a str,
    joint_dof: usize,
    from: f64,
    to: f64,
    grasp: &'a Grasp,
    base: &'a BaseConf,
}

fn pull_from(
    env: &mut Env,
    arm: usize,
    at: &Stance,
    opts: &ManipOptions,
    rng: &mut ChaCha8Rng,
) -> Result<PullPlan, SampleFailure> {
    let Stance {
        joint,
        joint_dof,
        from,
        to,
        grasp,
        base,
    } = *at;
    let scene = env.scene;
    let robot = &scene.robot;
    let solver = IkSolver::new(robot, arm, false)?;
    let bdofs = base_dofs(scene);
    let whole = IkSolver::with_extra(robot, arm, &bdofs[..3])?;
    let mut st = env.state().clone();
    base.write(scene, &mut st.robot);
    st.robot = env.canonical(&st.robot);
    env.set_state(&st);
    let start = st.robot.clone();
    let mut steps = Vec::new();
    let tool_at = |st: &world::WorldState, v: f64| -> Result<Pose, SampleFailure> {
        Ok(world_from_handle(scene, st, joint, v)? * grasp.hand_from_object.inverse())
    };
    let grasp_pose = tool_at(&st, from)?;
    let pre_pose = grasp_pose * Pose::translation(-grasp.pregrasp_offset, 0.0, 0.0);

    // Carry → pre-grasp (hand open) → grasp.
    set_gripper(env, &mut st.robot, arm, true);
    env.set_state(&st);
    let mut q = st.robot.clone();
    ik_from(env, &solver, &mut q, &pre_pose, &opts.ik, rng).inspect_err(|e| {
        tracing::debug!("pull: pre-grasp IK: {e}");
    })?;
    let pre = arm_of(env, &q, arm);
    let t = plan_arm(env, arm, &pre, &opts.rrt, rng).inspect_err(|e| {
        tracing::debug!("pull: to the pre-grasp: {e}");
    })?;
    steps.push(Step::Move(with_gripper(env, t, arm, &st.robot)));
    set_arm(env, &mut st.robot, arm, &pre);
    env.set_state(&st);
    let mut q = st.robot.clone();
    let path = crate::manip::cartesian(
        env,
        &solver,
        arm,
        &mut q,
        &grasp_pose,
        opts.cartesian_step,
        rng,
    )
    .inspect_err(|e| tracing::debug!("pull: onto the handle: {e}"))?;
    let dofs = robot.arms[arm].dofs.clone();
    let t = Trajectory::new(scene, TrajectoryKind::Arm, &dofs, path, attachments(env));
    steps.push(Step::Move(with_gripper(env, t, arm, &st.robot)));
    st.robot = q;

    // Along the arc and off the handle. A base that stays put leaves the arm to follow the
    // handle alone: near the end of a wide door's swing the arm is stretched to its limits,
    // cannot back off the handle, and folds into the door or itself. So the base follows a
    // share of the door's rotation about its hinge (all of it keeps the hand fixed in the
    // base frame); shares are tried in turn, the arm alone last.
    let grasped = st.clone();
    let mut last = None;
    for &share in follow_shares(scene, &st, joint, from, to)? {
        if cancelled(opts) {
            return Err(PlanFailure::Cancelled.into());
        }
        env.set_state(&grasped);
        let arc = Arc {
            arm,
            joint,
            joint_dof,
            from,
            to,
            grasp,
            share,
        };
        match finish_pull(env, &arc, (&solver, &whole), &grasped, opts, rng) {
            Ok((mut tail, end)) => {
                steps.append(&mut tail);
                env.set_state(&end);
                return Ok(PullPlan {
                    arm: robot.arms[arm].name.clone(),
                    base_start: *base,
                    base_end: BaseConf::of(scene, &end),
                    start,
                    sequence: Sequence { steps },
                    end,
                });
            }
            Err(SampleFailure::Plan(PlanFailure::Cancelled)) => {
                return Err(PlanFailure::Cancelled.into());
            }
            Err(e) => {
                tracing::debug!("pull with the base following {share}: {e}");
                last = Some(e);
            }
        }
    }
    Err(last.unwrap_or_else(|| SampleFailure::NotApplicable("no arc tried".into())))
}

/// Shares of the door's rotation the base follows, in the order tried: a door's arc is
/// followed mostly by the base, a knob or the faucet (whose axis is not vertical, and whose
/// arc is a few centimetres) by the arm alone.
fn follow_shares(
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
struct Arc<'a> {
    arm: usize,
    joint: &'a str,
    joint_dof: usize,
    from: f64,
    to: f64,
    grasp: &'a Grasp,
    /// Share of the door's rotation the base follows.
    share: f64,
}

/// The arc from the grasp in `grasped` (hand on the handle at `from`), then off the handle and
/// back to carry: the steps and the world after them.
fn finish_pull(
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
    let tool_at = |st: &world::WorldState, v: f64| -> Result<Pose, SampleFailure> {
        Ok(world_from_handle(scene, st, joint, v)? * grasp.hand_from_object.inverse())
    };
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
        let target = tool_at(&st, v)?;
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
    let end_grasp = tool_at(&st, to)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;
    use rand::SeedableRng;

    #[test]
    fn open_targets_follow_the_kind() {
        let scene = kitchen();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..20 {
            let door = joint_open_target(&scene, "fridge-door", 0.0, &mut rng).expect("door");
            assert!(
                (0.5 * 1.75 - 1e-9..=0.85 * 1.75 + 1e-9).contains(&door),
                "{door}"
            );
            assert!(is_open(&scene, "fridge-door", door).expect("open"));
            let faucet = joint_open_target(&scene, "faucet-handle", 0.0, &mut rng).expect("f");
            assert!(
                (0.26 * 1.57..=0.3 * 1.57 + 1e-9).contains(&faucet),
                "{faucet}"
            );
            assert!(is_open(&scene, "faucet-handle", faucet).expect("open"));
        }
        let closed = joint_closed_target(&scene, "left-knob").expect("closed");
        assert!(is_closed(&scene, "left-knob", closed).expect("closed"));
        assert!(joint_open_target(&scene, "pot-lid", 0.0, &mut rng).is_err());
    }
}
