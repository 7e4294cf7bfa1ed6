//! Collision checking.
//!
//! [`CollisionWorld`] is the compiled checker motion planning calls millions of times, in the
//! spirit of VAMP: each robot link is approximated conservatively (balls fitted to capsules
//! and spheres within a tolerance, oriented boxes for boxes and cylinders), the environment is
//! a flat list of primitives in world coordinates, the static ones in a uniform grid and the
//! moving ones (movable bodies, door and knob links) in per-body groups that can be refreshed
//! alone when one object moves or one door turns. Tests are closed-form (ball–box, ball–
//! cylinder, ball–capsule, box–box SAT); a box against a cylinder or capsule is refined with
//! parry's exact test. The boolean query stops at the first hit and allocates nothing; the
//! full query lists every hit with the names the planner reports (the paper's O_c).
//!
//! parry3d-f64 ([`exact`]) does the exact work: object–object tests, distances, ray casts,
//! and an exact robot check used to validate the compiled one.

mod base_probe;
mod env;
pub mod exact;
mod fit;
mod narrow;
mod parry_bridge;
mod prims;
mod query;
mod self_check;
mod self_prune;
mod still_pairs;
mod subset;

/// The repository's kitchen scene, for the tests of this module's parts.
#[cfg(test)]
fn test_kitchen() -> crate::Scene {
    let p =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    crate::Scene::load(p).expect("the kitchen scene")
}

use nalgebra::Vector3;

use crate::error::Result;
use crate::geometry::{Aabb, Pose, Shape};
use crate::kinematics::{CompiledFk, Rt};
use crate::model::LinkId;
use crate::scene::{Scene, WorldState};
use env::{EnvPrim, Grid};
use fit::Part;
use narrow::link_moves;
use prims::{Obb, Sphere};
pub use subset::MovingParts;

/// Default fitting tolerance for balls over capsules (metres).
pub const DEFAULT_TOLERANCE: f64 = 0.01;
/// Fitting tolerance for held objects: they go into tight places (the chicken leg into the pot,
/// near its round wall), where a centimetre of bulge is a false contact.
pub const HELD_TOLERANCE: f64 = 0.002;
const GRID_CELL: f64 = 0.1;
/// Inflations of the static grids below the top one: a part looks up the first grid inflated by
/// at least its bounding radius, so finer steps give the small parts (fingers, wrist, palm)
/// shorter candidate lists (these five: 1 % fewer instructions per cabinet reach than 0.12 /
/// 0.25 alone, for ≈ 290 kB more grid).
const GRID_LEVELS: [f64; 5] = [0.05, 0.08, 0.12, 0.18, 0.25];

/// A robot part touching an environment primitive.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Hit {
    /// The robot link (for a held object: the tool link holding it).
    pub robot_link: LinkId,
    /// True when the robot part is the object held by a hand.
    pub by_held_object: bool,
    /// The body hit.
    pub body: usize,
    /// The body's link hit.
    pub link: LinkId,
    /// The name the planner reports (articulated object, movable object, or body name).
    pub name: String,
    /// True when `name` is a movable or articulated planning object.
    pub planning_object: bool,
}

#[derive(Debug, Clone, Copy)]
struct Group {
    body: u32,
    start: u32,
    end: u32,
    aabb: Aabb,
}

/// Reusable buffers for queries, so the hot path allocates nothing.
#[derive(Debug, Clone)]
pub struct Scratch {
    links: Vec<Rt>,
    centers: Vec<Vector3<f64>>,
    groups: Vec<u32>,
    spheres: Vec<Vec<Sphere>>,
    obbs: Vec<Vec<Obb>>,
    placed: Vec<bool>,
    /// Whose still parts `links`, `centers` and the placed elements hold: (the world's
    /// generation, the moving parts' id), see [`MovingParts`].
    still: Option<(u64, u64)>,
    /// The configuration they were placed at.
    still_q: Vec<f64>,
    /// The still parts' centres in the layout of the cached moving parts' pair pass.
    still_centres: still_pairs::Centres,
}

