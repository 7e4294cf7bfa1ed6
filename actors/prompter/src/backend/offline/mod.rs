//! The offline VLM stand-in (DESIGN.md §6): deterministic, seeded, recipe-driven.
//!
//! It is not a vision-language model and says so wherever a user sees it. It reads the same
//! prompt text a real VLM gets (goal, objects, observed relations, history, hands, failure,
//! collisions), picks the recipe for the goal, and answers in the same text protocol. It makes the
//! kinds of mistakes gpt-4o-mini made in the published conversations, at the rates of the recipe
//! file; the answers are a function of (seed, prompt text) only, so a run is reproducible.

pub mod observe;
pub mod recipes;

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use self::observe::{Observation, observe, read_item};
use self::recipes::{Layout, RecipeBook, Step};
use super::replay::digest;
use super::{Backend, Request, Role, VlmError};
use crate::parse::Item;
use crate::prompt::{PHASE1_OPENING, PHASE2_OPENING};
use crate::vocab::Mode;

/// The stand-in backend.
#[derive(Debug, Clone)]
pub struct Offline {
    book: RecipeBook,
    seed: u64,
}

/// One step of the plan the stand-in gives: its sentence and formal items.
#[derive(Debug, Clone, PartialEq)]
struct Planned {
    english: String,
    items: Vec<String>,
    optional: bool,
    done: bool,
}

impl Offline {
    /// A stand-in answering from `book`; `seed` selects one of its plans per prompt.
    pub fn new(book: RecipeBook, seed: u64) -> Self {
        Offline { book, seed }
    }

    /// Reads the recipe file and builds the stand-in.
    pub fn from_file(path: &Path, seed: u64) -> Result<Self, VlmError> {
        Ok(Offline::new(RecipeBook::load(path)?, seed))
    }

    fn chance(&self, rng: &mut ChaCha8Rng, rate: &str) -> bool {
        let p = self.book.rate(rate);
        // Draw even when p is 0 or 1 so that changing one rate does not shift every other draw.
        let x: f64 = rng.random();
        x < p
    }

    /// Renders a step in `mode`, applying its mistakes; `None` when a mistake drops it.
    fn render(
        &self,
        step: &Step,
        mode: Mode,
        rng: &mut ChaCha8Rng,
        allow_omit: bool,
    ) -> Option<(String, Vec<String>)> {
        let mut english = step.english.clone();
        let mut items = match mode {
            Mode::Subgoals => step.subgoals.clone(),
            Mode::Actions => step.actions.clone(),
        };
        for m in &step.mistakes {
            if !self.chance(rng, &m.rate) {
                continue;
            }
            if m.omit {
                if allow_omit {
                    return None;
                }
                continue;
            }
            let replacement = match mode {
                Mode::Subgoals => m.subgoals.clone(),
                Mode::Actions => m.actions.clone(),
            };
            if let Some(r) = replacement {
                items = r;
                if let Some(e) = &m.english {
                    english = e.clone();
                }
                break;
            }
        }
        Some((english, items))
    }

    fn all_hold(obs: &Observation, items: &[String]) -> bool {
        items
            .iter()
            .all(|s| read_item(s).is_some_and(|i| obs.holds(&i)))
    }

