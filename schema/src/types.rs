//! Plain Rust forms of the shared tables (`common.fbs`): poses, the world state, solutions.

use flatbuffers::{Allocator, FlatBufferBuilder, WIPOffset};

use crate::fb::vlm_tamp as fb;
use crate::wire::{message_meta, read_f64s, read_str, read_strings, read_tables, strings, tables};
use crate::{DecodeError, Message, SCHEMA_VERSION};

/// A rigid transform `a_from_b`: translation in metres, rotation as a unit quaternion (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Translation in metres.
    pub translation: [f64; 3],
    /// Unit quaternion, scalar last.
    pub rotation: [f64; 4],
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        translation: [0.0; 3],
        rotation: [0.0, 0.0, 0.0, 1.0],
    };

    pub(crate) fn to_fb(self) -> fb::Pose {
        let [x, y, z] = self.translation;
        let [qx, qy, qz, qw] = self.rotation;
        fb::Pose::new(&fb::Vec3::new(x, y, z), &fb::Quat::new(qx, qy, qz, qw))
    }

    pub(crate) fn from_fb(p: &fb::Pose) -> Self {
        let (t, q) = (p.position(), p.orientation());
        Pose {
            translation: [t.x(), t.y(), t.z()],
            rotation: [q.x(), q.y(), q.z(), q.w()],
        }
    }

    /// Reads a pose field that must be present.
    pub(crate) fn required(
        p: Option<&fb::Pose>,
        message: &'static str,
        field: &'static str,
    ) -> Result<Self, DecodeError> {
        p.map(Pose::from_fb)
            .ok_or(DecodeError::MissingField { message, field })
    }
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

/// A planar base pose in the world frame (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Base2 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Heading in radians.
    pub yaw: f64,
}

/// The world pose of one object.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NamedPose {
    /// Object name as in the scene file.
    pub name: String,
    /// Pose of the object in the world frame.
    pub world_from_object: Pose,
}

/// A named scalar (a joint position in rad or m).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NamedValue {
    /// Joint (or quantity) name.
    pub name: String,
    /// Value in SI units.
    pub value: f64,
}

/// An object held by an arm.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Held {
    /// Arm name ("left", "right").
    pub arm: String,
    /// Object name.
    pub object: String,
    /// Grasp transform: the object's pose in the hand frame.
    pub hand_from_object: Pose,
}

/// The robot's base and joints.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotState {
    /// Base pose.
    pub base: Base2,
    /// Joint values by name.
    pub joints: Vec<NamedValue>,
}

/// The whole world state (DESIGN §3).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WorldState {
    /// The StateRequest answered; 0 when pushed unasked.
    pub request_id: u64,
    /// Object poses by name.
    pub objects: Vec<NamedPose>,
    /// Scene joints (doors, drawers, knobs) by name.
    pub joints: Vec<NamedValue>,
    /// The robot.
    pub robot: RobotState,
    /// What each arm holds.
    pub holding: Vec<Held>,
    /// Relations that hold, one English line each.
    pub relations: Vec<String>,
}

fn named_values<'b, A: Allocator + 'b>(
    fbb: &mut FlatBufferBuilder<'b, A>,
    values: &[NamedValue],
) -> WIPOffset<flatbuffers::Vector<'b, flatbuffers::ForwardsUOffset<fb::NamedValue<'b>>>> {
    tables(fbb, values, |v, fbb| {
        let name = fbb.create_string(&v.name);
        fb::NamedValue::create(
            fbb,
            &fb::NamedValueArgs {
                name: Some(name),
                value: v.value,
            },
        )
    })
}

fn read_named_values(
    v: Option<flatbuffers::Vector<'_, flatbuffers::ForwardsUOffset<fb::NamedValue<'_>>>>,
) -> Vec<NamedValue> {
    v.map(|v| {
        v.iter()
            .map(|nv| NamedValue {
                name: read_str(nv.name()),
                value: nv.value(),
            })
            .collect()
    })
    .unwrap_or_default()
}

