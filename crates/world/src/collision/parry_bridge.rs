//! The one place where nalgebra meets parry3d-f64's glam types: exact narrow phase,
//! distances and ray casts on primitive shapes.

use parry3d_f64::math::{Pose as PPose, Rotation as PRot, Vector as PVec};
use parry3d_f64::query::{self, Ray};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape as PShape};

use crate::geometry::{Point, Pose, Shape, Vec3};

fn vec(v: &Vec3) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

fn pose(p: &Pose) -> PPose {
    let q = p.rotation.quaternion();
    PPose::from_parts(
        vec(&p.translation.vector),
        PRot::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A parry shape and its pose for one of our primitives placed at `world_from_shape`.
/// parry's cylinders run along y, ours along z: a quarter turn about x maps one onto the other.
fn placed(s: &Shape, world_from_shape: &Pose) -> (Box<dyn PShape>, PPose) {
    let p = pose(world_from_shape);
    match *s {
        Shape::Box { half_extents } => (Box::new(Cuboid::new(vec(&half_extents))), p),
        Shape::Sphere { radius } => (Box::new(Ball::new(radius)), p),
        Shape::Capsule {
            radius,
            half_length,
        } => (Box::new(Capsule::new_z(half_length, radius)), p),
        Shape::Cylinder {
            radius,
            half_length,
        } => {
            let turn = PPose::from_rotation(PRot::from_rotation_x(std::f64::consts::FRAC_PI_2));
            (Box::new(Cylinder::new(half_length, radius)), p * turn)
        }
    }
}

/// Exact overlap test of two placed primitives (touching counts).
pub fn intersects(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> bool {
    let (sa, qa) = placed(a, pa);
    let (sb, qb) = placed(b, pb);
    query::intersection_test(&qa, sa.as_ref(), &qb, sb.as_ref())
        .map(|r| r.intersecting)
        // Every pair of our primitives is supported; if not, be conservative.
        .unwrap_or(true)
}

/// Separation distance of two placed primitives (0 when they overlap).
pub fn distance(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> f64 {
    let (sa, qa) = placed(a, pa);
    let (sb, qb) = placed(b, pb);
    query::distance(&qa, sa.as_ref(), &qb, sb.as_ref())
        .map(|r| r.distance)
        .unwrap_or(0.0)
}

/// Distance along a unit ray to the first hit of a placed primitive, within `max`.
pub fn cast_ray(s: &Shape, p: &Pose, origin: &Point, dir: &Vec3, max: f64) -> Option<f64> {
    let (shape, q) = placed(s, p);
    let ray = Ray::new(vec(&origin.coords), vec(dir));
    shape.cast_ray(&q, &ray, max, true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn cylinder_axis_is_z() {
        let c = Shape::Cylinder {
            radius: 0.1,
            half_length: 0.5,
        };
        let ball = Shape::Sphere { radius: 0.05 };
        let at = |x, y, z| Pose::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity());
        assert!(intersects(
            &c,
            &Pose::identity(),
            &ball,
            &at(0.0, 0.0, 0.54)
        ));
        assert!(!intersects(
            &c,
            &Pose::identity(),
            &ball,
            &at(0.0, 0.2, 0.0)
        ));
        assert!((distance(&c, &Pose::identity(), &ball, &at(0.0, 0.0, 0.7)) - 0.15).abs() < 1e-9);
        let hit = cast_ray(
            &c,
            &Pose::identity(),
            &Point::new(0.0, 0.0, 2.0),
            &Vec3::new(0.0, 0.0, -1.0),
            10.0,
        );
        assert!((hit.unwrap_or(0.0) - 1.5).abs() < 1e-9);
    }
}
