//! The subgoal kinds of the chicken-soup kitchen, each posed from a state where it needs steps
//! nobody asked for: the chicken leg into the pot with the fridge closed and the lid on the pot
//! (open the door, move the lid), a shaker out of the closed cabinet with the hand full (put
//! down what it holds, open a cabinet door), a knob turned on, every door opened and closed.
//!
//! Tests and `vlm-tamp bench subgoals --kinds` pose the very same problems, so the statistics
//! describe what the tests check. The states are made from any variant's start: what a variant
//! has open or uncovered is closed or covered first, so every variant poses the same difficulty
//! with its own arms.

use std::collections::BTreeSet;

use motion::PlaceKind;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use world::relations::{Relation, relations};
use world::{Scene, WorldState};

use super::{Kitchen, KitchenPlan, execute};

/// The doors of the chicken-soup kitchen.
pub const DOORS: [&str; 3] = ["fridge-door", "cabinet-left-door", "cabinet-right-door"];

/// A step a solution must contain: an action whose discrete arguments include one of `args`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Needed {
    /// Action schema (`pull`, `place` ...).
    pub action: String,
    /// Objects of which one must be among its discrete arguments.
    pub args: Vec<String>,
    /// Why it is needed, for messages.
    pub why: String,
}

/// One subproblem of a kind, ready to solve.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The kind: `chicken-into-covered-pot`, `shaker-with-full-hand`, `knob-on`, `open-door`,
    /// `close-door`.
    pub kind: &'static str,
    /// A readable name (`open cabinet-left-door`).
    pub name: String,
    /// The state to plan from.
    pub state: WorldState,
    /// The planning objects.
    pub objects: Vec<String>,
    /// The goal, in PDDL.
    pub goal: String,
    /// Steps every solution must contain (the ones nobody asked for).
    pub needed: Vec<Needed>,
    /// What holds in the world after a solution is played.
    pub achieved: Relation,
}

impl Scenario {
    /// Solves the scenario with `seed`.
    pub fn solve(
        &self,
        kitchen: &Kitchen,
        scene: &Scene,
        seed: u64,
    ) -> Result<Result<KitchenPlan, crate::Failure>, super::KitchenError> {
        kitchen.solve(
            scene,
            &self.state,
            &BTreeSet::new(),
            &self.objects,
            &self.goal,
            None,
            seed,
            None,
        )
    }

    /// Plays `plan` through the executor's dense check and checks that it contains the needed
    /// steps and achieves the goal; returns the state reached.
    pub fn check(&self, scene: &Scene, plan: &KitchenPlan) -> Result<WorldState, String> {
        let end = execute(scene, &self.state, plan)
            .map_err(|e| format!("{}: dense check: {e}", self.name))?;
        for n in &self.needed {
            let found = plan
                .steps
                .iter()
                .any(|s| s.action == n.action && s.args.iter().any(|a| n.args.contains(a)));
            if !found {
                return Err(format!(
                    "{}: no ({} .. {} ..) step ({}) in {}",
                    self.name,
                    n.action,
                    n.args.join("|"),
                    n.why,
                    steps_text(plan)
                ));
            }
        }
        if !relations(scene, &end).contains(&self.achieved) {
            return Err(format!(
                "{}: {:?} does not hold after {}",
                self.name,
                self.achieved,
                steps_text(plan)
            ));
        }
        Ok(end)
    }
}

/// `(move_base) (pick left chicken-leg) ...`.
pub fn steps_text(plan: &KitchenPlan) -> String {
    plan.steps
        .iter()
        .map(|s| s.text())
        .collect::<Vec<_>>()
        .join(" ")
}

