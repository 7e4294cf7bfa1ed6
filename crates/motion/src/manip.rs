//! Manipulation trajectories: pick (carry → pre-grasp → grasp, attach, lift and retreat →
//! carry), place (the reverse) and sprinkle (carry → over the region, tipped → shake → carry).
//!
//! Each starts and ends with the arm in its carry configuration at a given base conf. Free
//! motions are RRT-Connect; approach, lift and retreat are straight tool lines solved by IK
//! every centimetre and checked edge by edge. The gripper is open from the pre-grasp to the
//! grasp and after a release, closed otherwise; trajectories carry the gripper joints too.
//! While the open hand closes in on the object (and backs off a released one) that object is
//! left out of the checks: the grasp's fit was checked exactly when the grasp was made.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use world::{Pose, Vec3, WorldState};

use crate::config::BaseConf;
use crate::env::Env;
use crate::failure::{Collided, IkFailure, MotionError, PlanFailure, SampleFailure};
use crate::grasp::Grasp;
use crate::ik::{IkOptions, IkSolver};
use crate::plan::{attachments, plan_arm};
use crate::reach::ik_from;
use crate::rrt::RrtOptions;
use crate::space::JointSpace;
use crate::trajectory::{Attachment, Sequence, Step, Trajectory, TrajectoryKind};

/// Settings of the manipulation planners.
#[derive(Debug, Clone, PartialEq)]
pub struct ManipOptions {
    /// IK for the key poses.
    pub ik: IkOptions,
    /// Free motions.
    pub rrt: RrtOptions,
    /// Lift above the support after a grasp (and before a release), metres.
    pub lift: f64,
    /// Tool step of straight-line segments, metres.
    pub cartesian_step: f64,
}

impl Default for ManipOptions {
    fn default() -> Self {
        ManipOptions {
            ik: IkOptions {
                use_torso: false,
                restarts: 10,
                ..IkOptions::default()
            },
            rrt: RrtOptions::default(),
            lift: 0.05,
            cartesian_step: 0.01,
        }
    }
}

/// Seeds near the previous step a straight-line step tries when its solution collides.
const LOCAL_RETRIES: usize = 12;

/// Pre-grasp IK branches a pick tries.
const PICK_TRIES: usize = 4;

/// A planned manipulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manipulation {
    /// The arm used.
    pub arm: String,
    /// Where the robot stands throughout.
    pub base: BaseConf,
    /// The robot configuration it starts from (at `base`, arms canonical).
    pub start: Vec<f64>,
    /// The motions and grasp events.
    pub sequence: Sequence,
    /// The world after it (arm back at carry, object attached or released).
    pub end: WorldState,
}

/// Moves the arms of the env's robot, where it stands, to their canonical configuration
/// (usable arms at carry, the others tucked): once at the start of an episode, since scenes
/// start with the arms tucked. Empty when they are there already.
pub fn ready(env: &mut Env, rng: &mut ChaCha8Rng) -> Result<Sequence, PlanFailure> {
    let saved = env.state().clone();
    let goal = env.canonical(&saved.robot);
    let mut st = saved.clone();
    let mut steps = Vec::new();
    let result = (|| {
        for arm in 0..env.scene.robot.arms.len() {
            let target = arm_of(env, &goal, arm);
            if arm_of(env, &st.robot, arm) == target {
                continue;
            }
            env.set_state(&st);
            let t = plan_arm(env, arm, &target, &RrtOptions::default(), rng)?;
            set_arm(env, &mut st.robot, arm, &target);
            steps.push(Step::Move(t));
        }
        Ok(())
    })();
    env.set_state(&saved);
    result.map(|()| Sequence { steps })
}

/// Sets arm `arm` of `q` to `values`.
pub(crate) fn set_arm(env: &Env, q: &mut [f64], arm: usize, values: &[f64]) {
    for (&d, &v) in env.scene.robot.arms[arm].dofs.iter().zip(values) {
        q[d] = v;
    }
}

/// Sets arm `arm`'s gripper of `q` open or closed.
pub(crate) fn set_gripper(env: &Env, q: &mut [f64], arm: usize, open: bool) {
    let a = &env.scene.robot.arms[arm];
    let v = if open {
        &a.gripper_open
    } else {
        &a.gripper_closed
    };
    for (&d, &x) in a.gripper_dofs.iter().zip(v) {
        q[d] = x;
    }
}

