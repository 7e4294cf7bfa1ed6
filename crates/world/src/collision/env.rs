//! The environment side of the checker: every collision primitive of every body, in world
//! coordinates, and a uniform grid over the static ones.

use nalgebra::Vector3;

use super::prims::{Caps, Cyl, Obb, Sphere};
use crate::geometry::{Aabb, Pose, Shape};
use crate::kinematics::Rt;

/// A primitive in world coordinates, in the form the closed-form tests want.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum EnvShape {
    Obb(Obb),
    Cyl(Cyl),
    Sphere(Sphere),
    Caps(Caps),
}

/// One environment primitive.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EnvPrim {
    pub shape: EnvShape,
    pub exact: Shape,
    pub world_from_shape: Pose,
    pub aabb: Aabb,
    pub body: u32,
    pub link: u32,
}

impl EnvPrim {
    pub fn new(exact: Shape, world_from_shape: Pose, body: usize, link: usize) -> EnvPrim {
        let rt = Rt::from_pose(&world_from_shape);
        let axis = rt.r.column(2).into_owned();
        let shape = match exact {
            Shape::Box { half_extents } => EnvShape::Obb(Obb {
                c: rt.t,
                rot: rt.r,
                h: half_extents,
            }),
            Shape::Cylinder {
                radius,
                half_length,
            } => EnvShape::Cyl(Cyl {
                c: rt.t,
                axis,
                r: radius,
                h: half_length,
            }),
            Shape::Sphere { radius } => EnvShape::Sphere(Sphere { c: rt.t, r: radius }),
            Shape::Capsule {
                radius,
                half_length,
            } => EnvShape::Caps(Caps {
                c: rt.t,
                axis,
                r: radius,
                h: half_length,
            }),
        };
        EnvPrim {
            shape,
            exact,
            world_from_shape,
            aabb: exact.aabb(&world_from_shape),
            body: body as u32,
            link: link as u32,
        }
    }
}

/// True when a ball reaches into a box.
#[inline]
pub(crate) fn sphere_aabb(c: &Vector3<f64>, r: f64, b: &Aabb) -> bool {
    // Branch-free: the ball is inside, beside or beyond the box on each axis at random.
    let mut d2 = 0.0;
    for i in 0..3 {
        let e = max(max(b.min[i] - c[i], c[i] - b.max[i]), 0.0);
        d2 += e * e;
    }
    d2 <= r * r
}

/// The larger of two numbers as one `maxsd`: `f64::max`'s NaN rule costs four more
/// instructions, in tests that run for every candidate of every check. A NaN `a` gives `b`
/// (so `max(max(x, y), 0.0)` is 0 when either is NaN: a ball that cannot be placed touches).
#[inline(always)]
pub(crate) fn max(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The smaller of two numbers as one `minsd` (see [`max`]).
#[inline(always)]
pub(crate) fn min(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// Uniform grid: each cell lists the static primitives whose box, grown by `inflate`,
/// overlaps the cell. A ball of radius ≤ `inflate` can only touch primitives listed in the
/// cell holding its centre.
#[derive(Debug, Clone, Default)]
pub(crate) struct Grid {
    origin: Vector3<f64>,
    inv_cell: f64,
    dims: [usize; 3],
    /// `dims` as floats.
    dims_f: [f64; 3],
    starts: Vec<u32>,
    items: Vec<u32>,
    pub inflate: f64,
}

impl Grid {
    pub fn build(prims: &[EnvPrim], members: &[u32], inflate: f64, cell: f64) -> Grid {
        let mut bounds = Aabb::empty();
        for &i in members {
            bounds = bounds.merged(&prims[i as usize].aabb);
        }
        if bounds.is_empty() {
            return Grid {
                inflate,
                ..Grid::default()
            };
        }
        let bounds = bounds.inflated(inflate);
        let size = bounds.max - bounds.min;
        // Keep the grid under ~1M cells whatever the scene's extent.
        let mut cell = cell;
        while (size.x / cell).ceil() * (size.y / cell).ceil() * (size.z / cell).ceil() > 1.0e6 {
            cell *= 1.25;
        }
        let dims = [
            ((size.x / cell).ceil() as usize).max(1),
            ((size.y / cell).ceil() as usize).max(1),
            ((size.z / cell).ceil() as usize).max(1),
        ];
        let n = dims[0] * dims[1] * dims[2];
        let origin = bounds.min.coords;
        let range = |b: &Aabb| -> [(usize, usize); 3] {
            let mut r = [(0, 0); 3];
            for k in 0..3 {
                let lo = ((b.min[k] - inflate - origin[k]) / cell).floor().max(0.0) as usize;
                let hi = ((b.max[k] + inflate - origin[k]) / cell).floor().max(0.0) as usize;
                r[k] = (lo.min(dims[k] - 1), hi.min(dims[k] - 1));
            }
            r
        };
        let mut counts = vec![0u32; n + 1];
        let each_cell = |b: &Aabb, f: &mut dyn FnMut(usize)| {
            let r = range(b);
            for z in r[2].0..=r[2].1 {
                for y in r[1].0..=r[1].1 {
                    for x in r[0].0..=r[0].1 {
                        f((z * dims[1] + y) * dims[0] + x);
                    }
                }
            }
        };
        for &i in members {
            each_cell(&prims[i as usize].aabb, &mut |c| counts[c + 1] += 1);
        }
        for c in 0..n {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[n] as usize];
        for &i in members {
            each_cell(&prims[i as usize].aabb, &mut |c| {
                items[fill[c] as usize] = i;
                fill[c] += 1;
            });
        }
        Grid {
            origin,
            inv_cell: 1.0 / cell,
            dims,
            dims_f: dims.map(|d| d as f64),
            starts: counts,
            items,
            inflate,
        }
    }

    /// The static primitives that a ball of radius ≤ `inflate` centred at `p` may touch.
    #[inline]
    pub fn candidates(&self, p: &Vector3<f64>) -> &[u32] {
        if self.starts.is_empty() {
            return &[];
        }
        // Runs for every moving part of every check: the bounds as floats (also false for
        // NaN), the cell as one flat index.
        let mut c = 0usize;
        for k in (0..3).rev() {
            let f = (p[k] - self.origin[k]) * self.inv_cell;
            if !(f >= 0.0 && f < self.dims_f[k]) {
                return &[];
            }
            c = c * self.dims[k] + f as u32 as usize;
        }
        match (self.starts.get(c), self.starts.get(c + 1)) {
            (Some(&a), Some(&b)) => self.items.get(a as usize..b as usize).unwrap_or(&[]),
            _ => &[],
        }
    }
}