/// The compiled collision checker for one scene's robot against its environment.
#[derive(Debug, Clone)]
pub struct CollisionWorld {
    fk: CompiledFk,
    parts: Vec<Part>,
    attached: Vec<Option<Part>>,
    attached_bodies: Vec<usize>,
    hand_parts: Vec<Vec<bool>>,
    tool_links: Vec<usize>,
    prims: Vec<EnvPrim>,
    dyn_ranges: Vec<(usize, usize)>,
    groups: Vec<Group>,
    grids: Vec<Grid>,
    part_level: Vec<u8>,
    static_members: Vec<u32>,
    static_poses: Vec<Pose>,
    user_ignored: Vec<bool>,
    ignored: Vec<bool>,
    self_pairs: Vec<self_check::Pair>,
    /// Pairs left out of `self_pairs`: proven unable to touch within the joint limits.
    proven_apart: Vec<(u16, u16)>,
    /// Every robot part index, in order (the parts a full query visits).
    all_parts: Vec<u16>,
    allowed: Vec<(LinkId, LinkId)>,
    names: Vec<(String, bool)>,
    prim_name: Vec<u32>,
    tolerance: f64,
    /// Changes whenever the robot's parts may have (what the hands hold): scratches cache
    /// placed parts under it.
    generation: u64,
}

impl CollisionWorld {
    /// Compiles the checker for `scene` in state `st` with the default tolerance.
    pub fn new(scene: &Scene, st: &WorldState) -> Result<CollisionWorld> {
        Self::with_tolerance(scene, st, DEFAULT_TOLERANCE)
    }

