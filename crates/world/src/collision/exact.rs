//! Exact queries on parry3d-f64: object–object overlap, distances, ray casts, and an exact
//! robot–environment check (the reference the compiled checker is validated against).
//! These allocate and run GJK per pair: for sampling and validation, not the inner loop.

use super::parry_bridge;
use crate::geometry::{Point, Pose, Shape, Vec3};
use crate::model::LinkId;
use crate::scene::{Scene, WorldState};

/// A placed primitive: owner link, shape, world pose.
pub type Placed = (LinkId, Shape, Pose);

/// Every collision primitive of a body in the world.
pub fn body_shapes(scene: &Scene, st: &WorldState, body: usize) -> Vec<Placed> {
    let m = &scene.bodies[body].model;
    let poses = scene.link_poses(st, body);
    m.links
        .iter()
        .enumerate()
        .flat_map(|(l, link)| {
            let p = poses[l];
            link.collisions
                .iter()
                .map(move |s| (LinkId(l), s.shape, p * s.link_from_shape))
        })
        .collect()
}

/// Every collision primitive of the robot at configuration `q`.
pub fn robot_shapes(scene: &Scene, q: &[f64]) -> Vec<Placed> {
    let m = &scene.robot.model;
    let poses = m.forward_kinematics(q, &Pose::identity());
    m.links
        .iter()
        .enumerate()
        .flat_map(|(l, link)| {
            let p = poses[l];
            link.collisions
                .iter()
                .map(move |s| (LinkId(l), s.shape, p * s.link_from_shape))
        })
        .collect()
}

/// Exact overlap of two placed primitives (touching counts).
pub fn shapes_touch(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> bool {
    parry_bridge::intersects(a, pa, b, pb)
}

/// The touching pairs between two sets of placed primitives, as (owner in `a`, owner in `b`).
// Public for crates/motion (grasp filtering: hand shapes against the object's own shapes).
pub fn overlap(a: &[Placed], b: &[Placed]) -> Vec<(LinkId, LinkId)> {
    let mut out = Vec::new();
    for (la, sa, pa) in a {
        let ba = sa.aabb(pa);
        for (lb, sb, pb) in b {
            if ba.intersects(&sb.aabb(pb)) && parry_bridge::intersects(sa, pa, sb, pb) {
                out.push((*la, *lb));
            }
        }
    }
    out
}

fn min_distance(a: &[Placed], b: &[Placed]) -> f64 {
    let mut d = f64::INFINITY;
    for (_, sa, pa) in a {
        for (_, sb, pb) in b {
            d = d.min(parry_bridge::distance(sa, pa, sb, pb));
        }
    }
    d
}

/// True when two bodies touch.
pub fn bodies_touch(scene: &Scene, st: &WorldState, a: usize, b: usize) -> bool {
    scene.body_aabb(st, a).intersects(&scene.body_aabb(st, b))
        && !overlap(&body_shapes(scene, st, a), &body_shapes(scene, st, b)).is_empty()
}

/// The other bodies touching `body` (e.g. to test a sampled placement).
pub fn body_collisions(scene: &Scene, st: &WorldState, body: usize) -> Vec<usize> {
    let mine = body_shapes(scene, st, body);
    let bb = scene.body_aabb(st, body);
    (0..scene.bodies.len())
        .filter(|&o| o != body && bb.intersects(&scene.body_aabb(st, o)))
        .filter(|&o| !overlap(&mine, &body_shapes(scene, st, o)).is_empty())
        .collect()
}

/// Separation distance between two bodies (0 when touching).
pub fn body_distance(scene: &Scene, st: &WorldState, a: usize, b: usize) -> f64 {
    min_distance(&body_shapes(scene, st, a), &body_shapes(scene, st, b))
}

/// Separation distance between the robot at `q` and a body (0 when touching).
pub fn robot_distance(scene: &Scene, st: &WorldState, q: &[f64], body: usize) -> f64 {
    min_distance(&robot_shapes(scene, q), &body_shapes(scene, st, body))
}

/// Exact robot–environment contacts at `q`: (robot link, body, body link). Held objects and
/// their hand are not included (the compiled checker handles those).
pub fn robot_collisions(scene: &Scene, st: &WorldState, q: &[f64]) -> Vec<(LinkId, usize, LinkId)> {
    let robot = robot_shapes(scene, q);
    let held = scene.carried_bodies(st);
    let mut out = Vec::new();
    for b in 0..scene.bodies.len() {
        if held.contains(&b) {
            continue;
        }
        for (r, l) in overlap(&robot, &body_shapes(scene, st, b)) {
            out.push((r, b, l));
        }
    }
    out.sort();
    out.dedup();
    out
}

/// What a ray hits first.
#[derive(Debug, Clone, PartialEq)]
pub struct RayHit {
    /// The body hit, or `None` for the robot.
    pub body: Option<usize>,
    /// The link hit.
    pub link: LinkId,
    /// Distance along the (unit) direction.
    pub distance: f64,
}

/// Casts a ray from `origin` along `dir` (normalised here) up to `max` metres against every
/// body and, when `q` is given, the robot at `q`.
pub fn cast_ray(
    scene: &Scene,
    st: &WorldState,
    origin: &Point,
    dir: &Vec3,
    max: f64,
    q: Option<&[f64]>,
) -> Option<RayHit> {
    let dir = dir.try_normalize(1e-12)?;
    let mut best: Option<RayHit> = None;
    let mut consider = |body: Option<usize>, shapes: Vec<Placed>| {
        for (l, s, p) in shapes {
            let limit = best.as_ref().map_or(max, |b| b.distance);
            if let Some(t) = parry_bridge::cast_ray(&s, &p, origin, &dir, limit)
                && best.as_ref().is_none_or(|b| t < b.distance)
            {
                best = Some(RayHit {
                    body,
                    link: l,
                    distance: t,
                });
            }
        }
    };
    for b in 0..scene.bodies.len() {
        consider(Some(b), body_shapes(scene, st, b));
    }
    if let Some(q) = q {
        consider(None, robot_shapes(scene, q));
    }
    best
}
