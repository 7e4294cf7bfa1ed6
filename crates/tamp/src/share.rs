//! Splitting one solve's first round of skeletons across workers.
//!
//! Every worker of a job grounds the same task and lists the same first round of skeletons (the
//! listing is deterministic; only sampling depends on the seed). With a [`Share`] `i` of `n`, a
//! solve refines first the skeletons at positions `p ≡ i (mod n)` of that round, skipping the
//! others (the other workers take them), then goes on as an ordinary solve with everything it
//! learned — so each share stays complete on its own — or, without [`Share::alone_after`],
//! stops there. It reports each own first-round skeleton
//! that fails and the end of its share through [`ShareSink`], so the manager can take the
//! solution of the lowest first-round position as soon as every lower position has failed:
//! a deterministic choice (it depends on the seeds, not on which worker was faster) that does
//! not wait for one worker to try the skeletons in order.

use std::fmt;
use std::sync::Arc;

/// What a shared solve reports while it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShareEvent {
    /// The first-round skeleton at `position` (one of this share's) could not be refined.
    Failed {
        /// Its position in the first round, from 0.
        position: usize,
    },
    /// The share is over: none of its skeletons was refined (the solve goes on unshared).
    Done {
        /// How many skeletons the first round listed.
        first_round: usize,
    },
}

/// Where a shared solve sends its [`ShareEvent`]s (called on the solving thread).
#[derive(Clone)]
pub struct ShareSink(pub Arc<dyn Fn(ShareEvent) + Send + Sync>);

impl fmt::Debug for ShareSink {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ShareSink")
    }
}

/// This solve's part of the first round: positions `index`, `index + of`, ….
#[derive(Debug, Clone)]
pub struct Share {
    /// Which part, `0..of`.
    pub index: usize,
    /// Into how many parts the round is split.
    pub of: usize,
    /// Who hears about the share's failures.
    pub sink: Option<ShareSink>,
    /// After its share, go on as an ordinary solve (true), or stop and fail (false). In a
    /// portfolio only the lowest slot needs to go on: every skeleton is still tried by it, and
    /// a failure is decided without waiting for the other slots to try them all again.
    pub alone_after: bool,
}

impl Share {
    /// Whether the first-round skeleton at `position` belongs to this share.
    pub fn owns(&self, position: usize) -> bool {
        self.of <= 1 || position % self.of == self.index
    }

    pub(crate) fn report(&self, event: ShareEvent) {
        if let Some(s) = &self.sink {
            (s.0)(event);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_partition_the_round() {
        let shares: Vec<Share> = (0..3)
            .map(|index| Share {
                index,
                of: 3,
                sink: None,
                alone_after: true,
            })
            .collect();
        for p in 0..12 {
            assert_eq!(
                shares.iter().filter(|s| s.owns(p)).count(),
                1,
                "position {p}"
            );
        }
        let whole = Share {
            index: 0,
            of: 1,
            sink: None,
            alone_after: true,
        };
        assert!((0..12).all(|p| whole.owns(p)));
    }
}