impl Message for WorldState {
    message_meta!(WorldState, "world_state", "world_state.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let objects = tables(fbb, &self.objects, |o, fbb| {
            let name = fbb.create_string(&o.name);
            fb::NamedPose::create(
                fbb,
                &fb::NamedPoseArgs {
                    name: Some(name),
                    world_from_object: Some(&o.world_from_object.to_fb()),
                },
            )
        });
        let joints = named_values(fbb, &self.joints);
        let robot_joints = named_values(fbb, &self.robot.joints);
        let base = fb::Base2::new(self.robot.base.x, self.robot.base.y, self.robot.base.yaw);
        let robot = fb::RobotState::create(
            fbb,
            &fb::RobotStateArgs {
                base: Some(&base),
                joints: Some(robot_joints),
            },
        );
        let holding = tables(fbb, &self.holding, |h, fbb| {
            let arm = fbb.create_string(&h.arm);
            let object = fbb.create_string(&h.object);
            fb::Held::create(
                fbb,
                &fb::HeldArgs {
                    arm: Some(arm),
                    object: Some(object),
                    hand_from_object: Some(&h.hand_from_object.to_fb()),
                },
            )
        });
        let relations = strings(fbb, &self.relations);
        fb::WorldState::create(
            fbb,
            &fb::WorldStateArgs {
                version: SCHEMA_VERSION,
                request_id: self.request_id,
                objects: Some(objects),
                joints: Some(joints),
                robot: Some(robot),
                holding: Some(holding),
                relations: Some(relations),
            },
        )
    }

    fn from_root(root: Self::Root<'_>) -> Result<Self, DecodeError> {
        const NAME: &str = "vlm_tamp.WorldState";
        let objects = read_tables(root.objects(), |o| {
            Ok(NamedPose {
                name: read_str(o.name()),
                world_from_object: Pose::required(
                    o.world_from_object(),
                    "vlm_tamp.NamedPose",
                    "world_from_object",
                )?,
            })
        })?;
        let robot = match root.robot() {
            Some(r) => RobotState {
                base: r
                    .base()
                    .map(|b| Base2 {
                        x: b.x(),
                        y: b.y(),
                        yaw: b.yaw(),
                    })
                    .ok_or(DecodeError::MissingField {
                        message: "vlm_tamp.RobotState",
                        field: "base",
                    })?,
                joints: read_named_values(r.joints()),
            },
            None => {
                return Err(DecodeError::MissingField {
                    message: NAME,
                    field: "robot",
                });
            }
        };
        let holding = read_tables(root.holding(), |h| {
            Ok(Held {
                arm: read_str(h.arm()),
                object: read_str(h.object()),
                hand_from_object: Pose::required(
                    h.hand_from_object(),
                    "vlm_tamp.Held",
                    "hand_from_object",
                )?,
            })
        })?;
        Ok(WorldState {
            request_id: root.request_id(),
            objects,
            joints: read_named_values(root.joints()),
            robot,
            holding,
            relations: read_strings(root.relations()),
        })
    }
}

/// One grounded action: name, object arguments, continuous parameters.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroundedAction {
    /// Action name as in the domain.
    pub name: String,
    /// Object arguments.
    pub args: Vec<String>,
    /// Continuous parameters, in the order the domain's streams define them.
    pub values: Vec<f64>,
}

/// A joint-space trajectory; `waypoints` is row-major (`times.len()` rows × `joint_names.len()`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Index of the action (in [`Solution::actions`]) this trajectory executes.
    pub action_index: u32,
    /// Joint names, one per column.
    pub joint_names: Vec<String>,
    /// Flat row-major joint values.
    pub waypoints: Vec<f64>,
    /// Seconds from the start, one per row.
    pub times: Vec<f64>,
}

impl Trajectory {
    /// The joint values at row `i`, if it exists.
    pub fn waypoint(&self, i: usize) -> Option<&[f64]> {
        let n = self.joint_names.len();
        self.waypoints.get(i * n..(i + 1) * n)
    }
}

