//! Shared geometric vocabulary: poses, primitive shapes, axis-aligned boxes.
//!
//! Everything in the project is SI (metres, radians). A pose is named for what it maps:
//! `world_from_link` takes a point in link coordinates to world coordinates, so that
//! `world_from_base * base_from_link` reads right.

use nalgebra::{Isometry3, Point3, Vector3};

/// A rigid transform (rotation + translation), named `a_from_b` at use sites.
pub type Pose = Isometry3<f64>;
/// A 3-D vector in metres.
pub type Vec3 = Vector3<f64>;
/// A 3-D point in metres.
pub type Point = Point3<f64>;

/// A primitive collision or visual shape, centred on its own frame.
///
/// Cylinders and capsules have their axis along local z, as in URDF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A box given by its half extents along x, y, z.
    Box {
        /// Half extents along the local axes.
        half_extents: Vec3,
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius in metres.
        radius: f64,
        /// Half of the length along z.
        half_length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius in metres.
        radius: f64,
    },
    /// A capsule along local z: a cylinder of `half_length` with hemispherical caps.
    Capsule {
        /// Radius in metres.
        radius: f64,
        /// Half of the length of the cylindrical part along z.
        half_length: f64,
    },
}

impl Shape {
    /// The axis-aligned box that bounds the shape placed at `world_from_shape`.
    pub fn aabb(&self, world_from_shape: &Pose) -> Aabb {
        let r = world_from_shape.rotation.to_rotation_matrix();
        let m = r.matrix();
        let c = world_from_shape.translation.vector;
        let half = match *self {
            Shape::Box { half_extents } => m.abs() * half_extents,
            Shape::Sphere { radius } => Vec3::repeat(radius),
            Shape::Cylinder {
                radius,
                half_length,
            } => {
                // Extent of a disc of radius r with normal a along axis i: r * sqrt(1 - a_i^2).
                let a = m.column(2);
                Vec3::from_fn(|i, _| {
                    a[i].abs() * half_length + radius * (1.0 - a[i] * a[i]).max(0.0).sqrt()
                })
            }
            Shape::Capsule {
                radius,
                half_length,
            } => {
                let a = m.column(2);
                Vec3::from_fn(|i, _| a[i].abs() * half_length + radius)
            }
        };
        Aabb {
            min: Point::from(c - half),
            max: Point::from(c + half),
        }
    }

    /// The volume of the shape in cubic metres.
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Shape::Box { half_extents } => 8.0 * half_extents.x * half_extents.y * half_extents.z,
            Shape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            Shape::Cylinder {
                radius,
                half_length,
            } => PI * radius * radius * 2.0 * half_length,
            Shape::Capsule {
                radius,
                half_length,
            } => PI * radius * radius * 2.0 * half_length + 4.0 / 3.0 * PI * radius.powi(3),
        }
    }
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Point,
    /// The corner with the largest coordinates.
    pub max: Point,
}

impl Aabb {
    /// The empty box: merging anything into it gives that thing.
    pub fn empty() -> Self {
        Aabb {
            min: Point::new(f64::INFINITY, f64::INFINITY, f64::INFINITY),
            max: Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
        }
    }

    /// True when no point lies inside.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// The smallest box containing both.
    pub fn merged(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }

    /// True when the two boxes overlap (touching counts).
    pub fn intersects(&self, other: &Aabb) -> bool {
        self.min.x <= other.max.x
            && other.min.x <= self.max.x
            && self.min.y <= other.max.y
            && other.min.y <= self.max.y
            && self.min.z <= other.max.z
            && other.min.z <= self.max.z
    }

    /// True when `other` lies entirely inside `self`.
    pub fn contains(&self, other: &Aabb) -> bool {
        self.min.x <= other.min.x
            && self.min.y <= other.min.y
            && self.min.z <= other.min.z
            && other.max.x <= self.max.x
            && other.max.y <= self.max.y
            && other.max.z <= self.max.z
    }

    /// The centre point.
    pub fn center(&self) -> Point {
        nalgebra::center(&self.min, &self.max)
    }

    /// The box grown by `margin` on every side.
    pub fn inflated(&self, margin: f64) -> Aabb {
        let m = Vec3::repeat(margin);
        Aabb {
            min: self.min - m,
            max: self.max + m,
        }
    }

    /// The eight corners.
    pub fn corners(&self) -> [Point; 8] {
        let (a, b) = (self.min, self.max);
        [
            Point::new(a.x, a.y, a.z),
            Point::new(b.x, a.y, a.z),
            Point::new(a.x, b.y, a.z),
            Point::new(b.x, b.y, a.z),
            Point::new(a.x, a.y, b.z),
            Point::new(b.x, a.y, b.z),
            Point::new(a.x, b.y, b.z),
            Point::new(b.x, b.y, b.z),
        ]
    }
}

/// An RGBA colour, each channel 0..=1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgba(pub [f32; 4]);

impl Rgba {
    /// A fully opaque colour.
    pub const fn rgb(r: f32, g: f32, b: f32) -> Self {
        Rgba([r, g, b, 1.0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn rotated_box_aabb_grows() {
        let shape = Shape::Box {
            half_extents: Vec3::new(1.0, 0.5, 0.25),
        };
        let pose = Pose::from_parts(
            Translation3::new(1.0, 2.0, 3.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        );
        let aabb = shape.aabb(&pose);
        assert!((aabb.max.x - aabb.min.x - 1.0).abs() < 1e-9);
        assert!((aabb.max.y - aabb.min.y - 2.0).abs() < 1e-9);
        assert!((aabb.center() - Point::new(1.0, 2.0, 3.0)).norm() < 1e-9);
    }

    #[test]
    fn upright_cylinder_aabb_is_tight() {
        let shape = Shape::Cylinder {
            radius: 0.1,
            half_length: 0.3,
        };
        let aabb = shape.aabb(&Pose::identity());
        assert!((aabb.max - Point::new(0.1, 0.1, 0.3)).norm() < 1e-12);
    }

    #[test]
    fn empty_aabb_merges_to_other() {
        let b = Aabb {
            min: Point::new(0.0, 0.0, 0.0),
            max: Point::new(1.0, 1.0, 1.0),
        };
        assert_eq!(Aabb::empty().merged(&b), b);
        assert!(Aabb::empty().is_empty());
        assert!(b.contains(&b));
    }
}
