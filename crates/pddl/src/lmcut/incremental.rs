//! Incremental LM-cut (Pommerening & Helmert, ICAPS 2013): a successor starts from its
//! parent's cuts that the step taken does not hold.
//!
//! Such a cut stays a landmark of the successor (a relaxed plan from there, prefixed with
//! the step, is one from the parent, and it holds an operator of the cut other than the
//! step), and the kept cuts with their costs are a cost partitioning, so taking their costs
//! off the operators and running the usual cut rounds on what is left gives an admissible
//! estimate of at least the kept sum, usually in a few rounds instead of one per cut.
//! It is a different estimate from [`LmCut::eval`]'s (higher or lower).

use super::LmCut;

impl LmCut {
    /// The cuts of the last evaluation, as `[cost, n, op_1 .. op_n]` runs (LM-cut operators),
    /// for [`LmCut::eval_from`] of a successor.
    pub fn cuts(&self) -> &[u32] {
        &self.cuts
    }

    /// The incremental LM-cut estimate of `state`, reached from a state whose cuts were
    /// `parent_cuts` (from [`LmCut::cuts`]) by ground operator `op`.
    pub fn eval_from(&mut self, state: &[u64], parent_cuts: &[u32], op: u32) -> u32 {
        self.start_eval(state);
        let mut h = 0u32;
        let mut i = 0;
        while i + 2 <= parent_cuts.len() {
            let (m, n) = (parent_cuts[i], parent_cuts[i + 1] as usize);
            let Some(ops) = parent_cuts.get(i + 2..i + 2 + n) else {
                break;
            };
            i += 2 + n;
            if ops.iter().any(|&o| self.op_of[o as usize] == op) {
                continue;
            }
            // Never more than an operator's remaining cost: the parent's cuts partitioned
            // the same base costs.
            if ops.iter().any(|&o| self.cost[o as usize] < m) {
                continue;
            }
            self.cut.clear();
            self.cut.extend_from_slice(ops);
            self.take_cut(m);
            h = h.saturating_add(m);
        }
        self.cut_rounds(h)
    }
}
