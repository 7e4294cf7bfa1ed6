//! Reading a phase-1 prompt back into what it says, as a VLM would read it.

use crate::parse::Item;
use crate::prompt::{
    COLLIDED_HEADER, FAILED_HEADER, HANDS_HEADER, HISTORY_HEADER, OBJECTS_HEADER, RELATIONS_HEADER,
};

/// What a phase-1 prompt tells the model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Observation {
    /// The goal text.
    pub goal: String,
    /// The planning object names.
    pub objects: Vec<String>,
    /// Facts read off the relation sentences (and the hands section).
    pub facts: Vec<Item>,
    /// Items already achieved.
    pub history: Vec<Item>,
    /// What each arm holds (`None` = empty).
    pub holding: Vec<(String, Option<String>)>,
    /// The item that failed, if this is a reprompt after a failure.
    pub failed: Option<Item>,
    /// Objects collided with while planning.
    pub collided: Vec<String>,
}

impl Observation {
    /// True when `item` holds in the observed state.
    pub fn holds(&self, item: &Item) -> bool {
        self.facts.contains(item)
    }

    /// True when this prompt is a reprompt.
    pub fn is_reprompt(&self) -> bool {
        self.failed.is_some() || !self.history.is_empty()
    }
}

/// Reads a phase-1 prompt.
pub fn observe(prompt: &str) -> Observation {
    let mut obs = Observation::default();
    let mut section = "";
    for line in prompt.lines() {
        let t = line.trim();
        if let Some(rest) = t.split_once("following goal:").map(|(_, r)| r) {
            obs.goal = rest.trim().trim_end_matches('.').to_string();
            continue;
        }
        if let Some(rest) = t.strip_prefix(OBJECTS_HEADER) {
            obs.objects = rest
                .trim()
                .trim_end_matches('.')
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            continue;
        }
        if let Some(rest) = t.strip_prefix(COLLIDED_HEADER) {
            obs.collided = rest
                .trim()
                .trim_end_matches('.')
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            continue;
        }
        for header in [
            RELATIONS_HEADER,
            HISTORY_HEADER,
            HANDS_HEADER,
            FAILED_HEADER,
        ] {
            if t == header {
                section = header;
            }
        }
        if t.is_empty() {
            section = "";
            continue;
        }
        match section {
            s if s == RELATIONS_HEADER => {
                if let Some(sentence) = t.strip_prefix("- ") {
                    obs.facts.extend(read_relation(sentence));
                }
            }
            s if s == HISTORY_HEADER => {
                if let Some(item) = t.split_once(". ").and_then(|(_, i)| read_item(i)) {
                    obs.history.push(item);
                }
            }
            s if s == HANDS_HEADER => {
                if let Some(sentence) = t.strip_prefix("- the ") {
                    if let Some((arm, obj)) = sentence.split_once(" hand holds the ") {
                        obs.holding
                            .push((arm.to_string(), Some(obj.trim().to_string())));
                        obs.facts.push(Item::new("Holding", &[obj.trim()]));
                    } else if let Some(arm) = sentence.strip_suffix(" hand is empty") {
                        obs.holding.push((arm.to_string(), None));
                    }
                }
            }
            s if s == FAILED_HEADER => {
                if let Some((item, _)) = t
                    .strip_prefix("- ")
                    .and_then(|r| r.split_once(" could not"))
                {
                    obs.failed = read_item(item);
                }
            }
            _ => {}
        }
    }
    obs
}

/// Reads `Name(a, b)` (as the prompt and the recipe file write items).
pub fn read_item(text: &str) -> Option<Item> {
    let (name, rest) = text.trim().split_once('(')?;
    let args = rest.trim_end().strip_suffix(')')?;
    let args: Vec<&str> = args
        .split(',')
        .map(str::trim)
        .filter(|a| !a.is_empty())
        .collect();
    if name.trim().is_empty() {
        return None;
    }
    Some(Item::new(name.trim(), &args))
}

