//! The executor's dense check of planned motions, and the domain's collision tests
//! (`test-cfree-pose-pose`, `test-cfree-traj-pose`).
//!
//! A trajectory is checked at every waypoint and between waypoints every 1° / 5 mm (the
//! density the planner checks its returned paths at), with the objects its attachments name in the hands and the driven
//! joint (a door being pulled) moving along. One allowance, the same the planner makes: the
//! hand may touch the object it is about to grasp during the motion just before the grasp,
//! and the object it has just released during the motion just after the release; and during
//! the lift right after a grasp and the descent right before a release, the object's support
//! (world's checker covers round objects with slightly larger balls, which touch the support
//! while the object rests on it).
//!
//! Grippers open and close between motions (a trajectory's gripper joints may start away from
//! where the previous one left them). Attach and detach: [`validate`] plays a whole [`Sequence`] (attaching and detaching as its
//! steps say) and [`apply`] moves a state along it; a single [`Trajectory`] never changes what
//! is held — its caller does.

use world::collision::exact::bodies_touch;
use world::{Held, Pose, Scene, WorldState};

use crate::config::space_of;
use crate::env::Env;
use crate::failure::{Collided, MotionError};
use crate::trajectory::{Sequence, Step, Trajectory};

/// What is wrong with a planned motion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Violation {
    /// The robot or what it holds touches something.
    #[error("step {step}, t = {time:.3} s: collision with {}", names.join(", "))]
    Collision {
        /// Index of the step in the sequence.
        step: usize,
        /// Time into the trajectory, seconds.
        time: f64,
        /// What is touched (planning names, furniture by body name, `self`).
        names: Vec<String>,
    },
    /// A joint leaves its limits.
    #[error("step {step}: joint `{joint}` at {value:.4} is outside [{lower:.4}, {upper:.4}]")]
    JointLimit {
        /// Index of the step.
        step: usize,
        /// The joint.
        joint: String,
        /// Its value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A trajectory does not start where the robot is.
    #[error("step {step}: joint `{joint}` starts at {start:.4} but the robot is at {actual:.4}")]
    Discontinuity {
        /// Index of the step.
        step: usize,
        /// The joint.
        joint: String,
        /// Where the trajectory starts.
        start: f64,
        /// Where the robot is.
        actual: f64,
    },
    /// The sequence cannot be played at all (unknown names, bad sizes, holding nothing).
    #[error(transparent)]
    Invalid(#[from] MotionError),
}

impl From<world::Error> for Violation {
    fn from(e: world::Error) -> Self {
        Violation::Invalid(e.into())
    }
}

/// Largest change between two densely checked states, in tree-resolution steps.
const DENSE: f64 = 1.0 / crate::space::FINAL_REFINEMENT;

/// Checks one trajectory from `state` (whose hands are set from its attachments); `allowed` are
/// the bodies the hand may touch.
pub(crate) fn check_trajectory(
    env: &mut Env,
    state: &WorldState,
    t: &Trajectory,
    step: usize,
    allowed: &[usize],
) -> Result<(), Violation> {
    let scene = env.scene;
    check_limits(scene, state, t, step)?;
    let mut st = state.clone();
    for h in st.held.iter_mut() {
        *h = None;
    }
    for a in &t.attached {
        let arm = scene.robot.arm_index(&a.arm)?;
        let o = scene.object(&a.object)?;
        st.held[arm] = Some(Held {
            body: o.body,
            hand_from_object: a.hand_from_object,
            riders: riders_held(state, arm, o.body),
        });
    }
    let driven = match &t.driven {
        Some(d) => Some((
            scene
                .object(&d.object)?
                .joint
                .map(|r| r.dof)
                .ok_or_else(|| MotionError::Input(format!("`{}` is not articulated", d.object)))?,
            &d.values,
        )),
        None => None,
    };
    // Refreshing the checker costs more than a short path's checks: only when needed.
    if env.state() != &st {
        env.set_state(&st);
    }
    for &b in allowed {
        env.set_ignored(b, true);
    }
    let space = space_of(scene, &t.dofs);
    let mut q = st.robot.clone();
    let mut buf = vec![0.0; t.dofs.len()];
    let mut result = Ok(());
    let never = |_: usize, _: usize, _: usize| false;
    dense_points(&space, &t.waypoints, &mut buf, never, |k, s, n, x| {
        let f = s as f64 / n as f64;
        for (&d, &v) in t.dofs.iter().zip(x) {
            q[d] = v;
        }
        if let Some((dof, values)) = driven {
            let v0 = values[k.saturating_sub(1)];
            let v1 = values[k];
            st.joints[dof] = v0 + f * (v1 - v0);
            st.robot.clone_from(&q);
            env.set_state(&st);
            for &b in allowed {
                env.set_ignored(b, true);
            }
        }
        if env.robot_valid(&q) {
            return true;
        }
        let time = if k == 0 {
            0.0
        } else {
            t.times[k - 1] + f * (t.times[k] - t.times[k - 1])
        };
        result = Err(Violation::Collision {
            step,
            time,
            names: env.obstacles(&q),
        });
        false
    });
    for &b in allowed {
        env.set_ignored(b, false);
    }
    result
}

/// The points of `waypoints` the dense check tests, in order: the first waypoint (`k` = 0),
/// then for each edge `k` its points at fraction s / n, s = 1..=n (n twice the edge's
/// tree-resolution intervals, the end waypoint last). `f` is called with `k`, `s`, `n` and
/// the configuration of the trajectory's joints until it returns false; true when it never
/// does. `skip(k, s, n)` leaves a point out (one known to be valid).
pub(crate) fn dense_points(
    space: &crate::space::JointSpace,
    waypoints: &[Vec<f64>],
    buf: &mut [f64],
    skip: impl Fn(usize, usize, usize) -> bool,
    mut f: impl FnMut(usize, usize, usize, &[f64]) -> bool,
) -> bool {
    for k in 0..waypoints.len() {
        let (a, b) = if k == 0 {
            (&waypoints[0], &waypoints[0])
        } else {
            (&waypoints[k - 1], &waypoints[k])
        };
        let n = if k == 0 {
            1
        } else {
            ((space.intervals(a, b) as f64 / DENSE).ceil() as usize).max(1)
        };
        for s in 1..=n {
            if skip(k, s, n) {
                continue;
            }
            space.interpolate(a, b, s as f64 / n as f64, buf);
            if !f(k, s, n, buf) {
                return false;
            }
        }
    }
    true
}

/// The joint-limit and continuity part of the dense check: `t` is well formed, starts where
/// the robot is in `state` (grippers aside) and keeps every joint within its limits.
pub(crate) fn check_limits(
    scene: &Scene,
    state: &WorldState,
    t: &Trajectory,
    step: usize,
) -> Result<(), Violation> {
    t.check(scene)?;
    let m = &scene.robot.model;
    // Limits and continuity; grippers open and close between motions, so they may jump.
    for (i, &d) in t.dofs.iter().enumerate() {
        let j = m.joint(m.dofs[d]);
        let start = t.waypoints[0][i];
        let gripper = scene.robot.arms.iter().any(|a| a.gripper_dofs.contains(&d));
        // States keep continuous joints in (-pi, pi]; plans may carry them unwrapped.
        let gap = if j.kind == world::JointKind::Continuous {
            crate::trajectory::wrap_angle(start - state.robot[d])
        } else {
            start - state.robot[d]
        };
        if !gripper && gap.abs() > 1e-6 {
            return Err(Violation::Discontinuity {
                step,
                joint: j.name.clone(),
                start,
                actual: state.robot[d],
            });
        }
        for w in &t.waypoints {
            if !j.within_limits(w[i]) {
                return Err(Violation::JointLimit {
                    step,
                    joint: j.name.clone(),
                    value: w[i],
                    lower: j.lower,
                    upper: j.upper,
                });
            }
        }
    }
    Ok(())
}

/// What rides on `body` when arm `arm` holds it in `st` (nothing when it does not).
fn riders_held(st: &WorldState, arm: usize, body: usize) -> Vec<world::Rider> {
    st.held
        .get(arm)
        .and_then(|h| h.as_ref())
        .filter(|h| h.body == body)
        .map(|h| h.riders.clone())
        .unwrap_or_default()
}

/// The body a held `body` would rest on or in when released at `world_from_object`: the
/// body a placement may touch at its end (the pot's bottom under the chicken leg).
pub fn support_at(
    scene: &Scene,
    st: &WorldState,
    body: usize,
    world_from_object: &Pose,
) -> Option<usize> {
    let mut rest = st.clone();
    for h in rest.held.iter_mut() {
        if h.as_ref().is_some_and(|h| h.body == body) {
            *h = None;
        }
    }
    if let Some(p) = rest.poses.get_mut(body) {
        *p = *world_from_object;
    }
    support_of(scene, &rest, body)
}

/// The body `body` rests on or in in `st` (by world's `On` / `In` relations), if any.
pub(crate) fn support_of(scene: &Scene, st: &WorldState, body: usize) -> Option<usize> {
    let mut free = st.clone();
    for h in free.held.iter_mut() {
        if h.as_ref().is_some_and(|h| h.body == body)
            && let Some(held) = h.take()
        {
            free.poses[body] = scene.body_pose(st, held.body);
        }
    }
    let o = scene.movable_of_body(body)?;
    scene
        .objects
        .iter()
        .filter(|t| t.body != body)
        .find(|t| {
            world::relations::is_on(scene, &free, o, t)
                || world::relations::is_in(scene, &free, o, t)
        })
        .map(|t| t.body)
}

/// The bodies the hand may touch during step `i` (starting in `st`): the object attached right
/// after it; the object detached right before it, with what rests on or in it (the chicken leg
/// in the pot just set down, which the opened gripper may graze on the way back); or the
/// support of the object lifted right after its grasp or lowered right before its release.
fn allowance(scene: &Scene, seq: &Sequence, i: usize, st: &WorldState) -> Vec<usize> {
    allowance_of(scene, seq, i, st).unwrap_or_default()
}

fn allowance_of(scene: &Scene, seq: &Sequence, i: usize, st: &WorldState) -> Option<Vec<usize>> {
    if let Some(Step::Attach(a)) = seq.steps.get(i + 1) {
        return scene.object(&a.object).ok().map(|o| vec![o.body]);
    }
    if i > 0 {
        match seq.steps.get(i - 1) {
            Some(Step::Detach { object, .. }) => {
                let body = scene.object(object).ok()?.body;
                let riders = scene.riders_of(st, body).into_iter().map(|r| r.body);
                return Some(std::iter::once(body).chain(riders).collect());
            }
            Some(Step::Attach(a)) => {
                let body = scene.object(&a.object).ok()?.body;
                return support_of(scene, st, body).map(|b| vec![b]);
            }
            _ => {}
        }
    }
    if let (Some(Step::Detach { object, .. }), Some(Step::Move(t))) =
        (seq.steps.get(i + 1), seq.steps.get(i))
    {
        let body = scene.object(object).ok()?.body;
        let mut end = st.clone();
        t.apply(scene, &mut end).ok()?;
        return support_of(scene, &end, body).map(|b| vec![b]);
    }
    None
}

/// Checks a whole sequence densely from `state` (see the module docs) and returns the state it
/// ends in.
pub fn validate(
    scene: &Scene,
    state: &WorldState,
    seq: &Sequence,
) -> Result<WorldState, Violation> {
    let mut env = Env::new(scene, state)?;
    validate_in(&mut env, seq)
}

/// [`validate`] with an env compiled for the starting state (left in the end state).
pub fn validate_in(env: &mut Env, seq: &Sequence) -> Result<WorldState, Violation> {
    let scene = env.scene;
    let mut st = env.state().clone();
    for (i, s) in seq.steps.iter().enumerate() {
        match s {
            Step::Move(t) => {
                check_trajectory(env, &st, t, i, &allowance(scene, seq, i, &st))?;
                t.apply(scene, &mut st)?;
            }
            Step::Attach(a) => {
                scene
                    .attach_with(&mut st, &a.arm, &a.object, a.hand_from_object)
                    .map_err(MotionError::from)?;
            }
            Step::Detach { arm, .. } => scene.detach(&mut st, arm).map_err(MotionError::from)?,
        }
    }
    env.set_state(&st);
    Ok(st)
}

/// [`validate_trajectory`] in an env already compiled for its start state.
pub fn validate_trajectory_in(env: &mut Env, t: &Trajectory) -> Result<(), Violation> {
    let state = env.state().clone();
    let r = check_trajectory(env, &state, t, 0, &[]);
    env.set_state(&state);
    r
}

/// Checks one trajectory densely from `state` (holding what its attachments say).
pub fn validate_trajectory(
    scene: &Scene,
    state: &WorldState,
    t: &Trajectory,
) -> Result<(), Violation> {
    let mut env = Env::new(scene, state)?;
    check_trajectory(&mut env, state, t, 0, &[])
}

/// Moves `state` along a sequence without checking it.
pub fn apply(scene: &Scene, state: &mut WorldState, seq: &Sequence) -> Result<(), MotionError> {
    seq.apply(scene, state)
}

/// `test-cfree-pose-pose`: true when `o1` at `p1` and `o2` at `p2` do not touch.
pub fn test_pose_pose(
    scene: &Scene,
    state: &WorldState,
    o1: &str,
    p1: &Pose,
    o2: &str,
    p2: &Pose,
) -> Result<bool, MotionError> {
    let a = scene.object(o1)?.body;
    let b = scene.object(o2)?.body;
    if a == b {
        return Ok(true);
    }
    let mut st = state.clone();
    for h in st.held.iter_mut() {
        if h.as_ref().is_some_and(|h| h.body == a || h.body == b) {
            *h = None;
        }
    }
    st.poses[a] = *p1;
    st.poses[b] = *p2;
    Ok(!bodies_touch(scene, &st, a, b))
}

/// `test-cfree-traj-pose`: checks every trajectory of `seq` against `o2` at `p2` only (other
/// bodies are the planner's business); `Err` names `o2` with the number of colliding states.
pub fn test_traj_pose(env: &mut Env, seq: &Sequence, o2: &str, p2: &Pose) -> Result<(), Collided> {
    let scene = env.scene;
    let Ok(o) = scene.object(o2) else {
        return Ok(());
    };
    let body = o.body;
    let saved = env.state().clone();
    let mut st = saved.clone();
    // What the trajectory carries cannot be in its own way.
    let carried = seq
        .trajectories()
        .any(|t| t.attached.iter().any(|a| a.object == o2));
    if carried || scene.carried_bodies(&st).contains(&body) {
        return Ok(());
    }
    st.poses[body] = *p2;
    env.set_state(&st);
    for b in 0..scene.bodies.len() {
        env.set_ignored(b, b != body);
    }
    let mut hits = 0;
    let mut cur = st.clone();
    // The world along the sequence, for the validator's allowance: a trajectory that sets an
    // object down on `o2` (or lifts one off it) may touch it, as the validator lets it.
    let mut full = st.clone();
    for (i, s) in seq.steps.iter().enumerate() {
        let Step::Move(t) = s else {
            let _ = match s {
                Step::Attach(a) => {
                    scene.attach_with(&mut full, &a.arm, &a.object, a.hand_from_object)
                }
                Step::Detach { arm, .. } => scene.detach(&mut full, arm),
                Step::Move(_) => Ok(()),
            };
            continue;
        };
        let allowed = allowance(scene, seq, i, &full).contains(&body);
        let _ = t.apply(scene, &mut full);
        if allowed {
            cur.robot = t.configuration_at(&cur.robot, t.waypoints.len().saturating_sub(1));
            continue;
        }
        for h in cur.held.iter_mut() {
            *h = None;
        }
        for a in &t.attached {
            if let (Ok(arm), Ok(obj)) = (scene.robot.arm_index(&a.arm), scene.object(&a.object)) {
                cur.held[arm] = Some(Held {
                    body: obj.body,
                    hand_from_object: a.hand_from_object,
                    riders: riders_held(&full, arm, obj.body),
                });
            }
        }
        env.set_state(&cur);
        for b in 0..scene.bodies.len() {
            env.set_ignored(b, b != body);
        }
        let space = space_of(scene, &t.dofs);
        let mut q = cur.robot.clone();
        let mut buf = vec![0.0; t.dofs.len()];
        for k in 0..t.waypoints.len() {
            let (a, b) = if k == 0 {
                (&t.waypoints[0], &t.waypoints[0])
            } else {
                (&t.waypoints[k - 1], &t.waypoints[k])
            };
            let n = if k == 0 { 1 } else { space.intervals(a, b) };
            for s in 1..=n {
                space.interpolate(a, b, s as f64 / n as f64, &mut buf);
                for (&d, &v) in t.dofs.iter().zip(&buf) {
                    q[d] = v;
                }
                if !env.robot_env_free(&q) {
                    hits += 1;
                }
            }
        }
        let last = t.waypoints.len() - 1;
        cur.robot = t.configuration_at(&cur.robot, last);
    }
    for b in 0..scene.bodies.len() {
        env.set_ignored(b, false);
    }
    env.set_state(&saved);
    if hits == 0 {
        Ok(())
    } else {
        let mut c = Collided::new();
        c.add_n(o2, hits);
        Err(c)
    }
}
