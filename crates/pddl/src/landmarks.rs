//! Fact landmarks and a landmark-count heuristic, a light version of LAMA's: landmarks are
//! the goal atoms and, back-chained from them, atoms every achiever of a landmark requires
//! (Zhu and Givan style, without disjunctive landmarks). The count is path-dependent: a state
//! carries the set of landmarks reached on the path to it.

use crate::ground::GroundTask;
use crate::state::test;

/// Cap on landmarks, keeping per-state bitsets small on very large tasks.
const MAX_LANDMARKS: usize = 4096;

/// Landmarks of a task, with the "needed before" orderings found by back-chaining.
#[derive(Debug, Clone)]
pub struct Landmarks {
    /// The atom of each landmark.
    atoms: Vec<u32>,
    /// Landmark index of each atom, or `u32::MAX`.
    index: Vec<u32>,
    /// Whether the landmark is a goal atom.
    goal: Vec<bool>,
    /// For each landmark, the landmarks that must hold just before it is achieved.
    before: Vec<Vec<u32>>,
}

impl Landmarks {
    /// Finds the landmarks of `task`.
    pub fn new(task: &GroundTask) -> Self {
        let n = task.atoms.len();
        let mut achievers: Vec<Vec<(u32, bool)>> = vec![Vec::new(); n];
        for (i, op) in task.ops.iter().enumerate() {
            for &a in &op.add {
                achievers[a as usize].push((i as u32, false));
            }
            for c in op.cond.iter().filter(|c| c.add) {
                achievers[c.atom as usize].push((i as u32, true));
            }
        }
        let mut axiom_achievers: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (i, ax) in task.axioms.iter().enumerate() {
            axiom_achievers[ax.head as usize].push(i as u32);
        }
        let mut lm = Landmarks {
            atoms: Vec::new(),
            index: vec![u32::MAX; n],
            goal: Vec::new(),
            before: Vec::new(),
        };
        let mut queue = Vec::new();
        for &g in &task.goal_pos {
            lm.add(g, true, &mut queue);
        }
        let mut head = 0;
        while head < queue.len() && lm.atoms.len() < MAX_LANDMARKS {
            let l = queue[head];
            head += 1;
            let atom = lm.atoms[l as usize];
            if test(&task.init, atom) {
                continue;
            }
            // Conditions shared by every achiever of the landmark.
            let mut shared: Option<Vec<u32>> = None;
            let meet = |conds: Vec<u32>, shared: &mut Option<Vec<u32>>| {
                *shared = Some(match shared.take() {
                    None => conds,
                    Some(s) => s.into_iter().filter(|a| conds.contains(a)).collect(),
                });
            };
            for &(o, conditional) in &achievers[atom as usize] {
                let op = &task.ops[o as usize];
                let mut conds = op.pre_pos.clone();
                if conditional {
                    // Only the conditions common to all its effects on this atom.
                    let mut common: Option<Vec<u32>> = None;
                    for c in op.cond.iter().filter(|c| c.add && c.atom == atom) {
                        meet(c.pos.clone(), &mut common);
                    }
                    conds.extend(common.unwrap_or_default());
                }
                meet(conds, &mut shared);
            }
            for &ax in &axiom_achievers[atom as usize] {
                meet(task.axioms[ax as usize].pos.clone(), &mut shared);
            }
            for p in shared.unwrap_or_default() {
                if p != atom {
                    let pl = lm.add(p, false, &mut queue);
                    if !lm.before[l as usize].contains(&pl) {
                        lm.before[l as usize].push(pl);
                    }
                }
            }
        }
        lm
    }

    fn add(&mut self, atom: u32, goal: bool, queue: &mut Vec<u32>) -> u32 {
        let i = self.index[atom as usize];
        if i != u32::MAX {
            self.goal[i as usize] |= goal;
            return i;
        }
        let i = self.atoms.len() as u32;
        self.atoms.push(atom);
        self.goal.push(goal);
        self.before.push(Vec::new());
        self.index[atom as usize] = i;
        queue.push(i);
        i
    }

    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.atoms.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.atoms.is_empty()
    }

    /// Words of a reached-set bitset.
    pub fn words(&self) -> usize {
        self.atoms.len().div_ceil(64).max(1)
    }

    /// Adds the landmarks true in `state` to `reached`.
    pub fn update(&self, state: &[u64], reached: &mut [u64]) {
        for (i, &a) in self.atoms.iter().enumerate() {
            if test(state, a) {
                reached[i / 64] |= 1 << (i % 64);
            }
        }
    }

    /// Landmarks still to achieve: not yet reached, or reached but needed again (a false goal,
    /// or a false landmark required before one not yet reached).
    pub fn count(&self, state: &[u64], reached: &[u64]) -> u32 {
        let is = |r: &[u64], i: usize| (r[i / 64] >> (i % 64)) & 1 == 1;
        let mut h = 0u32;
        let mut again = vec![false; 0];
        for i in 0..self.atoms.len() {
            if !is(reached, i) {
                h += 1;
                for &b in &self.before[i] {
                    let b = b as usize;
                    if is(reached, b) && !test(state, self.atoms[b]) {
                        if again.is_empty() {
                            again = vec![false; self.atoms.len()];
                        }
                        again[b] = true;
                    }
                }
            } else if self.goal[i] && !test(state, self.atoms[i]) {
                h += 1;
            }
        }
        for (i, &a) in again.iter().enumerate() {
            // A false goal was counted above already.
            if a && (!self.goal[i] || test(state, self.atoms[i])) {
                h += 1;
            }
        }
        h
    }
}
