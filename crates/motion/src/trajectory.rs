//! Trajectories: what the planner hands the executor, serializable (it crosses processes).
//!
//! A [`Trajectory`] is one continuous motion of some robot joints (and, for a door pull, of the
//! articulated joint the hand drags along), with what each hand holds while it runs. A
//! [`Sequence`] strings trajectories together with the grasp and release events between them:
//! a pick is carry → pre-grasp → grasp, *attach*, lift → carry.

use serde::{Deserialize, Serialize};
use world::{JointKind, Pose, Scene, WorldState};

use crate::failure::MotionError;

/// Which joints a trajectory moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryKind {
    /// One arm (and possibly the torso).
    Arm,
    /// The base (x, y, yaw).
    Base,
    /// Base and one arm together.
    BaseArm,
}

/// An object held by a hand during a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attachment {
    /// The arm (`left`, `right`).
    pub arm: String,
    /// The object's planning name.
    pub object: String,
    /// The object in the tool frame.
    pub hand_from_object: Pose,
}

/// An articulated joint that moves along with the robot (the door in a pull).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrivenJoint {
    /// The articulated object's planning name.
    pub object: String,
    /// Its value at each waypoint.
    pub values: Vec<f64>,
}

/// One continuous motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Which joints move.
    pub kind: TrajectoryKind,
    /// Robot joint names (URDF), one per waypoint entry.
    pub joints: Vec<String>,
    /// Configuration indices of those joints (into the robot configuration).
    pub dofs: Vec<usize>,
    /// The joint values along the motion, first = start.
    pub waypoints: Vec<Vec<f64>>,
    /// Time of each waypoint from the start, seconds.
    pub times: Vec<f64>,
    /// What the hands hold while this runs.
    pub attached: Vec<Attachment>,
    /// An articulated joint moved by the hand, if any.
    pub driven: Option<DrivenJoint>,
}

/// Nominal joint speeds for timing a path: radians or metres per second.
const ARM_SPEED: f64 = 1.0;
const BASE_LINEAR_SPEED: f64 = 0.4;
const BASE_ANGULAR_SPEED: f64 = 0.8;
const TORSO_SPEED: f64 = 0.1;

impl Trajectory {
    /// A trajectory over `dofs` through `waypoints`, timed at nominal joint speeds.
    pub fn new(
        scene: &Scene,
        kind: TrajectoryKind,
        dofs: &[usize],
        waypoints: Vec<Vec<f64>>,
        attached: Vec<Attachment>,
    ) -> Trajectory {
        let m = &scene.robot.model;
        let joints = dofs
            .iter()
            .map(|&d| m.joint(m.dofs[d]).name.clone())
            .collect();
        let speeds: Vec<f64> = dofs
            .iter()
            .map(|&d| {
                if d == scene.robot.torso_dof {
                    TORSO_SPEED
                } else if d == scene.robot.base_dofs[0] || d == scene.robot.base_dofs[1] {
                    BASE_LINEAR_SPEED
                } else if d == scene.robot.base_dofs[2] {
                    BASE_ANGULAR_SPEED
                } else if m.joint(m.dofs[d]).kind == JointKind::Prismatic {
                    TORSO_SPEED
                } else {
                    ARM_SPEED
                }
            })
            .collect();
        let mut times = Vec::with_capacity(waypoints.len());
        let mut t = 0.0;
        for (i, w) in waypoints.iter().enumerate() {
            if i > 0 {
                let prev = &waypoints[i - 1];
                let dt = w
                    .iter()
                    .zip(prev)
                    .zip(&speeds)
                    .map(|((a, b), s)| (a - b).abs() / s)
                    .fold(0.0, f64::max);
                t += dt.max(1e-3);
            }
            times.push(t);
        }
        Trajectory {
            kind,
            joints,
            dofs: dofs.to_vec(),
            waypoints,
            times,
            attached,
            driven: None,
        }
    }

    /// The first waypoint.
    pub fn start(&self) -> &[f64] {
        self.waypoints.first().map_or(&[], |w| w.as_slice())
    }

    /// The last waypoint.
    pub fn end(&self) -> &[f64] {
        self.waypoints.last().map_or(&[], |w| w.as_slice())
    }

    /// Duration in seconds.
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The robot configuration at waypoint `i`, starting from `q`.
    pub fn configuration_at(&self, q: &[f64], i: usize) -> Vec<f64> {
        let mut out = q.to_vec();
        if let Some(w) = self.waypoints.get(i) {
            for (&d, &v) in self.dofs.iter().zip(w) {
                if let Some(x) = out.get_mut(d) {
                    *x = v;
                }
            }
        }
        out
    }

