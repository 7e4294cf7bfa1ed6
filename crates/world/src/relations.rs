//! Symbolic relations read off the geometry, and the text the prompt shows the VLM.
//!
//! - `On(obj, surface)`: the object rests on the surface's top face: the bottom of its box is
//!   within 2 cm of the face and its centre lies over the face.
//! - `In(obj, space)`: the object's box lies within the space's box (1 cm slack).
//! - Joints, by the fraction f of the way from closed to fully open: fully closed (f < 1 %),
//!   slightly open (f < 25 %), partially open (f < 75 %), fully open. A door is
//!   `OpenedJoint` from 25 % on and `ClosedJoint` below; a knob or faucet handle is `TurnedOn`
//!   from 25 % on and `TurnedOff` below (the 25 % threshold follows the published system).
//! - `Holding(arm, obj)` for every hand holding something, `HandEmpty(arm)` for every usable
//!   empty hand.

use serde::Serialize;

use crate::geometry::{Aabb, Point};
use crate::scene::{JointSemantic, Object, Scene, WorldState};

/// How far `On` lets an object's bottom sit from the surface (metres).
pub const ON_TOLERANCE: f64 = 0.02;
/// How far `In` lets an object stick out of the space (metres).
pub const IN_TOLERANCE: f64 = 0.01;
/// Fraction of the joint range from which a door counts as opened and a knob as on.
pub const OPEN_FRACTION: f64 = 0.25;

/// One relation.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Relation {
    /// `On(obj, surface)`.
    On(String, String),
    /// `In(obj, space)`.
    In(String, String),
    /// `OpenedJoint(joint)`.
    OpenedJoint(String),
    /// `ClosedJoint(joint)`.
    ClosedJoint(String),
    /// `TurnedOn(knob)`.
    TurnedOn(String),
    /// `TurnedOff(knob)`.
    TurnedOff(String),
    /// `Holding(arm, obj)`.
    Holding(String, String),
    /// `HandEmpty(arm)`.
    HandEmpty(String),
}

impl Relation {
    /// The predicate name as the planner spells it.
    pub fn predicate(&self) -> &'static str {
        match self {
            Relation::On(..) => "On",
            Relation::In(..) => "In",
            Relation::OpenedJoint(_) => "OpenedJoint",
            Relation::ClosedJoint(_) => "ClosedJoint",
            Relation::TurnedOn(_) => "TurnedOn",
            Relation::TurnedOff(_) => "TurnedOff",
            Relation::Holding(..) => "Holding",
            Relation::HandEmpty(_) => "HandEmpty",
        }
    }

    /// The arguments.
    pub fn args(&self) -> Vec<&str> {
        match self {
            Relation::On(a, b) | Relation::In(a, b) | Relation::Holding(a, b) => vec![a, b],
            Relation::OpenedJoint(a)
            | Relation::ClosedJoint(a)
            | Relation::TurnedOn(a)
            | Relation::TurnedOff(a)
            | Relation::HandEmpty(a) => vec![a],
        }
    }

    /// `[predicate, args...]`, the JSON form.
    pub fn to_list(&self) -> Vec<String> {
        std::iter::once(self.predicate())
            .chain(self.args())
            .map(str::to_string)
            .collect()
    }
}

impl std::fmt::Display for Relation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}({})", self.predicate(), self.args().join(", "))
    }
}

/// How far open a joint is, in words.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Openness {
    /// f < 1 %.
    FullyClosed,
    /// f < 25 %.
    SlightlyOpen,
    /// f < 75 %.
    PartiallyOpen,
    /// f ≥ 75 %.
    FullyOpen,
}

impl Openness {
    /// From the open fraction.
    pub fn of(fraction: f64) -> Openness {
        if fraction < 0.01 {
            Openness::FullyClosed
        } else if fraction < OPEN_FRACTION {
            Openness::SlightlyOpen
        } else if fraction < 0.75 {
            Openness::PartiallyOpen
        } else {
            Openness::FullyOpen
        }
    }

    /// The words used in the prompt.
    pub fn words(self) -> &'static str {
        match self {
            Openness::FullyClosed => "fully closed",
            Openness::SlightlyOpen => "slightly open",
            Openness::PartiallyOpen => "partially open",
            Openness::FullyOpen => "fully open",
        }
    }
}

/// The fraction of the way from closed to fully open (0..1) of an articulated object.
pub fn open_fraction(st: &WorldState, object: &Object) -> Option<f64> {
    let j = object.joint?;
    let q = st.joints.get(j.dof).copied()?;
    Some(((q - j.closed) / (j.open - j.closed)).clamp(0.0, 1.0))
}

