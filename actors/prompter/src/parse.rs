//! A strict parser for the VLM's formal answers, tolerant of the usual formatting.
//!
//! Accepted layouts (all seen in the published conversations): a bracketed list with a comma
//! after each item, numbered lines, a Python assignment of quoted strings (`actions = ['pick(x)',
//! ...]`), function calls with quoted arguments, code fences, and PDDL-style `(on a b)`.
//! Object names match in any case and with spaces, hyphens or underscores. What is rejected, with
//! a message the VLM can act on: unknown predicates or actions, wrong argument counts, unknown
//! objects, objects of the wrong kind.

use serde::{Deserialize, Serialize};

use crate::objects::Objects;
use crate::vocab::{self, Mode};

/// One formal subgoal or action: a vocabulary entry applied to planning objects.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Item {
    /// Canonical entry name (`On`, `pick`, ...).
    pub name: String,
    /// Canonical object names.
    pub args: Vec<String>,
}

impl Item {
    /// Builds an item from a name and arguments.
    pub fn new(name: &str, args: &[&str]) -> Self {
        Item {
            name: name.to_string(),
            args: args.iter().map(|a| a.to_string()).collect(),
        }
    }
}

impl std::fmt::Display for Item {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}({})", self.name, self.args.join(", "))
    }
}

/// One entry of an answer that could not be accepted.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ItemError {
    /// 1-based position among the items found in the answer.
    pub position: usize,
    /// The entry as the VLM wrote it.
    pub text: String,
    /// Why it was rejected, phrased for the VLM.
    pub reason: String,
}

impl std::fmt::Display for ItemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "item {} `{}`: {}", self.position, self.text, self.reason)
    }
}

/// The outcome of parsing one answer.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Parsed {
    /// Items accepted, in answer order.
    pub items: Vec<Item>,
    /// Items rejected, in answer order.
    pub errors: Vec<ItemError>,
}

impl Parsed {
    /// The feedback message for the VLM listing every rejected item, or `None` when all passed.
    pub fn feedback(&self, mode: Mode) -> Option<String> {
        if self.errors.is_empty() && !self.items.is_empty() {
            return None;
        }
        let mut msg = String::new();
        if self.items.is_empty() && self.errors.is_empty() {
            msg.push_str(&format!(
                "No {} in the formal language were found in your answer.",
                mode.noun()
            ));
        } else {
            msg.push_str("Some entries of your answer are not valid:\n");
            for e in &self.errors {
                msg.push_str(&format!("- {e}\n"));
            }
        }
        msg.push_str(&format!(
            "\nPlease answer again with the whole list of {}, one per line, using only the \
             formal language and the objects given above.",
            mode.noun()
        ));
        Some(msg)
    }
}

/// A candidate entry found in the text: a name and its raw argument strings.
#[derive(Debug, Clone, PartialEq)]
struct Raw {
    text: String,
    name: String,
    args: Vec<String>,
}

/// Parses a formal answer of `mode` over `objects`.
pub fn parse_answer(answer: &str, mode: Mode, objects: &Objects) -> Parsed {
    let mut parsed = Parsed::default();
    for (i, raw) in extract(answer).into_iter().enumerate() {
        match check(&raw, mode, objects) {
            Ok(item) => parsed.items.push(item),
            Err(reason) => parsed.errors.push(ItemError {
                position: i + 1,
                text: raw.text,
                reason,
            }),
        }
    }
    parsed
}

/// Finds every `name(args)` or `(name args)` in the answer, in order.
fn extract(answer: &str) -> Vec<Raw> {
    let mut out = Vec::new();
    for line in answer.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with("```") {
            continue;
        }
        extract_line(trimmed, &mut out);
    }
    out
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '-' || c == '_'
}

