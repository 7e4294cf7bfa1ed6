//! The deterministic portfolio: one subproblem attempt runs in several slots at once, slot `i`
//! with seed [`slot_seed`]`(job seed, i)`, and the answer is the solution of the LOWEST slot
//! that succeeds. A higher slot that succeeds first waits for every lower one still running; a
//! lower success cancels every higher slot. So the outcome depends on the seeds alone, never on
//! which worker was faster: a replay is identical, and a slot whose worker died is re-sent to
//! another worker with the same seed and gives the same answer.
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
    /// Sent to a worker.
    Running(String),
    /// Succeeded.
    Solved(S),
    /// Failed.
    Failed(F),
    /// Cancelled because a lower slot succeeded.
    Cancelled,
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
}

impl<S: Clone, F: Clone> Portfolio<S, F> {
    /// A job of `slots` slots over the live `workers`; returns the sends to make now.
    pub fn start(slots: u32, workers: &BTreeSet<String>) -> (Self, Vec<Action>) {
        let mut p = Portfolio {
            slots: vec![Slot::Waiting; slots.max(1) as usize],
            workers: workers.clone(),
            cancelled_from: None,
        };
        let actions = p.assign_waiting();
        (p, actions)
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
        let i = slot as usize;
        if !matches!(self.slots.get(i), Some(Slot::Running(_) | Slot::Waiting)) {
            return Vec::new();
        }
        self.slots[i] = Slot::Solved(solution);
        let from = slot + 1;
        let mut actions = Vec::new();
        if (from as usize) < self.slots.len() && self.cancelled_from.is_none_or(|c| from < c) {
            for s in &mut self.slots[from as usize..] {
                if matches!(s, Slot::Running(_) | Slot::Waiting) {
                    *s = Slot::Cancelled;
                }
            }
            self.cancelled_from = Some(from);
            actions.push(Action::Cancel { from_slot: from });
        }
        actions
    }

    /// Slot `slot` failed.
    pub fn failed(&mut self, slot: u32, failure: F) {
        let i = slot as usize;
        if matches!(self.slots.get(i), Some(Slot::Running(_) | Slot::Waiting)) {
            self.slots[i] = Slot::Failed(failure);
        }
    }

    /// The outcome, once it no longer depends on a running slot.
    pub fn decision(&self) -> Option<Decision<S, F>> {
        let mut failures = Vec::new();
        for (i, s) in self.slots.iter().enumerate() {
            match s {
                Slot::Solved(x) => return Some(Decision::Solved(i as u32, x.clone())),
                Slot::Failed(f) => failures.push(f.clone()),
                Slot::Running(_) | Slot::Waiting => return None,
                // Only slots above a success are cancelled, and that success comes first.
                Slot::Cancelled => {}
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
mod tests {
    use super::*;

    fn workers(names: &[&str]) -> BTreeSet<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    fn sends(a: &[Action]) -> Vec<(u32, String)> {
        a.iter()
            .filter_map(|a| match a {
                Action::Send { slot, worker } => Some((*slot, worker.clone())),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn slot_zero_keeps_the_seed_and_others_differ() {
        assert_eq!(slot_seed(42, 0), 42);
        let s: BTreeSet<u64> = (0..16).map(|i| slot_seed(42, i)).collect();
        assert_eq!(s.len(), 16);
    }

    #[test]
    fn a_higher_success_waits_for_lower_slots() {
        let (mut p, a) = Portfolio::<&str, &str>::start(3, &workers(&["a", "b", "c"]));
        assert_eq!(sends(&a).len(), 3);
        assert_eq!(p.solved(2, "two"), vec![]);
        assert_eq!(p.decision(), None, "slots 0 and 1 still run");
        p.failed(0, "f0");
        assert_eq!(p.decision(), None);
        assert_eq!(p.solved(1, "one"), vec![Action::Cancel { from_slot: 2 }]);
        assert_eq!(p.decision(), Some(Decision::Solved(1, "one")));
    }

    #[test]
    fn a_lower_success_cancels_the_rest_and_decides() {
        let (mut p, _) = Portfolio::<&str, &str>::start(4, &workers(&["a", "b"]));
        assert_eq!(p.solved(0, "zero"), vec![Action::Cancel { from_slot: 1 }]);
        assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
        // Late results of cancelled slots change nothing.
        p.failed(1, "late");
        assert_eq!(p.solved(3, "late"), vec![]);
        assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
    }

    #[test]
    fn all_failures_come_back_in_slot_order() {
        let (mut p, _) = Portfolio::<&str, &str>::start(2, &workers(&["a"]));
        p.failed(1, "f1");
        p.failed(0, "f0");
        assert_eq!(p.decision(), Some(Decision::Failed(vec!["f0", "f1"])));
    }

    #[test]
    fn a_dead_workers_slots_go_to_another_and_the_result_is_the_same() {
        let (mut p, a) = Portfolio::<&str, &str>::start(2, &workers(&["a", "b"]));
        assert_eq!(sends(&a), vec![(0, "a".into()), (1, "b".into())]);
        let again = p.worker_left("a");
        assert_eq!(sends(&again), vec![(0, "b".into())]);
        p.failed(1, "f1");
        p.solved(0, "zero");
        assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
    }

    #[test]
    fn slots_wait_for_a_worker_when_none_is_alive() {
        let (mut p, a) = Portfolio::<&str, &str>::start(2, &workers(&[]));
        assert!(a.is_empty() && p.starved());
        let a = p.worker_joined("x");
        assert_eq!(sends(&a), vec![(0, "x".into()), (1, "x".into())]);
        assert!(!p.starved());
    }
}
