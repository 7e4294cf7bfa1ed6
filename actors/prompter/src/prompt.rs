//! The two-phase query of the paper's Fig. 3, in our own words.
//!
//! Phase 1 asks for an English plan from the goal, the typed planning objects, the observed
//! relations, the labelled image, the robot's arms, the commonsense rules and (on a reprompt) what
//! was done, what each hand holds, what failed and what the robot collided with. Phase 2, in the
//! same chat, asks for the translation into the formal subgoals or actions.
//!
//! The section headers below are a contract: the offline stand-in reads the same text a real VLM
//! gets (see `backend::offline`), so change them in both places.

use serde::{Deserialize, Serialize};

use crate::objects::Objects;
use crate::parse::Item;
use crate::vocab::{self, Kind, Mode};

/// Header of the planning-objects section.
pub const OBJECTS_HEADER: &str = "Planning objects:";
/// Header of the observed-relations section.
pub const RELATIONS_HEADER: &str = "What you can currently observe:";
/// Header of the executed-history section.
pub const HISTORY_HEADER: &str = "Already achieved, in order:";
/// Header of the hands section.
pub const HANDS_HEADER: &str = "What the hands hold:";
/// Header of the failure section.
pub const FAILED_HEADER: &str = "What failed:";
/// Header of the collisions section.
pub const COLLIDED_HEADER: &str = "While planning, the robot collided with:";
/// The first words of phase 1.
pub const PHASE1_OPENING: &str = "Plan a short sequence of";
/// The first words of phase 2.
pub const PHASE2_OPENING: &str = "Translate the";

/// The commonsense rules of the published prompt, in our words.
pub const RULES: [&str; 5] = [
    "A hand must be empty before it picks up an object or opens, closes or turns a joint.",
    "Nothing may be on top of a container before sprinkling or pouring into it.",
    "Act only on objects you can see.",
    "Objects you cannot see may be behind doors or inside drawers.",
    "Open a door or drawer before using the space behind it.",
];

/// What went wrong with the previous plan, for a reprompt.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Failed {
    /// The subgoal or action that could not be achieved.
    pub item: Item,
    /// Why, in a sentence (no IK solution, collisions, not reachable symbolically, ...).
    pub reason: String,
}

/// Everything one VLM query is made of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Query {
    /// The natural-language goal, e.g. "make chicken soup".
    pub goal: String,
    /// Subgoals or actions.
    pub mode: Mode,
    /// The typed planning objects.
    pub objects: Objects,
    /// Observed relations, one sentence each ("the chicken-leg is on the fridge-shelf").
    pub relations: Vec<String>,
    /// The arms the robot may use, e.g. `["left"]` or `["left", "right"]`.
    pub arms: Vec<String>,
    /// The labelled image (PNG), sent to backends that take images.
    #[serde(skip)]
    pub image_png: Option<Vec<u8>>,
    /// Subgoals or actions achieved so far in the episode.
    pub history: Vec<Item>,
    /// For each usable arm, what it holds.
    pub holding: Vec<(String, Option<String>)>,
    /// The item that failed last time, on a reprompt.
    pub failed: Option<Failed>,
    /// Objects the robot collided with while planning the failed item.
    pub collided: Vec<String>,
}

impl Query {
    /// True when this query carries feedback from an earlier failure.
    pub fn is_reprompt(&self) -> bool {
        self.failed.is_some() || !self.history.is_empty()
    }
}

fn arms_sentence(arms: &[String]) -> String {
    match arms {
        [] => "The robot has no usable arm.".to_string(),
        [one] => format!("The robot has one arm, the {one} arm."),
        many => format!("The robot has {} arms: {}.", many.len(), many.join(" and ")),
    }
}