fn extract_line(line: &str, out: &mut Vec<Raw>) {
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        if chars[i] != '(' {
            i += 1;
            continue;
        }
        let Some(close) = chars[i + 1..]
            .iter()
            .position(|&c| c == ')')
            .map(|p| p + i + 1)
        else {
            break;
        };
        if chars[i + 1..close].contains(&'(') {
            // Nested parenthesis: restart from the inner one.
            i += 1;
            continue;
        }
        let inner: String = chars[i + 1..close].iter().collect();
        // The identifier right before '(' (spaces allowed between).
        let mut j = i;
        while j > 0 && chars[j - 1] == ' ' {
            j -= 1;
        }
        let end = j;
        while j > 0 && is_ident_char(chars[j - 1]) {
            j -= 1;
        }
        let name: String = chars[j..end].iter().collect();
        let raw = if name.chars().any(|c| c.is_ascii_alphabetic()) {
            Raw {
                text: chars[j..=close].iter().collect(),
                name,
                args: split_args(&inner),
            }
        } else {
            // PDDL style: (name arg arg).
            let mut words = inner.split_whitespace().map(clean_arg);
            let Some(name) = words.next().filter(|w| !w.is_empty()) else {
                i = close + 1;
                continue;
            };
            Raw {
                text: chars[i..=close].iter().collect(),
                name,
                args: words.filter(|w| !w.is_empty()).collect(),
            }
        };
        out.push(raw);
        i = close + 1;
    }
}

fn split_args(inner: &str) -> Vec<String> {
    if inner.trim().is_empty() {
        return Vec::new();
    }
    inner.split(',').map(clean_arg).collect()
}

/// Strips quotes, brackets, articles and trailing punctuation from one argument.
fn clean_arg(arg: &str) -> String {
    let trimmed = arg
        .trim()
        .trim_matches(|c: char| matches!(c, '\'' | '"' | '`' | '[' | ']' | '<' | '>' | '.' | ';'))
        .trim();
    let lower = trimmed.to_ascii_lowercase();
    let without_article = lower.strip_prefix("the ").unwrap_or(&lower);
    without_article.trim().to_string()
}

