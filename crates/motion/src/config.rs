//! Robot configurations the domain relies on, and the joint spaces the planners search.
//!
//! - The *carry* configuration of an arm (gripper forward in front of the shoulder, elbow bent,
//!   close to the body) starts and ends every manipulation, so arm configurations never enter
//!   the symbolic state. It is solved once by IK from the tucked configuration.
//! - A [`BaseConf`] is where the robot stands: base x, y, yaw and the torso height (the torso
//!   moves with the base, so IK at a base conf is arm-only and the base conf fully describes
//!   the stance a TAMP stream hands on).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use world::{JointKind, Pose, Scene, Vec3, WorldState};

use crate::failure::MotionError;
use crate::ik::{IkOptions, IkSolver};
use crate::space::{ANGLE_RESOLUTION, JointSpace, LINEAR_RESOLUTION};

/// Where the robot stands: base pose and torso height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaseConf {
    /// Base x, metres.
    pub x: f64,
    /// Base y, metres.
    pub y: f64,
    /// Base yaw, radians.
    pub yaw: f64,
    /// Torso lift, metres.
    pub torso: f64,
}

impl BaseConf {
    /// The stance of the robot in `state`.
    pub fn of(scene: &Scene, state: &WorldState) -> BaseConf {
        let b = scene.robot.base_dofs;
        BaseConf {
            x: state.robot[b[0]],
            y: state.robot[b[1]],
            yaw: state.robot[b[2]],
            torso: state.robot[scene.robot.torso_dof],
        }
    }

    /// Writes the stance into robot configuration `q`.
    pub fn write(&self, scene: &Scene, q: &mut [f64]) {
        scene.robot.set_base(q, self.x, self.y, self.yaw);
        q[scene.robot.torso_dof] = self.torso;
    }

    /// As the values of [`base_dofs`].
    pub fn values(&self) -> [f64; 4] {
        [self.x, self.y, self.yaw, self.torso]
    }

    /// From the values of [`base_dofs`].
    pub fn from_values(v: &[f64]) -> BaseConf {
        let at = |i: usize| v.get(i).copied().unwrap_or(0.0);
        BaseConf {
            x: at(0),
            y: at(1),
            yaw: at(2),
            torso: at(3),
        }
    }

    /// `world_from_base` as a pose (yaw about z).
    pub fn pose(&self) -> Pose {
        Pose::new(Vec3::new(self.x, self.y, 0.0), Vec3::z() * self.yaw)
    }
}

/// Configuration indices of a base motion: x, y, yaw, torso.
pub fn base_dofs(scene: &Scene) -> [usize; 4] {
    let b = scene.robot.base_dofs;
    [b[0], b[1], b[2], scene.robot.torso_dof]
}

/// The index of the arm called `name`, checked against the variant's usable arms.
pub fn arm_index(scene: &Scene, state: &WorldState, name: &str) -> Result<usize, MotionError> {
    let i = scene.robot.arm_index(name)?;
    if !state.usable_arms.iter().any(|a| a == name) {
        return Err(MotionError::Input(format!(
            "arm `{name}` is not usable in variant `{}` (usable: {})",
            state.variant,
            state.usable_arms.join(", ")
        )));
    }
    Ok(i)
}

/// The tool's carry pose in the frame of the link the arm hangs from (the torso): 52 cm ahead,
/// 30 cm out to the arm's side, 22 cm above the shoulder, gripper forward. High, so that what
/// the hand holds clears counters and stove when the robot stands at them; the elbow is bent
/// near its limit (nearer the chest the PR2 wrist cannot get).
fn carry_target(scene: &Scene, arm: usize) -> Result<Pose, MotionError> {
    let robot = &scene.robot;
    let a = &robot.arms[arm];
    let m = &robot.model;
    let first = m.joint(m.dofs[a.dofs[0]]);
    // Which side: the sign of the shoulder's offset from the torso.
    let side = first.parent_from_joint.translation.y.signum();
    let side = if side == 0.0 { 1.0 } else { side };
    Ok(Pose::translation(0.42, side * 0.28, 0.35))
}

/// Solves (and caches) both carry configurations of every arm now, so that the first motion
/// query of a process does not pay for them (an actor calls this while it starts up).
pub fn prepare_carries(scene: &Scene) -> Result<(), MotionError> {
    for a in 0..scene.robot.arms.len() {
        carry_configuration(scene, a)?;
        holding_carry_configuration(scene, a)?;
    }
    Ok(())
}

