//! The deterministic portfolio: one subproblem attempt runs in several slots at once, slot `i`
//! with seed [`slot_seed`]`(job seed, i)`, and the answer is the solution of the LOWEST slot
//! that succeeds. A higher slot that succeeds first waits for every lower one still running; a
//! lower success cancels every higher slot. So the outcome depends on the seeds alone, never on
//! which worker was faster: a replay is identical, and a slot whose worker died is re-sent to
//! another worker with the same seed and gives the same answer.
//!
//! Split mode ([`Portfolio::start_split`]) also shares the first round of skeletons among the
//! slots (`tamp::Share`): slot `i` of `n` refines the first-round positions `i, i + n, …` first.
//! A solution found in a share ranks by its first-round position, ahead of every solution found
//! after the first round (those rank by slot, as in the plain portfolio); the answer is the
//! best-ranked solution once no running slot can still produce a better one — known from the
//! slots' `share-failed` and `share-done` beats. Still a function of the seeds alone, and a
//! subgoal whose first skeleton fails gets its second one refined at the same time.
//!
//! Hedged mode ([`Portfolio::start_hedged`]) sends slot 0 alone and holds the others back until
//! the manager releases them ([`Portfolio::release`]): after a delay, or at once when slot 0
//! stops being on track ([`Portfolio::release_due`]: it finished without deciding, or failed a
//! skeleton of its share). The rules of the answer are the same, so it is still a function of
//! the seeds alone; only when the higher slots start changes. Why: with the lowest successful
//! slot winning, a higher slot changes the answer only when slot 0 fails (or, split, when the
//! first skeleton fails), yet it runs on every job; where the workers share the machine's cores
//! with each other and with the manager and executor, that work slows slot 0 (the tail-at-scale
//! "hedged request": ask a second server only once the first is late).
//!
//! [`Portfolio`] is the manager's side as a plain state machine: events in (a result, a worker
//! joining or leaving), actions out (send a slot to a worker, cancel slots, the decision).

use std::collections::{BTreeMap, BTreeSet};

/// The seed of portfolio slot `slot` of a job seeded `seed`. Slot 0 is the job's own seed, so a
/// one-worker pipeline plans exactly like `vlm-tamp run --in-process`.
pub fn slot_seed(seed: u64, slot: u32) -> u64 {
    if slot == 0 {
        return seed;
    }
    // SplitMix64 finaliser: neighbouring slots get unrelated seeds.
    let mut z = seed ^ u64::from(slot).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Where one slot stands.
#[derive(Debug, Clone, PartialEq)]
enum Slot<S, F> {
    /// Not sent yet: no worker alive.
    Waiting,
    /// Not sent yet: held back until slot 0 is late or off track (hedged mode).
    Held,
    /// Sent to a worker.
    Running(String),
    /// Succeeded, with the solution's rank.
    Solved(S, Rank),
    /// Failed.
    Failed(F),
    /// Cancelled because a lower slot succeeded.
    Cancelled,
}

/// How good a solution is, lower first: `(0, position)` when found in a share of the first
/// round, `(1, slot)` otherwise.
type Rank = (u8, usize);

/// How far a slot got through its share of the first round (split mode).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct ShareProgress {
    /// The last own first-round position known to have failed.
    failed: Option<usize>,
    /// The share is over (no own first-round skeleton was refined).
    done: bool,
}

/// What the manager must do next.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Send slot `slot` to worker `worker`.
    Send {
        /// The slot.
        slot: u32,
        /// The worker.
        worker: String,
    },
    /// Cancel every slot from `from_slot` up.
    Cancel {
        /// The lowest slot cancelled.
        from_slot: u32,
    },
}

/// The outcome of a job.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision<S, F> {
    /// The lowest successful slot and its solution.
    Solved(u32, S),
    /// Every slot failed: their failures in slot order.
    Failed(Vec<F>),
}

/// One job's slots and the workers that can run them.
#[derive(Debug, Clone)]
pub struct Portfolio<S, F> {
    slots: Vec<Slot<S, F>>,
    workers: BTreeSet<String>,
    cancelled_from: Option<u32>,
    /// Split mode: each slot's progress through its share.
    shares: Option<Vec<ShareProgress>>,
}

impl<S: Clone, F: Clone> Portfolio<S, F> {
    /// A job of `slots` slots over the live `workers`; returns the sends to make now.
    pub fn start(slots: u32, workers: &BTreeSet<String>) -> (Self, Vec<Action>) {
        Self::open(slots, workers, false, false)
    }

    /// A hedged job: like [`Portfolio::start`] (or [`Portfolio::start_split`] when `split`),
    /// but only slot 0 is sent; the others wait for [`Portfolio::release`].
    pub fn start_hedged(
        slots: u32,
        workers: &BTreeSet<String>,
        split: bool,
    ) -> (Self, Vec<Action>) {
        Self::open(slots, workers, split, true)
    }

