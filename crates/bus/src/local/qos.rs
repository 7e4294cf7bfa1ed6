//! Per-message sizing of iceoryx2 services: how much shared memory a sample starts with and how
//! many samples a subscriber may have queued before the publisher waits.

use std::time::Duration;

/// Sizing and delivery settings of one topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Bytes reserved for the FlatBuffer builder of each sample. Sized for the largest message
    /// expected, because growth (allowed, power-of-two) reallocates the publisher's segment.
    pub initial_bytes: usize,
    /// Samples a subscriber may have queued; when full, the publisher waits (never overwrites).
    pub subscriber_buffer: usize,
    /// How long a publisher waits for a full subscriber before giving up with
    /// [`BusError::Undeliverable`](crate::BusError::Undeliverable).
    pub block_timeout: Duration,
}

const KIB: usize = 1024;
const MIB: usize = 1024 * KIB;

impl Qos {
    /// The settings for message type `name` (`vlm_tamp.SceneImage`, ...).
    pub fn for_message(name: &str) -> Qos {
        let (initial_bytes, subscriber_buffer) = match name {
            // Labelled PNGs of the kitchen: a few MB each, few in flight.
            "vlm_tamp.SceneImage" => (8 * MIB, 4),
            // Trajectories and world states: up to a few MB for long solutions.
            "vlm_tamp.Solution" | "vlm_tamp.Execute" | "vlm_tamp.Executed" => (4 * MIB, 16),
            "vlm_tamp.Subproblem" | "vlm_tamp.WorldState" => (MIB, 16),
            "vlm_tamp.VlmQuery" | "vlm_tamp.Plan" => (256 * KIB, 16),
            _ => (16 * KIB, 64),
        };
        Qos {
            initial_bytes,
            subscriber_buffer,
            block_timeout: Duration::from_secs(30),
        }
    }

    /// The settings for message type `M`.
    pub fn of<M: schema::Message>() -> Qos {
        Self::for_message(M::NAME)
    }
}
