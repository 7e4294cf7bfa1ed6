//! Answers VLM calls from a recorded run, in order, so an episode re-runs exactly and offline.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Backend, Request, Role, VlmError};

/// One recorded VLM call: a digest of the question and the answer given.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Exchange {
    /// Which backend answered (as `Backend::describe` put it).
    pub backend: String,
    /// FNV-1a digest of the last user message, to detect a diverging re-run.
    pub question_digest: String,
    /// The first characters of the question, for error messages.
    pub question_start: String,
    /// The answer.
    pub answer: String,
}

/// 64-bit FNV-1a of a text, as hex: stable across platforms and releases.
pub fn digest(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Answers from a list of recorded exchanges.
#[derive(Debug)]
pub struct Replay {
    file: PathBuf,
    pending: VecDeque<Exchange>,
    used: usize,
}

impl Replay {
    /// Replays `exchanges`, naming `file` in errors.
    pub fn new(file: PathBuf, exchanges: Vec<Exchange>) -> Self {
        Replay {
            file,
            pending: exchanges.into(),
            used: 0,
        }
    }

    /// Reads a transcript written as JSON lines (one `Exchange` per line).
    pub fn from_jsonl(path: &Path) -> Result<Self, VlmError> {
        let text = std::fs::read_to_string(path).map_err(|e| VlmError::Replay {
            file: path.to_path_buf(),
            what: format!("cannot read it: {e}"),
        })?;
        let mut exchanges = Vec::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let ex: Exchange = serde_json::from_str(line).map_err(|e| VlmError::Replay {
                file: path.to_path_buf(),
                what: format!("line {}: not a recorded VLM exchange: {e}", i + 1),
            })?;
            exchanges.push(ex);
        }
        Ok(Replay::new(path.to_path_buf(), exchanges))
    }
}

impl Backend for Replay {
    fn describe(&self) -> String {
        format!("replay of {}", self.file.display())
    }

    fn complete(&mut self, request: &Request<'_>) -> Result<String, VlmError> {
        let question = request
            .messages
            .iter()
            .rev()
            .find(|m| m.role == Role::User)
            .map(|m| m.text.as_str())
            .unwrap_or_default();
        let Some(ex) = self.pending.pop_front() else {
            return Err(VlmError::Replay {
                file: self.file.clone(),
                what: format!(
                    "the recording holds {} VLM answers, but this run asks a further question \
                     (it diverged from the recorded run: same scene, variant, seed and flags?)",
                    self.used
                ),
            });
        };
        self.used += 1;
        if ex.question_digest != digest(question) {
            return Err(VlmError::Replay {
                file: self.file.clone(),
                what: format!(
                    "question {} differs from the recorded one (recorded: `{}`; now: `{}`); the \
                     run diverged: use the scene, variant, seed and flags of the recorded run",
                    self.used,
                    ex.question_start,
                    super::excerpt(question, 80)
                ),
            });
        }
        Ok(ex.answer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Message;

    #[test]
    fn replays_in_order_and_detects_divergence() {
        let ex = |q: &str, a: &str| Exchange {
            backend: "test".into(),
            question_digest: digest(q),
            question_start: q.into(),
            answer: a.into(),
        };
        let mut r = Replay::new("run.jsonl".into(), vec![ex("q1", "a1"), ex("q2", "a2")]);
        let ask = |r: &mut Replay, q: &str| {
            let m = [Message::user(q.into(), None)];
            r.complete(&Request {
                messages: &m,
                temperature: 0.0,
                max_tokens: 10,
            })
        };
        assert_eq!(ask(&mut r, "q1").ok().as_deref(), Some("a1"));
        assert!(ask(&mut r, "other").is_err());
        assert!(ask(&mut r, "q3").is_err(), "exhausted");
    }

    #[test]
    fn digest_is_stable() {
        assert_eq!(digest(""), "cbf29ce484222325");
        assert_ne!(digest("a"), digest("b"));
    }
}
