//! VLM prompter: the paper's two-phase query, a strict answer parser, and the VLM backends.
//!
//! The library is the prompter actor's logic; the process wrapper only moves messages.
//! Backends: [`backend::openai`] (any OpenAI-compatible endpoint), [`backend::offline`] (the
//! deterministic stand-in used when no VLM can be reached), [`backend::replay`] (recorded answers).

pub mod backend;
pub mod conversation;
pub mod objects;
pub mod parse;
pub mod process;
pub mod prompt;
pub mod vocab;

pub use conversation::{PlanAnswer, PromptError, Prompter, Settings, Vlm};
pub use objects::{Objects, PlanningObject};
pub use parse::{Item, ItemError, Parsed, parse_answer};
pub use prompt::{Failed, Query};
pub use vocab::{Kind, Mode};