/// The carry configuration of arm `arm` with an empty hand (values for its joints, shoulder
/// first).
pub fn carry_configuration(scene: &Scene, arm: usize) -> Result<Vec<f64>, MotionError> {
    carry_with(scene, arm, 0.0)
}

/// The carry configuration of arm `arm` while it holds something: the same tool pose, with the
/// wrist kept straight so the held object stays clear of the forearm.
pub fn holding_carry_configuration(scene: &Scene, arm: usize) -> Result<Vec<f64>, MotionError> {
    carry_with(scene, arm, 0.1)
}

/// Carry configurations solved so far, by robot fingerprint, arm and wrist weight. Every
/// [`crate::Env`] needs both carries of every arm (160 IK solves): without the cache they took
/// half of a whole episode's time, over and over for the same robot.
static CARRIES: std::sync::Mutex<Vec<(u64, Vec<f64>)>> = std::sync::Mutex::new(Vec::new());

/// What a carry configuration depends on: the robot's kinematics and arms (not the world).
fn carry_key(scene: &Scene, arm: usize, wrist_weight: f64) -> u64 {
    use std::hash::{Hash, Hasher};
    let r = &scene.robot;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    format!(
        "{:?}",
        (
            &r.model.joints,
            r.model.root,
            &r.arms,
            r.base_dofs,
            r.torso_dof
        )
    )
    .hash(&mut h);
    r.torso_default.to_bits().hash(&mut h);
    arm.hash(&mut h);
    wrist_weight.to_bits().hash(&mut h);
    h.finish()
}

fn carry_with(scene: &Scene, arm: usize, wrist_weight: f64) -> Result<Vec<f64>, MotionError> {
    let key = carry_key(scene, arm, wrist_weight);
    let cache = |c: std::sync::MutexGuard<'_, Vec<(u64, Vec<f64>)>>| {
        c.iter().find(|(k, _)| *k == key).map(|(_, q)| q.clone())
    };
    if let Some(q) = cache(CARRIES.lock().unwrap_or_else(|p| p.into_inner())) {
        return Ok(q);
    }
    let q = solve_carry(scene, arm, wrist_weight)?;
    let mut c = CARRIES.lock().unwrap_or_else(|p| p.into_inner());
    if !c.iter().any(|(k, _)| *k == key) {
        c.push((key, q.clone()));
    }
    Ok(q)
}

