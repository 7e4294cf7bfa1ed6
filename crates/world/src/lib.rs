//! Scene and robot model: URDF, kinematics, collision, relations, rendering.
//!
//! Layers, bottom up:
//! - [`geometry`] (poses, shapes, boxes) and [`error`];
//! - [`model`] + [`urdf`]: kinematic trees loaded from URDF; [`robot`]: what a robot's joints
//!   are for (base, torso, arms, grippers, tuck);
//! - [`kinematics`]: compiled FK, the one-arm fast path, Jacobians;
//! - [`scene`]: assets placed in a kitchen with planning names and roles, variants, and the
//!   serializable [`WorldState`];
//! - [`collision`]: the compiled checker and exact parry queries;
//! - [`relations`]: On / In / joint states / Holding read off the geometry, and prompt text;
//! - [`render`] + [`draw`]: the labelled image of the scene.

pub mod collision;
pub mod draw;
pub mod error;
pub mod geometry;
pub mod kinematics;
pub mod model;
pub mod relations;
pub mod render;
pub mod robot;
pub mod scene;
mod tomlfile;
pub mod urdf;

pub use collision::{CollisionWorld, Hit};
pub use error::{Error, Location, Result};
pub use geometry::{Aabb, Point, Pose, Rgba, Shape, Vec3};
pub use model::{Joint, JointId, JointKind, Link, LinkId, LinkShape, Model};
pub use relations::Relation;
pub use robot::{Arm, Robot};
pub use scene::{Held, JointSemantic, Object, Rider, Roles, Scene, WorldState};