/// Where a solver spent its time (seconds).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timings {
    /// Whole solve.
    pub total_s: f64,
    /// Task-level search.
    pub search_s: f64,
    /// Stream sampling (grasps, placements, IK).
    pub sampling_s: f64,
    /// Motion planning.
    pub motion_s: f64,
}

impl Timings {
    pub(crate) fn write<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<fb::Timings<'b>> {
        fb::Timings::create(
            fbb,
            &fb::TimingsArgs {
                total_s: self.total_s,
                search_s: self.search_s,
                sampling_s: self.sampling_s,
                motion_s: self.motion_s,
            },
        )
    }

    pub(crate) fn read(t: Option<fb::Timings<'_>>) -> Self {
        t.map(|t| Timings {
            total_s: t.total_s(),
            search_s: t.search_s(),
            sampling_s: t.sampling_s(),
            motion_s: t.motion_s(),
        })
        .unwrap_or_default()
    }
}

/// A solved subproblem.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Solution {
    /// The Subproblem's job id.
    pub job_id: u64,
    /// Worker that solved it.
    pub worker: String,
    /// The grounded plan.
    pub actions: Vec<GroundedAction>,
    /// Trajectories executing the actions.
    pub trajectories: Vec<Trajectory>,
    /// Actions the planner added beyond the VLM's plan.
    pub inserted: u32,
    /// Time spent.
    pub timings: Timings,
}

impl Message for Solution {
    message_meta!(Solution, "solution", "solution.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let worker = fbb.create_string(&self.worker);
        let actions = tables(fbb, &self.actions, |a, fbb| {
            let name = fbb.create_string(&a.name);
            let args = strings(fbb, &a.args);
            let values = fbb.create_vector(&a.values);
            fb::GroundedAction::create(
                fbb,
                &fb::GroundedActionArgs {
                    name: Some(name),
                    args: Some(args),
                    values: Some(values),
                },
            )
        });
        let trajectories = tables(fbb, &self.trajectories, |t, fbb| {
            let joint_names = strings(fbb, &t.joint_names);
            let waypoints = fbb.create_vector(&t.waypoints);
            let times = fbb.create_vector(&t.times);
            fb::Trajectory::create(
                fbb,
                &fb::TrajectoryArgs {
                    action_index: t.action_index,
                    joint_names: Some(joint_names),
                    waypoints: Some(waypoints),
                    times: Some(times),
                },
            )
        });
        let timings = self.timings.write(fbb);
        fb::Solution::create(
            fbb,
            &fb::SolutionArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                worker: Some(worker),
                actions: Some(actions),
                trajectories: Some(trajectories),
                inserted: self.inserted,
                timings: Some(timings),
            },
        )
    }

    fn from_root(root: Self::Root<'_>) -> Result<Self, DecodeError> {
        let actions = read_tables(root.actions(), |a| {
            Ok::<_, DecodeError>(GroundedAction {
                name: read_str(a.name()),
                args: read_strings(a.args()),
                values: read_f64s(a.values()),
            })
        })?;
        let trajectories = read_tables(root.trajectories(), |t| {
            let tr = Trajectory {
                action_index: t.action_index(),
                joint_names: read_strings(t.joint_names()),
                waypoints: read_f64s(t.waypoints()),
                times: read_f64s(t.times()),
            };
            if tr.waypoints.len() != tr.times.len() * tr.joint_names.len() {
                return Err(DecodeError::BadShape {
                    message: "vlm_tamp.Trajectory",
                    what: format!(
                        "{} waypoint values, expected {} times x {} joints",
                        tr.waypoints.len(),
                        tr.times.len(),
                        tr.joint_names.len()
                    ),
                });
            }
            Ok(tr)
        })?;
        Ok(Solution {
            job_id: root.job_id(),
            worker: read_str(root.worker()),
            actions,
            trajectories,
            inserted: root.inserted(),
            timings: Timings::read(root.timings()),
        })
    }
}
