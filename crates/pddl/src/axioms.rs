//! Stratified evaluation of ground axioms: stratum by stratum, a counter per axiom of its
//! unsatisfied same-stratum conditions; conditions on fluents and lower strata (negated ones
//! included) are final when a stratum starts, which is what PDDL's semantics requires.

use crate::ground::GroundAxiom;
use crate::state::{clear, set, test};

/// Precomputed watch lists for evaluating axioms in a state.
#[derive(Debug, Clone, Default)]
pub struct AxiomLayers {
    num_fluents: usize,
    num_atoms: usize,
    strata: Vec<std::ops::Range<usize>>,
    /// Per axiom: its positive conditions in its own stratum.
    same: Vec<Vec<u32>>,
    /// Per axiom: conditions outside its stratum (positive, negative).
    other_pos: Vec<Vec<u32>>,
    /// Per atom: axioms of the atom's stratum that have it as a positive condition.
    watchers: Vec<Vec<u32>>,
    counter: Vec<u32>,
    queue: Vec<u32>,
}

impl AxiomLayers {
    /// Prepares evaluation for `axioms`, which are sorted by stratum as given by `strata`.
    pub fn new(
        num_atoms: usize,
        num_fluents: usize,
        axioms: &[GroundAxiom],
        strata: &[std::ops::Range<usize>],
    ) -> Self {
        let mut stratum_of_atom = vec![usize::MAX; num_atoms];
        for (k, r) in strata.iter().enumerate() {
            for ax in &axioms[r.clone()] {
                stratum_of_atom[ax.head as usize] = k;
            }
        }
        let mut same = vec![Vec::new(); axioms.len()];
        let mut other_pos = vec![Vec::new(); axioms.len()];
        let mut watchers = vec![Vec::new(); num_atoms];
        for (k, r) in strata.iter().enumerate() {
            for i in r.clone() {
                for &p in &axioms[i].pos {
                    if stratum_of_atom[p as usize] == k {
                        same[i].push(p);
                        watchers[p as usize].push(i as u32);
                    } else {
                        other_pos[i].push(p);
                    }
                }
            }
        }
        AxiomLayers {
            num_fluents,
            num_atoms,
            strata: strata.to_vec(),
            same,
            other_pos,
            watchers,
            counter: vec![0; axioms.len()],
            queue: Vec::new(),
        }
    }

    /// Whether there are axioms at all.
    pub fn is_empty(&self) -> bool {
        self.same.is_empty()
    }

    /// Recomputes every derived atom of `state` from its fluent atoms.
    pub fn evaluate(&mut self, axioms: &[GroundAxiom], state: &mut [u64]) {
        if self.same.is_empty() {
            return;
        }
        for a in self.num_fluents..self.num_atoms {
            clear(state, a as u32);
        }
        for r in &self.strata {
            self.queue.clear();
            for i in r.clone() {
                let ax = &axioms[i];
                let ok = self.other_pos[i].iter().all(|&p| test(state, p))
                    && ax.neg.iter().all(|&n| !test(state, n));
                if !ok {
                    self.counter[i] = u32::MAX;
                    continue;
                }
                self.counter[i] = self.same[i].len() as u32;
                if self.counter[i] == 0 && !test(state, ax.head) {
                    set(state, ax.head);
                    self.queue.push(ax.head);
                }
            }
            while let Some(a) = self.queue.pop() {
                for &i in &self.watchers[a as usize] {
                    let c = &mut self.counter[i as usize];
                    if *c == u32::MAX || *c == 0 {
                        continue;
                    }
                    *c -= 1;
                    let head = axioms[i as usize].head;
                    if *c == 0 && !test(state, head) {
                        set(state, head);
                        self.queue.push(head);
                    }
                }
            }
        }
    }
}
