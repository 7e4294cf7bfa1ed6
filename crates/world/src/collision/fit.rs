//! Conservative approximation of robot links (and held objects) for the compiled checker:
//! spheres for balls and capsules, oriented boxes for boxes and cylinders.
//!
//! A capsule of radius r is covered by balls on its segment spaced d apart with radius
//! sqrt(r^2 + (d/2)^2); d is chosen so that this exceeds r by at most the tolerance. Boxes stay
//! boxes (exact); a cylinder becomes its bounding box, which over-covers the rim by at most
//! r (sqrt(2) - 1) at the box's vertical edges.

use nalgebra::Vector3;

use super::prims::{Obb, Sphere, obb_around};
use crate::geometry::{Pose, Shape};
use crate::kinematics::Rt;

/// The geometry of one moving part (a robot link or a held object) in its link's frame.
#[derive(Debug, Clone)]
pub(crate) struct Part {
    /// Index of the robot link whose transform moves the part.
    pub link: usize,
    /// Balls, in the link frame.
    pub spheres: Vec<Sphere>,
    /// Boxes, in the link frame.
    pub obbs: Vec<Obb>,
    /// A ball around everything, in the link frame.
    pub bound: Sphere,
}

impl Part {
    /// Fits `shapes` (link frame); `None` when there are none.
    pub fn fit(link: usize, shapes: &[(Shape, Pose)], tolerance: f64) -> Option<Part> {
        if shapes.is_empty() {
            return None;
        }
        let mut spheres = Vec::new();
        let mut obbs = Vec::new();
        for (shape, pose) in shapes {
            let rt = Rt::from_pose(pose);
            let axis = rt.r.column(2).into_owned();
            match *shape {
                Shape::Sphere { radius } => spheres.push(Sphere { c: rt.t, r: radius }),
                Shape::Capsule {
                    radius,
                    half_length,
                } => {
                    let d = 2.0 * ((radius + tolerance).powi(2) - radius * radius).sqrt();
                    let n = ((2.0 * half_length / d).ceil() as usize).max(1) + 1;
                    let step = 2.0 * half_length / (n - 1) as f64;
                    let r = (radius * radius + (step / 2.0).powi(2)).sqrt();
                    for k in 0..n {
                        let s = -half_length + step * k as f64;
                        spheres.push(Sphere {
                            c: rt.t + axis * s,
                            r,
                        });
                    }
                }
                Shape::Box { half_extents } => obbs.push(Obb {
                    c: rt.t,
                    rot: rt.r,
                    h: half_extents,
                }),
                Shape::Cylinder {
                    radius,
                    half_length,
                } => obbs.push(obb_around(&rt.t, &axis, radius, half_length)),
            }
        }
        // Bound: centred on the box around all elements.
        let (mut lo, mut hi) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for s in &spheres {
            lo = lo.inf(&s.c.add_scalar(-s.r));
            hi = hi.sup(&s.c.add_scalar(s.r));
        }
        for o in &obbs {
            let e = o.rot.abs() * o.h;
            lo = lo.inf(&(o.c - e));
            hi = hi.sup(&(o.c + e));
        }
        let c = (lo + hi) / 2.0;
        let mut r: f64 = 0.0;
        for s in &spheres {
            r = r.max((s.c - c).norm() + s.r);
        }
        for o in &obbs {
            for k in 0..8 {
                let sign = Vector3::new(
                    if k & 1 == 0 { -1.0 } else { 1.0 },
                    if k & 2 == 0 { -1.0 } else { 1.0 },
                    if k & 4 == 0 { -1.0 } else { 1.0 },
                );
                let corner = o.c + o.rot * o.h.component_mul(&sign);
                r = r.max((corner - c).norm());
            }
        }
        Some(Part {
            link,
            spheres,
            obbs,
            bound: Sphere { c, r: r + 1e-9 },
        })
    }
}
