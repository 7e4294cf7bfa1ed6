//! Scene and robot model: URDF, kinematics, collision, relations, rendering.
//!
//! Layers, bottom up: [`geometry`] (poses, shapes), [`model`] + [`urdf`] (kinematic trees
//! loaded from URDF), and the rest built on them.

pub mod error;
pub mod geometry;
pub mod model;
pub mod urdf;

pub use error::{Error, Location, Result};
pub use geometry::{Aabb, Point, Pose, Rgba, Shape, Vec3};
pub use model::{Joint, JointId, JointKind, Link, LinkId, LinkShape, Model};
pub mod robot;
mod tomlfile;

pub use robot::{Arm, Robot};
pub mod scene;

pub use scene::{Held, JointSemantic, Object, Roles, Scene, WorldState};
pub mod collision;
pub mod kinematics;

pub use collision::{CollisionWorld, Hit};
