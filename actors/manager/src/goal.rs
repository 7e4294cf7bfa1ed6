//! What one VLM item asks of the TAMP solver: a goal condition, the objects it names, and in
//! action mode the only action allowed besides base motions.

use std::collections::BTreeSet;

use prompter::{Item, Mode};
use serde::{Deserialize, Serialize};
use tamp::ActionPattern;
use world::relations::Relation;

/// Symbolic facts an episode accumulates that the geometry does not show.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EpisodeFacts {
    /// `SprinkledTo(shaker, region)` achieved so far.
    pub sprinkled: BTreeSet<(String, String)>,
}

/// One item translated for the solver.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Target {
    /// The item as the VLM gave it.
    pub item: Item,
    /// Subgoal or action.
    pub mode: Mode,
    /// The goal condition in the kitchen domain's PDDL.
    pub goal: String,
    /// In action mode: the one action allowed (besides base motions).
    pub only: Option<Vec<ActionPattern>>,
    /// The objects the item names.
    pub objects: Vec<String>,
}

/// Why an item cannot become a target.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct NotATarget(pub String);

fn any_arm(pred: &str, arms: &[String], obj: &str) -> String {
    let alts: Vec<String> = arms.iter().map(|a| format!("({pred} {a} {obj})")).collect();
    match alts.as_slice() {
        [one] => one.clone(),
        _ => format!("(or {})", alts.join(" ")),
    }
}

/// Translates an item into a target. `is_surface` and `is_space` tell what a receptacle is.
pub fn target(
    item: &Item,
    mode: Mode,
    arms: &[String],
    is_surface: impl Fn(&str) -> bool,
    is_space: impl Fn(&str) -> bool,
) -> Result<Target, NotATarget> {
    let a = &item.args;
    let arity = |n: usize| {
        if a.len() == n {
            Ok(())
        } else {
            Err(NotATarget(format!("{item} needs {n} arguments")))
        }
    };
    let pattern = |schema: &str, args: Vec<Option<String>>| {
        Some(vec![ActionPattern {
            schema: schema.into(),
            args,
        }])
    };
    let (goal, only) = match (mode, item.name.as_str()) {
        (Mode::Subgoals, "On") => (arity(2).map(|_| format!("(On {} {})", a[0], a[1]))?, None),
        (Mode::Subgoals, "In") => (arity(2).map(|_| format!("(In {} {})", a[0], a[1]))?, None),
        (Mode::Subgoals, "Holding") => (arity(1).map(|_| any_arm("Holding", arms, &a[0]))?, None),
        (Mode::Subgoals, p @ ("OpenedJoint" | "ClosedJoint" | "TurnedOn" | "TurnedOff")) => {
            (arity(1).map(|_| format!("({p} {})", a[0]))?, None)
        }
        (Mode::Subgoals, "SprinkledTo") => (
            arity(2).map(|_| format!("(SprinkledTo {} {})", a[0], a[1]))?,
            None,
        ),
        (Mode::Actions, "pick") => {
            arity(1)?;
            (
                any_arm("Holding", arms, &a[0]),
                pattern("pick", vec![None, Some(a[0].clone())]),
            )
        }
        (Mode::Actions, "place") => {
            arity(2)?;
            let goal = match (is_surface(&a[1]), is_space(&a[1])) {
                (true, true) => format!("(or (On {o} {r}) (In {o} {r}))", o = a[0], r = a[1]),
                (true, false) => format!("(On {} {})", a[0], a[1]),
                (false, true) => format!("(In {} {})", a[0], a[1]),
                (false, false) => {
                    return Err(NotATarget(format!(
                        "{} is neither a surface nor a space",
                        a[1]
                    )));
                }
            };
            (
                goal,
                pattern("place", vec![None, Some(a[0].clone()), Some(a[1].clone())]),
            )
        }
        (Mode::Actions, verb @ ("open" | "close" | "turn-on" | "turn-off")) => {
            arity(1)?;
            let pred = match verb {
                "open" => "OpenedJoint",
                "close" => "ClosedJoint",
                "turn-on" => "TurnedOn",
                _ => "TurnedOff",
            };
            (
                format!("({pred} {})", a[0]),
                pattern("pull", vec![None, Some(a[0].clone())]),
            )
        }
        (Mode::Actions, "sprinkle") => {
            arity(2)?;
            (
                format!("(SprinkledTo {} {})", a[0], a[1]),
                pattern(
                    "sprinkle",
                    vec![None, Some(a[0].clone()), Some(a[1].clone())],
                ),
            )
        }
        _ => {
            return Err(NotATarget(format!(
                "{item} is not a {} the solver knows",
                mode_word(mode)
            )));
        }
    };
    Ok(Target {
        item: item.clone(),
        mode,
        goal,
        only,
        objects: a.clone(),
    })
}

fn mode_word(mode: Mode) -> &'static str {
    match mode {
        Mode::Subgoals => "subgoal",
        Mode::Actions => "action",
    }
}

