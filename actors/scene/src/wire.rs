//! The world state across a process boundary: `world::WorldState` (index-based, as the planner
//! stores it) <-> `schema::WorldState` (name-based, as a message carries it).
//!
//! Names make a message readable on its own (in a recording, in Foxglove) and let the receiver
//! check it against the scene it loaded: every body, joint, robot joint and arm is matched by
//! name, and a state naming anything the scene lacks, or lacking anything it has, is refused.
//! The conversion is exact: poses keep their quaternion, joint values their bits.

use std::collections::BTreeSet;

use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use world::relations::Relation;
use world::{Held, Pose, Scene, WorldState};

/// Why a received world state does not fit the scene.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("received world state does not fit scene `{scene}`: {what}")]
pub struct WireError {
    /// The scene loaded by the receiver.
    pub scene: String,
    /// What is wrong.
    pub what: String,
}

/// A pose as the schema stores it.
pub fn pose_to_wire(p: &Pose) -> schema::Pose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion().coords;
    schema::Pose {
        translation: [t.x, t.y, t.z],
        rotation: [q.x, q.y, q.z, q.w],
    }
}

/// A schema pose as a rigid transform (the quaternion is taken as sent: it was unit when sent).
pub fn pose_from_wire(p: &schema::Pose) -> Pose {
    let [x, y, z] = p.translation;
    let [qx, qy, qz, qw] = p.rotation;
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::new_unchecked(Quaternion::new(qw, qx, qy, qz)),
    )
}

/// The name of scene joint `d` of body `b` in a message: `<body>/<joint>`.
fn body_joint_name(scene: &Scene, b: usize, d: usize) -> String {
    let body = &scene.bodies[b];
    format!(
        "{}/{}",
        body.name,
        body.model.joint(body.model.dofs[d]).name
    )
}

fn robot_joint_name(scene: &Scene, d: usize) -> String {
    let m = &scene.robot.model;
    m.joint(m.dofs[d]).name.clone()
}

/// The state as a message. `relations` and `facts` are left empty: the scene actor fills them
/// when it answers a state request ([`with_relations`]).
pub fn to_wire(scene: &Scene, st: &WorldState) -> schema::WorldState {
    let objects = scene
        .bodies
        .iter()
        .zip(&st.poses)
        .map(|(b, p)| schema::NamedPose {
            name: b.name.clone(),
            world_from_object: pose_to_wire(p),
        })
        .collect();
    let mut joints = Vec::with_capacity(st.joints.len());
    for (b, body) in scene.bodies.iter().enumerate() {
        for d in 0..body.model.dof_count() {
            if let Some(&value) = st.joints.get(body.joint_offset + d) {
                joints.push(schema::NamedValue {
                    name: body_joint_name(scene, b, d),
                    value,
                });
            }
        }
    }
    let [bx, by, byaw] = scene.robot.base_dofs;
    let at = |d: usize| st.robot.get(d).copied().unwrap_or(0.0);
    let robot = schema::RobotState {
        base: schema::Base2 {
            x: at(bx),
            y: at(by),
            yaw: at(byaw),
        },
        joints: (0..st.robot.len())
            .filter(|d| !scene.robot.base_dofs.contains(d))
            .map(|d| schema::NamedValue {
                name: robot_joint_name(scene, d),
                value: st.robot[d],
            })
            .collect(),
    };
    let holding = st
        .held
        .iter()
        .zip(&scene.robot.arms)
        .filter_map(|(h, arm)| {
            h.as_ref().map(|h| schema::Held {
                arm: arm.name.clone(),
                object: scene
                    .bodies
                    .get(h.body)
                    .map(|b| b.name.clone())
                    .unwrap_or_default(),
                hand_from_object: pose_to_wire(&h.hand_from_object),
                riders: h
                    .riders
                    .iter()
                    .map(|r| schema::Rider {
                        object: scene
                            .bodies
                            .get(r.body)
                            .map(|b| b.name.clone())
                            .unwrap_or_default(),
                        object_from_rider: pose_to_wire(&r.object_from_rider),
                    })
                    .collect(),
            })
        })
        .collect();
    schema::WorldState {
        request_id: 0,
        objects,
        joints,
        robot,
        holding,
        relations: Vec::new(),
        scene: st.scene.clone(),
        variant: st.variant.clone(),
        usable_arms: st.usable_arms.clone(),
        facts: Vec::new(),
    }
}

