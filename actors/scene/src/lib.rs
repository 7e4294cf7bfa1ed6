//! The scene actor's logic: the planning objects with their kinds as the prompt names them, and
//! the observed relations of a world state as facts and as prompt sentences.

pub mod process;
pub mod wire;

use prompter::{Kind, Objects, PlanningObject};
use world::relations::{Relation, describe, relations};
use world::{JointSemantic, Scene, WorldState};

/// The prompt's kinds of one planning object, from its roles.
pub fn kinds(o: &world::Object) -> Vec<Kind> {
    let r = o.roles;
    let mut k = Vec::new();
    if r.movable {
        k.push(Kind::Movable);
    }
    if r.surface {
        k.push(Kind::Surface);
    }
    if r.space {
        k.push(Kind::Space);
    }
    if r.region {
        k.push(Kind::Region);
    }
    if r.condiment {
        k.push(Kind::Condiment);
    }
    match o.joint.map(|j| j.kind) {
        Some(JointSemantic::Door) => k.push(Kind::Door),
        Some(JointSemantic::Knob | JointSemantic::Faucet) => k.push(Kind::Knob),
        None => {}
    }
    k
}

/// Every planning object of the scene, typed for the prompt.
pub fn prompt_objects(scene: &Scene) -> Result<Objects, prompter::objects::AmbiguousNames> {
    Objects::new(
        scene
            .objects
            .iter()
            .map(|o| PlanningObject {
                name: o.name.clone(),
                kinds: kinds(o),
            })
            .collect(),
    )
}

/// The relations of a state and the sentences the prompt lists.
pub fn observe(scene: &Scene, state: &WorldState) -> (Vec<Relation>, Vec<String>) {
    (relations(scene, state), describe(scene, state))
}

/// True when `name` is a surface of the scene.
pub fn is_surface(scene: &Scene, name: &str) -> bool {
    scene
        .objects
        .iter()
        .any(|o| o.name == name && o.roles.surface)
}

/// True when `name` is a space of the scene.
pub fn is_space(scene: &Scene, name: &str) -> bool {
    scene
        .objects
        .iter()
        .any(|o| o.name == name && o.roles.space)
}
