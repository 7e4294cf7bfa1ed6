//! VLM backends: a chat in, the assistant's next message out.

pub mod offline;
pub mod openai;
pub mod replay;

use std::path::PathBuf;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

/// Who wrote a chat message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Instructions to the model.
    System,
    /// The prompter's questions.
    User,
    /// The model's answers.
    Assistant,
}

/// One message of a chat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Message {
    /// Who wrote it.
    pub role: Role,
    /// Its text.
    pub text: String,
    /// A PNG image attached to it (only user messages carry one).
    #[serde(skip)]
    pub image_png: Option<Arc<Vec<u8>>>,
}

impl Message {
    /// A user message with an optional image.
    pub fn user(text: String, image_png: Option<Arc<Vec<u8>>>) -> Self {
        Message {
            role: Role::User,
            text,
            image_png,
        }
    }

    /// An assistant message.
    pub fn assistant(text: String) -> Self {
        Message {
            role: Role::Assistant,
            text,
            image_png: None,
        }
    }
}

/// One call to a backend.
#[derive(Debug, Clone, Copy)]
pub struct Request<'a> {
    /// The chat so far; the backend answers its last user message.
    pub messages: &'a [Message],
    /// Sampling temperature.
    pub temperature: f64,
    /// Answer length limit in tokens.
    pub max_tokens: u32,
}

/// Why a backend could not answer.
#[derive(Debug, thiserror::Error)]
pub enum VlmError {
    /// The endpoint refused the key.
    #[error(
        "the VLM endpoint {url} answered 401 Unauthorized: set a valid key in the environment \
         variable {key_env} (or name another one with --vlm-key-env)"
    )]
    Unauthorized {
        /// The endpoint.
        url: String,
        /// Where the key is read from.
        key_env: String,
    },
    /// The endpoint or model does not exist.
    #[error(
        "the VLM endpoint {url} answered 404 Not Found for model `{model}`: check --vlm-url \
         (it should end in /v1/chat/completions or be its base) and --vlm-model"
    )]
    NotFound {
        /// The endpoint.
        url: String,
        /// The model asked for.
        model: String,
    },
    /// Retries were used up on rate limits, server errors or time-outs.
    #[error("the VLM endpoint {url} kept failing after {attempts} attempts; last: {last}")]
    Exhausted {
        /// The endpoint.
        url: String,
        /// How many calls were made.
        attempts: u32,
        /// The last failure.
        last: String,
    },
    /// Any other HTTP status.
    #[error("the VLM endpoint {url} answered HTTP {status}: {body}")]
    Status {
        /// The endpoint.
        url: String,
        /// The status code.
        status: u16,
        /// The start of the body.
        body: String,
    },
    /// The endpoint answered something that is not a chat completion.
    #[error("the VLM endpoint {url} sent an answer that is not a chat completion ({what}): {body}")]
    BadResponse {
        /// The endpoint.
        url: String,
        /// What was wrong.
        what: String,
        /// The start of the body.
        body: String,
    },
    /// The offline stand-in has no recipe for the goal.
    #[error(
        "the offline VLM stand-in has no recipe for the goal `{goal}` in {file}; known goals: \
         {known}. Add a [[recipe]] for it, or use --vlm openai"
    )]
    NoRecipe {
        /// The goal asked for.
        goal: String,
        /// The recipe file.
        file: PathBuf,
        /// Goals it knows.
        known: String,
    },
    /// A recipe or configuration file is wrong.
    #[error("{0}")]
    Config(String),
    /// A replayed recording has no (more) answer for this question.
    #[error("replay {file}: {what}")]
    Replay {
        /// The recording.
        file: PathBuf,
        /// What did not match.
        what: String,
    },
}

/// A VLM: answers the last user message of a chat.
pub trait Backend: Send {
    /// A one-line description for logs and reports (never contains a key).
    fn describe(&self) -> String;
    /// True for the offline stand-in, which must be labelled as such wherever a user sees it.
    fn is_stand_in(&self) -> bool {
        false
    }
    /// The assistant's next message.
    fn complete(&mut self, request: &Request<'_>) -> Result<String, VlmError>;
}

/// The first `n` characters of a text, for error messages.
pub(crate) fn excerpt(text: &str, n: usize) -> String {
    let mut s: String = text.chars().take(n).collect();
    if text.chars().count() > n {
        s.push('…');
    }
    s
}