    fn open(
        slots: u32,
        workers: &BTreeSet<String>,
        split: bool,
        hedged: bool,
    ) -> (Self, Vec<Action>) {
        let n = slots.max(1) as usize;
        let mut p = Portfolio {
            slots: (0..n)
                .map(|i| {
                    if hedged && i > 0 {
                        Slot::Held
                    } else {
                        Slot::Waiting
                    }
                })
                .collect(),
            workers: workers.clone(),
            cancelled_from: None,
            shares: (split && n > 1).then(|| vec![ShareProgress::default(); n]),
        };
        let actions = p.assign_waiting();
        (p, actions)
    }

    /// Whether some slot is still held back.
    pub fn has_held(&self) -> bool {
        self.slots.iter().any(|s| matches!(s, Slot::Held))
    }

    /// Whether the held slots should start now, before their delay: slot 0 finished without a
    /// decision, or (split) failed a skeleton of its share, whose next one is another slot's.
    pub fn release_due(&self) -> bool {
        if !self.has_held() {
            return false;
        }
        let finished = !matches!(self.slots[0], Slot::Running(_) | Slot::Waiting);
        let off_track = self
            .shares
            .as_ref()
            .is_some_and(|s| s[0].failed.is_some() || s[0].done);
        finished || off_track
    }

    /// Sends the held slots.
    pub fn release(&mut self) -> Vec<Action> {
        for s in &mut self.slots {
            if matches!(s, Slot::Held) {
                *s = Slot::Waiting;
            }
        }
        self.assign_waiting()
    }

    /// A split job: like [`Portfolio::start`], and the first round of skeletons is shared.
    pub fn start_split(slots: u32, workers: &BTreeSet<String>) -> (Self, Vec<Action>) {
        Self::open(slots, workers, true, false)
    }

    /// Whether the first round is shared.
    pub fn is_split(&self) -> bool {
        self.shares.is_some()
    }

    /// The best rank slot `i` may still produce, if it has not finished.
    fn possible(&self, i: usize) -> Option<Rank> {
        if !matches!(self.slots[i], Slot::Running(_) | Slot::Waiting | Slot::Held) {
            return None;
        }
        let n = self.slots.len();
        match self.shares.as_ref().map(|s| s[i]) {
            Some(ShareProgress {
                done: false,
                failed,
            }) => Some((0, failed.map_or(i, |p| p + n))),
            _ => Some((1, i)),
        }
    }