/// Arm values of `q`.
pub(crate) fn arm_of(env: &Env, q: &[f64], arm: usize) -> Vec<f64> {
    env.scene.robot.arms[arm]
        .dofs
        .iter()
        .map(|&d| q[d])
        .collect()
}

/// Adds the gripper joints (constant at their values in `q`) to an arm trajectory.
pub(crate) fn with_gripper(env: &Env, mut t: Trajectory, arm: usize, q: &[f64]) -> Trajectory {
    let a = &env.scene.robot.arms[arm];
    let m = &env.scene.robot.model;
    for &d in &a.gripper_dofs {
        t.dofs.push(d);
        t.joints.push(m.joint(m.dofs[d]).name.clone());
        for w in &mut t.waypoints {
            w.push(q[d]);
        }
    }
    t
}

/// A straight tool line from the tool pose at `q` to `to`, by IK every `step` metres (and every
/// 5° of rotation), each configuration and each edge checked. Returns the arm waypoints (the
/// start included) and leaves `q` at the end.
pub(crate) fn cartesian(
    env: &mut Env,
    solver: &IkSolver,
    arm: usize,
    q: &mut Vec<f64>,
    to: &Pose,
    step: f64,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Vec<f64>>, SampleFailure> {
    let from = solver.tool_pose(q);
    let dist = (to.translation.vector - from.translation.vector).norm();
    let angle = from.rotation.angle_to(&to.rotation);
    let n = ((dist / step).ceil() as usize)
        .max((angle / 5f64.to_radians()).ceil() as usize)
        .max(1);
    let opts = IkOptions {
        use_torso: false,
        restarts: 0,
        iterations: 200,
        check_collisions: false,
        ..IkOptions::default()
    };
    let dofs = env.scene.robot.arms[arm].dofs.clone();
    let space = crate::config::arm_space(env.scene, arm).refined(crate::space::FINAL_REFINEMENT);
    let mut out = vec![arm_of(env, q, arm)];
    let mut buf = vec![0.0; dofs.len()];
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let pose = Pose::from_parts(
            from.translation
                .vector
                .lerp(&to.translation.vector, t)
                .into(),
            from.rotation.slerp(&to.rotation, t),
        );
        let prev_q = q.clone();
        ik_from(env, solver, q, &pose, &opts, rng)?;
        // In collision (an elbow dropping onto a counter): the arm is redundant, so look for
        // another solution near the previous step before giving up.
        let mut tries = 0;
        while !env.robot_valid(q) && tries < LOCAL_RETRIES {
            tries += 1;
            q.clone_from(&prev_q);
            for &d in &dofs {
                q[d] += rng.random_range(-0.35..0.35);
            }
            if ik_from(env, solver, q, &pose, &opts, rng).is_err() {
                q.clone_from(&prev_q);
            }
        }
        if !env.robot_valid(q) {
            tracing::debug!("straight line step {k}/{n} hits {:?}", env.obstacles(q));
            return Err(IkFailure::InCollision {
                collided: env.collided(q),
            }
            .into());
        }
        let next = arm_of(env, q, arm);
        let prev = out.last().cloned().unwrap_or_default();
        // A jump means IK found another branch: not a straight line any more.
        if space.distance(&prev, &next) > 20.0 * (1.0 + step / 0.01) {
            return Err(IkFailure::Unreachable {
                position_error: 0.0,
                rotation_error: 0.0,
                restarts: 0,
            }
            .into());
        }
        env.set_buffer(q);
        if !space.edge_valid(&prev, &next, &mut buf, &mut |x| env.sub_valid(&dofs, x)) {
            let mut hit_q = q.clone();
            for (&d, &v) in dofs.iter().zip(&buf) {
                hit_q[d] = v;
            }
            return Err(PlanFailure::NoPath {
                iterations: 0,
                restarts: 0,
                collided: env.collided(&hit_q),
            }
            .into());
        }
        out.push(next);
    }
    Ok(out)
}

/// The pose `p` raised by `dz` in the world.
fn raised(p: &Pose, dz: f64) -> Pose {
    Pose::from_parts((p.translation.vector + Vec3::z() * dz).into(), p.rotation)
}

struct Run {
    arm: usize,
    st: WorldState,
    steps: Vec<Step>,
}

