//! Narrow phase of the compiled checker: one part against one environment primitive.

use super::env::{EnvPrim, EnvShape, sphere_aabb};
use super::fit::Part;
use super::parry_bridge;
use super::prims::{
    Obb, Sphere, obb_around, obb_obb, sphere_capsule, sphere_cyl, sphere_obb, sphere_sphere,
};
use crate::geometry::Shape;
use crate::kinematics::Rt;
use crate::model::{JointKind, LinkId};
use crate::scene::Scene;

/// Which links of a body move when its joints or its root move.
pub(crate) fn link_moves(scene: &Scene, body: usize) -> Vec<bool> {
    let b = &scene.bodies[body];
    let m = &b.model;
    (0..m.links.len())
        .map(|l| {
            b.movable
                || m.chain_to(LinkId(l))
                    .iter()
                    .any(|&j| m.joint(j).kind != JointKind::Fixed)
        })
        .collect()
}

#[inline]
pub(crate) fn world_sphere(rt: &Rt, s: &Sphere) -> Sphere {
    Sphere {
        c: rt.apply(&s.c),
        r: s.r,
    }
}

#[inline]
pub(crate) fn world_obb(rt: &Rt, o: &Obb) -> Obb {
    Obb {
        c: rt.apply(&o.c),
        rot: rt.r * o.rot,
        h: o.h,
    }
}

/// Closed-form test of one part's world-space balls and boxes against one primitive.
#[inline]
pub(crate) fn elements_hit(spheres: &[Sphere], obbs: &[Obb], prim: &EnvPrim) -> bool {
    for w in spheres {
        if !sphere_aabb(&w.c, w.r, &prim.aabb) {
            continue;
        }
        let hit = match &prim.shape {
            EnvShape::Obb(o) => sphere_obb(w, o),
            EnvShape::Cyl(c) => sphere_cyl(w, c),
            EnvShape::Sphere(b) => sphere_sphere(w, b),
            EnvShape::Caps(c) => sphere_capsule(w, c),
        };
        if hit {
            return true;
        }
    }
    for w in obbs {
        // The box's own axis-aligned extent against the primitive's box first.
        let e = w.rot.abs() * w.h;
        let apart =
            (0..3).any(|k| w.c[k] - e[k] > prim.aabb.max[k] || w.c[k] + e[k] < prim.aabb.min[k]);
        if apart {
            continue;
        }
        let hit = match &prim.shape {
            EnvShape::Obb(b) => obb_obb(w, b),
            EnvShape::Sphere(b) => sphere_obb(b, w),
            EnvShape::Cyl(c) => {
                obb_obb(w, &obb_around(&c.c, &c.axis, c.r, c.h)) && exact_obb(w, prim)
            }
            EnvShape::Caps(c) => {
                obb_obb(w, &obb_around(&c.c, &c.axis, c.r, c.h + c.r)) && exact_obb(w, prim)
            }
        };
        if hit {
            return true;
        }
    }
    false
}

/// Balls and boxes of two parts, already in world space, touch; `bound_a`/`bound_b` are the
/// parts' world bounding balls, used to skip elements that cannot reach the other part.
#[inline]
pub(crate) fn elements_touch(
    (sa, oa, bound_a): (&[Sphere], &[Obb], &Sphere),
    (sb, ob, bound_b): (&[Sphere], &[Obb], &Sphere),
) -> bool {
    sa.iter()
        .filter(|x| sphere_sphere(x, bound_b))
        .any(|x| sb.iter().any(|y| sphere_sphere(x, y)) || ob.iter().any(|y| sphere_obb(x, y)))
        || oa.iter().filter(|x| sphere_obb(bound_b, x)).any(|x| {
            sb.iter()
                .filter(|y| sphere_sphere(y, bound_a))
                .any(|y| sphere_obb(y, x))
                || ob.iter().any(|y| {
                    // Circumscribed balls first: most box pairs are far apart.
                    let r = x.h.norm() + y.h.norm();
                    (x.c - y.c).norm_squared() <= r * r && obb_obb(x, y)
                })
        })
}

/// True when a ball touches one of a part's balls or boxes (in the same frame).
#[inline]
pub(crate) fn ball_reaches(ball: &Sphere, spheres: &[Sphere], obbs: &[Obb]) -> bool {
    spheres.iter().any(|x| sphere_sphere(ball, x)) || obbs.iter().any(|x| sphere_obb(ball, x))
}

/// Writes a part's balls and boxes at `rt` into the buffers.
#[inline]
pub(crate) fn place_part(part: &Part, rt: &Rt, spheres: &mut Vec<Sphere>, obbs: &mut Vec<Obb>) {
    spheres.clear();
    obbs.clear();
    spheres.extend(part.spheres.iter().map(|s| world_sphere(rt, s)));
    obbs.extend(part.obbs.iter().map(|o| world_obb(rt, o)));
}

fn exact_obb(o: &Obb, prim: &EnvPrim) -> bool {
    let rt = Rt { r: o.rot, t: o.c };
    parry_bridge::intersects(
        &Shape::Box { half_extents: o.h },
        &rt.to_pose(),
        &prim.exact,
        &prim.world_from_shape,
    )
}
