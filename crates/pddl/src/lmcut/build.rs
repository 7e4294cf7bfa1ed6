//! Building LM-cut's relaxed task: one operator per ground operator (conditions counted down
//! once), "not p" propositions for negative conditions, an artificial goal operator, and only
//! what is relevant to the goal.
//!
//! Relevance (backwards from the goal: operators adding a relevant proposition are relevant,
//! and so are their conditions) does not change a single estimate or discount. An irrelevant
//! proposition is a condition of irrelevant operators only, which add irrelevant propositions
//! only; so popping one pushes nothing relevant, the relevant entries of every LIFO bucket
//! come and go in the same order without them, every relevant h_max value and supporter is
//! the same, and goal zones and cuts (sets of relevant propositions and operators) too.
//! Numbering is kept monotone, so the relevant lists keep their order.

use super::{LmCut, NONE, Rows, UNREACHED};
use crate::ground::GroundTask;
use crate::heuristic::INF;

impl LmCut {
    /// Builds LM-cut for `task` with operator costs `cost_of`; `None` when the task has
    /// conditional effects or axioms.
    pub fn new(task: &GroundTask, cost_of: impl Fn(u32) -> u32) -> Option<Self> {
        Self::build(task, cost_of, true)
    }

    /// As [`LmCut::new`]; `prune: false` keeps irrelevant operators (to test that pruning
    /// changes nothing).
    pub(super) fn build(
        task: &GroundTask,
        cost_of: impl Fn(u32) -> u32,
        prune: bool,
    ) -> Option<Self> {
        if !task.axioms.is_empty() || task.ops.iter().any(|o| !o.cond.is_empty()) {
            return None;
        }
        let n = task.atoms.len() as u32;
        let mut neg_prop = vec![NONE; n as usize];
        let mut neg_list = Vec::new();
        let mut need = |a: u32, neg_prop: &mut Vec<u32>| {
            if neg_prop[a as usize] == NONE {
                neg_prop[a as usize] = n + neg_list.len() as u32;
                neg_list.push(a);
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
        let top = n + neg_list.len() as u32;
        let goal = top + 1;
        let num_props = goal as usize + 1;
        let neg = |a: u32| (neg_prop[a as usize] != NONE).then(|| neg_prop[a as usize]);
        let mut pre = Vec::new();
        let mut eff = Vec::new();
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
            op_of.push(i as u32);
        }
        let mut g: Vec<u32> = task.goal_pos.clone();
        g.extend(task.goal_neg.iter().filter_map(|&a| neg(a)));
        if g.is_empty() {
            g.push(top);
        }
        g.sort_unstable();
        g.dedup();
        pre.push(g);
        eff.push(vec![goal]);

        let (keep_op, new_id) = if prune {
            relevant(&pre, &eff, num_props, goal, top)
        } else {
            (vec![true; pre.len()], (0..num_props as u32).collect())
        };
        let map = |l: &[u32]| -> Vec<u32> {
            l.iter()
                .map(|&p| new_id[p as usize])
                .filter(|&p| p != NONE)
                .collect()
        };
        let mut pre_k = Vec::new();
        let mut eff_k = Vec::new();
        let mut base = Vec::new();
        let mut op_of_k = Vec::new();
        for i in 0..pre.len() {
            if !keep_op[i] {
                continue;
            }
            pre_k.push(map(&pre[i]));
            eff_k.push(map(&eff[i]));
            match op_of.get(i) {
                Some(&o) => {
                    base.push(cost_of(o));
                    op_of_k.push(o);
                }
                // The artificial goal operator costs 0, so it is never in a cut.
                None => base.push(0),
            }
        }
        let prop_of_atom = (0..n as usize).map(|a| new_id[a]).collect();
        let neg_atoms = neg_list
            .iter()
            .map(|&a| (a, new_id[neg_prop[a as usize] as usize]))
            .filter(|&(_, p)| p != NONE)
            .collect();
        let num_props = new_id.iter().filter(|&&p| p != NONE).count();
        let nops = pre_k.len();
        let pre = Rows::from_lists(&pre_k);
        let eff = Rows::from_lists(&eff_k);
        let pre_len = (0..nops).map(|i| pre.start[i + 1] - pre.start[i]).collect();
        let max_cost = base.iter().copied().max().unwrap_or(0);
        let pre_of = pre.transpose(num_props);
        let eff_of = eff.transpose(num_props);
        let mut lm = LmCut {
            prop_of_atom,
            neg_atoms,
            top: new_id[top as usize],
            goal: new_id[goal as usize],
            eff,
            base,
            pre_of,
            eff_of,
            cost: vec![0; nops],
            hmax: vec![INF; num_props],
            unsat: vec![0; nops],
            op_h: vec![0; nops],
            supporter: vec![NONE; nops],
            status: vec![UNREACHED; num_props],
            touched: Vec::new(),
            op_of: op_of_k,
            discount: vec![0; task.ops.len()],
            discounted: Vec::new(),
            queue: super::queue::Queue::new(max_cost),
            enters: vec![0; nops],
            round: 0,
            pre_len,
            max_cost,
            pop_log: Vec::new(),
            sat_log: Vec::new(),
            sup_head: vec![NONE; num_props],
            sup_next: vec![NONE; nops],
            resume: true,
            #[cfg(test)]
            settled_total: 0,
            #[cfg(test)]
            settled_kept: 0,
            stack: Vec::new(),
            cut: Vec::new(),
            init: Vec::new(),
            cuts: Vec::new(),
            eff_mask: Vec::new(),
        };
        if num_props <= super::small::MAX_PROPS {
            lm.eff_mask = lm.effect_masks();
        }
        Some(lm)
    }
}

/// Operators relevant to the goal, and the new (monotone) number of each relevant
/// proposition (`NONE` for the others). `top` and `goal` are always kept.
fn relevant(
    pre: &[Vec<u32>],
    eff: &[Vec<u32>],
    num_props: usize,
    goal: u32,
    top: u32,
) -> (Vec<bool>, Vec<u32>) {
    let achievers = Rows::from_lists(eff).transpose(num_props);
    let mut rel = vec![false; num_props];
    let mut keep = vec![false; pre.len()];
    let mut stack = vec![goal];
    rel[goal as usize] = true;
    rel[top as usize] = true;
    while let Some(p) = stack.pop() {
        for &o in achievers.row(p as usize) {
            if std::mem::replace(&mut keep[o as usize], true) {
                continue;
            }
            for &q in &pre[o as usize] {
                if !std::mem::replace(&mut rel[q as usize], true) {
                    stack.push(q);
                }
            }
        }
    }
    let mut next = 0;
    let new_id = rel
        .iter()
        .map(|&r| {
            if r {
                next += 1;
                next - 1
            } else {
                NONE
            }
        })
        .collect();
    (keep, new_id)
}
