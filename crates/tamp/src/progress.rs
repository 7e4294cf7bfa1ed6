//! Progress of long solves, as `info` events on the `progress` target (the binary prints them on
//! stderr); quiet for calls shorter than [`QUIET`].

use std::time::{Duration, Instant};

/// Calls shorter than this report nothing; longer ones report at most this often.
pub const QUIET: Duration = Duration::from_secs(2);

/// Rate-limited reporter of one solve.
#[derive(Debug)]
pub struct Progress {
    started: Instant,
    last: Instant,
}

impl Progress {
    /// Starts the clock of one solve.
    pub fn new(started: Instant) -> Self {
        Progress {
            started,
            last: started,
        }
    }

    /// Reports the state of the solve if the last report is at least [`QUIET`] old.
    pub fn tick(&mut self, what: impl FnOnce() -> String) {
        let now = Instant::now();
        if now.duration_since(self.last) >= QUIET {
            self.last = now;
            let secs = now.duration_since(self.started).as_secs_f64();
            tracing::info!(target: "progress", "tamp {secs:.1} s: {}", what());
        }
    }
}
