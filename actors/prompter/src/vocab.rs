//! The formal vocabulary the VLM translates into: subgoal predicates and primitive actions, with
//! the kinds of planning objects each argument takes.

use serde::{Deserialize, Serialize};

/// What the VLM is asked to produce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Subgoals (the paper's method): each is refined by full TAMP.
    Subgoals,
    /// Primitive actions (the paper's baseline): each is refined with only base motions added.
    Actions,
}

impl Mode {
    /// The plural noun used in prompts.
    pub fn noun(self) -> &'static str {
        match self {
            Mode::Subgoals => "subgoals",
            Mode::Actions => "actions",
        }
    }
}

/// A kind of planning object, as the prompt names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Something the robot can pick up.
    Movable,
    /// A surface objects can be placed on.
    Surface,
    /// An enclosed space objects can be placed in.
    Space,
    /// A container that can be sprinkled into.
    Region,
    /// A door (a revolute joint one pulls open).
    Door,
    /// A knob or handle one turns (stove knobs, the faucet handle).
    Knob,
    /// A shaker whose content can be sprinkled.
    Condiment,
}

impl Kind {
    /// Every kind, in the order the prompt lists them.
    pub const ALL: [Kind; 7] = [
        Kind::Condiment,
        Kind::Door,
        Kind::Knob,
        Kind::Movable,
        Kind::Region,
        Kind::Space,
        Kind::Surface,
    ];

    /// The word used in prompts and error messages.
    pub fn word(self) -> &'static str {
        match self {
            Kind::Movable => "movable",
            Kind::Surface => "surface",
            Kind::Space => "space",
            Kind::Region => "region",
            Kind::Door => "door",
            Kind::Knob => "knob",
            Kind::Condiment => "condiment",
        }
    }
}

/// The kind of object an argument position accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ArgType {
    /// A movable object.
    Movable,
    /// A surface.
    Surface,
    /// A space.
    Space,
    /// A surface or a space (where `place` may put something).
    Receptacle,
    /// A region one can sprinkle into.
    Region,
    /// Any articulated joint (door or knob).
    Joint,
    /// A knob or handle.
    Knob,
    /// A condiment shaker.
    Condiment,
}

impl ArgType {
    /// The placeholder shown in the prompt, e.g. `<movable>`.
    pub fn placeholder(self) -> &'static str {
        match self {
            ArgType::Movable => "<movable>",
            ArgType::Surface => "<surface>",
            ArgType::Space => "<space>",
            ArgType::Receptacle => "<surface or space>",
            ArgType::Region => "<region>",
            ArgType::Joint => "<joint>",
            ArgType::Knob => "<knob>",
            ArgType::Condiment => "<condiment>",
        }
    }

    /// True when an object of these kinds may fill this position.
    pub fn accepts(self, kinds: &[Kind]) -> bool {
        let has = |k| kinds.contains(&k);
        match self {
            ArgType::Movable => has(Kind::Movable),
            ArgType::Surface => has(Kind::Surface),
            ArgType::Space => has(Kind::Space),
            ArgType::Receptacle => has(Kind::Surface) || has(Kind::Space),
            ArgType::Region => has(Kind::Region),
            ArgType::Joint => has(Kind::Door) || has(Kind::Knob),
            ArgType::Knob => has(Kind::Knob),
            ArgType::Condiment => has(Kind::Condiment),
        }
    }
}

/// One entry of the vocabulary: a subgoal predicate or a primitive action.
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// Canonical name, as written in answers: `On`, `pick`, `turn-on`.
    pub name: &'static str,
    /// Argument types in order.
    pub args: &'static [ArgType],
    /// What it means, and for actions what must hold first (shown to the VLM).
    pub meaning: &'static str,
    /// Other spellings accepted when parsing (compared after normalisation).
    pub aliases: &'static [&'static str],
}

/// The subgoal predicates (the paper's Fig. 3b vocabulary, in our words).
pub const SUBGOALS: &[Entry] = &[
    Entry {
        name: "On",
        args: &[ArgType::Movable, ArgType::Surface],
        meaning: "the <movable> rests on the <surface>: the result of picking it up and placing it there",
        aliases: &["on", "placedon", "puton", "ontop"],
    },
    Entry {
        name: "In",
        args: &[ArgType::Movable, ArgType::Space],
        meaning: "the <movable> is inside the <space>: the result of picking it up and placing it there",
        aliases: &["in", "inside", "placedin", "putin"],
    },
    Entry {
        name: "Holding",
        args: &[ArgType::Movable],
        meaning: "the robot holds the <movable> in one of its hands",
        aliases: &["holding", "picked", "pickedup", "held", "grasped"],
    },
    Entry {
        name: "OpenedJoint",
        args: &[ArgType::Joint],
        meaning: "the <joint> (a door) is open wide enough to reach behind it",
        aliases: &[
            "openedjoint",
            "opened",
            "openeddoor",
            "openeddrawer",
            "pulledopen",
            "isopen",
        ],
    },
    Entry {
        name: "ClosedJoint",
        args: &[ArgType::Joint],
        meaning: "the <joint> (a door) is fully closed",
        aliases: &[
            "closedjoint",
            "closed",
            "closeddoor",
            "closeddrawer",
            "isclosed",
        ],
    },
    Entry {
        name: "TurnedOn",
        args: &[ArgType::Knob],
        meaning: "the <knob> (a stove knob or the faucet handle) is turned on",
        aliases: &["turnedon", "switchedon", "ison"],
    },
    Entry {
        name: "TurnedOff",
        args: &[ArgType::Knob],
        meaning: "the <knob> (a stove knob or the faucet handle) is turned off",
        aliases: &["turnedoff", "switchedoff", "isoff"],
    },
    Entry {
        name: "SprinkledTo",
        args: &[ArgType::Condiment, ArgType::Region],
        meaning: "some of the <condiment> has been sprinkled into the <region>; nothing may cover the <region>",
        aliases: &["sprinkledto", "sprinkled", "sprinkledinto"],
    },
];

