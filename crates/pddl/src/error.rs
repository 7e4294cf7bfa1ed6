//! Error types: every parse error carries file, line, column and what was expected.

use std::fmt;

/// A position in a source text (1-based line and column, in characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Span {
    /// 1-based line number.
    pub line: u32,
    /// 1-based column number (characters, not bytes).
    pub col: u32,
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// A syntax or structure error in a PDDL, problem, stream or plan text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{span}: {message}")]
pub struct ParseError {
    /// File name (or a label such as `<domain>` for in-memory text).
    pub file: String,
    /// Where the problem is.
    pub span: Span,
    /// What was wrong, and what was expected instead.
    pub message: String,
}

/// Errors while turning a parsed domain and problem into a ground task.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TaskError {
    /// A text could not be parsed.
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// A name is used that was never declared (predicate, type, object, action, variable).
    #[error("{file}:{span}: {message}")]
    Semantic {
        /// File the offending item is in.
        file: String,
        /// Where the offending item is.
        span: Span,
        /// What was wrong and what to do.
        message: String,
    },
    /// A problem detected while grounding (not tied to one place in a file).
    #[error("grounding: {0}")]
    Grounding(String),
    /// A file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The path that failed.
        path: String,
        /// The operating system's explanation.
        message: String,
    },
}

impl TaskError {
    /// Builds a semantic error at `span` of `file`.
    pub fn semantic(file: &str, span: Span, message: impl Into<String>) -> Self {
        TaskError::Semantic {
            file: file.to_string(),
            span,
            message: message.into(),
        }
    }
}