    /// Checks internal consistency (sizes) against `scene`.
    pub fn check(&self, scene: &Scene) -> Result<(), MotionError> {
        let n = scene.robot.model.dof_count();
        if self.dofs.iter().any(|&d| d >= n) || self.dofs.len() != self.joints.len() {
            return Err(MotionError::Input(
                "trajectory names joints the robot does not have".into(),
            ));
        }
        if self.waypoints.is_empty() || self.times.len() != self.waypoints.len() {
            return Err(MotionError::Input(format!(
                "trajectory has {} waypoints and {} times",
                self.waypoints.len(),
                self.times.len()
            )));
        }
        if let Some(w) = self.waypoints.iter().find(|w| w.len() != self.dofs.len()) {
            return Err(MotionError::Input(format!(
                "a waypoint has {} values for {} joints",
                w.len(),
                self.dofs.len()
            )));
        }
        if let Some(d) = &self.driven {
            scene.object(&d.object)?;
            if d.values.len() != self.waypoints.len() {
                return Err(MotionError::Input(format!(
                    "driven joint `{}` has {} values for {} waypoints",
                    d.object,
                    d.values.len(),
                    self.waypoints.len()
                )));
            }
        }
        Ok(())
    }

    /// Moves the robot (and the driven joint) of `state` to the end of the trajectory.
    /// Attachments are not changed: a [`Sequence`] does that.
    pub fn apply(&self, scene: &Scene, state: &mut WorldState) -> Result<(), MotionError> {
        self.check(scene)?;
        let mut q = self.configuration_at(&state.robot, self.waypoints.len() - 1);
        // Planners unwrap angles of continuous joints (the base turns the short way); the
        // state keeps them in (-pi, pi] so later plans and limit checks see one value per angle.
        let m = &scene.robot.model;
        for (d, v) in q.iter_mut().enumerate() {
            if m.joint(m.dofs[d]).kind == world::JointKind::Continuous {
                *v = wrap_angle(*v);
            }
        }
        scene.set_robot_configuration(state, &q)?;
        if let Some(d) = &self.driven
            && let Some(&v) = d.values.last()
        {
            scene.set_joint(state, &d.object, v)?;
        }
        Ok(())
    }
}

/// One step of a manipulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Step {
    /// Run a trajectory.
    Move(Trajectory),
    /// Close the hand on an object: from here on it moves with the tool.
    Attach(Attachment),
    /// Open the hand: the object stays where it is.
    Detach {
        /// The arm.
        arm: String,
        /// The object released.
        object: String,
    },
}

/// Trajectories with the grasp and release events between them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Sequence {
    /// The steps, in order.
    pub steps: Vec<Step>,
}

impl Sequence {
    /// The trajectories, in order.
    pub fn trajectories(&self) -> impl Iterator<Item = &Trajectory> {
        self.steps.iter().filter_map(|s| match s {
            Step::Move(t) => Some(t),
            _ => None,
        })
    }

    /// Total duration in seconds.
    pub fn duration(&self) -> f64 {
        self.trajectories().map(Trajectory::duration).sum()
    }

    /// Plays the sequence on `state`: robot and driven joints to each end, attach and detach.
    pub fn apply(&self, scene: &Scene, state: &mut WorldState) -> Result<(), MotionError> {
        for s in &self.steps {
            match s {
                Step::Move(t) => t.apply(scene, state)?,
                Step::Attach(a) => {
                    scene.attach_with(state, &a.arm, &a.object, a.hand_from_object)?;
                }
                Step::Detach { arm, .. } => scene.detach(state, arm)?,
            }
        }
        Ok(())
    }
}

/// An angle in (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI { w + TAU } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;

    #[test]
    fn times_grow_and_serde_round_trips() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let dofs = scene.robot.arms[0].dofs.clone();
        let a: Vec<f64> = dofs.iter().map(|&d| st.robot[d]).collect();
        let mut b = a.clone();
        b[0] += 0.5;
        let t = Trajectory::new(&scene, TrajectoryKind::Arm, &dofs, vec![a, b], vec![]);
        assert_eq!(t.joints[0], "l_shoulder_pan_joint");
        assert!((t.duration() - 0.5).abs() < 1e-9);
        let json = serde_json::to_string(&Sequence {
            steps: vec![Step::Move(t.clone())],
        })
        .expect("json");
        let back: Sequence = serde_json::from_str(&json).expect("back");
        assert_eq!(back.steps[0], Step::Move(t.clone()));
        let mut st2 = st.clone();
        t.apply(&scene, &mut st2).expect("apply");
        assert!((st2.robot[dofs[0]] - st.robot[dofs[0]] - 0.5).abs() < 1e-12);
    }
}