fn solve_carry(scene: &Scene, arm: usize, wrist_weight: f64) -> Result<Vec<f64>, MotionError> {
    let robot = &scene.robot;
    let a = robot
        .arms
        .get(arm)
        .ok_or_else(|| MotionError::Input(format!("arm index {arm} does not exist")))?;
    let m = &robot.model;
    let mut q = robot.tucked_configuration();
    let parent = m.joint(m.dofs[a.dofs[0]]).parent;
    let world_from_parent = m
        .relative_pose(&q, m.root, parent)
        .ok_or_else(|| MotionError::Setup("arm is not attached to the robot root".into()))?;
    let target = world_from_parent * carry_target(scene, arm)?;
    let solver = IkSolver::new(robot, arm, false)?;
    let side = carry_target(scene, arm)?.translation.y.signum();
    let opts = IkOptions {
        use_torso: false,
        restarts: 0,
        iterations: 200,
        ..IkOptions::default()
    };
    // Of the solutions from a fixed set of seeds, the one whose elbow and wrist stay closest to
    // the body (least out to the side, least forward): doors and shelves beside the robot
    // stay clear of its arms.
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut best: Option<(f64, Vec<f64>)> = None;
    for k in 0..40 {
        for (i, &d) in a.dofs.iter().enumerate() {
            let j = m.joint(m.dofs[d]);
            let (lo, hi) = if j.lower.is_finite() {
                (j.lower, j.upper)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            q[d] = if k == 0 {
                if i == 3 {
                    (-1.6_f64).clamp(lo, hi)
                } else {
                    0.0_f64.clamp(lo, hi)
                }
            } else {
                rand::RngExt::random_range(&mut rng, lo..=hi)
            };
        }
        if solver
            .solve(&mut q, &target, &opts, &mut rng, |_| Ok(()))
            .is_err()
        {
            continue;
        }
        let poses = m.forward_kinematics(&q, &Pose::identity());
        let parent_from_world = world_from_parent.inverse();
        let score = a
            .dofs
            .iter()
            .map(|&d| {
                let l = m.joint(m.dofs[d]).child;
                let p = parent_from_world * world::Point::from(poses[l.0].translation.vector);
                (side * p.y).max(0.0) + 0.5 * p.x.max(0.0)
            })
            .fold(0.0, f64::max)
            // A straight wrist keeps what the hand holds away from the forearm.
            + wrist_weight * q[a.dofs[a.dofs.len().saturating_sub(2)]].abs();
        if best.as_ref().is_none_or(|(s, _)| score < *s) {
            // Continuous joints in (-pi, pi], as world states keep them.
            let values = a
                .dofs
                .iter()
                .map(|&d| {
                    if m.joint(m.dofs[d]).kind == JointKind::Continuous {
                        crate::trajectory::wrap_angle(q[d])
                    } else {
                        q[d]
                    }
                })
                .collect();
            best = Some((score, values));
        }
    }
    best.map(|(_, v)| v)
        .ok_or_else(|| MotionError::Setup(format!("no carry configuration for arm `{}`", a.name)))
}

/// The arm configuration between actions: usable arms at carry (the holding carry when the
/// hand holds something), arms the variant does not use tucked. Writes into `q`.
pub fn canonical_arms(
    scene: &Scene,
    state: &WorldState,
    carry: &[Vec<f64>],
    holding: &[Vec<f64>],
    q: &mut [f64],
) {
    for (i, a) in scene.robot.arms.iter().enumerate() {
        let usable = state.usable_arms.iter().any(|u| u == &a.name);
        let held = state.held.get(i).is_some_and(|h| h.is_some());
        let pick = if held { holding } else { carry };
        let values = if usable {
            pick.get(i).map_or(a.tucked.as_slice(), |c| c.as_slice())
        } else {
            a.tucked.as_slice()
        };
        for (&d, &v) in a.dofs.iter().zip(values) {
            q[d] = v;
        }
    }
}

/// The joint space of one arm (2° resolution; continuous joints wrap).
pub fn arm_space(scene: &Scene, arm: usize) -> JointSpace {
    let dofs = &scene.robot.arms[arm].dofs;
    space_of(scene, dofs)
}

/// The base space: x, y within `limits` (min, max corners), yaw wrapping, torso in its limits.
pub fn base_space(scene: &Scene, limits: &BaseLimits) -> JointSpace {
    space_of(scene, &base_dofs(scene)).with_xy(limits)
}

/// Base and one arm: [`base_dofs`] followed by the arm's joints.
pub fn base_arm_space(scene: &Scene, arm: usize, limits: &BaseLimits) -> JointSpace {
    let mut dofs = base_dofs(scene).to_vec();
    dofs.extend(&scene.robot.arms[arm].dofs);
    space_of(scene, &dofs).with_xy(limits)
}

/// The joint space of `dofs` with the model's limits.
pub fn space_of(scene: &Scene, dofs: &[usize]) -> JointSpace {
    let m = &scene.robot.model;
    let mut s = JointSpace {
        lower: Vec::new(),
        upper: Vec::new(),
        wrap: Vec::new(),
        resolution: Vec::new(),
    };
    for &d in dofs {
        let j = m.joint(m.dofs[d]);
        let wrap = j.kind == JointKind::Continuous || !j.lower.is_finite();
        s.lower
            .push(if wrap { -std::f64::consts::PI } else { j.lower });
        s.upper
            .push(if wrap { std::f64::consts::PI } else { j.upper });
        s.wrap.push(wrap);
        s.resolution.push(if j.kind == JointKind::Prismatic {
            LINEAR_RESOLUTION
        } else {
            ANGLE_RESOLUTION
        });
    }
    s
}

impl JointSpace {
    /// Replaces the limits of the first two dimensions (base x, y) by `limits`.
    fn with_xy(mut self, limits: &BaseLimits) -> JointSpace {
        for i in 0..2 {
            self.lower[i] = limits.min[i];
            self.upper[i] = limits.max[i];
        }
        self
    }
}

/// Where the base may go: an x, y box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaseLimits {
    /// Lower x, y corner.
    pub min: [f64; 2],
    /// Upper x, y corner.
    pub max: [f64; 2],
}

/// Margin around the furniture the base may use, metres.
const BASE_MARGIN: f64 = 1.5;

