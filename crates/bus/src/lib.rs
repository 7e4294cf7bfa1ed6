//! Transport for vlm-tamp: iceoryx2 for actors on one machine (zero copy), zenoh for actors on
//! other machines, MCAP to record every message and replay it.
//!
//! Both transports use the same topic names (`vlm-tamp/<pipeline>/<topic>`, [`TopicName`]) and
//! the same bytes: one FlatBuffer per message (`schema` crate), built once.
//!
//! `crates/bus/README.md` has the design notes: delivery guarantees, iceoryx2 behaviours worth
//! knowing (connection on first receive, sample growth), recording format, measured numbers.

pub mod error;
pub mod local;
pub mod record;
pub mod remote;
pub mod topic;

pub use error::BusError;
pub use topic::{TopicError, TopicName};