/// The phase-1 text: ask for an English plan.
pub fn phase1(q: &Query) -> String {
    let (what, unit) = match q.mode {
        Mode::Subgoals => ("intermediate goals", "goal"),
        Mode::Actions => ("actions", "action"),
    };
    let names: Vec<&str> = q.objects.all().iter().map(|o| o.name.as_str()).collect();
    let mut s = format!(
        "{PHASE1_OPENING} {what} that accomplishes the following goal: {}.\n\
         Answer in English with a numbered list, one {unit} per line. Mention only the planning \
         objects listed below, by the names given.\n\n",
        q.goal.trim().trim_end_matches('.')
    );
    s.push_str(OBJECTS_HEADER);
    s.push(' ');
    s.push_str(&names.join(", "));
    s.push_str(".\n\n");
    s.push_str(RELATIONS_HEADER);
    s.push('\n');
    for r in &q.relations {
        s.push_str(&format!("- {r}\n"));
    }
    s.push_str(
        "\nThe accompanying image shows the scene twice: the top panel boxes and names the \
         movable objects and the joints, the bottom panel the movable objects, surfaces and \
         spaces.\n",
    );
    s.push_str(&arms_sentence(&q.arms));
    s.push('\n');
    if !q.history.is_empty() {
        s.push('\n');
        s.push_str(HISTORY_HEADER);
        s.push('\n');
        for (i, item) in q.history.iter().enumerate() {
            s.push_str(&format!("{}. {item}\n", i + 1));
        }
    }
    if !q.holding.is_empty() && q.is_reprompt() {
        s.push('\n');
        s.push_str(HANDS_HEADER);
        s.push('\n');
        for (arm, obj) in &q.holding {
            match obj {
                Some(o) => s.push_str(&format!("- the {arm} hand holds the {o}\n")),
                None => s.push_str(&format!("- the {arm} hand is empty\n")),
            }
        }
    }
    if let Some(f) = &q.failed {
        s.push('\n');
        s.push_str(FAILED_HEADER);
        s.push('\n');
        s.push_str(&format!(
            "- {} could not be achieved: {}\n\
             Plan again from the current state. Do not put {} first in your new list.\n",
            f.item, f.reason, f.item
        ));
    }
    if !q.collided.is_empty() {
        s.push('\n');
        s.push_str(COLLIDED_HEADER);
        s.push(' ');
        s.push_str(&q.collided.join(", "));
        s.push_str(".\n");
    }
    s.push_str("\nKeep these rules in mind:\n");
    for (i, r) in RULES.iter().enumerate() {
        s.push_str(&format!("{}. {r}\n", i + 1));
    }
    s
}

/// The phase-2 text: ask for the translation into the formal vocabulary.
pub fn phase2(q: &Query) -> String {
    let (what, noun) = match q.mode {
        Mode::Subgoals => ("intermediate goals", "subgoals"),
        Mode::Actions => (
            "actions (each English action may correspond to several primitive actions)",
            "actions",
        ),
    };
    let mut s = format!(
        "{PHASE2_OPENING} {what} above into the formal language defined by the following {noun}:\n\
         {noun} = [\n"
    );
    for e in vocab::entries(q.mode) {
        s.push_str(&format!("  '{}': {},\n", vocab::signature(e), e.meaning));
    }
    s.push_str("]\nUse objects of the right type:\n{\n");
    for kind in Kind::ALL {
        let names = q.objects.of_kind(kind);
        if !names.is_empty() {
            s.push_str(&format!("  '{}': [{}],\n", kind.word(), names.join(", ")));
        }
    }
    s.push_str(&format!(
        "}}\nAnswer with the list of {noun} only, one per line, in the same order as your English \
         plan. Do not name robot parts. If a step names something that is not listed, use the \
         listed object that mostly makes it up. Leave out steps that cannot be translated.\n"
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::kitchen_for_tests;

    fn query() -> Query {
        Query {
            goal: "make chicken soup".into(),
            mode: Mode::Subgoals,
            objects: kitchen_for_tests(),
            relations: vec!["the chicken-leg is on the fridge-shelf".into()],
            arms: vec!["left".into()],
            image_png: None,
            history: vec![],
            holding: vec![("left".into(), None)],
            failed: None,
            collided: vec![],
        }
    }

    #[test]
    fn first_query_has_goal_objects_relations_rules_but_no_feedback() {
        let t = phase1(&query());
        assert!(t.starts_with(PHASE1_OPENING));
        assert!(t.contains("goal: make chicken soup."));
        assert!(t.contains("chicken-leg, pot-body"));
        assert!(t.contains("- the chicken-leg is on the fridge-shelf"));
        assert!(t.contains("one arm, the left arm"));
        assert!(!t.contains(FAILED_HEADER));
        assert!(!t.contains(HANDS_HEADER));
        assert!(t.contains(RULES[0]));
    }

    #[test]
    fn reprompt_adds_history_hands_failure_and_collisions() {
        let mut q = query();
        q.history = vec![Item::new("OpenedJoint", &["fridge-door"])];
        q.holding = vec![("left".into(), Some("chicken-leg".into()))];
        q.failed = Some(Failed {
            item: Item::new("In", &["chicken-leg", "pot-body"]),
            reason: "no collision-free placement".into(),
        });
        q.collided = vec!["pot-lid".into()];
        let t = phase1(&q);
        assert!(t.contains("1. OpenedJoint(fridge-door)"));
        assert!(t.contains("the left hand holds the chicken-leg"));
        assert!(t.contains("In(chicken-leg, pot-body) could not be achieved"));
        assert!(t.contains("collided with: pot-lid."));
    }

    #[test]
    fn translation_lists_vocabulary_and_typed_objects() {
        let t = phase2(&query());
        assert!(t.contains("'On(<movable>, <surface>)'"));
        assert!(t.contains("'door': [fridge-door, cabinet-left-door, cabinet-right-door]"));
        let mut q = query();
        q.mode = Mode::Actions;
        let t = phase2(&q);
        assert!(t.contains("'pick(<movable>)'"));
        assert!(t.contains("empty hand"));
    }
}
