//! Delete-relaxation heuristics: h_max, h_add and h_FF (with preferred operators), computed by
//! a generalised Dijkstra over unary operators as in Fast Downward.
//!
//! Negative conditions on fluents are kept as "not p" propositions (made true by deletes), so
//! negative preconditions inform the heuristic; conditions on negated derived atoms are dropped,
//! which keeps every estimate a relaxation (h_max stays admissible and consistent).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::ground::GroundTask;
use crate::state::test;

/// Which estimate to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeuristicKind {
    /// Always 0 (blind search).
    Blind,
    /// Maximum over conditions (admissible).
    Max,
    /// Sum over conditions.
    Add,
    /// Cost of a relaxed plan extracted from h_add's best supporters.
    Ff,
    /// LM-cut (admissible, stronger than h_max); h_max on tasks with conditional effects or
    /// axioms.
    LmCut,
}

/// How operator costs are seen by heuristic and search (Fast Downward's `cost_type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostType {
    /// The task's costs.
    Normal,
    /// Every operator costs 1.
    One,
    /// Task cost + 1 (so zero-cost operators are not free).
    PlusOne,
}

impl CostType {
    /// The adjusted cost of an operator of cost `c`.
    pub fn adjust(self, c: u32) -> u32 {
        match self {
            CostType::Normal => c,
            CostType::One => 1,
            CostType::PlusOne => c.saturating_add(1),
        }
    }
}

/// The value for dead ends.
pub const INF: u32 = u32::MAX;

const NO_OP: u32 = u32::MAX;

/// A relaxed operator: one per operator (all its unconditional effects, so its conditions
/// are counted down once, not once per effect), per conditional effect and per axiom.
#[derive(Debug, Clone)]
struct Unary {
    pre_start: u32,
    pre_len: u32,
    eff_start: u32,
    eff_len: u32,
    base: u32,
    /// Ground operator, or `NO_OP` for axioms.
    op: u32,
}

/// Priority queue of propositions: buckets for small costs (last in, first out within a
/// bucket, like Fast Downward's bucket queue, which decides ties between equally cheap
/// supporters), a heap for large ones.
#[derive(Debug, Clone, Default)]
pub(crate) struct BucketQueue {
    buckets: Vec<Vec<u32>>,
    current: usize,
    len: usize,
    big: BinaryHeap<Reverse<(u32, u64, u32)>>,
    seq: u64,
}

const MAX_BUCKET: u32 = 4096;

impl BucketQueue {
    pub(crate) fn clear(&mut self) {
        for b in &mut self.buckets {
            b.clear();
        }
        self.current = 0;
        self.len = 0;
        self.big.clear();
    }

    pub(crate) fn push(&mut self, cost: u32, prop: u32) {
        if cost < MAX_BUCKET {
            let c = cost as usize;
            if self.buckets.len() <= c {
                self.buckets.resize_with(c + 1, Vec::new);
            }
            self.buckets[c].push(prop);
            self.current = self.current.min(c);
            self.len += 1;
        } else {
            self.seq += 1;
            self.big.push(Reverse((cost, u64::MAX - self.seq, prop)));
        }
    }

    pub(crate) fn pop(&mut self) -> Option<(u32, u32)> {
        if self.len > 0 {
            while self.buckets[self.current].is_empty() {
                self.current += 1;
            }
            self.len -= 1;
            let p = self.buckets[self.current].pop()?;
            return Some((self.current as u32, p));
        }
        self.big.pop().map(|Reverse((c, _, p))| (c, p))
    }
}

/// A delete-relaxation heuristic for one ground task.
#[derive(Debug, Clone)]
pub struct Relaxed {
    kind: HeuristicKind,
    num_atoms: u32,
    /// Proposition of "not atom" for each atom, or `u32::MAX` when not needed.
    neg_prop: Vec<u32>,
    neg_atoms: Vec<u32>,
    unary: Vec<Unary>,
    pre: Vec<u32>,
    /// Effects of the relaxed operators (`Unary::eff_start`, `eff_len`).
    effs: Vec<u32>,
    /// CSR: unary operators with a proposition among their conditions.
    pre_of_start: Vec<u32>,
    pre_of: Vec<u32>,
    goal: Vec<u32>,
    // Scratch state.
    cost: Vec<u32>,
    supporter: Vec<u32>,
    unsat: Vec<u32>,
    op_cost: Vec<u32>,
    heap: BucketQueue,
    marked: Vec<bool>,
    marked_ops: Vec<u32>,
    op_in_plan: Vec<bool>,
    stack: Vec<u32>,
    lmcut: Option<Box<crate::lmcut::LmCut>>,
}