    /// The best solution so far: its rank and slot.
    fn best(&self) -> Option<(Rank, usize)> {
        self.slots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| match s {
                Slot::Solved(_, r) => Some((*r, i)),
                _ => None,
            })
            .min()
    }

    /// Cancels the unfinished slots that can no longer beat the best solution: every slot from
    /// the one above the highest that still can (Cancel messages cancel a slot and all above).
    fn cancels(&mut self) -> Vec<Action> {
        let Some((best, _)) = self.best() else {
            return Vec::new();
        };
        let above_contenders = (0..self.slots.len())
            .filter(|&i| self.possible(i).is_some_and(|r| r < best))
            .max()
            .map_or(0, |i| i + 1);
        // Nothing to cancel below the lowest unfinished slot.
        let Some(from) = (above_contenders..self.slots.len()).find(|&i| self.possible(i).is_some())
        else {
            return Vec::new();
        };
        if self.cancelled_from.is_some_and(|c| c as usize <= from) {
            return Vec::new();
        }
        // A held slot was never sent: it is dropped without telling any worker.
        let mut sent = false;
        for s in &mut self.slots[from..] {
            match s {
                Slot::Running(_) | Slot::Waiting => {
                    sent = true;
                    *s = Slot::Cancelled;
                }
                Slot::Held => *s = Slot::Cancelled,
                _ => {}
            }
        }
        if !sent {
            return Vec::new();
        }
        self.cancelled_from = Some(from as u32);
        vec![Action::Cancel {
            from_slot: from as u32,
        }]
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Always false: a portfolio has at least one slot.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Slots sent to each worker and not finished.
    fn load(&self) -> BTreeMap<&str, usize> {
        let mut load: BTreeMap<&str, usize> =
            self.workers.iter().map(|w| (w.as_str(), 0)).collect();
        for s in &self.slots {
            if let Slot::Running(w) = s
                && let Some(n) = load.get_mut(w.as_str())
            {
                *n += 1;
            }
        }
        load
    }

    /// Sends every waiting slot: slot i to the i-th live worker when it is free, else to the
    /// least loaded one (ties by name), so slots spread evenly and deterministically.
    fn assign_waiting(&mut self) -> Vec<Action> {
        let mut actions = Vec::new();
        if self.workers.is_empty() {
            return actions;
        }
        let names: Vec<String> = self.workers.iter().cloned().collect();
        for i in 0..self.slots.len() {
            if !matches!(self.slots[i], Slot::Waiting) {
                continue;
            }
            let load = self.load();
            let preferred = &names[i % names.len()];
            let min = load.values().copied().min().unwrap_or(0);
            let worker = if load.get(preferred.as_str()).copied() == Some(min) {
                preferred.clone()
            } else {
                load.iter()
                    .find(|(_, n)| **n == min)
                    .map(|(w, _)| (*w).to_string())
                    .unwrap_or_else(|| preferred.clone())
            };
            self.slots[i] = Slot::Running(worker.clone());
            actions.push(Action::Send {
                slot: i as u32,
                worker,
            });
        }
        actions
    }

    /// A worker appeared: waiting slots go to it.
    pub fn worker_joined(&mut self, name: &str) -> Vec<Action> {
        self.workers.insert(name.to_string());
        self.assign_waiting()
    }

    /// A worker died: its running slots are re-sent (same slot, same seed) to the others.
    pub fn worker_left(&mut self, name: &str) -> Vec<Action> {
        self.workers.remove(name);
        for s in &mut self.slots {
            if matches!(s, Slot::Running(w) if w == name) {
                *s = Slot::Waiting;
            }
        }
        self.assign_waiting()
    }

    /// Slot `slot` succeeded. Returns the cancels to send.
    pub fn solved(&mut self, slot: u32, solution: S) -> Vec<Action> {
        self.solved_at(slot, None, solution)
    }

    /// Slot `slot` succeeded; in split mode `share_position` is the first-round position of
    /// the skeleton when its share found it. Returns the cancels to send.
    pub fn solved_at(
        &mut self,
        slot: u32,
        share_position: Option<usize>,
        solution: S,
    ) -> Vec<Action> {
        let i = slot as usize;
        if !matches!(self.slots.get(i), Some(Slot::Running(_) | Slot::Waiting)) {
            return Vec::new();
        }
        let rank = match share_position {
            Some(p) if self.shares.is_some() => (0, p),
            _ => (1, i),
        };
        self.slots[i] = Slot::Solved(solution, rank);
        self.cancels()
    }

    /// Slot `slot` failed. Returns the cancels to send.
    pub fn failed(&mut self, slot: u32, failure: F) -> Vec<Action> {
        let i = slot as usize;
        if matches!(self.slots.get(i), Some(Slot::Running(_) | Slot::Waiting)) {
            self.slots[i] = Slot::Failed(failure);
        }
        self.cancels()
    }

    /// Split mode: slot `slot` could not refine its first-round skeleton at `position`.
    pub fn share_failed(&mut self, slot: u32, position: usize) -> Vec<Action> {
        if let Some(p) = self.shares.as_mut().and_then(|s| s.get_mut(slot as usize))
            && p.failed.is_none_or(|f| position > f)
        {
            p.failed = Some(position);
        }
        self.cancels()
    }

    /// Split mode: slot `slot` is through its share without a solution.
    pub fn share_done(&mut self, slot: u32) -> Vec<Action> {
        if let Some(p) = self.shares.as_mut().and_then(|s| s.get_mut(slot as usize)) {
            p.done = true;
        }
        self.cancels()
    }

    /// The outcome, once it no longer depends on a running slot.
    pub fn decision(&self) -> Option<Decision<S, F>> {
        if let Some((best, i)) = self.best() {
            if (0..self.slots.len()).any(|j| self.possible(j).is_some_and(|r| r < best)) {
                return None;
            }
            let Slot::Solved(x, _) = &self.slots[i] else {
                return None;
            };
            return Some(Decision::Solved(i as u32, x.clone()));
        }
        let mut failures = Vec::new();
        for s in &self.slots {
            match s {
                Slot::Failed(f) => failures.push(f.clone()),
                Slot::Running(_) | Slot::Waiting | Slot::Held => return None,
                // Only slots that cannot beat a success are cancelled.
                Slot::Solved(..) | Slot::Cancelled => {}
            }
        }
        Some(Decision::Failed(failures))
    }

    /// The worker running `slot`, if any.
    pub fn worker_of(&self, slot: u32) -> Option<&str> {
        match self.slots.get(slot as usize) {
            Some(Slot::Running(w)) => Some(w),
            _ => None,
        }
    }

    /// True when no worker is alive to run a waiting slot.
    pub fn starved(&self) -> bool {
        self.workers.is_empty() && self.slots.iter().any(|s| matches!(s, Slot::Waiting))
    }
}

#[cfg(test)]
mod tests;
