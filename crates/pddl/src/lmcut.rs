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
    pre: Vec<Vec<u32>>,
    eff: Vec<Vec<u32>>,
    base: Vec<u32>,
    pre_of: Vec<Vec<u32>>,
    eff_of: Vec<Vec<u32>>,
    // scratch
    cost: Vec<u32>,
    hmax: Vec<u32>,
    unsat: Vec<u32>,
    op_h: Vec<u32>,
    supporter: Vec<u32>,
    zone: Vec<bool>,
    reached: Vec<bool>,
    queue: BucketQueue,
    stack: Vec<u32>,
    cut: Vec<u32>,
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
        for (i, op) in task.ops.iter().enumerate() {
            let mut p: Vec<u32> = op
                .pre_pos
                .iter()
                .copied()
                .chain(op.pre_neg.iter().filter_map(|&a| neg(a)))
                .collect();
            if p.is_empty() {
                p.push(top);
            }
            let e: Vec<u32> = op
                .add
                .iter()
                .copied()
                .chain(op.del.iter().filter_map(|&a| neg(a)))
                .collect();
            if e.is_empty() {
                continue;
            }
            pre.push(p);
            eff.push(e);
            base.push(cost_of(i as u32));
        }
        let mut g: Vec<u32> = task.goal_pos.clone();
        g.extend(task.goal_neg.iter().filter_map(|&a| neg(a)));
        if g.is_empty() {
            g.push(top);
        }
        pre.push(g);
        eff.push(vec![goal]);
        base.push(0);
        let mut pre_of = vec![Vec::new(); num_props];
        let mut eff_of = vec![Vec::new(); num_props];
        for (i, (p, e)) in pre.iter().zip(&eff).enumerate() {
            for &x in p {
                pre_of[x as usize].push(i as u32);
            }
            for &x in e {
                eff_of[x as usize].push(i as u32);
            }
        }
        let nops = pre.len();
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
            zone: vec![false; num_props],
            reached: vec![false; num_props],
            queue: BucketQueue::default(),
            stack: Vec::new(),
            cut: Vec::new(),
        })
    }

    fn state_props(&self, state: &[u64], mut f: impl FnMut(u32)) {
        f(self.top);
        for a in 0..self.num_atoms {
            if test(state, a) {
                f(a);
            }
        }
        for &a in &self.neg_atoms {
            if !test(state, a) {
                f(self.neg_prop[a as usize]);
            }
        }
    }

    /// h_max under the current costs, with each operator's h_max supporter.
    fn compute_hmax(&mut self, state: &[u64]) {
        self.hmax.fill(INF);
        self.queue.clear();
        let mut init = Vec::new();
        self.state_props(state, |p| init.push(p));
        for p in init {
            self.hmax[p as usize] = 0;
            self.queue.push(0, p);
        }
        for (i, p) in self.pre.iter().enumerate() {
            self.unsat[i] = p.len() as u32;
            self.op_h[i] = 0;
        }
        while let Some((c, p)) = self.queue.pop() {
            if c > self.hmax[p as usize] {
                continue;
            }
            for k in 0..self.pre_of[p as usize].len() {
                let o = self.pre_of[p as usize][k] as usize;
                self.unsat[o] -= 1;
                if self.unsat[o] == 0 {
                    // The last condition settled is one with maximal h_max: the supporter.
                    self.op_h[o] = c;
                    self.supporter[o] = p;
                    let v = c.saturating_add(self.cost[o]);
                    for j in 0..self.eff[o].len() {
                        let e = self.eff[o][j] as usize;
                        if v < self.hmax[e] {
                            self.hmax[e] = v;
                            self.queue.push(v, e as u32);
                        }
                    }
                }
            }
        }
    }

    /// The LM-cut estimate of `state` ([`INF`] for a dead end).
    pub fn eval(&mut self, state: &[u64]) -> u32 {
        self.cost.copy_from_slice(&self.base);
        let mut h = 0u32;
        loop {
            self.compute_hmax(state);
            let hg = self.hmax[self.goal as usize];
            if hg == INF {
                return INF;
            }
            if hg == 0 {
                return h;
            }
            // Goal zone: backwards from the goal over zero-cost operators' supporters.
            self.zone.fill(false);
            self.zone[self.goal as usize] = true;
            self.stack.clear();
            self.stack.push(self.goal);
            while let Some(p) = self.stack.pop() {
                for k in 0..self.eff_of[p as usize].len() {
                    let o = self.eff_of[p as usize][k] as usize;
                    if self.unsat[o] != 0 || self.cost[o] != 0 {
                        continue;
                    }
                    let s = self.supporter[o];
                    if !self.zone[s as usize] {
                        self.zone[s as usize] = true;
                        self.stack.push(s);
                    }
                }
            }
            // Forward from the state, not entering the zone; operators into it form the cut.
            self.reached.fill(false);
            self.stack.clear();
            let mut init = Vec::new();
            self.state_props(state, |p| init.push(p));
            for p in init {
                if !self.reached[p as usize] {
                    self.reached[p as usize] = true;
                    self.stack.push(p);
                }
            }
            self.cut.clear();
            while let Some(p) = self.stack.pop() {
                for k in 0..self.pre_of[p as usize].len() {
                    let o = self.pre_of[p as usize][k] as usize;
                    if self.unsat[o] != 0 || self.supporter[o] != p {
                        continue;
                    }
                    let mut into_zone = false;
                    for j in 0..self.eff[o].len() {
                        let e = self.eff[o][j] as usize;
                        if self.zone[e] {
                            into_zone = true;
                        } else if !self.reached[e] {
                            self.reached[e] = true;
                            self.stack.push(e as u32);
                        }
                    }
                    if into_zone {
                        self.cut.push(o as u32);
                    }
                }
            }
            let m = self
                .cut
                .iter()
                .map(|&o| self.cost[o as usize])
                .min()
                .unwrap_or(0);
            if m == 0 {
                // Cannot happen for a correct cut (zero-cost operators are in the zone).
                return h;
            }
            h = h.saturating_add(m);
            for &o in &self.cut {
                self.cost[o as usize] -= m;
            }
        }
    }
}