    /// The plan for this prompt, as a list of steps.
    fn plan(
        &self,
        obs: &Observation,
        mode: Mode,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<Planned>, VlmError> {
        let recipe = self
            .book
            .find(&obs.goal)
            .ok_or_else(|| VlmError::NoRecipe {
                goal: obs.goal.clone(),
                file: self.book.file.clone(),
                known: self
                    .book
                    .recipes
                    .iter()
                    .map(|r| format!("`{}`", r.goal))
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        let history: Vec<Item> = obs.history.clone();
        let mut steps = Vec::new();
        for step in &recipe.steps {
            if !step.only_if.is_empty() && !Self::all_hold(obs, &step.only_if) {
                continue;
            }
            if !step.skip_if.is_empty() && Self::all_hold(obs, &step.skip_if) {
                continue;
            }
            let Some((english, items)) = self.render(step, mode, rng, true) else {
                continue;
            };
            let done = !items.is_empty()
                && items
                    .iter()
                    .all(|s| read_item(s).is_some_and(|i| history.contains(&i)));
            steps.push(Planned {
                english,
                items,
                optional: step.optional,
                done,
            });
        }
        if obs.is_reprompt() {
            self.replan(obs, mode, rng, recipe, &mut steps);
        }
        self.corrupt(obs, rng, &mut steps);
        Ok(steps)
    }

    /// How a reprompt changes the plan (counts in the recipe file's comments).
    fn replan(
        &self,
        obs: &Observation,
        mode: Mode,
        rng: &mut ChaCha8Rng,
        recipe: &recipes::Recipe,
        steps: &mut Vec<Planned>,
    ) {
        // Steps already done are mostly left out; sometimes the last of them is listed again.
        let repeat = self.chance(rng, "repeat_done");
        let last_done = steps.iter().rposition(|s| s.done);
        let mut i = 0;
        steps.retain(|s| {
            let keep = !s.done || (repeat && Some(i) == last_done);
            i += 1;
            keep
        });
        if self.chance(rng, "drop_optional_on_reprompt") {
            steps.retain(|s| !s.optional);
        }
        let failed = obs.failed.as_ref().map(|f| f.to_string());
        let failed_at = failed.as_ref().and_then(|f| {
            steps
                .iter()
                .position(|s| s.items.iter().any(|i| same_item(i, f)))
        });
        // A collided object that a step deals with brings that step in before the failed item.
        let mut insert_at = failed_at.unwrap_or(0);
        for step in &recipe.steps {
            let named = step.on_collision.iter().any(|o| obs.collided.contains(o));
            if !named || (!step.only_if.is_empty() && !Self::all_hold(obs, &step.only_if)) {
                continue;
            }
            if let Some((english, items)) = self.render(step, mode, rng, false)
                && !steps.iter().any(|s| s.items == items)
            {
                steps.insert(
                    insert_at.min(steps.len()),
                    Planned {
                        english,
                        items,
                        optional: false,
                        done: false,
                    },
                );
                insert_at += 1;
            }
        }
        // The failed item is not listed first: dropped, or moved after the next step.
        if let Some(f) = &failed
            && let Some(0) = steps
                .iter()
                .position(|s| s.items.iter().any(|i| same_item(i, f)))
            && !self.chance(rng, "failed_first")
        {
            if self.chance(rng, "failed_dropped") || steps.len() == 1 {
                steps.remove(0);
            } else {
                steps.swap(0, 1);
            }
        }
        // Sometimes the hands are freed first.
        if self.chance(rng, "free_hands_first") {
            let surface = &self.book.stand_in.put_down_surface;
            let mut put_downs = Vec::new();
            for (_, held) in &obs.holding {
                if let Some(o) = held {
                    let item = match mode {
                        Mode::Subgoals => format!("On({o}, {surface})"),
                        Mode::Actions => format!("place({o}, {surface})"),
                    };
                    put_downs.push(Planned {
                        english: format!("Put the {o} down on the {surface}."),
                        items: vec![item],
                        optional: false,
                        done: false,
                    });
                }
            }
            steps.splice(0..0, put_downs);
        }
    }

    /// Formal-language slips (misspellings, wrong counts, unknown names): 0 by default.
    fn corrupt(&self, obs: &Observation, rng: &mut ChaCha8Rng, steps: &mut [Planned]) {
        for step in steps.iter_mut() {
            for item in step.items.iter_mut() {
                let Some(parsed) = read_item(item) else {
                    continue;
                };
                let mut name = parsed.name.clone();
                let mut args = parsed.args.clone();
                if self.chance(rng, "unknown_predicate") {
                    name = format!("{name}Done");
                }
                if self.chance(rng, "wrong_arity") {
                    if args.len() > 1 {
                        args.pop();
                    } else if let Some(extra) = obs.objects.first() {
                        args.push(extra.clone());
                    }
                }
                for a in args.iter_mut() {
                    if self.chance(rng, "misspell") && a.len() > 3 {
                        // Drop one inner letter, the commonest slip.
                        let k = rng.random_range(1..a.len() - 1);
                        if a.is_char_boundary(k) && a.is_char_boundary(k + 1) {
                            a.replace_range(k..k + 1, "");
                        }
                    }
                }
                *item = format!("{name}({})", args.join(", "));
            }
        }
    }

    fn layout(&self, rng: &mut ChaCha8Rng, reprompt: bool) -> Layout {
        let table = if reprompt {
            &self.book.stand_in.format.reprompt
        } else {
            &self.book.stand_in.format.first
        };
        let total: u32 = table.values().sum();
        let mut pick = rng.random_range(0..total.max(1));
        for (layout, w) in table {
            if pick < *w {
                return *layout;
            }
            pick -= w;
        }
        Layout::Numbered
    }
}

fn same_item(a: &str, b: &str) -> bool {
    let squash = |s: &str| s.chars().filter(|c| !c.is_whitespace()).collect::<String>();
    squash(a).eq_ignore_ascii_case(&squash(b))
}

/// Lays out formal items as a VLM would write them.
fn format_items(items: &[String], layout: Layout, mode: Mode) -> String {
    match layout {
        Layout::Bracketed => format!("[{}]", items.join(",\n ")),
        Layout::Python => {
            let lines: Vec<String> = items.iter().map(|i| format!("    '{i}'")).collect();
            format!("{} = [\n{}\n]", mode.noun(), lines.join(",\n"))
        }
        Layout::Numbered => items
            .iter()
            .enumerate()
            .map(|(k, i)| format!("{}. {i}", k + 1))
            .collect::<Vec<_>>()
            .join("\n"),
        Layout::QuotedCalls => items
            .iter()
            .map(|i| match read_item(i) {
                Some(it) => {
                    let args: Vec<String> = it.args.iter().map(|a| format!("'{a}'")).collect();
                    format!("{}({})", it.name, args.join(", "))
                }
                None => i.clone(),
            })
            .collect::<Vec<_>>()
            .join("\n"),
    }
}

/// Positions (1-based) of the items a feedback message rejects (`- item N ...`).
fn rejected_positions(feedback: &str) -> Vec<usize> {
    feedback
        .lines()
        .filter_map(|l| l.trim().strip_prefix("- item "))
        .filter_map(|r| r.split_whitespace().next())
        .filter_map(|n| n.parse().ok())
        .collect()
}

impl Backend for Offline {
    fn describe(&self) -> String {
        format!(
            "offline VLM stand-in (not a real VLM: deterministic recipe player, recipes {}, seed {})",
            self.book.file.display(),
            self.seed
        )
    }

    fn is_stand_in(&self) -> bool {
        true
    }

    fn complete(&mut self, request: &Request<'_>) -> Result<String, VlmError> {
        let users: Vec<&str> = request
            .messages
            .iter()
            .filter(|m| m.role == Role::User)
            .map(|m| m.text.as_str())
            .collect();
        let (Some(first), Some(last)) = (users.first(), users.last()) else {
            return Err(VlmError::Config(
                "the offline stand-in got a chat without a question".into(),
            ));
        };
        if !first.starts_with(PHASE1_OPENING) {
            return Err(VlmError::Config(
                "the offline stand-in only understands the prompter's own two-phase prompts".into(),
            ));
        }
        let obs = observe(first);
        let mode = if first.contains("sequence of actions") {
            Mode::Actions
        } else {
            Mode::Subgoals
        };
        let seed = self.seed ^ u64::from_str_radix(&digest(first), 16).unwrap_or(0);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let plan = self.plan(&obs, mode, &mut rng)?;
        if last.starts_with(PHASE1_OPENING) {
            return Ok(plan
                .iter()
                .enumerate()
                .map(|(k, s)| format!("{}. {}", k + 1, s.english))
                .collect::<Vec<_>>()
                .join("\n"));
        }
        let layout = self.layout(&mut rng, obs.is_reprompt());
        let items: Vec<String> = plan.into_iter().flat_map(|s| s.items).collect();
        if last.starts_with(PHASE2_OPENING) {
            return Ok(format_items(&items, layout, mode));
        }
        // A correction request. Each one's positions refer to the answer just before it, so
        // replay every correction of this chat in order over the indices still kept.
        let mut kept: Vec<usize> = (0..items.len()).collect();
        let corrections = request.messages.iter().filter(|m| {
            m.role == Role::User
                && !m.text.starts_with(PHASE1_OPENING)
                && !m.text.starts_with(PHASE2_OPENING)
        });
        for msg in corrections {
            if self.chance(&mut rng, "fix_by_dropping") {
                let drop: Vec<usize> = rejected_positions(&msg.text)
                    .iter()
                    .filter_map(|&p| p.checked_sub(1).and_then(|p| kept.get(p)).copied())
                    .collect();
                kept.retain(|i| !drop.contains(i));
            }
        }
        let kept: Vec<String> = kept
            .into_iter()
            .filter_map(|i| items.get(i).cloned())
            .collect();
        Ok(format_items(&kept, layout, mode))
    }
}

#[cfg(test)]
mod tests;
