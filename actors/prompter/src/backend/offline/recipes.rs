//! The recipe file the offline stand-in answers from (`scenes/kitchen/recipes.toml`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::backend::VlmError;

/// The whole recipe file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecipeBook {
    /// How the stand-in behaves.
    #[serde(rename = "stand-in")]
    pub stand_in: StandIn,
    /// The goals it knows.
    #[serde(rename = "recipe", default)]
    pub recipes: Vec<Recipe>,
    /// Where it was read from.
    #[serde(skip)]
    pub file: PathBuf,
}

/// Behaviour of the stand-in.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StandIn {
    /// Where a reprompted plan puts down held objects when it frees the hands.
    pub put_down_surface: String,
    /// Named probabilities (0..=1) of each kind of mistake.
    pub rates: BTreeMap<String, f64>,
    /// Weights of answer layouts.
    pub format: Formats,
}

/// Weights of the formal-answer layouts, for first answers and for reprompts.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Formats {
    /// Layouts of first answers.
    pub first: BTreeMap<Layout, u32>,
    /// Layouts of answers to reprompts.
    pub reprompt: BTreeMap<Layout, u32>,
}

/// How a formal answer is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// `[item,\n item,\n item]`
    Bracketed,
    /// `actions = [\n    'item',\n ...]`
    Python,
    /// `1. item`
    Numbered,
    /// `name('arg', 'arg')` one per line.
    QuotedCalls,
}

/// What one goal means, step by step.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// The goal text.
    pub goal: String,
    /// Other phrasings of the goal.
    #[serde(default)]
    pub aliases: Vec<String>,
    /// The goal as one conjunction of literals over the end state, for the pure-TAMP baseline
    /// (transient steps such as holding something or running the water do not appear).
    #[serde(default)]
    pub tamp_goal: Vec<String>,
    /// The steps in order.
    pub steps: Vec<Step>,
}

/// One step of a recipe.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// The English sentence.
    pub english: String,
    /// Formal subgoals of the step.
    pub subgoals: Vec<String>,
    /// Formal actions of the step.
    pub actions: Vec<String>,
    /// Left out when all of these hold.
    #[serde(default)]
    pub skip_if: Vec<String>,
    /// Included only when all of these hold.
    #[serde(default)]
    pub only_if: Vec<String>,
    /// Ways the step goes wrong.
    #[serde(default)]
    pub mistakes: Vec<Mistake>,
    /// Collided objects that make a reprompt insert this step before the failed item.
    #[serde(default)]
    pub on_collision: Vec<String>,
    /// May be dropped on a reprompt.
    #[serde(default)]
    pub optional: bool,
}

/// One way a step goes wrong.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mistake {
    /// The name of its rate in `[stand-in.rates]`.
    pub rate: String,
    /// Drop the step.
    #[serde(default)]
    pub omit: bool,
    /// Replacement English sentence.
    pub english: Option<String>,
    /// Replacement subgoals.
    pub subgoals: Option<Vec<String>>,
    /// Replacement actions.
    pub actions: Option<Vec<String>>,
}

impl RecipeBook {
    /// Reads and checks a recipe file.
    pub fn load(path: &Path) -> Result<Self, VlmError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            VlmError::Config(format!(
                "cannot read the recipe file {}: {e} (set --recipes or VLM_TAMP_SCENES)",
                path.display()
            ))
        })?;
        Self::parse(&text, path)
    }

    /// Parses recipe text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, VlmError> {
        let mut book: RecipeBook = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let (line, col) = line_col(text, s.start);
                    format!(":{line}:{col}")
                })
                .unwrap_or_default();
            VlmError::Config(format!(
                "{}{at}: not a valid recipe file: {}",
                path.display(),
                e.message()
            ))
        })?;
        book.file = path.to_path_buf();
        book.check()?;
        Ok(book)
    }

    fn check(&self) -> Result<(), VlmError> {
        let bad = |what: String| VlmError::Config(format!("{}: {what}", self.file.display()));
        for (name, r) in &self.stand_in.rates {
            if !(0.0..=1.0).contains(r) {
                return Err(bad(format!(
                    "rate `{name}` = {r} is not a probability in 0..=1"
                )));
            }
        }
        for layouts in [&self.stand_in.format.first, &self.stand_in.format.reprompt] {
            if layouts.values().sum::<u32>() == 0 {
                return Err(bad(
                    "every [stand-in.format.*] table needs a positive weight".into(),
                ));
            }
        }
        for recipe in &self.recipes {
            for (i, step) in recipe.steps.iter().enumerate() {
                for m in &step.mistakes {
                    if !self.stand_in.rates.contains_key(&m.rate) {
                        return Err(bad(format!(
                            "recipe `{}` step {}: mistake rate `{}` is not in [stand-in.rates]",
                            recipe.goal,
                            i + 1,
                            m.rate
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// The named rate, or 0 when the file does not set it.
    pub fn rate(&self, name: &str) -> f64 {
        self.stand_in.rates.get(name).copied().unwrap_or(0.0)
    }

    /// The recipe for a goal, matched on its text or aliases ignoring case and punctuation.
    pub fn find(&self, goal: &str) -> Option<&Recipe> {
        let key = crate::vocab::squash(goal);
        self.recipes.iter().find(|r| {
            crate::vocab::squash(&r.goal) == key
                || r.aliases.iter().any(|a| crate::vocab::squash(a) == key)
        })
    }
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before
        .rsplit('\n')
        .next()
        .map(|l| l.chars().count())
        .unwrap_or(0)
        + 1;
    (line, col)
}