    /// Compiles with a given ball-fitting tolerance.
    pub fn with_tolerance(
        scene: &Scene,
        st: &WorldState,
        tolerance: f64,
    ) -> Result<CollisionWorld> {
        let model = &scene.robot.model;
        let fk = CompiledFk::new(model);
        let parts: Vec<Part> = model
            .links
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                let shapes: Vec<(Shape, Pose)> = l
                    .collisions
                    .iter()
                    .map(|s| (s.shape, s.link_from_shape))
                    .collect();
                Part::fit(i, &shapes, tolerance)
            })
            .collect();
        let tool_links = scene.robot.arms.iter().map(|a| a.tool.0).collect();
        // A held object may touch its own hand: the links below the arm's last joint's parent.
        let hand_parts = scene
            .robot
            .arms
            .iter()
            .map(|a| {
                let last = a.dofs.last().map(|&d| model.joint(model.dofs[d]).parent);
                parts
                    .iter()
                    .map(|p| {
                        let mut at = LinkId(p.link);
                        loop {
                            if Some(at) == last {
                                return true;
                            }
                            match model.link(at).parent_joint {
                                Some(j) => at = model.joint(j).parent,
                                None => return false,
                            }
                        }
                    })
                    .collect()
            })
            .collect();
        let all_parts = (0..parts.len() as u16).collect();
        let mut names: Vec<(String, bool)> = Vec::new();
        let mut world = CollisionWorld {
            fk,
            parts,
            attached: vec![None; scene.robot.arms.len()],
            attached_bodies: Vec::new(),
            hand_parts,
            tool_links,
            prims: Vec::new(),
            dyn_ranges: Vec::new(),
            groups: Vec::new(),
            grids: Vec::new(),
            part_level: Vec::new(),
            static_members: Vec::new(),
            static_poses: Vec::new(),
            user_ignored: vec![false; scene.bodies.len()],
            ignored: vec![false; scene.bodies.len()],
            self_pairs: Vec::new(),
            proven_apart: Vec::new(),
            all_parts,
            allowed: Vec::new(),
            names: Vec::new(),
            prim_name: Vec::new(),
            tolerance,
            generation: 0,
        };
        world.rebuild(scene, st);
        for p in &world.prims {
            let name = scene.collision_name(p.body as usize, LinkId(p.link as usize));
            let planning = scene
                .objects
                .iter()
                .any(|o| o.name == name && (o.roles.movable || o.joint.is_some()));
            let idx = match names.iter().position(|(n, _)| n == name) {
                Some(i) => i,
                None => {
                    names.push((name.to_string(), planning));
                    names.len() - 1
                }
            };
            world.prim_name.push(idx as u32);
        }
        world.names = names;
        world.compute_self_pairs(scene);
        world.sync_attachments(scene, st);
        Ok(world)
    }

    /// Rebuilds every environment primitive and the static grid from `st`.
    fn rebuild(&mut self, scene: &Scene, st: &WorldState) {
        self.prims.clear();
        self.dyn_ranges.clear();
        self.static_members.clear();
        self.static_poses.clear();
        for (b, body) in scene.bodies.iter().enumerate() {
            let moves = link_moves(scene, b);
            let poses = scene.link_poses(st, b);
            for pass in [false, true] {
                if pass {
                    self.dyn_ranges.push((self.prims.len(), 0));
                }
                for (l, link) in body.model.links.iter().enumerate() {
                    if moves[l] != pass {
                        continue;
                    }
                    for s in &link.collisions {
                        if !pass {
                            self.static_members.push(self.prims.len() as u32);
                        }
                        self.prims
                            .push(EnvPrim::new(s.shape, poses[l] * s.link_from_shape, b, l));
                    }
                }
            }
            if let Some(r) = self.dyn_ranges.last_mut() {
                r.1 = self.prims.len();
            }
            self.static_poses.push(scene.body_pose(st, b));
        }
        // Grids at a few inflations: a small part looks up a grid whose lists are short.
        let top = self.max_bound().max(0.35);
        self.grids = GRID_LEVELS
            .iter()
            .copied()
            .filter(|&r| r < top)
            .chain([top])
            .map(|r| Grid::build(&self.prims, &self.static_members, r, GRID_CELL))
            .collect();
        self.assign_levels();
        self.groups.clear();
        for (b, &(start, end)) in self.dyn_ranges.iter().enumerate() {
            if end > start {
                self.groups.push(Group {
                    body: b as u32,
                    start: start as u32,
                    end: end as u32,
                    aabb: Aabb::empty(),
                });
            }
        }
        self.refresh_groups();
    }

    fn assign_levels(&mut self) {
        let grids = &self.grids;
        self.part_level = self
            .parts
            .iter()
            .chain(self.attached.iter().flatten())
            .map(|p| {
                grids
                    .iter()
                    .position(|g| g.inflate >= p.bound.r)
                    .unwrap_or(usize::MAX) as u8
            })
            .collect();
    }

    fn max_bound(&self) -> f64 {
        self.parts
            .iter()
            .chain(self.attached.iter().flatten())
            .map(|p| p.bound.r)
            .fold(0.0, f64::max)
    }

    fn refresh_groups(&mut self) {
        for g in &mut self.groups {
            g.aabb = self.prims[g.start as usize..g.end as usize]
                .iter()
                .fold(Aabb::empty(), |a, p| a.merged(&p.aabb));
        }
    }

    /// Refreshes one body's moving primitives (after it moved or one of its joints turned).
    /// A body whose fixed part moved needs [`CollisionWorld::sync`].
    pub fn update_body(&mut self, scene: &Scene, st: &WorldState, body: usize) {
        let Some(&(start, end)) = self.dyn_ranges.get(body) else {
            return;
        };
        if start == end {
            return;
        }
        let moves = link_moves(scene, body);
        let poses = scene.link_poses(st, body);
        let mut i = start;
        for (l, link) in scene.bodies[body].model.links.iter().enumerate() {
            if !moves[l] {
                continue;
            }
            for s in &link.collisions {
                self.prims[i] = EnvPrim::new(s.shape, poses[l] * s.link_from_shape, body, l);
                i += 1;
            }
        }
        for g in &mut self.groups {
            if g.body as usize == body {
                g.aabb = self.prims[start..end]
                    .iter()
                    .fold(Aabb::empty(), |a, p| a.merged(&p.aabb));
            }
        }
    }

    /// Brings the checker up to date with `st`: moving bodies, held objects, and (only when a
    /// fixed body moved) the static grid.
    pub fn sync(&mut self, scene: &Scene, st: &WorldState) {
        let static_moved = (0..scene.bodies.len()).any(|b| {
            let has_static = self
                .static_members
                .iter()
                .any(|&i| self.prims[i as usize].body as usize == b);
            has_static && {
                let p = scene.body_pose(st, b);
                let q = self.static_poses[b];
                (p.translation.vector - q.translation.vector).norm() > 1e-12
                    || p.rotation.angle_to(&q.rotation) > 1e-12
            }
        });
        self.sync_attachments(scene, st);
        if static_moved {
            self.rebuild(scene, st);
        } else {
            for b in 0..scene.bodies.len() {
                self.update_body(scene, st, b);
            }
        }
    }

    fn sync_attachments(&mut self, scene: &Scene, st: &WorldState) {
        self.generation = subset::NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.ignored.clone_from(&self.user_ignored);
        self.attached_bodies.clear();
        for (arm, held) in st.held.iter().enumerate() {
            self.attached[arm] = held.as_ref().and_then(|h| {
                // The held object and what rides on it move with the hand as one part.
                let mut shapes: Vec<(Shape, Pose)> = Vec::new();
                for (body, hand_from_body) in h.carried() {
                    self.ignored[body] = true;
                    self.attached_bodies.push(body);
                    let m = &scene.bodies[body].model;
                    let poses = m.forward_kinematics(scene.body_joints(st, body), &hand_from_body);
                    shapes.extend(m.links.iter().zip(&poses).flat_map(|(l, p)| {
                        l.collisions
                            .iter()
                            .map(move |s| (s.shape, p * s.link_from_shape))
                    }));
                }
                Part::fit(
                    self.tool_links[arm],
                    &shapes,
                    self.tolerance.min(HELD_TOLERANCE),
                )
            });
        }
        if self
            .grids
            .last()
            .is_none_or(|g| self.max_bound() > g.inflate)
        {
            self.rebuild(scene, st);
        } else {
            self.assign_levels();
        }
    }

    /// Leaves a body out of every check (e.g. the object a grasp is being planned for).
    pub fn set_ignored(&mut self, body: usize, ignored: bool) {
        if let Some(u) = self.user_ignored.get_mut(body) {
            *u = ignored;
        }
        if let Some(i) = self.ignored.get_mut(body) {
            // A held body stays ignored whatever the caller says.
            *i = ignored || self.attached_bodies.contains(&body);
        }
    }

    /// Buffers for queries.
    pub fn scratch(&self) -> Scratch {
        let n = self.parts.len() + self.attached.len();
        let most = self
            .parts
            .iter()
            .map(|p| p.spheres.len().max(p.obbs.len()))
            .max()
            .unwrap_or(0)
            .max(64);
        Scratch {
            links: vec![Rt::identity(); self.fk.link_count()],
            centers: vec![Vector3::zeros(); n],
            groups: Vec::with_capacity(self.groups.len()),
            spheres: vec![Vec::with_capacity(most); n],
            obbs: vec![Vec::with_capacity(most); n],
            placed: vec![false; n],
            still: None,
            still_q: Vec::new(),
            still_centres: Default::default(),
        }
    }

    /// Number of robot links with collision geometry.
    pub fn robot_part_count(&self) -> usize {
        self.parts.len()
    }

    /// Number of environment primitives.
    pub fn primitive_count(&self) -> usize {
        self.prims.len()
    }

    /// Number of balls and boxes approximating the robot.
    pub fn robot_element_count(&self) -> (usize, usize) {
        self.parts
            .iter()
            .fold((0, 0), |(s, o), p| (s + p.spheres.len(), o + p.obbs.len()))
    }

    /// The link pairs whose self-collision is ignored (adjacent, or touching at zero/tuck).
    pub fn allowed_pairs(&self) -> &[(LinkId, LinkId)] {
        &self.allowed
    }
}
