//! The LM-cut heuristic (Helmert & Domshlak 2009): repeatedly find a disjunctive action
//! landmark as the cut between the h_max "goal zone" and the part reachable from the state,
//! add its cheapest cost, and discount the cut. Admissible, usually much stronger than h_max.
//!
//! Defined for tasks without conditional effects and axioms (as in Fast Downward); callers
//! fall back to h_max otherwise. Negative conditions use "not p" propositions as in
//! [`crate::heuristic`].
//!
//! Speed without changing a value: only the part relevant to the goal is kept (`build`), the
//! h_max exploration after a cut resumes where it first differs from the last one, when that
//! keeps most of it (`hmax`), and the cut search walks per-supporter lists of operators
//! instead of every operator of every reached proposition.
//!
//! [`LmCut::eval_from`] is the incremental variant: a successor starts from its parent's
//! cuts that the step taken does not hold (`incremental`).

use crate::heuristic::INF;
use crate::state::test;

mod build;
mod hmax;
mod incremental;
mod queue;
mod small;

/// Compressed rows: `data[start[i]..start[i + 1]]` is row `i`.
#[derive(Debug, Clone, Default)]
struct Rows {
    start: Vec<u32>,
    data: Vec<u32>,
}

impl Rows {
    fn from_lists(lists: &[Vec<u32>]) -> Self {
        let mut start = Vec::with_capacity(lists.len() + 1);
        let mut data = Vec::new();
        start.push(0);
        for l in lists {
            data.extend_from_slice(l);
            start.push(data.len() as u32);
        }
        Rows { start, data }
    }

    /// Row `i` transposed: for each value, the rows holding it.
    fn transpose(&self, values: usize) -> Self {
        let mut lists = vec![Vec::new(); values];
        for i in 0..self.start.len().saturating_sub(1) {
            for &v in self.row(i) {
                lists[v as usize].push(i as u32);
            }
        }
        Rows::from_lists(&lists)
    }

