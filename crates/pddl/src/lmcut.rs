//! The LM-cut heuristic (Helmert & Domshlak 2009): repeatedly find a disjunctive action
//! landmark as the cut between the h_max "goal zone" and the part reachable from the state,
//! add its cheapest cost, and discount the cut. Admissible, usually much stronger than h_max.
//!
//! Defined for tasks without conditional effects and axioms (as in Fast Downward); callers
//! fall back to h_max otherwise. Negative conditions use "not p" propositions as in
//! [`crate::heuristic`].

use crate::ground::GroundTask;
use crate::heuristic::{BucketQueue, INF};
use crate::state::test;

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
    num_atoms: u32,
    neg_atoms: Vec<u32>,
    neg_prop: Vec<u32>,
    /// Always-true proposition (precondition of operators without one).
    top: u32,
    /// The artificial goal proposition.
    goal: u32,
    pre: Rows,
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
    queue: BucketQueue,
    stack: Vec<u32>,
    cut: Vec<u32>,
    init: Vec<u32>,
}

impl LmCut {
    /// Builds LM-cut for `task` with operator costs `cost_of`; `None` when the task has
    /// conditional effects or axioms.
    pub fn new(task: &GroundTask, cost_of: impl Fn(u32) -> u32) -> Option<Self> {
        if !task.axioms.is_empty() || task.ops.iter().any(|o| !o.cond.is_empty()) {
            return None;
        }
        let n = task.atoms.len() as u32;
        let mut neg_prop = vec![u32::MAX; n as usize];
        let mut neg_atoms = Vec::new();
        let mut need = |a: u32, neg_prop: &mut Vec<u32>| {
            if neg_prop[a as usize] == u32::MAX {
                neg_prop[a as usize] = n + neg_atoms.len() as u32;
                neg_atoms.push(a);
            }
        };
        for op in &task.ops {
            for &a in &op.pre_neg {
                need(a, &mut neg_prop);
            }
        }
        for &a in &task.goal_neg {
            need(a, &mut neg_prop);
        }
        let top = n + neg_atoms.len() as u32;
        let goal = top + 1;
        let num_props = goal as usize + 1;
        let neg = |a: u32| (neg_prop[a as usize] != u32::MAX).then(|| neg_prop[a as usize]);
        let mut pre = Vec::new();
        let mut eff = Vec::new();
        let mut base = Vec::new();
        let mut op_of = Vec::new();
        for (i, op) in task.ops.iter().enumerate() {
            let mut p: Vec<u32> = op
                .pre_pos
                .iter()
                .copied()
                .chain(op.pre_neg.iter().filter_map(|&a| neg(a)))
                .collect();
            p.sort_unstable();
            p.dedup();
            if p.is_empty() {
                p.push(top);
            }
            let mut e: Vec<u32> = op
                .add
                .iter()
                .copied()
                .chain(op.del.iter().filter_map(|&a| neg(a)))
                .collect();
            e.sort_unstable();
            e.dedup();
            if e.is_empty() {
                continue;
            }
            pre.push(p);
            eff.push(e);
            base.push(cost_of(i as u32));
            op_of.push(i as u32);
        }
        let mut g: Vec<u32> = task.goal_pos.clone();
        g.extend(task.goal_neg.iter().filter_map(|&a| neg(a)));
        if g.is_empty() {
            g.push(top);
        }
        pre.push(g);
        eff.push(vec![goal]);
        base.push(0);
        let nops = pre.len();
        let pre = Rows::from_lists(&pre);
        let eff = Rows::from_lists(&eff);
        let pre_of = pre.transpose(num_props);
        let eff_of = eff.transpose(num_props);
        Some(LmCut {
            num_atoms: n,
            neg_atoms,
            neg_prop,
            top,
            goal,
            pre,
            eff,
            base,
            pre_of,
            eff_of,
            cost: vec![0; nops],
            hmax: vec![INF; num_props],
            unsat: vec![0; nops],
            op_h: vec![0; nops],
            supporter: vec![u32::MAX; nops],
            status: vec![UNREACHED; num_props],
            touched: Vec::new(),
            op_of,
            discount: vec![0; task.ops.len()],
            discounted: Vec::new(),
            queue: BucketQueue::default(),
            stack: Vec::new(),
            cut: Vec::new(),
            init: Vec::new(),
        })
    }

