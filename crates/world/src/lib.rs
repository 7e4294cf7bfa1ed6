//! Scene and robot model: URDF, kinematics, collision, relations, rendering.

pub mod geometry;
pub mod render;

pub use geometry::{Aabb, Point, Pose, Rgba, Shape, Vec3};
