//! Which of the objects a failed step's samplers touched were really in its way.
//!
//! A sampler that runs dry reports everything its rejected candidates touched: the base of a
//! random stance brushing the pot, an RRT edge through the lid. Learning all of them as blockers
//! sends the skeleton search off moving things that never mattered. So each candidate is put to
//! the test: the step's failed sampler calls are re-run in the same state with the candidate
//! out of the way (see [`Samplers::without`]); only a candidate whose removal lets one of them
//! succeed is a blocker. Objects a collision test named are certain and not re-tested. When no
//! single removal helps, all candidates are removed together (a door and a lid both in the way),
//! and when that fails too, the candidates among a set the give-up probe of
//! `refine/structural.rs` saw unblock the step are taken.
//!
//! Re-runs are seeded from the call and the candidate, and counted as samples, so confirming
//! blockers is part of the solve's work budget and as reproducible as the rest.

use std::hash::{Hash, Hasher};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::refine::{FailedCall, ProbeUnblocked, Refiner, SkeletonFailure, materialise};
use crate::samplers::Samplers;

/// Re-runs per failed call and candidate at most (the call's own count when smaller).
const RERUNS: u32 = 2;

impl<S: Samplers> Refiner<'_, S> {
    /// Keeps a call that ran dry at the deepest step so far, for [`Refiner::confirm`].
    pub(crate) fn keep_failed_call(&mut self, call: FailedCall<S::State>) {
        if self.failed_calls.iter().any(|c| c.step > call.step) {
            return;
        }
        self.failed_calls.retain(|c| c.step == call.step);
        let same = |c: &FailedCall<S::State>| c.stream == call.stream && c.args == call.args;
        if self.failed_calls.len() < crate::refine::FAILED_CALLS_KEPT
            && !self.failed_calls.iter().any(same)
        {
            self.failed_calls.push(call);
        }
    }

    /// Of `candidates`, the objects in the way of the step `failure` stopped at.
    pub(crate) fn confirm(
        &mut self,
        failure: &SkeletonFailure,
        candidates: &[String],
    ) -> Vec<String> {
        let calls: Vec<FailedCall<S::State>> = self
            .failed_calls
            .iter()
            .filter(|c| c.step == failure.step)
            .cloned()
            .collect();
        if calls.is_empty() {
            return candidates.to_vec();
        }
        let mut keep = Vec::new();
        let mut retested = Vec::new();
        for c in candidates {
            if failure.tested.contains(c) {
                keep.push(c.clone());
                continue;
            }
            // `None`: the samplers cannot say, so they are believed.
            match self.unblocks(&calls, std::slice::from_ref(c)) {
                None | Some(true) => keep.push(c.clone()),
                Some(false) => retested.push(c.clone()),
            }
        }
        if keep.is_empty() && retested.len() > 1 && self.unblocks(&calls, &retested) == Some(true) {
            return retested;
        }
        if keep.is_empty() {
            // The give-up probe (`refine/structural.rs`) already saw this step succeed with a
            // set of objects out of the way, some of which cannot be learned here (objects
            // outside the planning set, such as the stove's knobs or the other shaker): the
            // candidates among that set are the blockers. With the rest of it back in place
            // the few re-runs, at low success rates, fail by bad luck alone, and learning
            // nothing would disable the step.
            if let Some((step, set)) = self.probe_set()
                && step == failure.step
            {
                let from_probe: Vec<String> = retested
                    .iter()
                    .filter(|c| set.contains(c))
                    .cloned()
                    .collect();
                if !from_probe.is_empty() {
                    tracing::debug!(?candidates, confirmed = ?from_probe, step = failure.step,
                        "blockers (from the give-up probe)");
                    return from_probe;
                }
            }
        }
        tracing::debug!(?candidates, confirmed = ?keep, step = failure.step, "blockers");
        keep
    }

    /// The step the give-up probe found blocked and the objects that unblocked it: the first
    /// candidate that does alone, else all of them, as the probe would have tried them.
    pub(crate) fn probe_set(&mut self) -> Option<(usize, Vec<String>)> {
        let (step, seen) = self.probe_unblocked.clone()?;
        let set = match seen {
            ProbeUnblocked::Set(set) => set,
            ProbeUnblocked::Together { calls, candidates } => {
                let alone = candidates
                    .iter()
                    .find(|c| self.unblocks(&calls, std::slice::from_ref(c)) == Some(true))
                    .cloned();
                alone.map_or(candidates, |c| vec![c])
            }
        };
        self.probe_unblocked = Some((step, ProbeUnblocked::Set(set.clone())));
        Some((step, set))
    }

    /// Whether some call succeeds with `objects` out of the way; `None` when the samplers
    /// cannot take them out.
    pub(crate) fn unblocks(
        &mut self,
        calls: &[FailedCall<S::State>],
        objects: &[String],
    ) -> Option<bool> {
        for call in calls {
            if self.call_unblocks(call, objects)? {
                return Some(true);
            }
        }
        Some(false)
    }

    /// Whether `call` succeeds with `objects` out of the way, remembered per call, state and
    /// objects: its re-runs are seeded from exactly those (and the solve's seed), so asking
    /// again (the give-up probe, then the blame test, then the arm swap's) would draw the very
    /// same samples to the same end.
    fn call_unblocks(&mut self, call: &FailedCall<S::State>, objects: &[String]) -> Option<bool> {
        let runs = call.calls.clamp(1, RERUNS);
        let key = (
            call.stream,
            call.args.clone(),
            self.samplers.digest(&call.state),
            runs,
            objects.to_vec(),
        );
        if let Some(&known) = self.reruns.get(&key) {
            return Some(known);
        }
        let mut state = call.state.clone();
        for o in objects {
            state = self.samplers.without(&state, o)?;
        }
        let name = self.streams[call.stream].name.clone();
        for attempt in 0..runs {
            if self.out_of_budget() {
                // Cut short, not answered: not remembered.
                return Some(false);
            }
            let mut h = std::collections::hash_map::DefaultHasher::new();
            (
                call.stream,
                &call.args,
                objects,
                attempt,
                self.settings.seed,
            )
                .hash(&mut h);
            let mut rng = ChaCha8Rng::seed_from_u64(h.finish());
            self.stats.samples += 1;
            self.stats.confirm_samples += 1;
            let inputs = materialise(self.opt, &self.values, &call.args);
            if self
                .samplers
                .sample(&name, &inputs, &state, attempt, &mut rng)
                .is_ok()
            {
                self.reruns.insert(key, true);
                return Some(true);
            }
        }
        self.reruns.insert(key, false);
        Some(false)
    }
}
