//! Kinematic tree of one URDF: links, joints, configuration vectors, forward kinematics.
//!
//! A configuration `q` has one entry per *degree of freedom*: every revolute, continuous or
//! prismatic joint that does not mimic another, in the order the joints appear in the file.
//! Mimic joints follow their master (`multiplier * q_master + offset`); fixed joints have none.

use std::collections::HashMap;

use nalgebra::{Translation3, Unit, UnitQuaternion};

use crate::error::{Error, Result};
use crate::geometry::{Pose, Rgba, Shape, Vec3};

/// Index of a link in [`Model::links`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

/// Index of a joint in [`Model::joints`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// The kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis within limits.
    Revolute,
    /// Rotation about the axis without limits.
    Continuous,
    /// Translation along the axis within limits.
    Prismatic,
    /// No motion.
    Fixed,
}

/// A primitive shape placed in its link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkShape {
    /// The primitive.
    pub shape: Shape,
    /// Where it sits in the link frame.
    pub link_from_shape: Pose,
    /// Display colour (visual shapes; collision shapes carry the link's first visual colour).
    pub color: Rgba,
}

/// One rigid link.
#[derive(Debug, Clone)]
pub struct Link {
    /// Name as in the URDF.
    pub name: String,
    /// The joint that connects this link to its parent (`None` for the root).
    pub parent_joint: Option<JointId>,
    /// Visual geometry (primitives; meshes fall back to the collision primitives).
    pub visuals: Vec<LinkShape>,
    /// Collision geometry (primitives only).
    pub collisions: Vec<LinkShape>,
}

/// `q_this = multiplier * q_master + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// The joint followed.
    pub master: JointId,
    /// Gain.
    pub multiplier: f64,
    /// Offset.
    pub offset: f64,
}

/// One joint.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Name as in the URDF.
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// The joint frame in the parent link frame (the URDF `<origin>`).
    pub parent_from_joint: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vec3>,
    /// Lower limit (radians or metres; `-inf` for continuous joints).
    pub lower: f64,
    /// Upper limit (`+inf` for continuous joints).
    pub upper: f64,
    /// Follows another joint.
    pub mimic: Option<Mimic>,
    /// Index into the configuration vector, for degrees of freedom.
    pub dof: Option<usize>,
}

impl Joint {
    /// The child link frame in the parent link frame at joint value `value`.
    pub fn parent_from_child(&self, value: f64) -> Pose {
        match self.kind {
            JointKind::Fixed => self.parent_from_joint,
            JointKind::Revolute | JointKind::Continuous => {
                self.parent_from_joint
                    * Pose::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&self.axis, value),
                    )
            }
            JointKind::Prismatic => {
                self.parent_from_joint
                    * Pose::from_parts(
                        Translation3::from(self.axis.into_inner() * value),
                        UnitQuaternion::identity(),
                    )
            }
        }
    }

    /// True when `value` is within the limits (with a tiny tolerance for round-off).
    pub fn within_limits(&self, value: f64) -> bool {
        value.is_finite() && value >= self.lower - 1e-9 && value <= self.upper + 1e-9
    }
}

/// A kinematic tree.
#[derive(Debug, Clone)]
pub struct Model {
    /// The URDF's robot name.
    pub name: String,
    /// Links; `LinkId(i)` is `links[i]`.
    pub links: Vec<Link>,
    /// Joints; `JointId(i)` is `joints[i]`.
    pub joints: Vec<Joint>,
    /// The root link (no parent).
    pub root: LinkId,
    /// Joints ordered so every parent link's pose is known before its children's.
    pub topological: Vec<JointId>,
    /// The joint of each degree of freedom, in configuration order.
    pub dofs: Vec<JointId>,
    link_index: HashMap<String, LinkId>,
    joint_index: HashMap<String, JointId>,
}

