//! The changing part of a world: poses of bodies, joint positions, the robot configuration,
//! and what each hand holds. Cheap to clone and serializable (it crosses process boundaries).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::file::PlaceFile;
use super::{Scene, pose_xyz_rpy};
use crate::error::{Error, Result};
use crate::geometry::{Aabb, Pose, Vec3};
use crate::model::LinkId;

/// An object held by a hand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Held {
    /// Index of the held body in [`Scene::bodies`].
    pub body: usize,
    /// The object's frame in the tool frame: `world_from_object = world_from_tool * this`.
    pub hand_from_object: Pose,
    /// Movables resting on or in the held one when it was picked up (the lid on the pot, the
    /// chicken leg in it): they move with it until it is released.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub riders: Vec<Rider>,
}

impl Held {
    /// Holding `body` at `hand_from_object`, nothing riding along.
    pub fn new(body: usize, hand_from_object: Pose) -> Held {
        Held {
            body,
            hand_from_object,
            riders: Vec::new(),
        }
    }

    /// The held body and every rider, each with its frame in the tool frame.
    pub fn carried(&self) -> impl Iterator<Item = (usize, Pose)> + '_ {
        std::iter::once((self.body, self.hand_from_object)).chain(
            self.riders
                .iter()
                .map(|r| (r.body, self.hand_from_object * r.object_from_rider)),
        )
    }
}

/// A movable carried along with a held object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rider {
    /// Index of the riding body in [`Scene::bodies`].
    pub body: usize,
    /// The rider's frame in the held object's frame.
    pub object_from_rider: Pose,
}

/// The state of a scene at one moment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldState {
    /// Scene name (a sanity check when a state crosses a process boundary).
    pub scene: String,
    /// Variant the state was made from.
    pub variant: String,
    /// `world_from_body` root pose of every body (a held body's entry is stale until released).
    pub poses: Vec<Pose>,
    /// Joint values of every body, concatenated (see [`super::Body::joint_offset`]).
    pub joints: Vec<f64>,
    /// Robot configuration (base x, y, yaw included), as [`crate::Model`] orders it.
    pub robot: Vec<f64>,
    /// Names of the arms the planner may use.
    pub usable_arms: Vec<String>,
    /// What each robot arm holds, indexed like [`crate::Robot::arms`].
    pub held: Vec<Option<Held>>,
}

impl Scene {
    /// The initial state of `variant`; `seed` jitters the variant's listed joint angles.
    pub fn state(&self, variant: &str, seed: Option<u64>) -> Result<WorldState> {
        let v = self.variant_file(variant)?;
        let mut st = WorldState {
            scene: self.name.clone(),
            variant: variant.to_string(),
            poses: vec![Pose::identity(); self.bodies.len()],
            joints: Vec::new(),
            robot: self.robot.tucked_configuration(),
            usable_arms: self.usable_arms(variant)?,
            held: vec![None; self.robot.arms.len()],
        };
        for a in &st.usable_arms {
            self.robot.arm(a).map_err(|e| {
                Error::invalid(self.at(&format!("variant.{variant}")), e.to_string())
            })?;
        }
        for (b, bf) in self.bodies.iter().zip(&self.file.body) {
            let mut q = b.model.zero_configuration();
            for (name, &value) in &bf.joints {
                let d = b.model.dof_of(name)?;
                q[d] = value;
            }
            b.model.check_configuration(&q).map_err(|e| {
                Error::invalid(self.at(&format!("name = \"{}\"", b.name)), e.to_string())
            })?;
            st.joints.extend(q);
        }
        let mut rng = seed.map(ChaCha8Rng::seed_from_u64);
        for (name, &value) in &v.joints {
            let here = self.at(&format!("\"{name}\" ="));
            let o = self
                .object(name)
                .map_err(|e| Error::invalid(here.clone(), e.to_string()))?;
            let role = o.joint.ok_or_else(|| {
                Error::invalid(
                    here.clone(),
                    format!("`{name}` is not an articulated object"),
                )
            })?;
            let mut value = value;
            if let (Some(rng), Some(&amp)) = (rng.as_mut(), v.jitter.get(name)) {
                value += rng.random_range(-amp..=amp);
            }
            let j = self.bodies[o.body].model.joint(role.joint);
            if rng.is_some() {
                value = value.clamp(j.lower, j.upper);
            }
            self.set_joint(&mut st, name, value)
                .map_err(|e| Error::invalid(here, format!("variant `{variant}`: {e}")))?;
        }
        let start = &self.file.robot_start;
        self.robot
            .set_base(&mut st.robot, start.base[0], start.base[1], start.base[2]);
        if let Some(t) = start.torso {
            st.robot[self.robot.torso_dof] = t;
        }
        for (name, &value) in &start.joints {
            let d = self
                .robot
                .model
                .dof_of(name)
                .map_err(|e| Error::invalid(self.at(name), e.to_string()))?;
            st.robot[d] = value;
        }
        self.robot
            .model
            .check_configuration(&st.robot)
            .map_err(|e| Error::invalid(self.at("[robot_start]"), e.to_string()))?;
        self.place_bodies(&mut st, &v.place, variant)?;
        Ok(st)
    }

