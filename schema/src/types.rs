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
    /// Movables riding on or in the held object (the lid on a carried pot).
    pub riders: Vec<Rider>,
}

/// A movable riding along with a held one.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rider {
    /// Object name.
    pub object: String,
    /// Its pose in the held object's frame.
    pub object_from_rider: Pose,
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
    /// Scene name (checked by receivers against the scene they loaded).
    pub scene: String,
    /// Scene variant.
    pub variant: String,
    /// Arms the planner may use.
    pub usable_arms: Vec<String>,
    /// The relations as formal literals (`On(chicken-leg, fridge-shelf)`).
    pub facts: Vec<String>,
}

/// `SprinkledTo(shaker, region)`, achieved earlier in the episode.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Default)]
pub struct Sprinkled {
    /// The shaker.
    pub shaker: String,
    /// The region sprinkled.
    pub region: String,
}

/// Writes a vector of Sprinkled tables.
pub(crate) fn write_sprinkled<'b, A: Allocator + 'b>(
    fbb: &mut FlatBufferBuilder<'b, A>,
    items: &[Sprinkled],
) -> WIPOffset<flatbuffers::Vector<'b, flatbuffers::ForwardsUOffset<fb::Sprinkled<'b>>>> {
    tables(fbb, items, |x, fbb| {
        let shaker = fbb.create_string(&x.shaker);
        let region = fbb.create_string(&x.region);
        fb::Sprinkled::create(
            fbb,
            &fb::SprinkledArgs {
                shaker: Some(shaker),
                region: Some(region),
            },
        )
    })
}

/// Reads a vector of Sprinkled tables (absent reads as empty).
pub(crate) fn read_sprinkled(
    v: Option<flatbuffers::Vector<'_, flatbuffers::ForwardsUOffset<fb::Sprinkled<'_>>>>,
) -> Vec<Sprinkled> {
    v.map(|v| {
        v.iter()
            .map(|x| Sprinkled {
                shaker: read_str(x.shaker()),
                region: read_str(x.region()),
            })
            .collect()
    })
    .unwrap_or_default()
}

/// How often an object got in the way.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CollisionCount {
    /// Object name.
    pub object: String,
    /// Collisions counted while sampling, IK and motion planning.
    pub count: u32,
}

/// Writes a vector of CollisionCount tables.
pub(crate) fn write_collided<'b, A: Allocator + 'b>(
    fbb: &mut FlatBufferBuilder<'b, A>,
    items: &[CollisionCount],
) -> WIPOffset<flatbuffers::Vector<'b, flatbuffers::ForwardsUOffset<fb::CollisionCount<'b>>>> {
    tables(fbb, items, |c, fbb| {
        let object = fbb.create_string(&c.object);
        fb::CollisionCount::create(
            fbb,
            &fb::CollisionCountArgs {
                object: Some(object),
                count: c.count,
            },
        )
    })
}

/// Reads a vector of CollisionCount tables (absent reads as empty).
pub(crate) fn read_collided(
    v: Option<flatbuffers::Vector<'_, flatbuffers::ForwardsUOffset<fb::CollisionCount<'_>>>>,
) -> Vec<CollisionCount> {
    v.map(|v| {
        v.iter()
            .map(|c| CollisionCount {
                object: read_str(c.object()),
                count: c.count(),
            })
            .collect()
    })
    .unwrap_or_default()
}

fn write_held<'b, A: Allocator + 'b>(
    fbb: &mut FlatBufferBuilder<'b, A>,
    items: &[Held],
) -> WIPOffset<flatbuffers::Vector<'b, flatbuffers::ForwardsUOffset<fb::Held<'b>>>> {
    tables(fbb, items, |h, fbb| {
        let arm = fbb.create_string(&h.arm);
        let object = fbb.create_string(&h.object);
        let riders = tables(fbb, &h.riders, |r, fbb| {
            let object = fbb.create_string(&r.object);
            fb::Rider::create(
                fbb,
                &fb::RiderArgs {
                    object: Some(object),
                    object_from_rider: Some(&r.object_from_rider.to_fb()),
                },
            )
        });
        fb::Held::create(
            fbb,
            &fb::HeldArgs {
                arm: Some(arm),
                object: Some(object),
                hand_from_object: Some(&h.hand_from_object.to_fb()),
                riders: Some(riders),
            },
        )
    })
}