impl Model {
    /// Assembles a model and checks it is a tree; `links`/`joints` hold indices already.
    pub(crate) fn new(name: String, links: Vec<Link>, mut joints: Vec<Joint>) -> Result<Self> {
        let link_index: HashMap<String, LinkId> = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.clone(), LinkId(i)))
            .collect();
        let joint_index: HashMap<String, JointId> = joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.clone(), JointId(i)))
            .collect();
        let roots: Vec<LinkId> = (0..links.len())
            .map(LinkId)
            .filter(|l| links[l.0].parent_joint.is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(Error::State(format!(
                    "model `{name}` has no root link (a cycle?)"
                )));
            }
            many => {
                let names: Vec<&str> = many.iter().map(|l| links[l.0].name.as_str()).collect();
                return Err(Error::State(format!(
                    "model `{name}` has {} root links ({}); connect them with joints into one tree",
                    many.len(),
                    names.join(", ")
                )));
            }
        };
        // Breadth-first from the root gives a parent-before-child order.
        let mut children: Vec<Vec<JointId>> = vec![Vec::new(); links.len()];
        for (i, j) in joints.iter().enumerate() {
            children[j.parent.0].push(JointId(i));
        }
        let mut topological = Vec::with_capacity(joints.len());
        let mut queue = std::collections::VecDeque::from([root]);
        while let Some(l) = queue.pop_front() {
            for &j in &children[l.0] {
                topological.push(j);
                queue.push_back(joints[j.0].child);
            }
        }
        if topological.len() != joints.len() {
            return Err(Error::State(format!(
                "model `{name}`: some joints are not reachable from root link `{}` (a cycle?)",
                links[root.0].name
            )));
        }
        let mut dofs = Vec::new();
        for (i, j) in joints.iter_mut().enumerate() {
            if j.kind != JointKind::Fixed && j.mimic.is_none() {
                j.dof = Some(dofs.len());
                dofs.push(JointId(i));
            }
        }
        Ok(Model {
            name,
            links,
            joints,
            root,
            topological,
            dofs,
            link_index,
            joint_index,
        })
    }

    /// The link called `name`.
    pub fn link_id(&self, name: &str) -> Result<LinkId> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| Error::unknown("link", name, self.links.iter().map(|l| l.name.as_str())))
    }

    /// The joint called `name`.
    pub fn joint_id(&self, name: &str) -> Result<JointId> {
        self.joint_index.get(name).copied().ok_or_else(|| {
            Error::unknown("joint", name, self.joints.iter().map(|j| j.name.as_str()))
        })
    }

    /// The link.
    pub fn link(&self, id: LinkId) -> &Link {
        &self.links[id.0]
    }

    /// The joint.
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0]
    }

    /// Number of degrees of freedom (length of a configuration vector).
    pub fn dof_count(&self) -> usize {
        self.dofs.len()
    }

    /// The configuration-vector index of the joint called `name`.
    pub fn dof_of(&self, name: &str) -> Result<usize> {
        let j = self.joint_id(name)?;
        self.joints[j.0].dof.ok_or_else(|| {
            Error::State(format!(
                "joint `{name}` of `{}` is fixed or mimics another joint: it has no value of its own",
                self.name
            ))
        })
    }

    /// The configuration with every joint at 0 clamped into its limits.
    pub fn zero_configuration(&self) -> Vec<f64> {
        self.dofs
            .iter()
            .map(|j| {
                let j = &self.joints[j.0];
                0.0_f64.clamp(j.lower, j.upper)
            })
            .collect()
    }

    /// The value of any joint (fixed: 0; mimic: from its master) in configuration `q`.
    pub fn joint_value(&self, q: &[f64], id: JointId) -> f64 {
        let j = &self.joints[id.0];
        if let Some(d) = j.dof {
            return q.get(d).copied().unwrap_or(0.0);
        }
        if let Some(m) = j.mimic {
            let master = self.joints[m.master.0].dof;
            let qm = master.and_then(|d| q.get(d).copied()).unwrap_or(0.0);
            return m.multiplier * qm + m.offset;
        }
        0.0
    }

    /// Checks the length of `q` and that every value is within its joint's limits.
    pub fn check_configuration(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dofs.len() {
            return Err(Error::State(format!(
                "configuration for `{}` has {} values, the model has {} degrees of freedom",
                self.name,
                q.len(),
                self.dofs.len()
            )));
        }
        for (d, &jid) in self.dofs.iter().enumerate() {
            let j = &self.joints[jid.0];
            if !j.within_limits(q[d]) {
                return Err(Error::OutOfLimits {
                    joint: j.name.clone(),
                    value: q[d],
                    lower: j.lower,
                    upper: j.upper,
                });
            }
        }
        Ok(())
    }

    /// World pose of every link (indexed by `LinkId`), the root placed at `world_from_root`.
    pub fn forward_kinematics(&self, q: &[f64], world_from_root: &Pose) -> Vec<Pose> {
        let mut out = vec![Pose::identity(); self.links.len()];
        self.forward_kinematics_into(q, world_from_root, &mut out);
        out
    }

    /// As [`Model::forward_kinematics`], writing into `out` (length = number of links).
    pub fn forward_kinematics_into(&self, q: &[f64], world_from_root: &Pose, out: &mut [Pose]) {
        if out.len() < self.links.len() {
            return;
        }
        out[self.root.0] = *world_from_root;
        for &jid in &self.topological {
            let j = &self.joints[jid.0];
            let value = self.joint_value(q, jid);
            out[j.child.0] = out[j.parent.0] * j.parent_from_child(value);
        }
    }

    /// The chain of joints from the root down to `link` (root first).
    pub fn chain_to(&self, link: LinkId) -> Vec<JointId> {
        let mut chain = Vec::new();
        let mut at = link;
        while let Some(j) = self.links[at.0].parent_joint {
            chain.push(j);
            at = self.joints[j.0].parent;
        }
        chain.reverse();
        chain
    }

    /// The pose of `link` relative to `ancestor` at configuration `q`
    /// (`None` when `ancestor` is not an ancestor of `link`).
    pub fn relative_pose(&self, q: &[f64], ancestor: LinkId, link: LinkId) -> Option<Pose> {
        let mut pose = Pose::identity();
        let mut at = link;
        while at != ancestor {
            let j = self.links[at.0].parent_joint?;
            let joint = &self.joints[j.0];
            pose = joint.parent_from_child(self.joint_value(q, j)) * pose;
            at = joint.parent;
        }
        Some(pose)
    }
}