/// The facts one relation sentence states ("the chicken-leg is on the fridge-shelf").
fn read_relation(sentence: &str) -> Vec<Item> {
    let s = sentence.trim().trim_end_matches('.');
    let s = s.strip_prefix("the ").unwrap_or(s);
    let Some((subject, predicate)) = s.split_once(" is ") else {
        return Vec::new();
    };
    let subject = subject.trim();
    let predicate = predicate.trim();
    let object = |prefix: &str| {
        predicate.strip_prefix(prefix).map(|o| {
            o.trim()
                .strip_prefix("the ")
                .unwrap_or(o.trim())
                .to_string()
        })
    };
    if let Some(o) = object("holding ") {
        return vec![Item::new("Holding", &[&o])];
    }
    if let Some(o) = object("on ") {
        return vec![Item::new("On", &[subject, &o])];
    }
    if let Some(o) = object("in ").or_else(|| object("inside ")) {
        return vec![Item::new("In", &[subject, &o])];
    }
    if predicate.contains("fully closed") || predicate == "closed" {
        return vec![Item::new("ClosedJoint", &[subject])];
    }
    if predicate.contains("partially open")
        || predicate.contains("fully open")
        || predicate == "open"
    {
        return vec![Item::new("OpenedJoint", &[subject])];
    }
    if predicate.contains("turned on") {
        return vec![Item::new("TurnedOn", &[subject])];
    }
    if predicate.contains("turned off") {
        return vec![Item::new("TurnedOff", &[subject])];
    }
    Vec::new()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::kitchen_for_tests;
    use crate::prompt::{Failed, Query, phase1};
    use crate::vocab::Mode;

    #[test]
    fn reads_back_what_phase1_wrote() {
        let q = Query {
            goal: "make chicken soup".into(),
            mode: Mode::Subgoals,
            objects: kitchen_for_tests(),
            relations: vec![
                "the chicken-leg is on the fridge-shelf".into(),
                "the salt-shaker is in the cabinet".into(),
                "the fridge-door is fully closed".into(),
                "the cabinet-left-door is slightly open".into(),
                "the left-knob is turned off".into(),
                "the right hand is holding the pot-lid".into(),
            ],
            arms: vec!["left".into(), "right".into()],
            image_png: None,
            history: vec![Item::new("OpenedJoint", &["fridge-door"])],
            holding: vec![
                ("left".into(), Some("chicken-leg".into())),
                ("right".into(), None),
            ],
            failed: Some(Failed {
                item: Item::new("In", &["chicken-leg", "pot-body"]),
                reason: "collisions".into(),
            }),
            collided: vec!["pot-lid".into(), "pot-body".into()],
        };
        let obs = observe(&phase1(&q));
        assert_eq!(obs.goal, "make chicken soup");
        assert_eq!(obs.objects.len(), 19);
        assert!(obs.holds(&Item::new("On", &["chicken-leg", "fridge-shelf"])));
        assert!(obs.holds(&Item::new("In", &["salt-shaker", "cabinet"])));
        assert!(obs.holds(&Item::new("ClosedJoint", &["fridge-door"])));
        assert!(!obs.holds(&Item::new("OpenedJoint", &["cabinet-left-door"])));
        assert!(obs.holds(&Item::new("TurnedOff", &["left-knob"])));
        assert!(obs.holds(&Item::new("Holding", &["chicken-leg"])));
        assert!(obs.holds(&Item::new("Holding", &["pot-lid"])));
        assert_eq!(
            obs.history,
            vec![Item::new("OpenedJoint", &["fridge-door"])]
        );
        assert_eq!(
            obs.failed,
            Some(Item::new("In", &["chicken-leg", "pot-body"]))
        );
        assert_eq!(
            obs.collided,
            vec!["pot-lid".to_string(), "pot-body".to_string()]
        );
        assert_eq!(obs.holding[1], ("right".to_string(), None));
    }
}
