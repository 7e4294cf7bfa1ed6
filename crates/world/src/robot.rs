//! A robot: its kinematic model plus the description of what its joints are for
//! (base, torso, arms, tool frames, grippers, tucked configuration, allowed self-collisions).
//!
//! The description is a TOML file next to the URDF (`scenes/robots/pr2.toml`).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Location, Result, line_of};
use crate::model::{LinkId, Model};
use crate::tomlfile;
use crate::urdf;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    urdf: String,
    base_joints: [String; 3],
    torso_joint: String,
    #[serde(default)]
    torso_default: f64,
    arm: Vec<ArmFile>,
    #[serde(default)]
    self_collision: SelfCollisionFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmFile {
    name: String,
    joints: Vec<String>,
    tool_frame: String,
    #[serde(default)]
    gripper_joints: Vec<String>,
    #[serde(default)]
    gripper_open: Vec<f64>,
    #[serde(default)]
    gripper_closed: Vec<f64>,
    tucked: Vec<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SelfCollisionFile {
    #[serde(default)]
    allowed: Vec<[String; 2]>,
}

/// One arm of a robot.
#[derive(Debug, Clone)]
pub struct Arm {
    /// Name used by the planner (`left`, `right`).
    pub name: String,
    /// Configuration indices of the arm joints, shoulder first.
    pub dofs: Vec<usize>,
    /// The tool (grasp) frame.
    pub tool: LinkId,
    /// Configuration indices of the gripper joints.
    pub gripper_dofs: Vec<usize>,
    /// Gripper values when open.
    pub gripper_open: Vec<f64>,
    /// Gripper values when closed.
    pub gripper_closed: Vec<f64>,
    /// The tucked arm configuration (one value per arm joint).
    pub tucked: Vec<f64>,
}

/// A robot model with its description.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The kinematic model.
    pub model: Model,
    /// The description file it was loaded from.
    pub path: PathBuf,
    /// Configuration indices of base x, y, yaw.
    pub base_dofs: [usize; 3],
    /// Configuration index of the torso lift.
    pub torso_dof: usize,
    /// Torso height of the default configuration.
    pub torso_default: f64,
    /// Arms in file order.
    pub arms: Vec<Arm>,
    /// Extra allowed self-collision pairs from the file (the computed ones live in the checker).
    pub allowed_extra: Vec<(LinkId, LinkId)>,
}

impl Robot {
    /// Loads a robot description (TOML) and the URDF it names (relative to the TOML).
    pub fn load(path: impl AsRef<Path>) -> Result<Robot> {
        let path = path.as_ref();
        let (file, text): (RobotFile, String) = tomlfile::read(path)?;
        let at = |needle: &str| Location::line(path, line_of(&text, needle));
        let dir = path.parent().unwrap_or(Path::new("."));
        let model = urdf::load_file(dir.join(&file.urdf))?;
        let dof = |name: &str| {
            model
                .dof_of(name)
                .map_err(|e| Error::invalid(at(name), e.to_string()))
        };
        let base_dofs = [
            dof(&file.base_joints[0])?,
            dof(&file.base_joints[1])?,
            dof(&file.base_joints[2])?,
        ];
        let torso_dof = dof(&file.torso_joint)?;
        let mut arms = Vec::new();
        for a in &file.arm {
            let dofs = a
                .joints
                .iter()
                .map(|j| dof(j))
                .collect::<Result<Vec<_>>>()?;
            let gripper_dofs = a
                .gripper_joints
                .iter()
                .map(|j| dof(j))
                .collect::<Result<Vec<_>>>()?;
            let tool = model
                .link_id(&a.tool_frame)
                .map_err(|e| Error::invalid(at(&a.tool_frame), e.to_string()))?;
            if a.tucked.len() != dofs.len() {
                return Err(Error::invalid(
                    at(&format!("name = \"{}\"", a.name)),
                    format!(
                        "arm `{}`: `tucked` has {} values for {} joints",
                        a.name,
                        a.tucked.len(),
                        dofs.len()
                    ),
                ));
            }
            for (v, n) in [
                (&a.gripper_open, "gripper_open"),
                (&a.gripper_closed, "gripper_closed"),
            ] {
                if v.len() != gripper_dofs.len() {
                    return Err(Error::invalid(
                        at(n),
                        format!("arm `{}`: `{n}` needs one value per gripper joint", a.name),
                    ));
                }
            }
            arms.push(Arm {
                name: a.name.clone(),
                dofs,
                tool,
                gripper_dofs,
                gripper_open: a.gripper_open.clone(),
                gripper_closed: a.gripper_closed.clone(),
                tucked: a.tucked.clone(),
            });
        }
        let mut allowed_extra = Vec::new();
        for [a, b] in &file.self_collision.allowed {
            let la = model
                .link_id(a)
                .map_err(|e| Error::invalid(at(a), e.to_string()))?;
            let lb = model
                .link_id(b)
                .map_err(|e| Error::invalid(at(b), e.to_string()))?;
            allowed_extra.push((la, lb));
        }
        let robot = Robot {
            model,
            path: path.to_path_buf(),
            base_dofs,
            torso_dof,
            torso_default: file.torso_default,
            arms,
            allowed_extra,
        };
        robot
            .model
            .check_configuration(&robot.tucked_configuration())
            .map_err(|e| {
                Error::invalid(Location::file(path), format!("tucked configuration: {e}"))
            })?;
        Ok(robot)
    }

    /// The arm called `name`.
    pub fn arm(&self, name: &str) -> Result<&Arm> {
        self.arms
            .iter()
            .find(|a| a.name == name)
            .ok_or_else(|| Error::unknown("arm", name, self.arms.iter().map(|a| a.name.as_str())))
    }

    /// Index of the arm called `name`.
    pub fn arm_index(&self, name: &str) -> Result<usize> {
        self.arms
            .iter()
            .position(|a| a.name == name)
            .ok_or_else(|| Error::unknown("arm", name, self.arms.iter().map(|a| a.name.as_str())))
    }

    /// Base at the origin, torso at its default, every arm tucked, grippers closed.
    pub fn tucked_configuration(&self) -> Vec<f64> {
        let mut q = self.model.zero_configuration();
        if let Some(t) = q.get_mut(self.torso_dof) {
            *t = self.torso_default;
        }
        for arm in &self.arms {
            for (&d, &v) in arm.dofs.iter().zip(&arm.tucked) {
                q[d] = v;
            }
            for (&d, &v) in arm.gripper_dofs.iter().zip(&arm.gripper_closed) {
                q[d] = v;
            }
        }
        q
    }

    /// Configuration indices of an arm's joints, optionally followed by the torso and the
    /// base (x, y, yaw): the columns of [`crate::kinematics::jacobian`] for that chain.
    pub fn chain_dofs(&self, arm: usize, torso: bool, base: bool) -> Vec<usize> {
        let mut dofs = self
            .arms
            .get(arm)
            .map(|a| a.dofs.clone())
            .unwrap_or_default();
        if torso {
            dofs.push(self.torso_dof);
        }
        if base {
            dofs.extend(self.base_dofs);
        }
        dofs
    }

    /// Writes the base pose (x, y, yaw) into configuration `q`.
    pub fn set_base(&self, q: &mut [f64], x: f64, y: f64, yaw: f64) {
        q[self.base_dofs[0]] = x;
        q[self.base_dofs[1]] = y;
        q[self.base_dofs[2]] = yaw;
    }
}