impl Relaxed {
    /// Prepares the heuristic `kind` for `task`, seeing costs through `cost_type`.
    pub fn new(task: &GroundTask, kind: HeuristicKind, cost_type: CostType) -> Self {
        let lmcut = if kind == HeuristicKind::LmCut {
            crate::lmcut::LmCut::new(task, |o| cost_type.adjust(task.ops[o as usize].cost))
                .map(Box::new)
        } else {
            None
        };
        let kind = if kind == HeuristicKind::LmCut && lmcut.is_none() {
            HeuristicKind::Max
        } else {
            kind
        };
        let n = task.atoms.len() as u32;
        let mut neg_prop = vec![u32::MAX; n as usize];
        let mut neg_atoms = Vec::new();
        let mut need = |a: u32, neg_prop: &mut Vec<u32>| {
            if (a as usize) < task.num_fluents && neg_prop[a as usize] == u32::MAX {
                neg_prop[a as usize] = n + neg_atoms.len() as u32;
                neg_atoms.push(a);
            }
        };
        for op in &task.ops {
            for &a in &op.pre_neg {
                need(a, &mut neg_prop);
            }
            for c in &op.cond {
                for &a in &c.neg {
                    need(a, &mut neg_prop);
                }
            }
        }
        for ax in &task.axioms {
            for &a in &ax.neg {
                need(a, &mut neg_prop);
            }
        }
        for &a in &task.goal_neg {
            need(a, &mut neg_prop);
        }
        let num_props = n as usize + neg_atoms.len();
        let lit = |a: u32, positive: bool| -> Option<u32> {
            if positive {
                Some(a)
            } else {
                let p = neg_prop[a as usize];
                (p != u32::MAX).then_some(p)
            }
        };
        let mut unary = Vec::new();
        let mut pre: Vec<u32> = Vec::new();
        let mut effs: Vec<u32> = Vec::new();
        let mut push =
            |conds: &mut Vec<u32>, eff: &[u32], base: u32, op: u32, unary: &mut Vec<Unary>| {
                if eff.is_empty() {
                    return;
                }
                conds.sort_unstable();
                conds.dedup();
                unary.push(Unary {
                    pre_start: pre.len() as u32,
                    pre_len: conds.len() as u32,
                    eff_start: effs.len() as u32,
                    eff_len: eff.len() as u32,
                    base,
                    op,
                });
                pre.extend_from_slice(conds);
                effs.extend_from_slice(eff);
            };
        let (mut conds, mut eff) = (Vec::new(), Vec::new());
        for (i, op) in task.ops.iter().enumerate() {
            let base = cost_type.adjust(op.cost);
            let op_pre: Vec<u32> = op
                .pre_pos
                .iter()
                .map(|&a| Some(a))
                .chain(op.pre_neg.iter().map(|&a| lit(a, false)))
                .flatten()
                .collect();
            eff.clear();
            eff.extend(op.add.iter().copied());
            eff.extend(op.del.iter().filter_map(|&a| lit(a, false)));
            conds.clone_from(&op_pre);
            push(&mut conds, &eff, base, i as u32, &mut unary);
            for c in &op.cond {
                let Some(e) = lit(c.atom, c.add) else {
                    continue;
                };
                conds.clone_from(&op_pre);
                conds.extend(c.pos.iter().copied());
                conds.extend(c.neg.iter().filter_map(|&a| lit(a, false)));
                push(&mut conds, &[e], base, i as u32, &mut unary);
            }
        }
        for ax in &task.axioms {
            conds.clear();
            conds.extend(ax.pos.iter().copied());
            conds.extend(ax.neg.iter().filter_map(|&a| lit(a, false)));
            push(&mut conds, &[ax.head], 0, NO_OP, &mut unary);
        }
        let mut count = vec![0u32; num_props + 1];
        for u in &unary {
            for &p in &pre[u.pre_start as usize..(u.pre_start + u.pre_len) as usize] {
                count[p as usize + 1] += 1;
            }
        }
        for i in 0..num_props {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut pre_of = vec![0u32; pre.len()];
        for (ui, u) in unary.iter().enumerate() {
            for &p in &pre[u.pre_start as usize..(u.pre_start + u.pre_len) as usize] {
                pre_of[fill[p as usize] as usize] = ui as u32;
                fill[p as usize] += 1;
            }
        }
        let mut goal: Vec<u32> = task.goal_pos.clone();
        goal.extend(task.goal_neg.iter().filter_map(|&a| lit(a, false)));
        let nu = unary.len();
        Relaxed {
            kind,
            num_atoms: n,
            neg_prop,
            neg_atoms,
            unary,
            pre,
            effs,
            pre_of_start: count,
            pre_of,
            goal,
            cost: vec![INF; num_props],
            supporter: vec![NO_OP; num_props],
            unsat: vec![0; nu],
            op_cost: vec![0; nu],
            heap: BucketQueue::default(),
            marked: vec![false; num_props],
            marked_ops: Vec::new(),
            op_in_plan: vec![false; task.ops.len()],
            stack: Vec::new(),
            lmcut,
        }
    }

    /// Operators of the relaxed plan found by the last h_FF evaluation.
    pub fn relaxed_plan_ops(&self) -> &[u32] {
        &self.marked_ops
    }

    /// The kind of estimate computed.
    pub fn kind(&self) -> HeuristicKind {
        self.kind
    }

    /// With LM-cut: how much of the last finite estimate lies on landmarks holding `op`
    /// (see [`crate::lmcut::LmCut::discount`]); `None` for the other kinds.
    pub fn lmcut_discount(&self, op: u32) -> Option<u32> {
        self.lmcut.as_deref().map(|lm| lm.discount(op))
    }

    /// With LM-cut: the cuts of the last evaluation (see [`crate::lmcut::LmCut::cuts`]).
    pub fn lmcut_cuts(&self) -> Option<&[u32]> {
        self.lmcut.as_deref().map(|lm| lm.cuts())
    }

    /// With LM-cut: the incremental estimate of `state`, reached by `op` from a state whose
    /// cuts were `parent_cuts` (see [`crate::lmcut::LmCut::eval_from`]); otherwise as
    /// [`Relaxed::eval`].
    pub fn eval_from(
        &mut self,
        task: &GroundTask,
        state: &[u64],
        parent_cuts: &[u32],
        op: u32,
    ) -> u32 {
        if task.goal_unreachable {
            return INF;
        }
        match self.lmcut.as_deref_mut() {
            Some(lm) => lm.eval_from(state, parent_cuts, op),
            None => self.eval(task, state, None),
        }
    }

    /// Estimates the cost to a goal from `state`; [`INF`] for a proven dead end. When
    /// `preferred` is given (h_FF only) it receives the relaxed plan's operators that are
    /// applicable now.
    pub fn eval(
        &mut self,
        task: &GroundTask,
        state: &[u64],
        preferred: Option<&mut Vec<u32>>,
    ) -> u32 {
        if task.goal_unreachable {
            return INF;
        }
        if self.kind == HeuristicKind::Blind {
            return 0;
        }
        if let Some(lm) = self.lmcut.as_deref_mut() {
            return lm.eval(state);
        }
        let max = self.kind == HeuristicKind::Max;
        self.cost.fill(INF);
        self.heap.clear();
        for a in 0..self.num_atoms {
            if test(state, a) {
                self.cost[a as usize] = 0;
                self.heap.push(0, a);
            }
        }
        for &a in &self.neg_atoms {
            if !test(state, a) {
                let p = self.neg_prop[a as usize];
                self.cost[p as usize] = 0;
                self.heap.push(0, p);
            }
        }
        for (i, u) in self.unary.iter().enumerate() {
            self.unsat[i] = u.pre_len;
            self.op_cost[i] = u.base;
            if u.pre_len == 0 {
                for &e in &self.effs[u.eff_start as usize..(u.eff_start + u.eff_len) as usize] {
                    if u.base < self.cost[e as usize] {
                        self.cost[e as usize] = u.base;
                        self.supporter[e as usize] = i as u32;
                        self.heap.push(u.base, e);
                    }
                }
            }
        }
        let mut goals_left = self.goal.len();
        for &g in &self.goal {
            if self.cost[g as usize] == 0 {
                goals_left -= 1;
            }
        }
        // Unreached goals count down as they are settled.
        let mut goal_flag = std::mem::take(&mut self.marked);
        for &g in &self.goal {
            goal_flag[g as usize] = self.cost[g as usize] != 0;
        }
        while goals_left > 0 {
            let Some((c, p)) = self.heap.pop() else { break };
            if c > self.cost[p as usize] {
                continue;
            }
            if goal_flag[p as usize] {
                goal_flag[p as usize] = false;
                goals_left -= 1;
                if goals_left == 0 {
                    break;
                }
            }
            let (s, e) = (
                self.pre_of_start[p as usize] as usize,
                self.pre_of_start[p as usize + 1] as usize,
            );
            for k in s..e {
                let ui = self.pre_of[k] as usize;
                let oc = &mut self.op_cost[ui];
                *oc = if max {
                    (*oc).max(self.unary[ui].base.saturating_add(c))
                } else {
                    oc.saturating_add(c)
                };
                self.unsat[ui] -= 1;
                if self.unsat[ui] == 0 {
                    let v = self.op_cost[ui];
                    let u = &self.unary[ui];
                    for &e in &self.effs[u.eff_start as usize..(u.eff_start + u.eff_len) as usize] {
                        if v < self.cost[e as usize] {
                            self.cost[e as usize] = v;
                            self.supporter[e as usize] = ui as u32;
                            self.heap.push(v, e);
                        }
                    }
                }
            }
        }
        for &g in &self.goal {
            goal_flag[g as usize] = false;
        }
        self.marked = goal_flag;
        if goals_left > 0 {
            return INF;
        }
        let mut h = 0u32;
        for &g in &self.goal {
            let c = self.cost[g as usize];
            h = if max { h.max(c) } else { h.saturating_add(c) };
        }
        if self.kind != HeuristicKind::Ff {
            return h;
        }
        self.relaxed_plan(task, state, preferred)
    }

    fn relaxed_plan(
        &mut self,
        task: &GroundTask,
        state: &[u64],
        mut preferred: Option<&mut Vec<u32>>,
    ) -> u32 {
        if let Some(p) = preferred.as_deref_mut() {
            p.clear();
        }
        for o in self.marked_ops.drain(..) {
            self.op_in_plan[o as usize] = false;
        }
        self.stack.clear();
        self.stack.extend(self.goal.iter().copied());
        let mut marked_props = Vec::new();
        let mut h = 0u32;
        while let Some(p) = self.stack.pop() {
            if self.marked[p as usize] || self.cost[p as usize] == 0 {
                continue;
            }
            self.marked[p as usize] = true;
            marked_props.push(p);
            let ui = self.supporter[p as usize];
            if ui == NO_OP {
                continue;
            }
            let u = &self.unary[ui as usize];
            let pre = &self.pre[u.pre_start as usize..(u.pre_start + u.pre_len) as usize];
            self.stack.extend(pre.iter().copied());
            if u.op != NO_OP && !self.op_in_plan[u.op as usize] {
                self.op_in_plan[u.op as usize] = true;
                self.marked_ops.push(u.op);
                h = h.saturating_add(u.base);
                // Preferred: its relaxed conditions all hold now.
                if let Some(pref) = preferred.as_deref_mut()
                    && pre.iter().all(|&q| self.cost[q as usize] == 0)
                    && crate::successor::is_applicable(task, u.op, state)
                {
                    pref.push(u.op);
                }
            }
        }
        for p in marked_props {
            self.marked[p as usize] = false;
        }
        h
    }
}