fn object_box(scene: &Scene, st: &WorldState, o: &Object) -> Aabb {
    scene.body_aabb(st, o.body)
}

fn held_bodies(st: &WorldState) -> Vec<usize> {
    st.held.iter().flatten().map(|h| h.body).collect()
}

/// True when `obj` rests on `surface`.
pub fn is_on(scene: &Scene, st: &WorldState, obj: &Object, surface: &Object) -> bool {
    let Some(face) = surface.surface else {
        return false;
    };
    if obj.body == surface.body || held_bodies(st).contains(&obj.body) {
        return false;
    }
    let b = object_box(scene, st, obj);
    if b.is_empty() {
        return false;
    }
    let world_from_link = scene.link_pose(st, surface.body, surface.link);
    let c = world_from_link.inverse_transform_point(&b.center());
    let over = c.x >= face.min[0] && c.x <= face.max[0] && c.y >= face.min[1] && c.y <= face.max[1];
    let top = world_from_link
        .transform_point(&Point::new(c.x, c.y, face.z))
        .z;
    over && (b.min.z - top).abs() <= ON_TOLERANCE
}

/// True when `obj` lies within `space`.
pub fn is_in(scene: &Scene, st: &WorldState, obj: &Object, space: &Object) -> bool {
    let Some(volume) = space.space else {
        return false;
    };
    if obj.body == space.body || held_bodies(st).contains(&obj.body) {
        return false;
    }
    let b = object_box(scene, st, obj);
    let world_from_link = scene.link_pose(st, space.body, space.link);
    let world = volume
        .corners()
        .iter()
        .fold(Aabb::empty(), |acc, p| {
            let w = world_from_link.transform_point(p);
            acc.merged(&Aabb { min: w, max: w })
        })
        .inflated(IN_TOLERANCE);
    !b.is_empty() && world.contains(&b)
}

/// Every relation that holds in `st`, in scene order.
pub fn relations(scene: &Scene, st: &WorldState) -> Vec<Relation> {
    let mut out = Vec::new();
    for o in scene.objects.iter().filter(|o| o.roles.movable) {
        for s in scene.objects.iter().filter(|s| s.roles.surface) {
            if is_on(scene, st, o, s) {
                out.push(Relation::On(o.name.clone(), s.name.clone()));
            }
        }
        for s in scene.objects.iter().filter(|s| s.roles.space) {
            if is_in(scene, st, o, s) {
                out.push(Relation::In(o.name.clone(), s.name.clone()));
            }
        }
    }
    for o in &scene.objects {
        let (Some(j), Some(f)) = (o.joint, open_fraction(st, o)) else {
            continue;
        };
        let open = f >= OPEN_FRACTION;
        out.push(match (j.kind, open) {
            (JointSemantic::Door, true) => Relation::OpenedJoint(o.name.clone()),
            (JointSemantic::Door, false) => Relation::ClosedJoint(o.name.clone()),
            (_, true) => Relation::TurnedOn(o.name.clone()),
            (_, false) => Relation::TurnedOff(o.name.clone()),
        });
    }
    for (i, arm) in scene.robot.arms.iter().enumerate() {
        match scene.held_by(st, i) {
            Some(obj) => out.push(Relation::Holding(arm.name.clone(), obj.to_string())),
            None if st.usable_arms.contains(&arm.name) => {
                out.push(Relation::HandEmpty(arm.name.clone()))
            }
            None => {}
        }
    }
    out
}

/// The relations as the sentences the prompt lists.
pub fn describe(scene: &Scene, st: &WorldState) -> Vec<String> {
    relations(scene, st)
        .iter()
        .map(|r| match r {
            Relation::On(a, b) => format!("the {a} is on the {b}"),
            Relation::In(a, b) => format!("the {a} is in the {b}"),
            Relation::OpenedJoint(j) | Relation::ClosedJoint(j) => {
                let f = scene
                    .object(j)
                    .ok()
                    .and_then(|o| open_fraction(st, o))
                    .unwrap_or(0.0);
                format!("the {j} is {}", Openness::of(f).words())
            }
            Relation::TurnedOn(j) => format!("the {j} is turned on"),
            Relation::TurnedOff(j) => format!("the {j} is turned off"),
            Relation::Holding(arm, o) => format!("the {arm} hand is holding the {o}"),
            Relation::HandEmpty(arm) => format!("the {arm} hand is empty"),
        })
        .collect()
}