fn read_held(
    v: Option<flatbuffers::Vector<'_, flatbuffers::ForwardsUOffset<fb::Held<'_>>>>,
) -> Result<Vec<Held>, DecodeError> {
    read_tables(v, |h| {
        Ok(Held {
            arm: read_str(h.arm()),
            object: read_str(h.object()),
            hand_from_object: Pose::required(
                h.hand_from_object(),
                "vlm_tamp.Held",
                "hand_from_object",
            )?,
            riders: read_tables(h.riders(), |r| {
                Ok(Rider {
                    object: read_str(r.object()),
                    object_from_rider: Pose::required(
                        r.object_from_rider(),
                        "vlm_tamp.Rider",
                        "object_from_rider",
                    )?,
                })
            })?,
        })
    })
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
        let holding = write_held(fbb, &self.holding);
        let relations = strings(fbb, &self.relations);
        let scene = fbb.create_string(&self.scene);
        let variant = fbb.create_string(&self.variant);
        let usable_arms = strings(fbb, &self.usable_arms);
        let facts = strings(fbb, &self.facts);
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
                scene: Some(scene),
                variant: Some(variant),
                usable_arms: Some(usable_arms),
                facts: Some(facts),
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
        let holding = read_held(root.holding())?;
        Ok(WorldState {
            request_id: root.request_id(),
            objects,
            joints: read_named_values(root.joints()),
            robot,
            holding,
            relations: read_strings(root.relations()),
            scene: read_str(root.scene()),
            variant: read_str(root.variant()),
            usable_arms: read_strings(root.usable_arms()),
            facts: read_strings(root.facts()),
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
    /// Which joints move: `arm`, `base` or `base-arm`.
    pub kind: String,
    /// Configuration indices of the joints in the robot model.
    pub dofs: Vec<u32>,
    /// What the hands hold while it runs.
    pub attached: Vec<Held>,
    /// An articulated scene joint dragged along; empty when none.
    pub driven_object: String,
    /// Its value at each row (empty when none).
    pub driven_values: Vec<f64>,
}

/// What happens between trajectories of an action's motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MotionEventKind {
    /// Run a trajectory.
    #[default]
    Move,
    /// Close a hand on an object.
    Attach,
    /// Open a hand.
    Detach,
}

/// One step of an action's motion sequence.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotionEvent {
    /// Index into the solution's actions.
    pub action_index: u32,
    /// What happens.
    pub kind: MotionEventKind,
    /// Index into the solution's trajectories (Move only).
    pub trajectory: u32,
    /// The arm (Attach, Detach).
    pub arm: String,
    /// The object (Attach, Detach).
    pub object: String,
    /// The object in the tool frame (Attach).
    pub hand_from_object: Pose,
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
    /// Every action's motion, in order.
    pub events: Vec<MotionEvent>,
    /// The portfolio slot that found it.
    pub slot: u32,
    /// Plan skeletons tried.
    pub skeletons: u32,
    /// Objects collided with while searching.
    pub collided: Vec<CollisionCount>,
    /// Split mode: 1 + the first-round position of the refined skeleton when the slot's share
    /// found it; 0 otherwise.
    pub share_position: u32,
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
            let kind = fbb.create_string(&t.kind);
            let dofs = fbb.create_vector(&t.dofs);
            let attached = write_held(fbb, &t.attached);
            let driven_object = fbb.create_string(&t.driven_object);
            let driven_values = fbb.create_vector(&t.driven_values);
            fb::Trajectory::create(
                fbb,
                &fb::TrajectoryArgs {
                    action_index: t.action_index,
                    joint_names: Some(joint_names),
                    waypoints: Some(waypoints),
                    times: Some(times),
                    kind: Some(kind),
                    dofs: Some(dofs),
                    attached: Some(attached),
                    driven_object: Some(driven_object),
                    driven_values: Some(driven_values),
                },
            )
        });
        let timings = self.timings.write(fbb);
        let events = tables(fbb, &self.events, |e, fbb| {
            let arm = fbb.create_string(&e.arm);
            let object = fbb.create_string(&e.object);
            fb::MotionEvent::create(
                fbb,
                &fb::MotionEventArgs {
                    action_index: e.action_index,
                    kind: match e.kind {
                        MotionEventKind::Move => fb::MotionEventKind::Move,
                        MotionEventKind::Attach => fb::MotionEventKind::Attach,
                        MotionEventKind::Detach => fb::MotionEventKind::Detach,
                    },
                    trajectory: e.trajectory,
                    arm: Some(arm),
                    object: Some(object),
                    hand_from_object: Some(&e.hand_from_object.to_fb()),
                },
            )
        });
        let collided = write_collided(fbb, &self.collided);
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
                events: Some(events),
                slot: self.slot,
                skeletons: self.skeletons,
                collided: Some(collided),
                share_position: self.share_position,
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
                kind: read_str(t.kind()),
                dofs: t.dofs().map(|v| v.iter().collect()).unwrap_or_default(),
                attached: read_held(t.attached())?,
                driven_object: read_str(t.driven_object()),
                driven_values: read_f64s(t.driven_values()),
            };
            if !tr.dofs.is_empty() && tr.dofs.len() != tr.joint_names.len() {
                return Err(DecodeError::BadShape {
                    message: "vlm_tamp.Trajectory",
                    what: format!(
                        "{} dofs for {} joint names",
                        tr.dofs.len(),
                        tr.joint_names.len()
                    ),
                });
            }
            if !tr.driven_values.is_empty() && tr.driven_values.len() != tr.times.len() {
                return Err(DecodeError::BadShape {
                    message: "vlm_tamp.Trajectory",
                    what: format!(
                        "{} driven values for {} times",
                        tr.driven_values.len(),
                        tr.times.len()
                    ),
                });
            }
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
        let events = read_tables(root.events(), |e| {
            let kind = match e.kind() {
                fb::MotionEventKind::Move => MotionEventKind::Move,
                fb::MotionEventKind::Attach => MotionEventKind::Attach,
                fb::MotionEventKind::Detach => MotionEventKind::Detach,
                other => {
                    return Err(DecodeError::BadShape {
                        message: "vlm_tamp.MotionEvent",
                        what: format!("unknown event kind {}", other.0),
                    });
                }
            };
            if kind == MotionEventKind::Move && e.trajectory() as usize >= trajectories.len() {
                return Err(DecodeError::BadShape {
                    message: "vlm_tamp.MotionEvent",
                    what: format!(
                        "a move names trajectory {} of {}",
                        e.trajectory(),
                        trajectories.len()
                    ),
                });
            }
            Ok(MotionEvent {
                action_index: e.action_index(),
                kind,
                trajectory: e.trajectory(),
                arm: read_str(e.arm()),
                object: read_str(e.object()),
                hand_from_object: e.hand_from_object().map(Pose::from_fb).unwrap_or_default(),
            })
        })?;
        Ok(Solution {
            job_id: root.job_id(),
            worker: read_str(root.worker()),
            actions,
            trajectories,
            inserted: root.inserted(),
            timings: Timings::read(root.timings()),
            events,
            slot: root.slot(),
            skeletons: root.skeletons(),
            collided: read_collided(root.collided()),
            share_position: root.share_position(),
        })
    }
}
