//! One VLM query as a chat: English plan, translation, and corrections of rejected entries.

use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::backend::replay::{Exchange, digest};
use crate::backend::{Backend, Message, Request, VlmError, excerpt};
use crate::parse::{Item, ItemError, parse_answer};
use crate::prompt::{Query, phase1, phase2};

/// The system message that opens every chat.
pub const SYSTEM: &str = "You are the planner of a household robot. You answer precisely, in the \
                          format asked for, using only the objects you are given.";

/// Settings of the conversation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Sampling temperature (the paper: 0.2).
    pub temperature: f64,
    /// Answer length limit.
    pub max_tokens: u32,
    /// How many times rejected entries are sent back for correction within one query.
    pub max_corrections: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            temperature: 0.2,
            max_tokens: 1000,
            max_corrections: 2,
        }
    }
}

/// What one query produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanAnswer {
    /// The accepted formal items, in order.
    pub items: Vec<Item>,
    /// The English plan (phase 1).
    pub english: String,
    /// The last formal answer as written.
    pub formal: String,
    /// Entries still rejected after the last correction (left out of `items`).
    pub rejected: Vec<ItemError>,
    /// How many correction rounds were needed.
    pub corrections: usize,
    /// Seconds spent waiting for the VLM.
    pub vlm_seconds: f64,
}

/// Why a query produced no plan.
#[derive(Debug, thiserror::Error)]
pub enum PromptError {
    /// The backend failed.
    #[error(transparent)]
    Vlm(#[from] VlmError),
    /// No entry of the answer could be accepted, even after corrections.
    #[error(
        "the VLM's answer held no valid {what} after {corrections} corrections; last answer: {answer}"
    )]
    NoPlan {
        /// Subgoals or actions.
        what: &'static str,
        /// Correction rounds tried.
        corrections: usize,
        /// The last answer, shortened.
        answer: String,
        /// What was rejected.
        rejected: Vec<ItemError>,
    },
}

/// Something that answers VLM queries with plans: the prompter itself, or (in the pipeline) a
/// client of the prompter actor.
pub trait Vlm {
    /// Asks for a plan.
    fn query(&mut self, q: &Query) -> Result<PlanAnswer, PromptError>;
    /// Which backend answers (the offline stand-in says so).
    fn describe(&self) -> String;
    /// True when answers come from the offline stand-in.
    fn is_stand_in(&self) -> bool;
    /// Seconds spent waiting for the VLM so far.
    fn vlm_seconds(&self) -> f64;
}

impl Vlm for Prompter {
    fn query(&mut self, q: &Query) -> Result<PlanAnswer, PromptError> {
        Prompter::query(self, q)
    }
    fn describe(&self) -> String {
        Prompter::describe(self)
    }
    fn is_stand_in(&self) -> bool {
        Prompter::is_stand_in(self)
    }
    fn vlm_seconds(&self) -> f64 {
        Prompter::vlm_seconds(self)
    }
}

/// Runs queries against one backend and keeps the transcript of every call.
pub struct Prompter {
    backend: Box<dyn Backend>,
    settings: Settings,
    transcript: Vec<Exchange>,
    waited: f64,
}

impl Prompter {
    /// A prompter over `backend`.
    pub fn new(backend: Box<dyn Backend>, settings: Settings) -> Self {
        Prompter {
            backend,
            settings,
            transcript: Vec::new(),
            waited: 0.0,
        }
    }

    /// The backend's description (labels the offline stand-in as such).
    pub fn describe(&self) -> String {
        self.backend.describe()
    }

    /// True when answers come from the offline stand-in.
    pub fn is_stand_in(&self) -> bool {
        self.backend.is_stand_in()
    }

    /// Seconds spent waiting for the VLM over all queries so far.
    pub fn vlm_seconds(&self) -> f64 {
        self.waited
    }

    /// Every VLM call so far, for recording and replay.
    pub fn transcript(&self) -> &[Exchange] {
        &self.transcript
    }

    fn ask(
        &mut self,
        chat: &mut Vec<Message>,
        text: String,
        image: Option<Arc<Vec<u8>>>,
        waited: &mut f64,
    ) -> Result<String, VlmError> {
        chat.push(Message::user(text, image));
        let started = Instant::now();
        let answer = self.backend.complete(&Request {
            messages: chat,
            temperature: self.settings.temperature,
            max_tokens: self.settings.max_tokens,
        })?;
        let took = started.elapsed().as_secs_f64();
        *waited += took;
        self.waited += took;
        let question = chat.last().map(|m| m.text.as_str()).unwrap_or_default();
        self.transcript.push(Exchange {
            backend: self.backend.describe(),
            question_digest: digest(question),
            question_start: excerpt(question, 80),
            answer: answer.clone(),
        });
        chat.push(Message::assistant(answer.clone()));
        Ok(answer)
    }

    /// Asks for a plan: English first, then its formal translation, correcting rejected entries.
    pub fn query(&mut self, q: &Query) -> Result<PlanAnswer, PromptError> {
        let mut waited = 0.0;
        let mut chat = vec![Message {
            role: crate::backend::Role::System,
            text: SYSTEM.to_string(),
            image_png: None,
        }];
        let image = q.image_png.clone().map(Arc::new);
        let english = self.ask(&mut chat, phase1(q), image, &mut waited)?;
        let mut formal = self.ask(&mut chat, phase2(q), None, &mut waited)?;
        let mut parsed = parse_answer(&formal, q.mode, &q.objects);
        let mut corrections = 0;
        while let Some(feedback) = parsed.feedback(q.mode) {
            if corrections >= self.settings.max_corrections {
                break;
            }
            corrections += 1;
            formal = self.ask(&mut chat, feedback, None, &mut waited)?;
            parsed = parse_answer(&formal, q.mode, &q.objects);
        }
        if parsed.items.is_empty() {
            return Err(PromptError::NoPlan {
                what: q.mode.noun(),
                corrections,
                answer: excerpt(&formal, 300),
                rejected: parsed.errors,
            });
        }
        Ok(PlanAnswer {
            items: parsed.items,
            english,
            formal,
            rejected: parsed.errors,
            corrections,
            vlm_seconds: waited,
        })
    }
}
