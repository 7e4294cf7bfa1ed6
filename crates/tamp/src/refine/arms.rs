//! Whether a blocker of one arm's step blocks the other arm's too.
//!
//! Learning generalises a confirmed blocker from the failing operator to its siblings with the
//! other arm (`Settings::blocker_wildcards`): the closed fridge door is in the way of either
//! hand. But not every blocker is: on the dual-arm kitchen the right arm cannot stand to reach
//! into the fridge while the pot sits in the sink, where the left arm can. Learned for both
//! arms, "move the pot first" then sends every later skeleton off carrying the pot around
//! (easy-dual seed 4: 6 skeletons, obstacles-dual seed 12: 12 and no solution).
//!
//! So before a blocker is learned for a sibling with another arm, the step's failed sampler
//! calls are re-run with that arm, in the same state: the blocker holds for it only when the
//! swapped calls still run dry with the blocker in place and one succeeds with it out of the
//! way (asked in the other order: the dry re-runs with the blocker in place only when its
//! removal frees the other arm). Re-runs are seeded and counted as samples, as in `blame.rs`,
//! and as thorough (every kept call, twice): with only the first call re-run once, the left arm's chicken pick looked
//! blocked by the pot too, and easy-dual seed 4 went back to 6 skeletons.

use super::{FailedCall, Ref, Refiner, SkeletonFailure};
use crate::samplers::Samplers;

impl<S: Samplers> Refiner<'_, S> {
    /// Of `blockers` (confirmed for the step `failure` stopped at), those that also block the
    /// step with each `(from, to)` of `swaps` substituted in its sampler calls (another arm).
    pub(crate) fn confirm_swapped(
        &mut self,
        failure: &SkeletonFailure,
        swaps: &[(String, String)],
        blockers: &[String],
    ) -> Vec<String> {
        let ids: Vec<(Ref, Ref)> = swaps
            .iter()
            .filter_map(|(a, b)| Some((Ref::Object(self.opt.id(a)?), Ref::Object(self.opt.id(b)?))))
            .collect();
        let mut changed = false;
        let calls: Vec<FailedCall<S::State>> = self
            .failed_calls
            .iter()
            .filter(|c| c.step == failure.step)
            .map(|c| {
                let mut c = c.clone();
                for r in &mut c.args {
                    if let Some(&(_, to)) = ids.iter().find(|(from, _)| from == r) {
                        *r = to;
                        changed = true;
                    }
                }
                c
            })
            .collect();
        // No sampler call to re-run, or none that depends on the arm: as believed before.
        if !changed {
            return blockers.to_vec();
        }
        let mut keep = Vec::new();
        let mut rest = Vec::new();
        for b in blockers {
            match self.unblocks(&calls, std::slice::from_ref(b)) {
                None | Some(true) => keep.push(b.clone()),
                Some(false) => rest.push(b.clone()),
            }
        }
        if keep.is_empty() && rest.len() > 1 && self.unblocks(&calls, &rest) == Some(true) {
            keep = rest;
        }
        // Whether the other arm is blocked at all is asked only when a blocker's removal
        // frees it: when none does, nothing is generalised either way, and the re-runs with
        // everything in place (dry ones are the dearest) are spared. Every re-run is seeded
        // from its call and objects alone, so the order does not change an answer.
        if !keep.is_empty() && self.unblocks(&calls, &[]) != Some(false) {
            tracing::debug!(
                ?swaps,
                ?blockers,
                "blockers not generalised: the other arm is free"
            );
            return Vec::new();
        }
        tracing::debug!(?swaps, ?blockers, generalised = ?keep, "blockers for the other arm");
        keep
    }
}