    fn state_props(&mut self, state: &[u64]) {
        self.init.clear();
        self.init.push(self.top);
        self.init
            .extend(crate::state::ones(state).filter(|&a| a < self.num_atoms));
        for &a in &self.neg_atoms {
            if !test(state, a) {
                self.init.push(self.neg_prop[a as usize]);
            }
        }
    }

    /// Lowers the h_max value of `e` to `v` if that is an improvement.
    #[inline]
    fn lower(&mut self, e: usize, v: u32) {
        if v < self.hmax[e] {
            self.hmax[e] = v;
            self.queue.push(v, e as u32);
        }
    }

    /// h_max under the current costs, with each operator's h_max supporter.
    fn compute_hmax(&mut self) {
        self.hmax.fill(INF);
        self.queue.clear();
        for i in 0..self.init.len() {
            let p = self.init[i];
            self.hmax[p as usize] = 0;
            self.queue.push(0, p);
        }
        for i in 0..self.unsat.len() {
            self.unsat[i] = self.pre.start[i + 1] - self.pre.start[i];
        }
        while let Some((c, p)) = self.queue.pop() {
            if c > self.hmax[p as usize] {
                continue;
            }
            let (a, b) = (
                self.pre_of.start[p as usize] as usize,
                self.pre_of.start[p as usize + 1] as usize,
            );
            for k in a..b {
                let o = self.pre_of.data[k] as usize;
                self.unsat[o] -= 1;
                if self.unsat[o] == 0 {
                    // The last condition settled is one with maximal h_max: the supporter.
                    self.op_h[o] = c;
                    self.supporter[o] = p;
                    let v = c.saturating_add(self.cost[o]);
                    for j in self.eff.start[o] as usize..self.eff.start[o + 1] as usize {
                        let e = self.eff.data[j] as usize;
                        self.lower(e, v);
                    }
                }
            }
        }
    }