/// The state as a message with the relations that hold in it, as sentences and as literals.
pub fn with_relations(scene: &Scene, st: &WorldState) -> schema::WorldState {
    let mut w = to_wire(scene, st);
    let (relations, text) = crate::observe(scene, st);
    w.relations = text;
    w.facts = relations.iter().map(ToString::to_string).collect();
    w
}

/// A received state, checked against `scene` (names, counts, limits, held bodies).
pub fn from_wire(scene: &Scene, w: &schema::WorldState) -> Result<WorldState, WireError> {
    let err = |what: String| WireError {
        scene: scene.name.clone(),
        what,
    };
    if w.scene != scene.name {
        return Err(err(format!("it is a state of scene `{}`", w.scene)));
    }
    if w.objects.len() != scene.bodies.len() {
        return Err(err(format!(
            "it has {} bodies, the scene {}",
            w.objects.len(),
            scene.bodies.len()
        )));
    }
    let mut poses = Vec::with_capacity(scene.bodies.len());
    for (b, o) in scene.bodies.iter().zip(&w.objects) {
        if b.name != o.name {
            return Err(err(format!(
                "body `{}` where the scene has `{}`",
                o.name, b.name
            )));
        }
        poses.push(pose_from_wire(&o.world_from_object));
    }
    let n_joints: usize = scene.bodies.iter().map(|b| b.model.dof_count()).sum();
    if w.joints.len() != n_joints {
        return Err(err(format!(
            "it has {} scene joints, the scene {n_joints}",
            w.joints.len()
        )));
    }
    let mut joints = Vec::with_capacity(n_joints);
    let mut k = 0;
    for (b, body) in scene.bodies.iter().enumerate() {
        for d in 0..body.model.dof_count() {
            let want = body_joint_name(scene, b, d);
            let got = &w.joints[k];
            if got.name != want {
                return Err(err(format!("joint `{}` where `{want}` belongs", got.name)));
            }
            joints.push(got.value);
            k += 1;
        }
    }
    let m = &scene.robot.model;
    let mut robot = vec![f64::NAN; m.dof_count()];
    let [bx, by, byaw] = scene.robot.base_dofs;
    robot[bx] = w.robot.base.x;
    robot[by] = w.robot.base.y;
    robot[byaw] = w.robot.base.yaw;
    for j in &w.robot.joints {
        let d = m
            .dof_of(&j.name)
            .map_err(|_| err(format!("the robot has no joint `{}`", j.name)))?;
        robot[d] = j.value;
    }
    if let Some(d) = robot.iter().position(|v| v.is_nan()) {
        return Err(err(format!(
            "robot joint `{}` is missing",
            robot_joint_name(scene, d)
        )));
    }
    let mut held: Vec<Option<Held>> = vec![None; scene.robot.arms.len()];
    for h in &w.holding {
        let arm = scene
            .robot
            .arms
            .iter()
            .position(|a| a.name == h.arm)
            .ok_or_else(|| err(format!("the robot has no arm `{}`", h.arm)))?;
        let body = scene
            .body_index(&h.object)
            .map_err(|_| err(format!("arm {} holds unknown `{}`", h.arm, h.object)))?;
        let mut riders = Vec::with_capacity(h.riders.len());
        for r in &h.riders {
            let body = scene.body_index(&r.object).map_err(|_| {
                err(format!(
                    "`{}` rides on `{}` but is not in the scene",
                    r.object, h.object
                ))
            })?;
            riders.push(world::Rider {
                body,
                object_from_rider: pose_from_wire(&r.object_from_rider),
            });
        }
        held[arm] = Some(Held {
            body,
            hand_from_object: pose_from_wire(&h.hand_from_object),
            riders,
        });
    }
    let st = WorldState {
        scene: w.scene.clone(),
        variant: w.variant.clone(),
        poses,
        joints,
        robot,
        usable_arms: w.usable_arms.clone(),
        held,
    };
    scene.check_state(&st).map_err(|e| err(e.to_string()))?;
    Ok(st)
}