    /// Checks that a state (e.g. one received from another process) fits this scene: the
    /// scene name, vector lengths, held bodies, and every joint within its limits. The other
    /// methods assume a state that passed this check.
    pub fn check_state(&self, st: &WorldState) -> Result<()> {
        if st.scene != self.name {
            return Err(Error::State(format!(
                "state is for scene `{}`, not `{}`",
                st.scene, self.name
            )));
        }
        let joints: usize = self.bodies.iter().map(|b| b.model.dof_count()).sum();
        if st.poses.len() != self.bodies.len()
            || st.joints.len() != joints
            || st.held.len() != self.robot.arms.len()
        {
            return Err(Error::State(format!(
                "state has {} poses, {} joint values and {} hands; scene `{}` has {} bodies, {} \
                 joints and {} arms",
                st.poses.len(),
                st.joints.len(),
                st.held.len(),
                self.name,
                self.bodies.len(),
                joints,
                self.robot.arms.len()
            )));
        }
        for (b, body) in self.bodies.iter().enumerate() {
            body.model.check_configuration(self.body_joints(st, b))?;
        }
        self.robot.model.check_configuration(&st.robot)?;
        for h in st.held.iter().flatten() {
            if self.movable_of_body(h.body).is_none() {
                return Err(Error::State(format!(
                    "a hand holds body {}, which is not movable",
                    h.body
                )));
            }
        }
        for a in &st.usable_arms {
            self.robot.arm(a)?;
        }
        Ok(())
    }

    /// Resolves every body's pose; a body placed on/in another waits for that one.
    fn place_bodies(
        &self,
        st: &mut WorldState,
        overrides: &std::collections::BTreeMap<String, PlaceFile>,
        variant: &str,
    ) -> Result<()> {
        for name in overrides.keys() {
            self.body_index(name).map_err(|e| {
                Error::invalid(
                    self.at(&format!("variant.{variant}")),
                    format!("place: {e}"),
                )
            })?;
        }
        let specs: Vec<&PlaceFile> = self
            .bodies
            .iter()
            .zip(&self.file.body)
            .map(|(b, bf)| overrides.get(&b.name).unwrap_or(&bf.place))
            .collect();
        let mut placed = vec![false; self.bodies.len()];
        loop {
            let mut progress = false;
            for i in 0..self.bodies.len() {
                if placed[i] {
                    continue;
                }
                let spec = specs[i];
                let here = self.at(&format!("name = \"{}\"", self.bodies[i].name));
                let target = spec.on.as_ref().or(spec.inside.as_ref());
                let pose = match target {
                    None => {
                        pose_xyz_rpy(spec.xyz.unwrap_or_default(), spec.rpy.unwrap_or_default())
                    }
                    Some(t) => {
                        let o = self
                            .object(t)
                            .map_err(|e| Error::invalid(here.clone(), e.to_string()))?;
                        if o.body == i {
                            return Err(Error::invalid(
                                here,
                                format!("body is placed on itself (`{t}`)"),
                            ));
                        }
                        if !placed[o.body] {
                            continue;
                        }
                        let world_from_link = self.link_pose(st, o.body, o.link);
                        let at = spec.at.unwrap_or([0.0, 0.0]);
                        let (cx, cy, z) = if spec.on.is_some() {
                            let s = o.surface.ok_or_else(|| {
                                Error::invalid(here.clone(), format!("`{t}` is not a surface"))
                            })?;
                            (
                                (s.min[0] + s.max[0]) / 2.0,
                                (s.min[1] + s.max[1]) / 2.0,
                                s.z,
                            )
                        } else {
                            let s = o.space.ok_or_else(|| {
                                Error::invalid(here.clone(), format!("`{t}` is not a space"))
                            })?;
                            let c = s.center();
                            (c.x, c.y, s.min.z)
                        };
                        let bottom = self.body_local_aabb(i).min.z;
                        let link_from_obj = pose_xyz_rpy(
                            [cx + at[0], cy + at[1], z - bottom + 1e-4],
                            [0.0, 0.0, spec.yaw.unwrap_or(0.0)],
                        );
                        world_from_link * link_from_obj
                    }
                };
                st.poses[i] = pose;
                placed[i] = true;
                progress = true;
            }
            if placed.iter().all(|&p| p) {
                return Ok(());
            }
            if !progress {
                let stuck: Vec<&str> = (0..placed.len())
                    .filter(|&i| !placed[i])
                    .map(|i| self.bodies[i].name.as_str())
                    .collect();
                return Err(Error::invalid(
                    self.at("[[body]]"),
                    format!(
                        "bodies placed on each other in a cycle: {}",
                        stuck.join(", ")
                    ),
                ));
            }
        }
    }