/// Checks one raw entry against the vocabulary and the objects.
fn check(raw: &Raw, mode: Mode, objects: &Objects) -> Result<Item, String> {
    let entry = vocab::lookup(mode, &raw.name).ok_or_else(|| {
        let names: Vec<&str> = vocab::entries(mode).iter().map(|e| e.name).collect();
        let other = match mode {
            Mode::Subgoals => Mode::Actions,
            Mode::Actions => Mode::Subgoals,
        };
        let hint = if vocab::lookup(other, &raw.name).is_some() {
            format!(
                " (`{}` is one of the {}, not of the {})",
                raw.name,
                other.noun(),
                mode.noun()
            )
        } else {
            String::new()
        };
        format!(
            "`{}` is not one of the {}{hint}; use one of: {}",
            raw.name,
            mode.noun(),
            names.join(", ")
        )
    })?;
    if raw.args.len() != entry.args.len() {
        return Err(format!(
            "{} takes {} argument{} {}, but {} {} given",
            vocab::signature(entry),
            entry.args.len(),
            if entry.args.len() == 1 { "" } else { "s" },
            "in this order",
            raw.args.len(),
            if raw.args.len() == 1 { "was" } else { "were" }
        ));
    }
    let mut args = Vec::with_capacity(raw.args.len());
    for (arg, ty) in raw.args.iter().zip(entry.args) {
        let Some(obj) = objects.find(arg) else {
            let hint = objects
                .closest(arg)
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            return Err(format!("`{arg}` is not one of the planning objects{hint}"));
        };
        if !ty.accepts(&obj.kinds) {
            let fitting = objects.accepted_by(*ty);
            let kinds: Vec<&str> = obj.kinds.iter().map(|k| k.word()).collect();
            return Err(format!(
                "`{}` is a {}, not a {} as {} needs there; objects that fit: {}",
                obj.name,
                kinds.join(" and "),
                ty.placeholder(),
                vocab::signature(entry),
                if fitting.is_empty() {
                    "none".to_string()
                } else {
                    fitting.join(", ")
                }
            ));
        }
        args.push(obj.name.clone());
    }
    Ok(Item {
        name: entry.name.to_string(),
        args,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::kitchen_for_tests;

    fn items(answer: &str, mode: Mode) -> Vec<String> {
        let p = parse_answer(answer, mode, &kitchen_for_tests());
        assert!(p.errors.is_empty(), "unexpected errors: {:?}", p.errors);
        p.items.iter().map(|i| i.to_string()).collect()
    }

    #[test]
    fn bracketed_list_with_commas() {
        let a = "[OpenedJoint(fridge door),\n Holding(chicken leg),\n In(chicken leg, pot body)]";
        assert_eq!(
            items(a, Mode::Subgoals),
            vec![
                "OpenedJoint(fridge-door)",
                "Holding(chicken-leg)",
                "In(chicken-leg, pot-body)"
            ]
        );
    }

    #[test]
    fn numbered_lines_without_brackets() {
        let a = "1. opened-door(fridge-door)\n2. picked(chicken-leg)\n3. turned-on(left-knob)";
        assert_eq!(
            items(a, Mode::Subgoals),
            vec![
                "OpenedJoint(fridge-door)",
                "Holding(chicken-leg)",
                "TurnedOn(left-knob)"
            ]
        );
    }

    #[test]
    fn python_assignment_of_quoted_strings_in_a_fence() {
        let a = "```python\nactions = [\n    'open(fridge_door)',\n    'pick(\"chicken_leg\")',\n    \
                 'place(chicken_leg, pot_body)'\n]\n```";
        assert_eq!(
            items(a, Mode::Actions),
            vec![
                "open(fridge-door)",
                "pick(chicken-leg)",
                "place(chicken-leg, pot-body)"
            ]
        );
    }

    #[test]
    fn function_calls_with_quoted_arguments_and_articles() {
        let a = "turn_on('left knob')\nsprinkle(\"the salt shaker\", 'pot body')";
        assert_eq!(
            items(a, Mode::Actions),
            vec!["turn-on(left-knob)", "sprinkle(salt-shaker, pot-body)"]
        );
    }

    #[test]
    fn pddl_style_entries() {
        let a = "(on pot-lid left-counter)\n(sprinkledto pepper-shaker pot-body)";
        assert_eq!(
            items(a, Mode::Subgoals),
            vec![
                "On(pot-lid, left-counter)",
                "SprinkledTo(pepper-shaker, pot-body)"
            ]
        );
    }

    #[test]
    fn wrong_kind_is_rejected_with_the_fitting_objects() {
        let p = parse_answer(
            "opened-door(pot lid)\nOn(chicken-leg, pot-bottom)",
            Mode::Subgoals,
            &kitchen_for_tests(),
        );
        assert_eq!(p.items.len(), 1);
        assert_eq!(p.errors.len(), 1);
        let reason = &p.errors[0].reason;
        assert!(reason.contains("`pot-lid` is a movable"), "{reason}");
        assert!(reason.contains("fridge-door"), "{reason}");
        assert!(p.feedback(Mode::Subgoals).is_some());
    }

    #[test]
    fn wrong_arity_unknown_object_and_unknown_name_are_rejected() {
        let p = parse_answer(
            "On(chicken-leg)\nHolding(chiken-leg)\nCook(chicken-leg)\npick(salt-shaker)",
            Mode::Subgoals,
            &kitchen_for_tests(),
        );
        assert!(p.items.is_empty());
        let reasons: Vec<&str> = p.errors.iter().map(|e| e.reason.as_str()).collect();
        assert!(reasons[0].contains("takes 2 arguments"), "{}", reasons[0]);
        assert!(
            reasons[1].contains("did you mean `chicken-leg`"),
            "{}",
            reasons[1]
        );
        assert!(
            reasons[2].contains("not one of the subgoals"),
            "{}",
            reasons[2]
        );
        assert!(reasons[3].contains("one of the actions"), "{}", reasons[3]);
    }

    #[test]
    fn empty_or_prose_answers_ask_again() {
        let p = parse_answer(
            "Sure! Here is the plan.",
            Mode::Subgoals,
            &kitchen_for_tests(),
        );
        assert!(p.items.is_empty());
        assert!(
            p.feedback(Mode::Subgoals)
                .unwrap_or_default()
                .contains("No subgoals")
        );
    }

    #[test]
    fn garbage_never_panics() {
        for s in [
            "((((",
            ")))",
            "(",
            "a(",
            "a(b",
            "\u{0}(\u{1})",
            "[,,,]",
            "f(,)",
            "é(ü)",
            "()",
        ] {
            let _ = parse_answer(s, Mode::Subgoals, &kitchen_for_tests());
            let _ = parse_answer(s, Mode::Actions, &kitchen_for_tests());
        }
    }
}