fn needed(action: &str, args: &[&str], why: &str) -> Needed {
    Needed {
        action: action.into(),
        args: args.iter().map(|a| a.to_string()).collect(),
        why: why.into(),
    }
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// `state` with `joint` at `x`.
fn with_joint(
    scene: &Scene,
    state: &WorldState,
    joint: &str,
    x: f64,
) -> Result<WorldState, String> {
    let mut st = state.clone();
    scene.set_joint(&mut st, joint, x).map_err(err)?;
    Ok(st)
}

/// `state` with `joint` at its closed position.
fn closed(scene: &Scene, state: &WorldState, joint: &str) -> Result<WorldState, String> {
    with_joint(
        scene,
        state,
        joint,
        motion::joint_closed_target(scene, joint).map_err(err)?,
    )
}

/// `state` with `joint` opened, to a position its open sampler could choose.
fn opened(scene: &Scene, state: &WorldState, joint: &str, seed: u64) -> Result<WorldState, String> {
    let from = scene.joint_value(state, joint).map_err(err)?;
    let x = motion::joint_open_target(scene, joint, from, &mut ChaCha8Rng::seed_from_u64(seed))
        .map_err(err)?;
    with_joint(scene, state, joint, x)
}

/// `state` with `joint` opened (`open`) or closed, unless it already is.
fn set_open(
    scene: &Scene,
    state: &WorldState,
    joint: &str,
    open: bool,
    seed: u64,
) -> Result<WorldState, String> {
    let closed_now = relations(scene, state).contains(&Relation::ClosedJoint(joint.into()));
    match (open, closed_now) {
        (true, true) => opened(scene, state, joint, seed),
        (false, false) => closed(scene, state, joint),
        _ => Ok(state.clone()),
    }
}

/// `state` with the fridge closed and the lid on the pot (as the Obstacles variants start).
pub fn closed_fridge_covered_pot(
    scene: &Scene,
    state: &WorldState,
    seed: u64,
) -> Result<WorldState, String> {
    let mut st = closed(scene, state, "fridge-door")?;
    let on_pot = |s: &WorldState| {
        relations(scene, s).contains(&Relation::On("pot-lid".into(), "pot-body".into()))
    };
    if !on_pot(&st) {
        // Where the Obstacles variants have it (the pot stands in the sink in every variant);
        // a sampled placement on the rim would be a different, harder problem.
        let lid = scene.object("pot-lid").map_err(err)?.body;
        let pot = scene.object("pot-body").map_err(err)?.body;
        let reference = scene.state("obstacles-dual", None).map_err(err)?;
        if on_pot(&reference) && reference.poses[pot] == st.poses[pot] {
            st.poses[lid] = reference.poses[lid];
        } else {
            let p = motion::sample_placement(
                scene,
                &st,
                "pot-lid",
                "pot-body",
                PlaceKind::On,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
            .map_err(|e| format!("the lid onto the pot: {e}"))?;
            scene
                .set_pose(&mut st, "pot-lid", p.world_from_object)
                .map_err(err)?;
        }
    }
    Ok(st)
}

/// The chicken leg into the pot from a closed fridge, with the lid on the pot.
pub fn chicken_into_covered_pot(
    scene: &Scene,
    start: &WorldState,
    seed: u64,
) -> Result<Scenario, String> {
    let state = closed_fridge_covered_pot(scene, start, seed)?;
    Ok(Scenario {
        kind: "chicken-into-covered-pot",
        name: "chicken leg into the covered pot from the closed fridge".into(),
        state,
        objects: [
            "chicken-leg",
            "pot-body",
            "pot-lid",
            "fridge-door",
            "fridge-shelf",
            "left-counter",
            "sink-bottom",
        ]
        .map(String::from)
        .to_vec(),
        goal: "(In chicken-leg pot-body)".into(),
        needed: vec![
            needed("pull", &["fridge-door"], "the fridge is closed"),
            needed("pick", &["pot-lid"], "the lid covers the pot"),
        ],
        achieved: Relation::In("chicken-leg".into(), "pot-body".into()),
    })
}

/// The left hand picks the lid (a real TAMP solve, played densely): the state the shaker
/// scenario starts from, with both cabinet doors closed.
pub fn holding_the_lid(
    kitchen: &Kitchen,
    scene: &Scene,
    start: &WorldState,
    seed: u64,
) -> Result<WorldState, String> {
    let mut st = start.clone();
    for d in ["cabinet-left-door", "cabinet-right-door"] {
        st = closed(scene, &st, d)?;
    }
    let plan = kitchen
        .solve(
            scene,
            &st,
            &BTreeSet::new(),
            &["pot-lid".to_string()],
            "(Holding left pot-lid)",
            None,
            seed,
            None,
        )
        .map_err(err)?
        .map_err(|f| format!("picking the lid: {}", f.reason))?;
    execute(scene, &st, &plan).map_err(|e| format!("picking the lid: dense check: {e}"))
}

/// The salt shaker out of the closed cabinet into the left hand, which holds the lid.
pub fn shaker_with_full_hand(holding_lid: &WorldState) -> Scenario {
    Scenario {
        kind: "shaker-with-full-hand",
        name: "salt shaker out of the closed cabinet with the lid in the left hand".into(),
        state: holding_lid.clone(),
        objects: [
            "salt-shaker",
            "cabinet",
            "cabinet-left-door",
            "cabinet-right-door",
            "pot-lid",
            "left-counter",
        ]
        .map(String::from)
        .to_vec(),
        goal: "(Holding left salt-shaker)".into(),
        needed: vec![
            needed("place", &["pot-lid"], "the left hand holds the lid"),
            needed(
                "pull",
                &["cabinet-left-door", "cabinet-right-door"],
                "the cabinet is closed",
            ),
        ],
        achieved: Relation::Holding("left".into(), "salt-shaker".into()),
    }
}

/// The left knob turned on.
pub fn knob_on(start: &WorldState) -> Scenario {
    Scenario {
        kind: "knob-on",
        name: "left knob on".into(),
        state: start.clone(),
        objects: vec!["left-knob".into()],
        goal: "(TurnedOn left-knob)".into(),
        needed: vec![needed("pull", &["left-knob"], "the knob is off")],
        achieved: Relation::TurnedOn("left-knob".into()),
    }
}

/// `door` opened from closed (`open`) or closed from open, whatever the variant starts with.
pub fn door(
    scene: &Scene,
    start: &WorldState,
    door: &str,
    open: bool,
    seed: u64,
) -> Result<Scenario, String> {
    // Posed the other way round from the goal.
    let state = set_open(scene, start, door, !open, seed)?;
    let (kind, verb, pred, achieved) = if open {
        (
            "open-door",
            "open",
            "OpenedJoint",
            Relation::OpenedJoint(door.into()),
        )
    } else {
        (
            "close-door",
            "close",
            "ClosedJoint",
            Relation::ClosedJoint(door.into()),
        )
    };
    Ok(Scenario {
        kind,
        name: format!("{verb} {door}"),
        state,
        objects: vec![door.into()],
        goal: format!("({pred} {door})"),
        needed: vec![needed("pull", &[door], "the door is the other way")],
        achieved,
    })
}

/// Every kind, for one variant's start (the shaker's needs a solve to fill the hand).
pub fn all(
    kitchen: &Kitchen,
    scene: &Scene,
    start: &WorldState,
    seed: u64,
) -> Result<Vec<Scenario>, String> {
    let mut out = vec![chicken_into_covered_pot(scene, start, seed)?];
    out.push(shaker_with_full_hand(&holding_the_lid(
        kitchen, scene, start, seed,
    )?));
    out.push(knob_on(start));
    for d in DOORS {
        out.push(door(scene, start, d, true, seed)?);
        out.push(door(scene, start, d, false, seed)?);
    }
    Ok(out)
}
