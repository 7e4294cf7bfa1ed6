//! Articulated motions: target positions for opening and closing joints, and the pull that
//! moves a door, knob or faucet handle with the hand on its handle (the domain's one
//! grasp–pull–release action). The base follows a share of a door's rotation about its hinge
//! (the arm alone cannot follow a wide door's arc and still let go of the handle at the end);
//! knobs and the faucet handle are turned by the arm alone.
//!
//! The hand stays open around the handle while it pulls (a hook grasp): closing the fingers
//! on a bar would only put them inside it in this geometric world.

mod arc;
mod targets;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use world::{JointSemantic, Pose, Scene};

use crate::config::{BaseConf, base_dofs};
use crate::env::Env;
use crate::failure::{Collided, MotionError, PlanFailure, SampleFailure};
use crate::grasp::{Grasp, world_from_handle};
use crate::ik::IkSolver;
use crate::manip::{ManipOptions, arm_of, set_arm, set_gripper, with_gripper};
use crate::plan::{attachments, plan_arm};
use crate::reach::{ik_from, sample_base};
use crate::trajectory::{Sequence, Step, Trajectory, TrajectoryKind};
use arc::{Arc, finish_pull, follow_shares};
pub use targets::{OPEN_FRACTION, is_closed, is_open, joint_closed_target, joint_open_target};

/// Stances a pull tries.
const PULL_STANCES: usize = 3;
/// Largest joint change between two waypoints of a pull: 1.5°.
pub const PULL_STEP: f64 = 1.5 * std::f64::consts::PI / 180.0;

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
    let grasp_pose = tool_at(scene, &st, joint, grasp, from)?;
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

/// Where the tool goes for `grasp` on `joint`'s handle with the joint at `v`.
fn tool_at(
    scene: &Scene,
    st: &world::WorldState,
    joint: &str,
    grasp: &Grasp,
    v: f64,
) -> Result<Pose, SampleFailure> {
    Ok(world_from_handle(scene, st, joint, v)? * grasp.hand_from_object.inverse())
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
    let grasp_pose = tool_at(scene, &st, joint, grasp, from)?;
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