    /// The bounding box of a body's collision geometry in its own frame, at its zero configuration.
    pub fn body_local_aabb(&self, body: usize) -> Aabb {
        let m = &self.bodies[body].model;
        let poses = m.forward_kinematics(&m.zero_configuration(), &Pose::identity());
        let mut b = Aabb::empty();
        for (l, p) in m.links.iter().zip(&poses) {
            for s in &l.collisions {
                b = b.merged(&s.shape.aabb(&(p * s.link_from_shape)));
            }
        }
        b
    }

    /// The joint values of one body.
    pub fn body_joints<'a>(&self, st: &'a WorldState, body: usize) -> &'a [f64] {
        let b = &self.bodies[body];
        &st.joints[b.joint_offset..b.joint_offset + b.model.dof_count()]
    }

    /// World pose of a body's root (follows the hand when held or riding on what is held).
    pub fn body_pose(&self, st: &WorldState, body: usize) -> Pose {
        for (arm, held) in st.held.iter().enumerate() {
            if let Some(h) = held
                && let Some((_, hand_from_body)) = h.carried().find(|(b, _)| *b == body)
            {
                return self.tool_pose(st, arm) * hand_from_body;
            }
        }
        st.poses[body]
    }

    /// Bodies a hand carries: held ones and what rides on them.
    pub fn carried_bodies(&self, st: &WorldState) -> Vec<usize> {
        st.held
            .iter()
            .flatten()
            .flat_map(|h| h.carried().map(|(b, _)| b))
            .collect()
    }

    /// The movables resting on or in `body` (and on or in those, and so on), with their frames
    /// in `body`'s frame: what rides along when `body` is picked up.
    pub fn riders_of(&self, st: &WorldState, body: usize) -> Vec<Rider> {
        let carried = self.carried_bodies(st);
        let mut on: Vec<usize> = vec![body];
        let mut changed = true;
        while changed {
            changed = false;
            for m in self.objects.iter().filter(|o| o.roles.movable) {
                if on.contains(&m.body) || carried.contains(&m.body) {
                    continue;
                }
                let rests = self.objects.iter().any(|t| {
                    on.contains(&t.body)
                        && t.body != m.body
                        && (crate::relations::is_on(self, st, m, t)
                            || crate::relations::is_in(self, st, m, t))
                });
                if rests {
                    on.push(m.body);
                    changed = true;
                }
            }
        }
        let body_from_world = self.body_pose(st, body).inverse();
        on.into_iter()
            .skip(1)
            .map(|b| Rider {
                body: b,
                object_from_rider: body_from_world * self.body_pose(st, b),
            })
            .collect()
    }

    /// World pose of every link of a body.
    pub fn link_poses(&self, st: &WorldState, body: usize) -> Vec<Pose> {
        self.bodies[body]
            .model
            .forward_kinematics(self.body_joints(st, body), &self.body_pose(st, body))
    }

    /// World pose of one link of a body.
    pub fn link_pose(&self, st: &WorldState, body: usize, link: LinkId) -> Pose {
        let m = &self.bodies[body].model;
        let rel = m
            .relative_pose(self.body_joints(st, body), m.root, link)
            .unwrap_or_else(Pose::identity);
        self.body_pose(st, body) * rel
    }

    /// World pose of every robot link.
    pub fn robot_link_poses(&self, st: &WorldState) -> Vec<Pose> {
        self.robot
            .model
            .forward_kinematics(&st.robot, &Pose::identity())
    }

    /// World pose of an arm's tool frame.
    pub fn tool_pose(&self, st: &WorldState, arm: usize) -> Pose {
        let m = &self.robot.model;
        match self.robot.arms.get(arm) {
            Some(a) => m
                .relative_pose(&st.robot, m.root, a.tool)
                .unwrap_or_else(Pose::identity),
            None => Pose::identity(),
        }
    }

    /// World bounding box of a body's collision geometry.
    pub fn body_aabb(&self, st: &WorldState, body: usize) -> Aabb {
        let m = &self.bodies[body].model;
        let poses = self.link_poses(st, body);
        let mut b = Aabb::empty();
        for (l, p) in m.links.iter().zip(&poses) {
            for s in &l.collisions {
                b = b.merged(&s.shape.aabb(&(p * s.link_from_shape)));
            }
        }
        b
    }

    /// Sets an articulated object's joint (by planning name), checking limits.
    pub fn set_joint(&self, st: &mut WorldState, name: &str, value: f64) -> Result<()> {
        let o = self.object(name)?;
        let role = o
            .joint
            .ok_or_else(|| Error::State(format!("`{name}` is not an articulated object")))?;
        let j = self.bodies[o.body].model.joint(role.joint);
        if !j.within_limits(value) {
            return Err(Error::OutOfLimits {
                joint: name.to_string(),
                value,
                lower: j.lower,
                upper: j.upper,
            });
        }
        st.joints[role.dof] = value;
        Ok(())
    }

    /// The value of an articulated object's joint.
    pub fn joint_value(&self, st: &WorldState, name: &str) -> Result<f64> {
        let o = self.object(name)?;
        let role = o
            .joint
            .ok_or_else(|| Error::State(format!("`{name}` is not an articulated object")))?;
        Ok(st.joints[role.dof])
    }

    /// Sets one robot joint by URDF name, checking limits.
    pub fn set_robot_joint(&self, st: &mut WorldState, joint: &str, value: f64) -> Result<()> {
        let m = &self.robot.model;
        let d = m.dof_of(joint)?;
        let j = m.joint(m.dofs[d]);
        if !j.within_limits(value) {
            return Err(Error::OutOfLimits {
                joint: joint.to_string(),
                value,
                lower: j.lower,
                upper: j.upper,
            });
        }
        st.robot[d] = value;
        Ok(())
    }

    /// Replaces the robot configuration, checking length and limits.
    pub fn set_robot_configuration(&self, st: &mut WorldState, q: &[f64]) -> Result<()> {
        self.robot.model.check_configuration(q)?;
        st.robot.copy_from_slice(q);
        Ok(())
    }

    /// Moves a movable object (by planning name) to `world_from_object`.
    pub fn set_pose(&self, st: &mut WorldState, name: &str, world_from_object: Pose) -> Result<()> {
        let o = self.object(name)?;
        if !o.roles.movable {
            return Err(Error::State(format!("`{name}` is not movable")));
        }
        if self.carried_bodies(st).contains(&o.body) {
            return Err(Error::State(format!(
                "`{name}` is held: release it before moving it"
            )));
        }
        st.poses[o.body] = world_from_object;
        Ok(())
    }

    /// The object an arm holds (planning name), if any.
    pub fn held_by<'a>(&'a self, st: &WorldState, arm: usize) -> Option<&'a str> {
        let h = st.held.get(arm)?.as_ref()?;
        self.movable_of_body(h.body).map(|o| o.name.as_str())
    }

    /// Attaches a movable to an arm at its current pose (grasp = current relative pose).
    pub fn attach(&self, st: &mut WorldState, arm: &str, name: &str) -> Result<()> {
        let a = self.robot.arm_index(arm)?;
        let o = self.object(name)?;
        if !o.roles.movable {
            return Err(Error::State(format!("`{name}` is not movable")));
        }
        if let Some(other) = self.held_by(st, a) {
            return Err(Error::State(format!(
                "the {arm} hand already holds `{other}`"
            )));
        }
        if st.held.iter().flatten().any(|h| h.body == o.body) {
            return Err(Error::State(format!("`{name}` is already held")));
        }
        if self.carried_bodies(st).contains(&o.body) {
            return Err(Error::State(format!(
                "`{name}` rides on what the other hand holds"
            )));
        }
        let riders = self.riders_of(st, o.body);
        let hand_from_object = self.tool_pose(st, a).inverse() * st.poses[o.body];
        st.held[a] = Some(Held {
            body: o.body,
            hand_from_object,
            riders,
        });
        Ok(())
    }

    /// Attaches with a given grasp `hand_from_object`.
    pub fn attach_with(
        &self,
        st: &mut WorldState,
        arm: &str,
        name: &str,
        hand_from_object: Pose,
    ) -> Result<()> {
        self.attach(st, arm, name)?;
        let a = self.robot.arm_index(arm)?;
        if let Some(h) = st.held[a].as_mut() {
            h.hand_from_object = hand_from_object;
        }
        Ok(())
    }

    /// Releases what an arm holds, leaving it where the hand put it.
    pub fn detach(&self, st: &mut WorldState, arm: &str) -> Result<()> {
        let a = self.robot.arm_index(arm)?;
        let held = st.held[a]
            .take()
            .ok_or_else(|| Error::State(format!("the {arm} hand holds nothing")))?;
        let world_from_tool = self.tool_pose(st, a);
        for (b, hand_from_body) in held.carried() {
            st.poses[b] = world_from_tool * hand_from_body;
        }
        Ok(())
    }

    /// The robot's base pose as (x, y, yaw).
    pub fn base_pose(&self, st: &WorldState) -> Vec3 {
        let b = self.robot.base_dofs;
        Vec3::new(st.robot[b[0]], st.robot[b[1]], st.robot[b[2]])
    }
}
