//! Replaying operator sequences on a ground task (for callers outside the search, such as the
//! TAMP solver checking a skeleton against a task whose operators it has constrained).

use super::GroundTask;
use crate::state::State;
use crate::successor::{apply, is_applicable};

impl GroundTask {
    /// The states along `ops` from the initial state (`ops.len() + 1` states, derived atoms
    /// evaluated), or the index of the first operator that is not applicable.
    pub fn replay(&self, ops: &[u32]) -> Result<Vec<State>, usize> {
        let mut axioms = self.axiom_eval.clone();
        let mut states = Vec::with_capacity(ops.len() + 1);
        states.push(self.init.clone());
        let mut next = Vec::new();
        for (i, &op) in ops.iter().enumerate() {
            let cur = &states[states.len() - 1];
            if op as usize >= self.ops.len() || !is_applicable(self, op, cur) {
                return Err(i);
            }
            apply(self, op, cur, &mut next, &mut axioms);
            states.push(std::mem::take(&mut next));
        }
        Ok(states)
    }
}