impl Run {
    /// Starts at `base` with arm `arm` at carry (the env is put back by the caller).
    fn start(env: &mut Env, arm: usize, base: &BaseConf) -> Result<Self, SampleFailure> {
        if arm >= env.scene.robot.arms.len() {
            return Err(MotionError::Input(format!("arm index {arm} does not exist")).into());
        }
        let mut st = env.state().clone();
        base.write(env.scene, &mut st.robot);
        st.robot = env.canonical(&st.robot);
        env.set_state(&st);
        if !env.robot_valid(&st.robot) {
            return Err(PlanFailure::InvalidStart {
                collided: env.collided(&st.robot),
            }
            .into());
        }
        Ok(Run {
            arm,
            st,
            steps: Vec::new(),
        })
    }

    /// Free motion of the arm to `goal` (arm values).
    fn free(
        &mut self,
        env: &mut Env,
        goal: &[f64],
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Result<(), SampleFailure> {
        env.set_state(&self.st);
        let t = plan_arm(env, self.arm, goal, opts, rng)?;
        let t = with_gripper(env, t, self.arm, &self.st.robot);
        // The planner checks edges at its own resolution; what it returns must also pass the
        // executor's dense check, or another sample is wanted.
        if let Err(v) = crate::validate::check_trajectory(env, &self.st, &t, 0, &[]) {
            env.set_state(&self.st);
            let mut collided = Collided::new();
            if let crate::validate::Violation::Collision { names, .. } = &v {
                for n in names {
                    if env.scene.object(n).is_ok() {
                        collided.add(n);
                    }
                }
            }
            return Err(PlanFailure::NoPath {
                iterations: 0,
                restarts: 0,
                collided,
            }
            .into());
        }
        env.set_state(&self.st);
        set_arm(env, &mut self.st.robot, self.arm, goal);
        self.steps.push(Step::Move(t));
        Ok(())
    }

    /// Straight tool line to `to`; `ignore` is left out of the checks.
    fn line(
        &mut self,
        env: &mut Env,
        solver: &IkSolver,
        to: &Pose,
        ignore: &[usize],
        opts: &ManipOptions,
        rng: &mut ChaCha8Rng,
    ) -> Result<(), SampleFailure> {
        env.set_state(&self.st);
        for &b in ignore {
            env.set_ignored(b, true);
        }
        let mut q = self.st.robot.clone();
        // The line starts where the last motion ended, but a gripper that opened or closed in
        // between (no motion of its own) may now touch something: the executor checks it.
        let r = if env.robot_valid(&q) {
            cartesian(env, solver, self.arm, &mut q, to, opts.cartesian_step, rng)
        } else {
            Err(PlanFailure::NoPath {
                iterations: 0,
                restarts: 0,
                collided: env.collided(&q),
            }
            .into())
        };
        for &b in ignore {
            env.set_ignored(b, false);
        }
        if let Err(e) = &r {
            tracing::debug!(
                "straight line to {:?} after {} steps: {e}",
                to.translation.vector,
                self.steps.len()
            );
        }
        let path = r?;
        let dofs = env.scene.robot.arms[self.arm].dofs.clone();
        let t = Trajectory::new(
            env.scene,
            TrajectoryKind::Arm,
            &dofs,
            path,
            attachments(env),
        );
        let t = with_gripper(env, t, self.arm, &self.st.robot);
        self.st.robot = q;
        self.steps.push(Step::Move(t));
        Ok(())
    }

    fn gripper(&mut self, env: &Env, open: bool) {
        let mut q = self.st.robot.clone();
        set_gripper(env, &mut q, self.arm, open);
        self.st.robot = q;
    }
}

/// Runs `body` from the env's state and puts the env back whatever happens.
fn guarded(
    env: &mut Env,
    arm: usize,
    base: &BaseConf,
    body: impl FnOnce(&mut Env, &mut Run) -> Result<(), SampleFailure>,
) -> Result<Manipulation, SampleFailure> {
    let saved = env.state().clone();
    let mut start = Vec::new();
    let result = Run::start(env, arm, base).and_then(|mut run| {
        start.clone_from(&run.st.robot);
        body(env, &mut run).map(|()| run)
    });
    env.set_state(&saved);
    let run = result?;
    Ok(Manipulation {
        arm: env.scene.robot.arms[arm].name.clone(),
        base: *base,
        start,
        sequence: Sequence { steps: run.steps },
        end: run.st,
    })
}

/// Picks `object` with `grasp` by arm `arm`, standing at `base`.
pub fn pick(
    env: &mut Env,
    arm: usize,
    grasp: &Grasp,
    base: &BaseConf,
    opts: &ManipOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Manipulation, SampleFailure> {
    let scene = env.scene;
    let o = scene.object(&grasp.object)?;
    if !o.roles.movable {
        return Err(SampleFailure::NotApplicable(format!(
            "`{}` is not movable",
            o.name
        )));
    }
    if env.state().held.get(arm).is_some_and(|h| h.is_some()) {
        return Err(SampleFailure::NotApplicable(format!(
            "the {} hand is not empty",
            scene.robot.arms.get(arm).map_or("?", |a| a.name.as_str())
        )));
    }
    if env.state().held.iter().flatten().any(|h| h.body == o.body) {
        return Err(SampleFailure::NotApplicable(format!(
            "`{}` is already held",
            o.name
        )));
    }
    let body = o.body;
    let solver = IkSolver::new(&scene.robot, arm, false)?;
    // Different IK branches at the pre-grasp give different approach and lift lines: a few
    // are tried before the pick gives up.
    let mut last = None;
    let space = crate::config::arm_space(scene, arm);
    for attempt in 0..PICK_TRIES {
        let r = guarded(env, arm, base, |env, run| {
            let world_from_object = scene.body_pose(&run.st, body);
            let grasp_pose = grasp.world_from_tool(&world_from_object);
            let pre_pose = grasp.world_from_pregrasp(&world_from_object);
            run.gripper(env, true);
            env.set_state(&run.st);
            let mut qp = run.st.robot.clone();
            if attempt > 0 {
                // Another branch: IK from a random arm configuration.
                let mut x = vec![0.0; space.dim()];
                space.sample(rng, &mut x);
                set_arm(env, &mut qp, arm, &x);
            }
            ik_from(env, &solver, &mut qp, &pre_pose, &opts.ik, rng)?;
            let pre = arm_of(env, &qp, arm);
            run.free(env, &pre, &opts.rrt, rng)?;
            run.line(env, &solver, &grasp_pose, &[body], opts, rng)?;
            // Close on the object: from here it moves with the hand.
            run.gripper(env, false);
            let arm_name = scene.robot.arms[arm].name.clone();
            scene.attach_with(
                &mut run.st,
                &arm_name,
                &grasp.object,
                grasp.hand_from_object,
            )?;
            run.steps.push(Step::Attach(Attachment {
                arm: arm_name,
                object: grasp.object.clone(),
                hand_from_object: grasp.hand_from_object,
            }));
            // Lifting off, the object's support is out of the checks (see crate::validate).
            let support = crate::validate::support_of(scene, &run.st, body);
            run.line(
                env,
                &solver,
                &raised(&grasp_pose, opts.lift),
                support.as_slice(),
                opts,
                rng,
            )?;
            run.line(env, &solver, &raised(&pre_pose, opts.lift), &[], opts, rng)?;
            let carry = env.carry_holding(arm).to_vec();
            run.free(env, &carry, &opts.rrt, rng)
        });
        match r {
            Ok(m) => return Ok(m),
            // Nothing to retry when the stance itself is wrong.
            Err(e @ SampleFailure::Plan(PlanFailure::InvalidStart { .. })) => return Err(e),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| SampleFailure::NotApplicable("no pick attempt".into())))
}

/// Places what arm `arm` holds at `world_from_object`, standing at `base`.
pub fn place(
    env: &mut Env,
    arm: usize,
    world_from_object: &Pose,
    base: &BaseConf,
    opts: &ManipOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Manipulation, SampleFailure> {
    let scene = env.scene;
    let held = env
        .state()
        .held
        .get(arm)
        .cloned()
        .flatten()
        .ok_or_else(|| SampleFailure::NotApplicable("the hand holds nothing to place".into()))?;
    let solver = IkSolver::new(&scene.robot, arm, false)?;
    guarded(env, arm, base, |env, run| {
        let place_pose = world_from_object * held.hand_from_object.inverse();
        let above = raised(&place_pose, opts.lift);
        let back = place_pose * Pose::translation(-crate::grasp::PREGRASP_OFFSET, 0.0, 0.0);
        let mut qa = run.st.robot.clone();
        ik_from(env, &solver, &mut qa, &above, &opts.ik, rng)?;
        let above_q = arm_of(env, &qa, arm);
        run.free(env, &above_q, &opts.rrt, rng)?;
        // Setting down, the support it will rest on is out of the checks (see crate::validate).
        let mut rest = run.st.clone();
        rest.held[arm] = None;
        rest.poses[held.body] = *world_from_object;
        let support = crate::validate::support_of(scene, &rest, held.body);
        run.line(env, &solver, &place_pose, support.as_slice(), opts, rng)?;
        let arm_name = scene.robot.arms[arm].name.clone();
        let object = scene
            .movable_of_body(held.body)
            .map_or_else(|| scene.bodies[held.body].name.clone(), |o| o.name.clone());
        scene.detach(&mut run.st, &arm_name)?;
        run.steps.push(Step::Detach {
            arm: arm_name,
            object,
        });
        run.gripper(env, true);
        // Backing off, the object just set down and what rides in it (the chicken leg in the
        // pot) are out of the checks, as the validator allows.
        let released: Vec<usize> = held.carried().map(|(b, _)| b).collect();
        run.line(env, &solver, &back, &released, opts, rng)?;
        run.gripper(env, false);
        let carry = env.carry(arm).to_vec();
        run.free(env, &carry, &opts.rrt, rng)
    })
}

/// Sprinkles from the shaker arm `arm` holds: to `world_from_shaker` over the region (tipped),
/// a shake of the wrist, and back to carry.
pub fn sprinkle(
    env: &mut Env,
    arm: usize,
    world_from_shaker: &Pose,
    base: &BaseConf,
    opts: &ManipOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Manipulation, SampleFailure> {
    let scene = env.scene;
    let held = env
        .state()
        .held
        .get(arm)
        .cloned()
        .flatten()
        .ok_or_else(|| SampleFailure::NotApplicable("the hand holds no shaker".into()))?;
    let solver = IkSolver::new(&scene.robot, arm, false)?;
    guarded(env, arm, base, |env, run| {
        let pour = world_from_shaker * held.hand_from_object.inverse();
        let mut qs = run.st.robot.clone();
        ik_from(env, &solver, &mut qs, &pour, &opts.ik, rng)?;
        let pour_q = arm_of(env, &qs, arm);
        run.free(env, &pour_q, &opts.rrt, rng)?;
        // Shake: the wrist flexes a little each way and comes back.
        let wrist = pour_q.len().saturating_sub(2);
        let space = crate::config::arm_space(scene, arm).refined(crate::space::FINAL_REFINEMENT);
        let mut shake = vec![pour_q.clone()];
        for d in [0.15, -0.15, 0.0] {
            let mut w = pour_q.clone();
            w[wrist] = (w[wrist] + d).clamp(space.lower[wrist], space.upper[wrist]);
            shake.push(w);
        }
        env.set_state(&run.st);
        check_path(env, arm, &space, &shake)?;
        let dofs = scene.robot.arms[arm].dofs.clone();
        let t = Trajectory::new(scene, TrajectoryKind::Arm, &dofs, shake, attachments(env));
        let t = with_gripper(env, t, arm, &run.st.robot);
        run.steps.push(Step::Move(t));
        let carry = env.carry_holding(arm).to_vec();
        run.free(env, &carry, &opts.rrt, rng)
    })
}

/// Checks a path of arm values edge by edge in the env's current state.
fn check_path(
    env: &mut Env,
    arm: usize,
    space: &JointSpace,
    path: &[Vec<f64>],
) -> Result<(), SampleFailure> {
    let dofs = env.scene.robot.arms[arm].dofs.clone();
    let q = env.state().robot.clone();
    env.set_buffer(&q);
    let mut buf = vec![0.0; dofs.len()];
    for w in path.windows(2) {
        if !space.edge_valid(&w[0], &w[1], &mut buf, &mut |x| env.sub_valid(&dofs, x))
            || !env.sub_valid(&dofs, &w[1])
        {
            let hit = crate::plan::with(&q, &dofs, &buf);
            let mut collided = Collided::new();
            collided.merge(&env.collided(&hit));
            return Err(PlanFailure::NoPath {
                iterations: 0,
                restarts: 0,
                collided,
            }
            .into());
        }
    }
    Ok(())
}
