//! Motion for the kitchen TAMP streams: inverse kinematics, grasps, placements, base poses,
//! RRT-Connect motion planning, articulated (door, knob, faucet) motions, collision tests and a
//! dense trajectory validator.
//!
//! Every function takes the static [`world::Scene`] and the changing [`world::WorldState`]
//! explicitly, and every random choice comes from a caller's [`rand_chacha::ChaCha8Rng`]: the
//! same seed gives the same samples. Every failure says why and names the movable or
//! articulated objects it hit ([`Collided`]), which the TAMP solver turns into the paper's O_c.
//!
//! Hand-written parts and why: the compiled kinematic chain ([`chain`]) because world's
//! Jacobian allocates and evaluates the whole tree; numerical IK ([`ik`]) because the scene may
//! bring any URDF (no IKFast); RRT-Connect ([`rrt`]) because no maintained Rust crate plans
//! over a caller's allocation-free validity test with bisection-ordered edge checks.

pub mod bench;
pub mod chain;
pub mod config;
pub mod env;
pub mod failure;
pub mod grasp;
pub mod ik;
pub mod manip;
pub mod placement;
pub mod plan;
pub mod pull;
pub mod reach;
pub mod rrt;
pub mod space;
pub mod trajectory;
pub mod validate;

#[cfg(test)]
pub(crate) mod testutil;

pub use config::{BaseConf, BaseLimits};
pub use env::Env;
pub use failure::{Collided, IkFailure, MotionError, PlanFailure, SampleFailure};
pub use grasp::{Grasp, GraspKind, grasps, handle_grasps};
pub use ik::{IkOptions, IkSolver};
pub use manip::{ManipOptions, Manipulation, pick, place, ready, sprinkle};
pub use placement::{PlaceKind, Placement, sample_placement, sample_sprinkle_pose};
pub use plan::{plan_arm, plan_base, plan_base_arm};
pub use pull::{PullPlan, joint_closed_target, joint_open_target, plan_pull};
pub use reach::{Reach, ik, sample_base_for, sample_base_for_poses};
pub use rrt::{Rrt, RrtOptions, RrtStats};
pub use space::JointSpace;
pub use trajectory::{Attachment, DrivenJoint, Sequence, Step, Trajectory, TrajectoryKind};
pub use validate::{
    Violation, apply, test_pose_pose, test_traj_pose, validate, validate_in, validate_trajectory,
};
