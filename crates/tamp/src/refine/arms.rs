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
//! way. Re-runs are seeded and counted as samples, as in `blame.rs`, but each call is re-run
//! once, and the "still dry" test re-runs the first call only: a stance search is itself hundreds
//! of base draws, so one dry run is evidence enough, and the test is paid for on every blocker
//! learned for an arm's step (most of them the door, in the way of both hands).

use std::hash::{Hash, Hasher};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::{FailedCall, Ref, Refiner, SkeletonFailure, materialise};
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
        // The other arm is not blocked at all here.
        if self.rerun(&calls[..1], &[]) != Some(false) {
            tracing::debug!(
                ?swaps,
                ?blockers,
                "blockers not generalised: the other arm is free"
            );
            return Vec::new();
        }
        let mut keep = Vec::new();
        let mut rest = Vec::new();
        for b in blockers {
            match self.rerun(&calls, std::slice::from_ref(b)) {
                None | Some(true) => keep.push(b.clone()),
                Some(false) => rest.push(b.clone()),
            }
        }
        if keep.is_empty() && rest.len() > 1 && self.rerun(&calls, &rest) == Some(true) {
            keep = rest;
        }
        tracing::debug!(?swaps, ?blockers, generalised = ?keep, "blockers for the other arm");
        keep
    }

    /// Whether one of `calls`, each re-run once with `objects` out of the way, succeeds;
    /// `None` when the samplers cannot take them out.
    fn rerun(&mut self, calls: &[FailedCall<S::State>], objects: &[String]) -> Option<bool> {
        for call in calls {
            if self.out_of_budget() {
                return Some(false);
            }
            let mut state = call.state.clone();
            for o in objects {
                state = self.samplers.without(&state, o)?;
            }
            let name = self.streams[call.stream].name.clone();
            let mut h = std::collections::hash_map::DefaultHasher::new();
            (
                "arm swap",
                call.stream,
                &call.args,
                objects,
                self.settings.seed,
            )
                .hash(&mut h);
            let mut rng = ChaCha8Rng::seed_from_u64(h.finish());
            self.stats.samples += 1;
            self.stats.confirm_samples += 1;
            let inputs = materialise(self.opt, &self.values, &call.args);
            if self
                .samplers
                .sample(&name, &inputs, &state, 0, &mut rng)
                .is_ok()
            {
                return Some(true);
            }
        }
        Some(false)
    }
}