/// True when the item's effect already holds (the manager then skips it).
pub fn achieved(item: &Item, mode: Mode, relations: &[Relation], facts: &EpisodeFacts) -> bool {
    let a = &item.args;
    let has = |r: Relation| relations.contains(&r);
    let held = |o: &str| {
        relations
            .iter()
            .any(|r| matches!(r, Relation::Holding(_, x) if x == o))
    };
    match (mode, item.name.as_str(), a.as_slice()) {
        (Mode::Subgoals, "On", [o, r]) => has(Relation::On(o.clone(), r.clone())),
        (Mode::Subgoals, "In", [o, r]) => has(Relation::In(o.clone(), r.clone())),
        (Mode::Subgoals, "Holding", [o]) | (Mode::Actions, "pick", [o]) => held(o),
        (Mode::Subgoals, "OpenedJoint", [j]) | (Mode::Actions, "open", [j]) => {
            has(Relation::OpenedJoint(j.clone()))
        }
        (Mode::Subgoals, "ClosedJoint", [j]) | (Mode::Actions, "close", [j]) => {
            has(Relation::ClosedJoint(j.clone()))
        }
        (Mode::Subgoals, "TurnedOn", [j]) | (Mode::Actions, "turn-on", [j]) => {
            has(Relation::TurnedOn(j.clone()))
        }
        (Mode::Subgoals, "TurnedOff", [j]) | (Mode::Actions, "turn-off", [j]) => {
            has(Relation::TurnedOff(j.clone()))
        }
        (Mode::Subgoals, "SprinkledTo", [o, r]) => {
            facts.sprinkled.contains(&(o.clone(), r.clone()))
        }
        (Mode::Actions, "place", [o, r]) => {
            !held(o)
                && (has(Relation::On(o.clone(), r.clone()))
                    || has(Relation::In(o.clone(), r.clone())))
        }
        _ => false,
    }
}

/// Non-motion actions an item needs by itself, given what the hands hold: what the solver adds
/// beyond these is what it inserted.
pub fn direct_actions(item: &Item, held: &[String]) -> usize {
    let holding = |o: &str| held.iter().any(|h| h == o);
    match (item.name.as_str(), item.args.first()) {
        ("On" | "In" | "SprinkledTo", Some(o)) => {
            if holding(o) {
                1
            } else {
                2
            }
        }
        _ => 1,
    }
}

/// The symbolic check of a target in the kitchen's discrete-only domain, for every engine:
/// `Err` says why the target cannot be reached (or why the check could not run).
pub fn symbolic_check(
    kitchen: &tamp::kitchen::Kitchen,
    scene: &world::Scene,
    state: &world::WorldState,
    facts: &EpisodeFacts,
    target: &Target,
) -> Result<(), String> {
    match kitchen.reachable(scene, state, &facts.sprinkled, &target.goal) {
        Ok(r) => r,
        Err(e) => Err(e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arms() -> Vec<String> {
        vec!["left".into(), "right".into()]
    }

    #[test]
    fn subgoals_become_goal_conditions() {
        let t = target(
            &Item::new("Holding", &["chicken-leg"]),
            Mode::Subgoals,
            &arms(),
            |_| false,
            |_| false,
        )
        .expect("valid");
        assert_eq!(
            t.goal,
            "(or (Holding left chicken-leg) (Holding right chicken-leg))"
        );
        assert!(t.only.is_none());
        let t = target(
            &Item::new("In", &["chicken-leg", "pot-body"]),
            Mode::Subgoals,
            &arms(),
            |_| false,
            |_| false,
        )
        .expect("valid");
        assert_eq!(t.goal, "(In chicken-leg pot-body)");
    }

    #[test]
    fn actions_become_their_effects_with_one_allowed_schema() {
        let t = target(
            &Item::new("place", &["pot-lid", "pot-body"]),
            Mode::Actions,
            &["left".into()],
            |_| true,
            |_| true,
        )
        .expect("valid");
        assert_eq!(t.goal, "(or (On pot-lid pot-body) (In pot-lid pot-body))");
        let only = t.only.expect("constrained");
        assert_eq!(only[0].schema, "place");
        assert_eq!(
            only[0].args,
            vec![
                None,
                Some("pot-lid".to_string()),
                Some("pot-body".to_string())
            ]
        );
        let t = target(
            &Item::new("turn-on", &["faucet-handle"]),
            Mode::Actions,
            &arms(),
            |_| false,
            |_| false,
        )
        .expect("valid");
        assert_eq!(t.goal, "(TurnedOn faucet-handle)");
        assert!(
            target(
                &Item::new("On", &["a", "b"]),
                Mode::Actions,
                &arms(),
                |_| true,
                |_| true
            )
            .is_err()
        );
    }

    #[test]
    fn achieved_reads_relations_and_episode_facts() {
        let rel = vec![
            Relation::On("pot-lid".into(), "pot-body".into()),
            Relation::ClosedJoint("fridge-door".into()),
            Relation::Holding("left".into(), "salt-shaker".into()),
        ];
        let mut facts = EpisodeFacts::default();
        assert!(achieved(
            &Item::new("On", &["pot-lid", "pot-body"]),
            Mode::Subgoals,
            &rel,
            &facts
        ));
        assert!(!achieved(
            &Item::new("OpenedJoint", &["fridge-door"]),
            Mode::Subgoals,
            &rel,
            &facts
        ));
        assert!(achieved(
            &Item::new("pick", &["salt-shaker"]),
            Mode::Actions,
            &rel,
            &facts
        ));
        let s = Item::new("SprinkledTo", &["salt-shaker", "pot-body"]);
        assert!(!achieved(&s, Mode::Subgoals, &rel, &facts));
        facts
            .sprinkled
            .insert(("salt-shaker".into(), "pot-body".into()));
        assert!(achieved(&s, Mode::Subgoals, &rel, &facts));
        assert_eq!(
            direct_actions(
                &Item::new("In", &["salt-shaker", "cabinet"]),
                &["salt-shaker".into()]
            ),
            1
        );
        assert_eq!(
            direct_actions(&Item::new("In", &["chicken-leg", "pot-body"]), &[]),
            2
        );
    }
}
