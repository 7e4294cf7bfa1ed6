//! Removing what dead processes left in shared memory.

use iceoryx2::prelude::*;

use super::LocalConfig;
use crate::error::{BusError, local};

/// What a cleanup did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CleanupReport {
    /// Dead nodes whose resources were removed.
    pub removed: u64,
    /// Dead nodes that could not be removed (permissions, or another process is removing them).
    pub failed: u64,
}

/// Removes the nodes of dead processes under `config`'s prefix, and with them their ports and
/// any service nobody else holds. The supervisor calls this at start and before restarting a
/// crashed actor; it is safe while other processes of the pipeline run.
pub fn cleanup_dead_nodes(config: &LocalConfig) -> Result<CleanupReport, BusError> {
    let iox = config.iceoryx_config()?;
    let mut report = CleanupReport::default();
    Node::<ipc::Service>::list(&iox, |state| {
        if let NodeState::Dead(dead) = state {
            match dead.try_remove_stale_resources() {
                Ok(_) => report.removed += 1,
                Err(e) => {
                    tracing::warn!("could not remove a dead iceoryx2 node: {e:?}");
                    report.failed += 1;
                }
            }
        }
        CallbackProgression::Continue
    })
    .map_err(local("list nodes", &config.prefix))?;
    Ok(report)
}

/// Removes what is left of a prefix once no process uses it: iceoryx2 keeps one small
/// management segment per prefix in shared memory for the prefix's lifetime. For run- or
/// test-unique prefixes call this at the very end (after [`cleanup_dead_nodes`]); returns
/// whether something was removed. Refuses while a live node of the prefix exists.
pub fn remove_domain(config: &LocalConfig) -> Result<bool, BusError> {
    let iox = config.iceoryx_config()?;
    let mut alive = 0usize;
    Node::<ipc::Service>::list(&iox, |state| {
        if !matches!(state, NodeState::Dead(_)) {
            alive += 1;
        }
        CallbackProgression::Continue
    })
    .map_err(local("list nodes", &config.prefix))?;
    if alive > 0 {
        return Err(BusError::Local {
            action: "remove the domain",
            topic: config.prefix.clone(),
            detail: format!("{alive} node(s) of this prefix still exist"),
        });
    }
    cleanup_dead_nodes(config)?;
    // SAFETY: iceoryx2 requires that no process uses the prefix's domain any more. We just
    // checked that no node of it exists, and callers only use this for prefixes owned by one
    // run or one test. iceoryx2 0.10 offers this removal only through its hidden `testing`
    // module; nothing else removes the segment.
    #[allow(unsafe_code)]
    let removed = unsafe { iceoryx2::testing::remove_global_mgmt_segment::<ipc::Service>(&iox) }
        .map_err(local("remove the management segment", &config.prefix))?;
    Ok(removed)
}

/// What a process that used a prefix calls as it exits: removes dead nodes and, if it was the
/// last live process of the prefix, the prefix's management segment too, so a standalone
/// actor or `vlm-tamp replay` leaves nothing in shared memory. Returns whether the segment went.
/// Call it only after every bus object of the process is dropped.
pub fn leave_domain(config: &LocalConfig) -> Result<bool, BusError> {
    match remove_domain(config) {
        Ok(removed) => Ok(removed),
        // Another process of the prefix still runs: it (or its supervisor) removes the segment.
        Err(BusError::Local {
            action: "remove the domain",
            ..
        }) => Ok(false),
        Err(e) => Err(e),
    }
}
