//! Giving up a skeleton early when a step is blocked by something the skeleton never moves.
//!
//! A skeleton that picks the chicken leg without opening the fridge first is doomed: every
//! stance search for the pick runs dry, blocked by the closed door. The depth-first search
//! does not know that: a fluent sampler's failure rests on the whole state before its step, so
//! it backtracks over every earlier choice (where the lid went, where the robot stood) and
//! runs the same dry searches again in each new state until the skeleton's sample budget is
//! spent, which is most of a compound subgoal's time. Yet no earlier choice of this skeleton
//! can move the door, and the failure's learning (a blocker precondition) removes the skeleton
//! whatever the search does after.
//!
//! So once a step's fluent sampler has run dry in a second state, the objects it collided
//! with that no earlier step of the skeleton acts on are put to the blame test of
//! [`Refiner::confirm`]: the failed calls are re-run with the objects out of the way (all
//! together, then each alone). When that unblocks the step, the skeleton is given up at once,
//! with that failure as its deepest (PDDLStream's adaptive idea: fail a stream fast, learn,
//! move on), and the unblocking set is kept for the blame test that follows
//! ([`Refiner::confirm`]). When nothing does, the probe is repeated with the objects that
//! earlier steps move (a lid set down in front of the cabinet) out of the way as well: a
//! candidate that unblocks the step only then blocks it wherever those go. The first state
//! is always searched in full (every grasp, every stance), so a marginal stance that one grasp
//! finds is still found.

use std::collections::BTreeSet;

use pddl::GroundTask;

use super::search::Search;
use super::{FailedCall, ProbeUnblocked, Refiner};
use crate::samplers::{Samplers, StreamFailure};

/// Distinct states a step's fluent samplers must run dry in before the step is probed.
const DRY_STATES: usize = 2;

impl<S: Samplers> Refiner<'_, S> {
    /// Notes that a fluent sampler of step `owner` ran dry in the state with `digest`, with
    /// the objects of `failure` in its way; returns true when the skeleton should be given up:
    /// an object no step before `owner` acts on is confirmed to block it.
    pub(super) fn blocked_for_good(
        &mut self,
        ground: &GroundTask,
        search: &mut Search<'_, S::State>,
        owner: usize,
        digest: u64,
        failure: &StreamFailure,
    ) -> bool {
        if !self.settings.give_up_blocked || failure.collided.is_empty() {
            return false;
        }
        let seen = search.dry_states.entry(owner).or_default();
        if !seen.contains(&digest) {
            seen.push(digest);
        }
        tracing::trace!(step = owner, states = seen.len(), "dry fluent sampler");
        if seen.len() < DRY_STATES || search.probed.contains(&owner) {
            return false;
        }
        let calls: Vec<FailedCall<S::State>> = self
            .failed_calls
            .iter()
            .filter(|c| c.step == owner)
            .cloned()
            .collect();
        search.probed.insert(owner);
        // What the steps up to and including `owner` act on: an earlier step may move it (a
        // re-sampled choice could then help), and the step's own objects are not blockers.
        let acted: BTreeSet<&str> = search.plan[..=owner]
            .iter()
            .flat_map(|&op| ground.ops[op as usize].args.iter())
            .map(|&g| ground.objects[g as usize].as_str())
            .collect();
        let candidates: Vec<String> = failure
            .collided
            .keys()
            .filter(|n| !acted.contains(n.as_str()))
            .cloned()
            .collect();
        tracing::trace!(step = owner, calls = calls.len(), ?candidates, "probing");
        // Two doors of one cabinet may each be enough to block the step (as in `confirm`), so
        // all candidates are taken out together first: when that frees the step the skeleton
        // is given up without the dry re-runs of each alone (which one alone frees it is
        // asked only if the blame test needs it, `Refiner::probe_set`). Every re-run is
        // seeded from its call and objects, so the order changes no answer, only the work.
        if candidates.len() > 1 && self.unblocks(&calls, &candidates) == Some(true) {
            tracing::debug!(
                step = owner,
                blockers = ?candidates,
                "giving the skeleton up: blocked by objects it does not move"
            );
            self.probe_unblocked = Some((owner, ProbeUnblocked::Together { calls, candidates }));
            return true;
        }
        for c in &candidates {
            if self.unblocks(&calls, std::slice::from_ref(c)) == Some(true) {
                self.probe_unblocked = Some((owner, ProbeUnblocked::Set(vec![c.clone()])));
                tracing::debug!(
                    step = owner,
                    blocker = %c,
                    "giving the skeleton up: blocked by an object it does not move"
                );
                return true;
            }
        }
        self.blocked_past_moved(ground, search, owner, &calls, failure, &candidates)
    }

    /// The probe again with what earlier steps move out of the way too.
    ///
    /// A lid this skeleton sets down in front of the cabinet shares the blame with the closed
    /// doors: with the lid where the failed calls saw it, opening a door alone does not
    /// help, so the probe above finds nothing and the search tries every other place for
    /// the lid, each running the whole dry stance search again (hundreds of samples). When
    /// the step stays blocked with those moved objects gone but is freed with a candidate
    /// gone as well, no choice of theirs can help: the candidate blocks whatever they do.
    fn blocked_past_moved(
        &mut self,
        ground: &GroundTask,
        search: &Search<'_, S::State>,
        owner: usize,
        calls: &[FailedCall<S::State>],
        failure: &StreamFailure,
        candidates: &[String],
    ) -> bool {
        let own: BTreeSet<&str> = ground.ops[search.plan[owner] as usize]
            .args
            .iter()
            .map(|&g| ground.objects[g as usize].as_str())
            .collect();
        let moved: Vec<String> = failure
            .collided
            .keys()
            .filter(|n| !own.contains(n.as_str()) && !candidates.contains(n))
            .cloned()
            .collect();
        if moved.is_empty() || candidates.is_empty() {
            return false;
        }
        let with = |c: &String| -> Vec<String> { moved.iter().chain([c]).cloned().collect() };
        // One candidate at a time (with everything taken out at once, the other shaker and the
        // knobs too, the re-runs were seen to fail where one door did not), and the moved
        // objects alone only once one unblocks: a step that is merely hard costs one set of
        // re-runs per candidate.
        let Some(blocker) = candidates
            .iter()
            .find(|c| self.unblocks(calls, &with(c)) == Some(true))
            .cloned()
        else {
            return false;
        };
        if self.unblocks(calls, &moved) != Some(false) {
            return false;
        }
        tracing::debug!(step = owner, %blocker, ?moved,
            "giving the skeleton up: blocked by an object it does not move, past those it moves");
        self.probe_unblocked = Some((owner, ProbeUnblocked::Set(vec![blocker])));
        true
    }
}