/// The primitive actions (the paper's Fig. 3c vocabulary, in our words).
pub const ACTIONS: &[Entry] = &[
    Entry {
        name: "pick",
        args: &[ArgType::Movable],
        meaning: "pick up the <movable>; the robot must have an empty hand",
        aliases: &["pick", "pickup", "grasp", "grab", "take"],
    },
    Entry {
        name: "place",
        args: &[ArgType::Movable, ArgType::Receptacle],
        meaning: "place the <movable> the robot is holding on a <surface> or into a <space>",
        aliases: &[
            "place", "put", "putdown", "placeon", "placein", "puton", "putin", "arrange",
        ],
    },
    Entry {
        name: "open",
        args: &[ArgType::Joint],
        meaning: "open the <joint> (a door) by pulling its handle; the robot must have an empty hand",
        aliases: &["open", "opendoor", "pullopen"],
    },
    Entry {
        name: "close",
        args: &[ArgType::Joint],
        meaning: "close the <joint> (a door); the robot must have an empty hand",
        aliases: &["close", "closedoor", "shut", "pushclosed"],
    },
    Entry {
        name: "turn-on",
        args: &[ArgType::Knob],
        meaning: "turn on the <knob> (a stove knob, or the faucet handle for water); the robot must have an empty hand",
        aliases: &["turnon", "switchon"],
    },
    Entry {
        name: "turn-off",
        args: &[ArgType::Knob],
        meaning: "turn off the <knob>; the robot must have an empty hand",
        aliases: &["turnoff", "switchoff"],
    },
    Entry {
        name: "sprinkle",
        args: &[ArgType::Condiment, ArgType::Region],
        meaning: "sprinkle the held <condiment> into the <region>; nothing may cover the <region>",
        aliases: &["sprinkle", "sprinkleinto", "sprinkleto"],
    },
];

/// The vocabulary of a mode.
pub fn entries(mode: Mode) -> &'static [Entry] {
    match mode {
        Mode::Subgoals => SUBGOALS,
        Mode::Actions => ACTIONS,
    }
}

/// Lower-case, letters and digits only: how names are compared when parsing.
pub fn squash(name: &str) -> String {
    name.chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .map(|c| c.to_ascii_lowercase())
        .collect()
}

/// Finds the entry of `mode` that `name` spells, in any of its accepted spellings.
pub fn lookup(mode: Mode, name: &str) -> Option<&'static Entry> {
    let key = squash(name);
    entries(mode)
        .iter()
        .find(|e| squash(e.name) == key || e.aliases.contains(&key.as_str()))
}

/// The prompt line describing one entry: `'On(<movable>, <surface>)': the <movable> rests ...`.
pub fn signature(entry: &Entry) -> String {
    let args: Vec<&str> = entry.args.iter().map(|a| a.placeholder()).collect();
    format!("{}({})", entry.name, args.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aliases_find_canonical_entries() {
        assert_eq!(
            lookup(Mode::Subgoals, "opened-door").map(|e| e.name),
            Some("OpenedJoint")
        );
        assert_eq!(
            lookup(Mode::Subgoals, "Sprinkled_To").map(|e| e.name),
            Some("SprinkledTo")
        );
        assert_eq!(
            lookup(Mode::Subgoals, "TURNED ON").map(|e| e.name),
            Some("TurnedOn")
        );
        assert_eq!(
            lookup(Mode::Actions, "turn_on").map(|e| e.name),
            Some("turn-on")
        );
        assert!(
            lookup(Mode::Subgoals, "pick").is_none(),
            "actions are not subgoals"
        );
        assert!(lookup(Mode::Actions, "On").is_none());
    }

    #[test]
    fn every_alias_is_squashed_and_unique_within_a_mode() {
        for mode in [Mode::Subgoals, Mode::Actions] {
            let mut seen = std::collections::HashSet::new();
            for e in entries(mode) {
                assert!(seen.insert(squash(e.name)), "duplicate {}", e.name);
                for a in e.aliases {
                    assert_eq!(*a, squash(a), "alias {a} must be squashed");
                    if *a != squash(e.name) {
                        assert!(seen.insert(a.to_string()), "alias {a} used twice");
                    }
                }
            }
        }
    }

    #[test]
    fn argument_types_accept_the_right_kinds() {
        assert!(ArgType::Joint.accepts(&[Kind::Knob]));
        assert!(ArgType::Joint.accepts(&[Kind::Door]));
        assert!(!ArgType::Joint.accepts(&[Kind::Movable]));
        assert!(ArgType::Receptacle.accepts(&[Kind::Space]));
        assert!(!ArgType::Knob.accepts(&[Kind::Door]));
        assert_eq!(
            signature(&SUBGOALS[0]),
            "On(<movable>, <surface>)".to_string()
        );
    }
}
