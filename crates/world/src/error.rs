//! The crate's one error type: every variant says what was wrong, where, and what to do.

use std::path::{Path, PathBuf};

/// Result alias for this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// A place in a text file (1-based line and column; either may be unknown).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    /// The file.
    pub path: PathBuf,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
}

impl Location {
    /// A whole file, no line known.
    pub fn file(path: impl AsRef<Path>) -> Self {
        Location {
            path: path.as_ref().to_path_buf(),
            line: None,
            column: None,
        }
    }

    /// A file at a 1-based line (column unknown).
    pub fn line(path: impl AsRef<Path>, line: Option<usize>) -> Self {
        Location {
            path: path.as_ref().to_path_buf(),
            line,
            column: None,
        }
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        Ok(())
    }
}

/// Everything that can go wrong loading or querying a world.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A file's content is wrong (malformed XML/TOML, unsupported element, bad reference).
    #[error("{at}: {message}")]
    Invalid {
        /// Where.
        at: Location,
        /// What is wrong and what to do.
        message: String,
    },
    /// A name that the scene or model does not know.
    #[error("unknown {kind} `{name}`; known: {known}")]
    UnknownName {
        /// What kind of thing was looked up (object, joint, link, arm, variant...).
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The names that exist (possibly abbreviated).
        known: String,
    },
    /// A joint value outside the joint's limits.
    #[error("joint `{joint}` value {value} is outside its limits [{lower}, {upper}]")]
    OutOfLimits {
        /// The joint.
        joint: String,
        /// The value asked for.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A call that does not fit the current state (wrong vector length, hand already full ...).
    #[error("{0}")]
    State(String),
}

impl Error {
    /// An `Invalid` error at a location.
    pub fn invalid(at: Location, message: impl Into<String>) -> Self {
        Error::Invalid {
            at,
            message: message.into(),
        }
    }

    /// An `UnknownName` error listing up to 20 of the known names.
    pub fn unknown<'a>(
        kind: &'static str,
        name: &str,
        known: impl IntoIterator<Item = &'a str>,
    ) -> Self {
        let all: Vec<&str> = known.into_iter().collect();
        let mut list = all.iter().take(20).copied().collect::<Vec<_>>().join(", ");
        if all.len() > 20 {
            list.push_str(&format!(", ... ({} in all)", all.len()));
        }
        if list.is_empty() {
            list = "(none)".into();
        }
        Error::UnknownName {
            kind,
            name: name.to_string(),
            known: list,
        }
    }
}

/// The 1-based line of the first occurrence of `needle` in `text`.
pub(crate) fn line_of(text: &str, needle: &str) -> Option<usize> {
    text.find(needle)
        .map(|at| text[..at].bytes().filter(|&b| b == b'\n').count() + 1)
}