    /// The LM-cut estimate of `state` ([`INF`] for a dead end).
    pub fn eval(&mut self, state: &[u64]) -> u32 {
        self.cost.copy_from_slice(&self.base);
        for &o in &self.discounted {
            self.discount[o as usize] = 0;
        }
        self.discounted.clear();
        self.state_props(state);
        self.compute_hmax();
        self.status.fill(UNREACHED);
        let mut h = 0u32;
        loop {
            let hg = self.hmax[self.goal as usize];
            if hg == INF {
                return INF;
            }
            if hg == 0 {
                return h;
            }
            self.mark_goal_zone();
            self.find_cut();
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
            for &o in &self.cut {
                self.cost[o as usize] -= m;
                // The artificial goal operator costs 0, so it is never in a cut.
                let g = self.op_of[o as usize] as usize;
                if self.discount[g] == 0 {
                    self.discounted.push(g as u32);
                }
                self.discount[g] += m;
            }
            // h_max is recomputed rather than updated incrementally (as Fast Downward does):
            // the incremental update keeps other supporters on ties, which made LM-cut much
            // weaker here (rovers p05: 1.7M instead of 219k states evaluated for top-12).
            self.compute_hmax();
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

    /// Goal zone: backwards from the goal over zero-cost operators' supporters.
    fn mark_goal_zone(&mut self) {
        self.status[self.goal as usize] = GOAL_ZONE;
        self.touched.push(self.goal);
        self.stack.clear();
        self.stack.push(self.goal);
        while let Some(p) = self.stack.pop() {
            let p = p as usize;
            for k in self.eff_of.start[p] as usize..self.eff_of.start[p + 1] as usize {
                let o = self.eff_of.data[k] as usize;
                if self.unsat[o] != 0 || self.cost[o] != 0 {
                    continue;
                }
                let s = self.supporter[o];
                if self.status[s as usize] != GOAL_ZONE {
                    self.status[s as usize] = GOAL_ZONE;
                    self.touched.push(s);
                    self.stack.push(s);
                }
            }
        }
    }

    /// Forward from the state along supporters, not entering the zone; the operators that
    /// would enter it form the cut (their other effects are not followed, as in Fast
    /// Downward: a smaller reached set gives a smaller cut).
    fn find_cut(&mut self) {
        self.stack.clear();
        self.cut.clear();
        for i in 0..self.init.len() {
            let p = self.init[i];
            if self.status[p as usize] == UNREACHED {
                self.status[p as usize] = BEFORE_ZONE;
                self.touched.push(p);
                self.stack.push(p);
            }
        }
        while let Some(p) = self.stack.pop() {
            let pu = p as usize;
            for k in self.pre_of.start[pu] as usize..self.pre_of.start[pu + 1] as usize {
                let o = self.pre_of.data[k] as usize;
                if self.unsat[o] != 0 || self.supporter[o] != p {
                    continue;
                }
                let effs = self.eff.start[o] as usize..self.eff.start[o + 1] as usize;
                if effs
                    .clone()
                    .any(|j| self.status[self.eff.data[j] as usize] == GOAL_ZONE)
                {
                    self.cut.push(o as u32);
                    continue;
                }
                for j in effs {
                    let e = self.eff.data[j];
                    if self.status[e as usize] == UNREACHED {
                        self.status[e as usize] = BEFORE_ZONE;
                    } else {
                        continue;
                    }
                    {
                        self.touched.push(e);
                        self.stack.push(e);
                    }
                }
            }
        }
    }
}

const UNREACHED: u8 = 0;
const BEFORE_ZONE: u8 = 1;
const GOAL_ZONE: u8 = 2;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Task;
    use crate::successor::{Successors, apply};

    fn ground(domain: &str, problem: &str) -> GroundTask {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/domains");
        let t = Task::from_files(
            &dir.join(domain).join("domain.pddl"),
            &dir.join(domain).join(problem),
        );
        t.and_then(|t| t.ground())
            .unwrap_or_else(|e| panic!("{domain}: {e}"))
    }

    /// On states of a random walk, h_max <= LM-cut <= the optimal cost to a goal, and the
    /// parent's landmarks that do not hold the step taken still bound the child's cost.
    #[test]
    fn lmcut_lies_between_hmax_and_the_optimum() {
        use crate::heuristic::{CostType, HeuristicKind, Relaxed};
        use crate::search::{Outcome, SearchOptions, Strategy, search};
        let mut discounted = 0;
        for (domain, problem) in [
            ("gripper", "p01.pddl"),
            ("logistics", "p01.pddl"),
            ("blocksworld", "p02.pddl"),
            ("roads-costs", "p01.pddl"),
        ] {
            let task = ground(domain, problem);
            let mut lm = LmCut::new(&task, |o| task.ops[o as usize].cost).expect("STRIPS task");
            let mut hmax = Relaxed::new(&task, HeuristicKind::Max, CostType::Normal);
            let succ = Successors::new(&task);
            let mut axioms = task.axiom_eval.clone();
            let (mut state, mut next, mut apps) = (task.init.clone(), Vec::new(), Vec::new());
            // A fixed linear congruential walk: deterministic without a rand dependency.
            let mut x: u64 = 12345;
            let mut positive = 0;
            // The previous state's estimate minus the discount of the step taken: a lower
            // bound on this state's cost to a goal.
            let mut child_bound = 0u32;
            for _ in 0..30 {
                let h = lm.eval(&state);
                assert!(
                    h >= hmax.eval(&task, &state, None),
                    "{domain}: LM-cut below h_max"
                );
                let mut from_here = task.clone();
                from_here.init = state.clone();
                let opts = SearchOptions {
                    strategy: Strategy::AStar,
                    heuristic: HeuristicKind::Blind,
                    ..SearchOptions::optimal()
                };
                // Relaxations need not see every dead end, so only plans are compared.
                if let Outcome::Plan(p) = search(&from_here, &opts).outcome {
                    assert!(
                        u64::from(h) <= p.cost,
                        "{domain}: LM-cut {h} > h* {}",
                        p.cost
                    );
                    assert!(
                        u64::from(child_bound) <= p.cost,
                        "{domain}: parent's landmarks bound {child_bound} > h* {}",
                        p.cost
                    );
                }
                positive += usize::from(h > 0 && h != INF);
                succ.applicable(&task, &state, &mut apps);
                if apps.is_empty() {
                    break;
                }
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let o = apps[(x >> 33) as usize % apps.len()];
                child_bound = if h == INF { 0 } else { h - lm.discount(o) };
                let cost = task.ops[o as usize].cost;
                discounted += usize::from(h != INF && lm.discount(o) < cost);
                apply(&task, o, &state, &mut next, &mut axioms);
                std::mem::swap(&mut state, &mut next);
            }
            assert!(positive > 0, "{domain}: the walk met no informative state");
        }
        assert!(
            discounted > 0,
            "no step kept more than pathmax of its parent's estimate"
        );
    }
}
