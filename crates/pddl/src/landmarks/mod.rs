//! Landmarks and a landmark-count heuristic, a light version of LAMA's: fact and small
//! disjunctive landmarks found by back-chaining from the goals over possible first achievers
//! ([`generate`], RHW-style), with greedy-necessary orderings. The count is path-dependent: a
//! state carries the set of landmarks reached on the path to it.

mod generate;
mod reasonable;

use crate::ground::GroundTask;
use crate::state::test;

/// Cap on landmarks, keeping per-state bitsets small on very large tasks.
const MAX_LANDMARKS: usize = 4096;

/// Landmarks of a task, with the "needed before" orderings found by back-chaining.
#[derive(Debug, Clone)]
pub struct Landmarks {
    /// Atoms of landmark `i`: `atoms[start[i]..start[i + 1]]` (more than one: a disjunction).
    start: Vec<u32>,
    atoms: Vec<u32>,
    /// Whether the landmark is a goal atom.
    goal: Vec<bool>,
    /// For each landmark, the landmarks that must hold just before it is achieved.
    before: Vec<Vec<u32>>,
    /// For each landmark, those it must hold just before (the inverse of `before`).
    gn_children: Vec<Vec<u32>>,
    /// For each landmark, those reasonably ordered before it (achieving it earlier is
    /// wasted: it would have to be achieved again).
    reasonable_parents: Vec<Vec<u32>>,
    /// For each landmark, every landmark ordered before it.
    parents: Vec<Vec<u32>>,
}

impl Landmarks {
    /// Finds the landmarks of `task`.
    pub fn new(task: &GroundTask) -> Self {
        let mut found = generate::find(task, MAX_LANDMARKS);
        reasonable::add_orderings(task, &mut found);
        let mut start = vec![0u32];
        let mut atoms = Vec::new();
        for s in &found.sets {
            atoms.extend_from_slice(s);
            start.push(atoms.len() as u32);
        }
        let n = found.goal.len();
        let mut gn_children = vec![Vec::new(); n];
        for (then, firsts) in found.before.iter().enumerate() {
            for &f in firsts {
                gn_children[f as usize].push(then as u32);
            }
        }
        let mut parents = found.before.clone();
        for (p, r) in parents.iter_mut().zip(&found.reasonable) {
            p.extend(
                r.iter()
                    .filter(|x| !p.contains(x))
                    .copied()
                    .collect::<Vec<_>>(),
            );
        }
        Landmarks {
            start,
            atoms,
            goal: found.goal,
            before: found.before,
            gn_children,
            reasonable_parents: found.reasonable,
            parents,
        }
    }

    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.goal.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.goal.is_empty()
    }

    /// Number of disjunctive landmarks.
    pub fn disjunctive(&self) -> usize {
        self.start.windows(2).filter(|w| w[1] - w[0] > 1).count()
    }

    /// Number of orderings (greedy-necessary, reasonable).
    pub fn orderings(&self) -> (usize, usize) {
        (
            self.before.iter().map(Vec::len).sum(),
            self.reasonable_parents.iter().map(Vec::len).sum(),
        )
    }

    /// Words of a landmark status (past and future bitsets) kept per state.
    pub fn words(&self) -> usize {
        2 * self.half()
    }

    fn half(&self) -> usize {
        self.len().div_ceil(64).max(1)
    }

    fn holds(&self, state: &[u64], i: usize) -> bool {
        self.atoms[self.start[i] as usize..self.start[i + 1] as usize]
            .iter()
            .any(|&a| test(state, a))
    }

    fn truth(&self, state: &[u64]) -> Vec<u64> {
        let mut t = vec![0u64; self.half()];
        for i in 0..self.len() {
            if self.holds(state, i) {
                t[i / 64] |= 1 << (i % 64);
            }
        }
        t
    }

    /// The status of the initial state into `status` ([`Landmarks::words`] words): past
    /// landmarks are those true in it; future, the others and those true but ordered after
    /// a landmark that is not.
    pub fn init(&self, state: &[u64], status: &mut [u64]) {
        let t = self.truth(state);
        let (past, fut) = status.split_at_mut(self.half());
        for i in 0..self.len() {
            if bit(&t, i) {
                set_bit(past, i);
                if self.parents[i].iter().any(|&p| !bit(&t, p as usize)) {
                    set_bit(fut, i);
                }
            } else {
                set_bit(fut, i);
            }
        }
    }

    /// The status of `state`, reached from `parent_state` (status `parent`), into `status`
    /// (as Fast Downward's landmark status manager): a landmark is past once true on the
    /// path; future while not yet achieved after it was last needed: not past, a false goal,
    /// false and greedy-necessarily before a landmark not past, or reasonably after a
    /// landmark not past.
    pub fn progress(
        &self,
        parent: &[u64],
        parent_state: &[u64],
        state: &[u64],
        status: &mut [u64],
    ) {
        let w = self.half();
        let t = self.truth(state);
        let (pp, pf) = parent.split_at(w);
        let (past, fut) = status.split_at_mut(w);
        for k in 0..w {
            past[k] = pp[k] | t[k];
            // Future stays future unless this transition made it true.
            fut[k] = pf[k] & !t[k];
        }
        for i in 0..self.len() {
            if bit(pf, i) && bit(&t, i) && self.holds(parent_state, i) {
                set_bit(fut, i);
            }
        }
        for i in 0..self.len() {
            if bit(fut, i) || bit(&t, i) {
                continue;
            }
            if self.goal[i] || self.gn_children[i].iter().any(|&c| !bit(past, c as usize)) {
                set_bit(fut, i);
            }
        }
        for i in 0..self.len() {
            if self.reasonable_parents[i]
                .iter()
                .any(|&p| !bit(past, p as usize))
            {
                set_bit(fut, i);
            }
        }
    }

    /// Landmarks still to achieve (future) in a status.
    pub fn count(&self, status: &[u64]) -> u32 {
        status[self.half()..].iter().map(|w| w.count_ones()).sum()
    }
}

fn bit(b: &[u64], i: usize) -> bool {
    (b[i / 64] >> (i % 64)) & 1 == 1
}

fn set_bit(b: &mut [u64], i: usize) {
    b[i / 64] |= 1 << (i % 64);
}
