//! Topic names shared by both transports: `vlm-tamp/<pipeline>/<topic>`.

use std::fmt;

/// The first segment of every topic name.
pub const ROOT: &str = "vlm-tamp";

/// A validated topic name, `vlm-tamp/<pipeline>/<topic>`, usable as an iceoryx2 service name
/// and as a zenoh key expression alike.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TopicName(String);

/// Why a pipeline or topic name was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "invalid {what} name {name:?}: {why}; use lower-case letters, digits, '-' and '_' \
     (topics may have several segments separated by '/')"
)]
pub struct TopicError {
    /// "pipeline" or "topic".
    pub what: &'static str,
    /// The name as given.
    pub name: String,
    /// What is wrong with it.
    pub why: &'static str,
}

fn check_segment(what: &'static str, name: &str, segment: &str) -> Result<(), TopicError> {
    let err = |why| TopicError {
        what,
        name: name.to_owned(),
        why,
    };
    if segment.is_empty() {
        return Err(err("it has an empty segment"));
    }
    if segment.starts_with('_') {
        // Leading underscores are reserved for the bus's own companion services.
        return Err(err("a segment starts with '_' (reserved)"));
    }
    if !segment
        .bytes()
        .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-' || b == b'_')
    {
        return Err(err("it contains a character other than a-z, 0-9, '-', '_'"));
    }
    Ok(())
}

impl TopicName {
    /// `vlm-tamp/<pipeline>/<topic>`; the pipeline is one segment, the topic one or more.
    pub fn new(pipeline: &str, topic: &str) -> Result<Self, TopicError> {
        check_segment("pipeline", pipeline, pipeline)?;
        if pipeline.contains('/') {
            return Err(TopicError {
                what: "pipeline",
                name: pipeline.to_owned(),
                why: "it contains '/'",
            });
        }
        for segment in topic.split('/') {
            check_segment("topic", topic, segment)?;
        }
        Ok(TopicName(format!("{ROOT}/{pipeline}/{topic}")))
    }

    /// The message type's default topic in `pipeline`.
    pub fn of<M: schema::Message>(pipeline: &str) -> Result<Self, TopicError> {
        Self::new(pipeline, M::TOPIC)
    }

    /// Parses a full name as produced by [`TopicName::new`].
    pub fn parse(full: &str) -> Result<Self, TopicError> {
        let rest = full.strip_prefix(ROOT).and_then(|r| r.strip_prefix('/'));
        let Some((pipeline, topic)) = rest.and_then(|r| r.split_once('/')) else {
            return Err(TopicError {
                what: "topic",
                name: full.to_owned(),
                why: "it is not of the form vlm-tamp/<pipeline>/<topic>",
            });
        };
        Self::new(pipeline, topic)
    }

    /// The full name.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The pipeline segment.
    pub fn pipeline(&self) -> &str {
        self.0[ROOT.len() + 1..]
            .split('/')
            .next()
            .unwrap_or_default()
    }

    /// The topic part after the pipeline.
    pub fn topic(&self) -> &str {
        let rest = &self.0[ROOT.len() + 1..];
        rest.split_once('/').map(|(_, t)| t).unwrap_or_default()
    }

    /// The zenoh key expression matching every topic of `pipeline`.
    pub fn pipeline_wildcard(pipeline: &str) -> String {
        format!("{ROOT}/{pipeline}/**")
    }

    /// A companion name for the bus's own services (event channels of request–response).
    pub(crate) fn companion(&self, suffix: &str) -> String {
        format!("{}/_{suffix}", self.0)
    }
}

impl fmt::Display for TopicName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_have_three_parts() {
        let t = TopicName::new("local", "solver/2/heartbeat").expect("valid");
        assert_eq!(t.as_str(), "vlm-tamp/local/solver/2/heartbeat");
        assert_eq!(t.pipeline(), "local");
        assert_eq!(t.topic(), "solver/2/heartbeat");
        assert_eq!(TopicName::parse(t.as_str()), Ok(t));
        let d = TopicName::of::<schema::Plan>("p1").expect("valid");
        assert_eq!(d.as_str(), "vlm-tamp/p1/plan");
    }

    #[test]
    fn bad_names_say_what_is_wrong() {
        for (p, t) in [
            ("", "x"),
            ("Local", "x"),
            ("a/b", "x"),
            ("p", ""),
            ("p", "a//b"),
            ("p", "_x"),
            ("p", "x y"),
        ] {
            let err = TopicName::new(p, t).expect_err("must be refused");
            assert!(err.to_string().contains("invalid"), "{err}");
        }
        assert!(TopicName::parse("other/p/t").is_err());
        assert!(TopicName::parse("vlm-tamp/p").is_err());
    }
}
