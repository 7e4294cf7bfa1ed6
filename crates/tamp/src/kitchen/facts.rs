//! The symbolic side of a kitchen subproblem: objects and initial facts of the kitchen domain,
//! read off the world state, for the planning objects only.

use std::collections::BTreeSet;

use motion::{BaseConf, PlaceKind, Placement};
use world::relations::{OPEN_FRACTION, Relation, open_fraction, relations};
use world::{JointSemantic, Scene, WorldState};

use super::{KValue, KitchenError};
use crate::problem::{ActionPattern, Fact, Problem};

/// The name of the continuous object holding an object's current pose.
pub fn pose_name(object: &str) -> String {
    format!("p-{object}")
}

/// The name of the continuous object holding a joint's current position.
pub fn position_name(joint: &str) -> String {
    format!("x-{joint}")
}

/// The name of the robot's current stance.
pub const BASE_NAME: &str = "q-now";

/// Builds the kitchen problem for `objects` (the planning objects) in `state`.
///
/// Objects outside `objects` get no facts at all: the planner cannot act on them, but the
/// samplers still see them in the world and report them when they are in the way.
pub fn problem(
    scene: &Scene,
    state: &WorldState,
    sprinkled: &BTreeSet<(String, String)>,
    objects: &[String],
    goal: &str,
    only: Option<Vec<ActionPattern>>,
) -> Result<Problem<KValue>, KitchenError> {
    let included: BTreeSet<&str> = objects.iter().map(String::as_str).collect();
    for o in objects {
        if !scene.objects.iter().any(|x| &x.name == o) {
            return Err(KitchenError::UnknownObject(o.clone()));
        }
    }
    let mut names: Vec<String> = Vec::new();
    let mut values: Vec<(String, KValue)> = Vec::new();
    let mut init: Vec<Fact> = Vec::new();
    let fact = |init: &mut Vec<Fact>, p: &str, a: &[&str]| init.push(Fact::new(p, a));

    // The robot: usable arms, what they hold, where it stands.
    for (i, arm) in scene.robot.arms.iter().enumerate() {
        if !state.usable_arms.contains(&arm.name) {
            continue;
        }
        names.push(arm.name.clone());
        fact(&mut init, "Arm", &[&arm.name]);
        fact(&mut init, "Controllable", &[&arm.name]);
        match (
            scene.held_by(state, i),
            state.held.get(i).and_then(|h| h.as_ref()),
        ) {
            (Some(obj), Some(held)) => {
                let g = format!("g-{obj}-held");
                values.push((
                    g.clone(),
                    KValue::Grasp(motion::Grasp {
                        object: obj.to_string(),
                        kind: motion::GraspKind::Side,
                        hand_from_object: held.hand_from_object,
                        pregrasp_offset: motion::grasp::PREGRASP_OFFSET,
                    }),
                ));
                fact(&mut init, "Grasp", &[obj, &g]);
                fact(&mut init, "AtGrasp", &[&arm.name, obj, &g]);
            }
            _ => fact(&mut init, "HandEmpty", &[&arm.name]),
        }
    }
    values.push((
        BASE_NAME.to_string(),
        KValue::Base(BaseConf::of(scene, state)),
    ));
    fact(&mut init, "BConf", &[BASE_NAME]);
    fact(&mut init, "AtBConf", &[BASE_NAME]);
    fact(&mut init, "CanMove", &[]);

    let rel = relations(scene, state);
    let held: BTreeSet<&str> = rel
        .iter()
        .filter_map(|r| match r {
            Relation::Holding(_, o) => Some(o.as_str()),
            _ => None,
        })
        .collect();
    for o in scene
        .objects
        .iter()
        .filter(|o| included.contains(o.name.as_str()))
    {
        let n = o.name.as_str();
        names.push(o.name.clone());
        let r = o.roles;
        if r.movable {
            fact(&mut init, "Graspable", &[n]);
            if r.food {
                fact(&mut init, "Food", &[n]);
            }
            if r.condiment {
                fact(&mut init, "Sprinkler", &[n]);
            }
            if r.lid {
                fact(&mut init, "Lid", &[n]);
            }
            if !held.contains(n) {
                let p = pose_name(n);
                let supporter = rel.iter().find_map(|x| match x {
                    Relation::On(a, s) if a == n && included.contains(s.as_str()) => {
                        Some((s.clone(), PlaceKind::On))
                    }
                    Relation::In(a, s) if a == n && included.contains(s.as_str()) => {
                        Some((s.clone(), PlaceKind::In))
                    }
                    _ => None,
                });
                values.push((
                    p.clone(),
                    KValue::Pose(Placement {
                        object: o.name.clone(),
                        target: supporter.as_ref().map(|s| s.0.clone()).unwrap_or_default(),
                        kind: supporter.as_ref().map_or(PlaceKind::On, |s| s.1),
                        world_from_object: state.poses[o.body],
                        target_from_object: None,
                    }),
                ));
                fact(&mut init, "Pose", &[n, &p]);
                fact(&mut init, "AtPose", &[n, &p]);
                for x in &rel {
                    match x {
                        Relation::On(a, s) if a == n && included.contains(s.as_str()) => {
                            fact(&mut init, "Supported", &[n, &p, s])
                        }
                        Relation::In(a, s) if a == n && included.contains(s.as_str()) => {
                            fact(&mut init, "Contained", &[n, &p, s])
                        }
                        _ => {}
                    }
                }
            }
        }
        if r.surface {
            fact(&mut init, "Surface", &[n]);
        }
        if r.space {
            fact(&mut init, "Space", &[n]);
        }
        if r.region {
            fact(&mut init, "Region", &[n]);
        }
        if let Some(j) = o.joint {
            fact(&mut init, "Joint", &[n]);
            match j.kind {
                JointSemantic::Door => fact(&mut init, "Door", &[n]),
                JointSemantic::Knob | JointSemantic::Faucet => fact(&mut init, "Knob", &[n]),
            }
            let x = position_name(n);
            let value = state.joints.get(j.dof).copied().unwrap_or(j.closed);
            values.push((x.clone(), KValue::Position(value)));
            fact(&mut init, "Position", &[n, &x]);
            fact(&mut init, "AtPosition", &[n, &x]);
            let f = open_fraction(state, o).unwrap_or(0.0);
            if f >= OPEN_FRACTION {
                fact(&mut init, "IsOpenedPosition", &[n, &x]);
            } else {
                fact(&mut init, "IsClosedPosition", &[n, &x]);
            }
        }
    }
    // Where each included movable may go among the included surfaces and spaces.
    for m in scene
        .objects
        .iter()
        .filter(|o| o.roles.movable && included.contains(o.name.as_str()))
    {
        for t in scene
            .objects
            .iter()
            .filter(|t| included.contains(t.name.as_str()) && t.name != m.name)
        {
            if !scene.may_place(&m.name, &t.name) || t.body == m.body {
                continue;
            }
            if t.roles.surface {
                fact(&mut init, "Stackable", &[&m.name, &t.name]);
            }
            if t.roles.space {
                fact(&mut init, "Containable", &[&m.name, &t.name]);
            }
        }
    }
    // A surface of a container's own body (the pot's bottom) is part of it.
    for s in scene
        .objects
        .iter()
        .filter(|s| s.roles.surface && included.contains(s.name.as_str()))
    {
        for c in scene
            .objects
            .iter()
            .filter(|c| c.roles.region && c.name != s.name && included.contains(c.name.as_str()))
        {
            if c.body == s.body {
                fact(&mut init, "PartOf", &[&s.name, &c.name]);
            }
        }
    }
    for (o, r) in sprinkled {
        if included.contains(o.as_str()) && included.contains(r.as_str()) {
            fact(&mut init, "SprinkledTo", &[o, r]);
        }
    }
    Ok(Problem {
        objects: names,
        values,
        init,
        goal: goal.to_string(),
        only_actions: only,
    })
}
