//! The bus's error type: every variant names the topic and says what to do.

use std::time::Duration;

use crate::topic::TopicError;

/// Why a bus operation failed.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    /// A topic or pipeline name is malformed.
    #[error(transparent)]
    Topic(#[from] TopicError),
    /// iceoryx2 refused an operation (creating a node, service or port; loaning; sending).
    #[error(
        "iceoryx2: could not {action} on {topic}: {detail}; if a previous run was killed, \
         run the bus cleanup (`bus::local::cleanup_dead_nodes`) or check /dev/shm"
    )]
    Local {
        /// What was attempted.
        action: &'static str,
        /// The topic (or "-" for node-level operations).
        topic: String,
        /// iceoryx2's error.
        detail: String,
    },
    /// zenoh refused an operation.
    #[error("zenoh: could not {action} on {topic}: {detail}")]
    Remote {
        /// What was attempted.
        action: &'static str,
        /// The key expression.
        topic: String,
        /// zenoh's error.
        detail: String,
    },
    /// A subscriber's buffer stayed full: the message was not delivered to it.
    #[error(
        "{topic}: a subscriber did not take messages for {waited:?}, so the message was not \
         delivered to it; the receiving actor is stuck or too slow"
    )]
    Undeliverable {
        /// The topic.
        topic: String,
        /// How long the publisher waited.
        waited: Duration,
    },
    /// A message reached fewer subscribers than the topic has.
    #[error(
        "{topic}: the message reached {delivered} of {subscribers} subscribers; a subscriber \
         that had not received since this publisher appeared had a full buffer. Start \
         subscribers before publishers and let them receive before the first burst"
    )]
    NotDelivered {
        /// The topic.
        topic: String,
        /// Subscribers that got it.
        delivered: usize,
        /// Subscribers on the topic.
        subscribers: usize,
    },
    /// No answer arrived in time.
    #[error("{topic}: no {what} within {timeout:?}; is the answering actor running?")]
    Timeout {
        /// The topic.
        topic: String,
        /// What was awaited ("response").
        what: &'static str,
        /// How long was waited.
        timeout: Duration,
    },
    /// A received message did not decode.
    #[error("{topic}: {source}")]
    Decode {
        /// The topic.
        topic: String,
        /// The decoding error.
        source: schema::DecodeError,
    },
    /// An MCAP recording could not be written or read.
    #[error("recording {path}: {detail}")]
    Recording {
        /// The file.
        path: String,
        /// What went wrong.
        detail: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Shorthand for iceoryx2 failures.
pub(crate) fn local<'t, E: std::fmt::Debug>(
    action: &'static str,
    topic: &'t str,
) -> impl FnOnce(E) -> BusError + 't {
    move |e| BusError::Local {
        action,
        topic: topic.to_owned(),
        detail: format!("{e:?}"),
    }
}

/// Shorthand for zenoh failures.
pub(crate) fn remote<'t, E: std::fmt::Display>(
    action: &'static str,
    topic: &'t str,
) -> impl FnOnce(E) -> BusError + 't {
    move |e| BusError::Remote {
        action,
        topic: topic.to_owned(),
        detail: e.to_string(),
    }
}
