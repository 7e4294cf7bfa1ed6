//! Errors of the solver's inputs (as opposed to planning failures, which are results).

/// A problem with the domain, stream file or problem given to the solver.
#[derive(Debug, thiserror::Error)]
pub enum TampError {
    /// The domain or a goal could not be parsed or grounded.
    #[error(transparent)]
    Pddl(#[from] pddl::TaskError),
    /// The goal text is not a PDDL condition.
    #[error(transparent)]
    Goal(#[from] pddl::ParseError),
    /// A stream of the stream file has a shape the solver cannot use.
    #[error("{file}: stream `{stream}`: {what}")]
    Stream {
        /// The stream file.
        file: String,
        /// The stream.
        stream: String,
        /// What is wrong.
        what: String,
    },
    /// An initial fact names an object the problem does not declare.
    #[error(
        "the initial fact {fact} names `{object}`, which is not an object or value of the problem"
    )]
    UnknownObject {
        /// The object.
        object: String,
        /// The fact.
        fact: String,
    },
    /// Optimistic instantiation grew past its bound.
    #[error(
        "optimistic stream instantiation passed {limit} instances: reduce the planning objects \
         or the level bound"
    )]
    TooManyInstances {
        /// The bound.
        limit: usize,
    },
}