impl BaseLimits {
    /// The box around every non-movable body, grown by 1.5 m, except that the base never goes
    /// past the far side of the furniture from where the robot starts (the scene has no walls:
    /// the kitchen's counters stand against one). The scene file has no base limits of its own.
    pub fn of(scene: &Scene, state: &WorldState) -> BaseLimits {
        let mut b = world::Aabb::empty();
        for (i, body) in scene.bodies.iter().enumerate() {
            if !body.movable {
                b = b.merged(&scene.body_aabb(state, i));
            }
        }
        let p = BaseConf::of(scene, state);
        if b.is_empty() {
            return BaseLimits {
                min: [p.x - BASE_MARGIN, p.y - BASE_MARGIN],
                max: [p.x + BASE_MARGIN, p.y + BASE_MARGIN],
            };
        }
        let start = [p.x, p.y];
        let (lo, hi) = ([b.min.x, b.min.y], [b.max.x, b.max.y]);
        let mut out = BaseLimits {
            min: [lo[0] - BASE_MARGIN, lo[1] - BASE_MARGIN],
            max: [hi[0] + BASE_MARGIN, hi[1] + BASE_MARGIN],
        };
        for i in 0..2 {
            if start[i] > hi[i] {
                out.min[i] = lo[i];
            } else if start[i] < lo[i] {
                out.max[i] = hi[i];
            }
        }
        out
    }

    /// True when (x, y) is inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.min[0] && x <= self.max[0] && y >= self.min[1] && y <= self.max[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::Env;
    use crate::testutil::kitchen;

    #[test]
    fn cached_carries_are_the_solved_ones_and_follow_a_changed_robot() {
        let scene = kitchen();
        for arm in 0..scene.robot.arms.len() {
            let cached = carry_configuration(&scene, arm).expect("carry");
            assert_eq!(cached, solve_carry(&scene, arm, 0.0).expect("solve"));
            let holding = holding_carry_configuration(&scene, arm).expect("carry");
            assert_eq!(holding, solve_carry(&scene, arm, 0.1).expect("solve"));
        }
        // Another robot (a shoulder lowered by 5 cm) is not served the first one's carry.
        let mut other = kitchen();
        let first = other.robot.model.dofs[other.robot.arms[0].dofs[0]];
        other.robot.model.joints[first.0]
            .parent_from_joint
            .translation
            .z -= 0.05;
        let moved = carry_configuration(&other, 0).expect("carry");
        assert_eq!(moved, solve_carry(&other, 0, 0.0).expect("solve"));
        assert_ne!(moved, carry_configuration(&scene, 0).expect("carry"));
    }

    #[test]
    fn carry_is_collision_free_and_in_front_of_the_shoulder() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let mut q = st.robot.clone();
        for arm in 0..scene.robot.arms.len() {
            let c = carry_configuration(&scene, arm).expect("carry");
            for (&d, &v) in scene.robot.arms[arm].dofs.iter().zip(&c) {
                q[d] = v;
            }
        }
        scene.robot.model.check_configuration(&q).expect("limits");
        assert!(env.robot_valid(&q), "{:?}", env.obstacles(&q));
        // Gripper forward: the tool x axis is the base's x axis.
        let solver = IkSolver::new(&scene.robot, 0, false).expect("solver");
        let tool = solver.tool_pose(&q);
        let base = BaseConf::of(&scene, &st).pose();
        let fwd = (base.inverse() * tool).rotation * Vec3::x();
        assert!(fwd.x > 0.99, "{fwd:?}");
    }

    #[test]
    fn canonical_arms_are_collision_free_in_every_variant() {
        let scene = kitchen();
        for v in &scene.variants {
            let st = scene.state(v, None).expect("state");
            let mut env = Env::new(&scene, &st).expect("env");
            let carry: Vec<Vec<f64>> = (0..2).map(|a| env.carry(a).to_vec()).collect();
            let holding: Vec<Vec<f64>> = (0..2).map(|a| env.carry_holding(a).to_vec()).collect();
            let mut q = st.robot.clone();
            canonical_arms(&scene, &st, &carry, &holding, &mut q);
            assert!(env.robot_valid(&q), "{v}: {:?}", env.obstacles(&q));
        }
    }

    #[test]
    fn base_limits_hold_the_start() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let l = BaseLimits::of(&scene, &st);
        let p = BaseConf::of(&scene, &st);
        assert!(l.contains(p.x, p.y));
        let s = base_space(&scene, &l);
        assert_eq!(s.dim(), 4);
        assert!(s.wrap[2] && !s.wrap[3]);
    }
}