    #[inline]
    fn row(&self, i: usize) -> &[u32] {
        &self.data[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// LM-cut for one ground task.
#[derive(Debug, Clone)]
pub struct LmCut {
    /// Per atom: its proposition, `NONE` when irrelevant to the goal.
    prop_of_atom: Vec<u32>,
    /// Atoms whose "not p" proposition is relevant, with that proposition.
    neg_atoms: Vec<(u32, u32)>,
    /// Always-true proposition (precondition of operators without one).
    top: u32,
    /// The artificial goal proposition.
    goal: u32,
    eff: Rows,
    base: Vec<u32>,
    pre_of: Rows,
    eff_of: Rows,
    // scratch
    cost: Vec<u32>,
    hmax: Vec<u32>,
    unsat: Vec<u32>,
    op_h: Vec<u32>,
    supporter: Vec<u32>,
    /// Per proposition: `UNREACHED`, `BEFORE_ZONE` or `GOAL_ZONE` in the current round.
    status: Vec<u8>,
    /// Propositions whose status was set this round (reset before the next).
    touched: Vec<u32>,
    /// Per LM-cut operator: its ground operator.
    op_of: Vec<u32>,
    /// Per ground operator: the cost the last evaluation's cuts took from it (see
    /// [`LmCut::discount`]).
    discount: Vec<u32>,
    /// Ground operators with a nonzero `discount`.
    discounted: Vec<u32>,
    queue: queue::Queue,
    /// Per LM-cut operator: the last cut round in which it achieved a goal-zone proposition.
    enters: Vec<u32>,
    /// The current cut round (stamps `enters`).
    round: u32,
    /// Per LM-cut operator: its effects as a bit mask, on tasks of at most
    /// [`small::MAX_PROPS`] propositions (empty otherwise).
    eff_mask: Vec<u128>,
    /// Per LM-cut operator: its number of conditions (`unsat` before an exploration).
    pre_len: Vec<u32>,
    /// The largest operator cost (bounds how far back a resumed exploration looks).
    max_cost: u32,
    /// Propositions in the order the last exploration settled them (non-decreasing h_max).
    pop_log: Vec<u32>,
    /// Operators in the order their last condition settled (non-decreasing `op_h`).
    sat_log: Vec<u32>,
    /// Per proposition: the last operator settled with it as supporter (`NONE`: none); per
    /// operator: the one settled before it with the same supporter. Lists are in reverse
    /// settling order, so undoing the latest settlings pops their heads.
    sup_head: Vec<u32>,
    sup_next: Vec<u32>,
    /// Resume h_max after a cut instead of recomputing it (off only to test the two agree).
    resume: bool,
    /// Settled propositions before resumed explorations, and how many of them were kept.
    #[cfg(test)]
    settled_total: u64,
    #[cfg(test)]
    settled_kept: u64,
    stack: Vec<u32>,
    cut: Vec<u32>,
    init: Vec<u32>,
    /// The cuts of the last evaluation, each as `[cost, n, op_1 .. op_n]` (LM-cut operators).
    cuts: Vec<u32>,
}

impl LmCut {
    fn state_props(&mut self, state: &[u64]) {
        self.init.clear();
        self.init.push(self.top);
        let props = &self.prop_of_atom;
        self.init.extend(
            crate::state::ones(state)
                .filter_map(|a| props.get(a as usize).copied())
                .filter(|&p| p != NONE),
        );
        for &(a, p) in &self.neg_atoms {
            if !test(state, a) {
                self.init.push(p);
            }
        }
    }

    /// The LM-cut estimate of `state` ([`INF`] for a dead end).
    pub fn eval(&mut self, state: &[u64]) -> u32 {
        self.start_eval(state);
        self.cut_rounds(0)
    }

    /// Resets the costs, discounts and recorded cuts, and reads `state`'s propositions.
    fn start_eval(&mut self, state: &[u64]) {
        self.cost.copy_from_slice(&self.base);
        for &o in &self.discounted {
            self.discount[o as usize] = 0;
        }
        self.discounted.clear();
        self.cuts.clear();
        self.state_props(state);
    }

    /// Takes `m` from the cost of every operator of `cut` and records the cut.
    fn take_cut(&mut self, m: u32) {
        self.cuts.push(m);
        self.cuts.push(self.cut.len() as u32);
        for i in 0..self.cut.len() {
            let o = self.cut[i];
            self.cuts.push(o);
            self.cost[o as usize] -= m;
            // The artificial goal operator costs 0, so it is never in a cut.
            let g = self.op_of[o as usize] as usize;
            if self.discount[g] == 0 {
                self.discounted.push(g as u32);
            }
            self.discount[g] += m;
        }
    }

    /// LM-cut rounds from the current costs, on top of an estimate `h` already found.
    fn cut_rounds(&mut self, mut h: u32) -> u32 {
        self.compute_hmax();
        self.status.fill(UNREACHED);
        loop {
            let hg = self.hmax[self.goal as usize];
            if hg == INF {
                return INF;
            }
            if hg == 0 {
                return h;
            }
            if self.eff_mask.is_empty() {
                self.mark_goal_zone();
                self.find_cut();
            } else {
                let zone = self.goal_zone_mask();
                self.find_cut_mask(zone);
            }
            let m = self
                .cut
                .iter()
                .map(|&o| self.cost[o as usize])
                .min()
                .unwrap_or(0);
            for &p in &self.touched {
                self.status[p as usize] = UNREACHED;
            }
            self.touched.clear();
            if m == 0 {
                // Cannot happen for a correct cut (zero-cost operators are in the zone).
                return h;
            }
            h = h.saturating_add(m);
            self.take_cut(m);
            // Every h_max event below the cheapest new push of a cut operator repeats.
            let from = self
                .cut
                .iter()
                .map(|&o| self.op_h[o as usize].saturating_add(self.cost[o as usize]))
                .min()
                .unwrap_or(INF);
            // Not Fast Downward's incremental update: it keeps other supporters on ties,
            // which made LM-cut much weaker here (rovers p05: 1.7M instead of 219k states
            // evaluated for top-12). Resuming gives exactly what recomputing would.
            if self.resume {
                self.resume_hmax(from);
            } else {
                self.compute_hmax();
            }
        }
    }

    /// How much of the last estimate lies on cuts holding ground operator `op`. The other
    /// cuts stay landmarks after `op` is applied (a plan from there, prefixed with `op`, is
    /// a plan from the evaluated state), so `estimate - discount(op)` bounds the successor's
    /// cost from below, as in Pommerening & Helmert's incremental LM-cut; it is at least
    /// `estimate - cost(op)` and often the whole estimate.
    pub fn discount(&self, op: u32) -> u32 {
        self.discount[op as usize]
    }

    /// Starts a cut round: `enters` stamps of earlier rounds no longer count.
    fn next_round(&mut self) {
        self.round = self.round.wrapping_add(1);
        if self.round == 0 {
            self.enters.fill(0);
            self.round = 1;
        }
    }

    /// Goal zone: backwards from the goal over zero-cost operators' supporters.
    fn mark_goal_zone(&mut self) {
        self.next_round();
        let LmCut {
            goal,
            status,
            touched,
            stack,
            eff_of,
            unsat,
            cost,
            supporter,
            enters,
            round,
            ..
        } = self;
        status[*goal as usize] = GOAL_ZONE;
        touched.push(*goal);
        stack.clear();
        stack.push(*goal);
        while let Some(p) = stack.pop() {
            let p = p as usize;
            for &o in &eff_of.data[eff_of.start[p] as usize..eff_of.start[p + 1] as usize] {
                let o = o as usize;
                // Every achiever of a zone proposition: the cut search's test.
                enters[o] = *round;
                if unsat[o] != 0 || cost[o] != 0 {
                    continue;
                }
                let s = supporter[o];
                if status[s as usize] != GOAL_ZONE {
                    status[s as usize] = GOAL_ZONE;
                    touched.push(s);
                    stack.push(s);
                }
            }
        }
    }

    /// Forward from the state along supporters, not entering the zone; the operators that
    /// would enter it form the cut (their other effects are not followed, as in Fast
    /// Downward: a smaller reached set gives a smaller cut). The reached set and the cut do
    /// not depend on the order operators are visited in.
    fn find_cut(&mut self) {
        let LmCut {
            stack,
            cut,
            init,
            status,
            touched,
            sup_head,
            sup_next,
            eff,
            enters,
            round,
            ..
        } = self;
        stack.clear();
        cut.clear();
        for &p in init.iter() {
            if status[p as usize] == UNREACHED {
                status[p as usize] = BEFORE_ZONE;
                touched.push(p);
                stack.push(p);
            }
        }
        while let Some(p) = stack.pop() {
            let mut o = sup_head[p as usize];
            while o != NONE {
                let ou = o as usize;
                if enters[ou] == *round {
                    cut.push(o);
                } else {
                    for &e in &eff.data[eff.start[ou] as usize..eff.start[ou + 1] as usize] {
                        if status[e as usize] == UNREACHED {
                            status[e as usize] = BEFORE_ZONE;
                            touched.push(e);
                            stack.push(e);
                        }
                    }
                }
                o = sup_next[ou];
            }
        }
    }
}

/// End of a supporter list.
const NONE: u32 = u32::MAX;
const UNREACHED: u8 = 0;
const BEFORE_ZONE: u8 = 1;
const GOAL_ZONE: u8 = 2;

#[cfg(test)]
mod tests;
