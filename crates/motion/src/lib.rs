//! Motion for the kitchen TAMP streams: inverse kinematics, grasps, placements, base poses,
//! RRT-Connect motion planning, articulated (door, knob, faucet) motions, collision tests and a
//! dense trajectory validator.
//!
//! Every call works on an [`Env`]: the static [`world::Scene`] and a [`world::WorldState`]
//! with world's collision checker compiled for them (build one per state, clone it to reuse
//! the compiled parts). Every random choice comes from a caller's
//! [`rand_chacha::ChaCha8Rng`]: the same seed gives the same samples. Every failure says why
//! and names the movable or articulated objects it hit ([`Collided`], with counts), which the
//! TAMP solver turns into the paper's O_c; furniture and self-contact are never in it.
//!
//! # The streams of `scenes/kitchen/stream.pddl`
//!
//! | stream | call |
//! |---|---|
//! | `sample-grasp` | [`grasps`] (top and side grasps per primitive, exact hand-clearance filter) |
//! | `sample-handle-grasp` | [`handle_grasps`] (door bars, knobs, the faucet lever) |
//! | `sample-pose-on` / `sample-pose-in` | [`sample_placement`] with [`PlaceKind`] (restrictions respected, relative to a movable supporter) |
//! | `sample-pose-sprinkle` | [`sample_sprinkle_pose`] |
//! | `inverse-reachability` | [`sample_base_for`] (poses) or [`sample_base_for_grasp`] → [`Reach`] (a [`BaseConf`]: base x, y, yaw and torso) |
//! | `inverse-kinematics` | [`pick`], [`place`] → [`Manipulation`] (a [`Sequence`] from carry back to carry) |
//! | `plan-sprinkle` | [`sprinkle`] |
//! | `plan-base-motion` | [`plan_base`] (also [`plan_arm`], [`plan_base_arm`]) |
//! | `sample-joint-open` / `-closed` | [`joint_open_target`], [`joint_closed_target`] |
//! | `inverse-kinematics-pull` | [`plan_pull`] → [`PullPlan`] (base start and end, arc with the driven joint) |
//! | `test-cfree-pose-pose` / `-traj-pose` | [`test_pose_pose`], [`test_traj_pose`] |
//!
//! # Conventions
//!
//! - Between actions the arms are *canonical*: usable arms at carry (an empty-hand carry and a
//!   holding carry that keeps the wrist straight), unused arms tucked. Scenes start tucked:
//!   [`ready`] plans the one motion to canonical. A manipulation's [`Manipulation::start`] is
//!   the configuration it expects (robot at its base conf, arms canonical).
//! - Resolution: tree edges every 2° / 1 cm ([`space::ANGLE_RESOLUTION`],
//!   [`space::LINEAR_RESOLUTION`]); returned paths, straight tool lines and the validator every
//!   1° / 5 mm. Held objects are checked with the hand that holds them.
//! - Grippers open at the pre-grasp and close at the grasp (between trajectories); attach and
//!   detach are [`Step`]s of a [`Sequence`]: [`Sequence::apply`] and [`validate()`] handle them,
//!   a single [`Trajectory`] never changes what is held.
//! - While the open hand closes on an object (and backs off one it released) that object is
//!   left out of the checks; the planner and [`validate()`] make the same allowance.
//!
//! Hand-written parts and why: the compiled kinematic chain ([`chain`]) because world's
//! Jacobian allocates and evaluates the whole tree; numerical IK ([`mod@ik`]) because the scene may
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
pub use pull::{PullPlan, joint_closed_target, joint_open_target, plan_pull, plan_pull_with};
pub use reach::{Reach, ik, sample_base_for, sample_base_for_grasp};
pub use rrt::{Rrt, RrtOptions, RrtStats};
pub use space::JointSpace;
pub use trajectory::{Attachment, DrivenJoint, Sequence, Step, Trajectory, TrajectoryKind};
pub use validate::{
    Violation, apply, support_at, test_pose_pose, test_traj_pose, validate, validate_in,
    validate_trajectory, validate_trajectory_in,
};