/// Reads a formal relation literal (`On(chicken-leg, fridge-shelf)`) as written by
/// [`with_relations`].
pub fn parse_relation(text: &str) -> Option<Relation> {
    let (pred, rest) = text.split_once('(')?;
    let args: Vec<String> = rest
        .strip_suffix(')')?
        .split(',')
        .map(|a| a.trim().to_string())
        .filter(|a| !a.is_empty())
        .collect();
    let one = |f: fn(String) -> Relation| match args.as_slice() {
        [a] => Some(f(a.clone())),
        _ => None,
    };
    let two = |f: fn(String, String) -> Relation| match args.as_slice() {
        [a, b] => Some(f(a.clone(), b.clone())),
        _ => None,
    };
    match pred.trim() {
        "On" => two(Relation::On),
        "In" => two(Relation::In),
        "Holding" => two(Relation::Holding),
        "OpenedJoint" => one(Relation::OpenedJoint),
        "ClosedJoint" => one(Relation::ClosedJoint),
        "TurnedOn" => one(Relation::TurnedOn),
        "TurnedOff" => one(Relation::TurnedOff),
        "HandEmpty" => one(Relation::HandEmpty),
        _ => None,
    }
}

/// The SprinkledTo facts as messages.
pub fn sprinkled_to_wire(s: &BTreeSet<(String, String)>) -> Vec<schema::Sprinkled> {
    s.iter()
        .map(|(shaker, region)| schema::Sprinkled {
            shaker: shaker.clone(),
            region: region.clone(),
        })
        .collect()
}

/// SprinkledTo facts from messages.
pub fn sprinkled_from_wire(s: &[schema::Sprinkled]) -> BTreeSet<(String, String)> {
    s.iter()
        .map(|x| (x.shaker.clone(), x.region.clone()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
        Scene::load(&path).expect("the chicken-soup scene loads")
    }

    #[test]
    fn world_state_round_trips_exactly() {
        let scene = scene();
        let mut st = scene
            .state(&scene.default_variant, Some(3))
            .expect("variant");
        // Hold something so the hands are covered too.
        let body = scene.body_index("chicken-leg").expect("chicken-leg");
        let rider = scene.body_index("pot-lid").expect("pot-lid");
        st.held[0] = Some(Held {
            body,
            hand_from_object: Pose::from_parts(
                Translation3::new(0.01, -0.02, 0.1),
                UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
            ),
            riders: vec![world::Rider {
                body: rider,
                object_from_rider: Pose::from_parts(
                    Translation3::new(0.0, 0.0, 0.12),
                    UnitQuaternion::from_euler_angles(0.0, 0.0, 0.4),
                ),
            }],
        });
        let w = with_relations(&scene, &st);
        assert!(!w.relations.is_empty() && w.relations.len() == w.facts.len());
        let bytes = schema::Message::encode(&w);
        let w2: schema::WorldState = schema::Message::decode(&bytes).expect("decodes");
        let back = from_wire(&scene, &w2).expect("fits the scene");
        assert_eq!(back, st);
        for f in &w.facts {
            let r = parse_relation(f).unwrap_or_else(|| panic!("`{f}` parses"));
            assert_eq!(&r.to_string(), f);
        }
    }

    #[test]
    fn a_state_of_another_scene_or_shape_is_refused() {
        let scene = scene();
        let st = scene.state(&scene.default_variant, None).expect("variant");
        let good = to_wire(&scene, &st);
        let mut other = good.clone();
        other.scene = "other".into();
        assert!(from_wire(&scene, &other).is_err());
        let mut short = good.clone();
        short.robot.joints.pop();
        let e = from_wire(&scene, &short).expect_err("a missing joint is refused");
        assert!(e.to_string().contains("missing"), "{e}");
        let mut renamed = good;
        renamed.joints[0].name = "nope".into();
        assert!(from_wire(&scene, &renamed).is_err());
    }
}
