//! PDDLStream's diverse rule: no plan's action set may contain an earlier plan's. Each next
//! plan is the cheapest plan meeting that rule, found by A* over states augmented with which
//! earlier-plan actions the path has used (the compilation PDDLStream does with flag atoms and
//! a dead-end axiom, without re-grounding). The rule only removes plans, so costs are
//! non-decreasing.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use rustc_hash::{FxHashMap, FxHashSet};

use super::{TopKOptions, TopKResult};
use crate::ground::GroundTask;
use crate::heuristic::{INF, Relaxed};
use crate::search::{Limits, Outcome, Plan, Stats};
use crate::state::StateRegistry;
use crate::successor::{Successors, apply};

const NONE: u32 = u32::MAX;

struct Ctx<'t> {
    task: &'t GroundTask,
    h: Relaxed,
    succ: Successors,
    axioms: crate::axioms::AxiomLayers,
    reg: StateRegistry,
    hcache: Vec<u32>,
    /// Per state: (operator, successor id, successor h), computed on first expansion; a
    /// state is expanded up to K times, so this makes repeated expansions cheap.
    children: Vec<Option<Vec<(u32, u32, u32)>>>,
    stats: Stats,
}

impl Ctx<'_> {
    /// Registers a state and returns its id and heuristic value.
    fn intern(&mut self, s: &[u64]) -> (u32, u32) {
        let (id, new) = self.reg.insert(s);
        if new {
            self.stats.evaluated += 1;
            let v = self.h.eval(self.task, s, None);
            self.hcache.push(v);
        }
        (id, self.hcache[id as usize])
    }

    /// Successors of state `sid` as (operator, successor id, h), one per distinct printed
    /// action name, into `out`.
    fn successors(&mut self, sid: u32, out: &mut Vec<(u32, u32, u32)>) {
        out.clear();
        if let Some(Some(c)) = self.children.get(sid as usize) {
            out.extend_from_slice(c);
            return;
        }
        let state = self.reg.get(sid).to_vec();
        let mut apps = Vec::new();
        self.succ.applicable(self.task, &state, &mut apps);
        let mut names = FxHashSet::default();
        let mut buf = Vec::new();
        for o in apps {
            if !names.insert(self.task.ops[o as usize].name) {
                continue;
            }
            apply(self.task, o, &state, &mut buf, &mut self.axioms);
            self.stats.generated += 1;
            let (cid, hv) = self.intern(&buf);
            out.push((o, cid, hv));
        }
        if self.children.len() <= sid as usize {
            self.children.resize(sid as usize + 1, None);
        }
        self.children[sid as usize] = Some(out.clone());
    }
}

/// The plans of `opts.k` rounds of the forbid-superset rule, cheapest first.
pub(super) fn forbid(
    task: &GroundTask,
    opts: &TopKOptions,
    limits: &Limits,
    kind: crate::heuristic::HeuristicKind,
) -> TopKResult {
    let mut ctx = Ctx {
        task,
        h: Relaxed::new(task, kind, crate::heuristic::CostType::Normal),
        succ: Successors::new(task),
        axioms: task.axiom_eval.clone(),
        reg: StateRegistry::new(task.words()),
        hcache: Vec::new(),
        children: Vec::new(),
        stats: Stats::default(),
    };
    let mut r = rounds(&mut ctx, opts, limits);
    r.stats = ctx.stats;
    r
}

fn rounds(cx: &mut Ctx, opts: &TopKOptions, limits: &Limits) -> TopKResult {
    let task = cx.task;
    let mut plans: Vec<Plan> = Vec::new();
    // Bit index of every action name used by an accepted plan, and each plan's bit set.
    let mut bit_of: FxHashMap<u32, usize> = FxHashMap::default();
    let mut plan_bits: Vec<Vec<u64>> = Vec::new();
    while plans.len() < opts.k {
        let words = bit_of.len().div_ceil(64);
        let found = forbid_astar(cx, limits, &bit_of, &plan_bits, words);
        match found {
            Ok(Some(plan)) => {
                for &o in &plan.ops {
                    let name = task.ops[o as usize].name;
                    let n = bit_of.len();
                    bit_of.entry(name).or_insert(n);
                }
                let words = bit_of.len().div_ceil(64);
                for b in &mut plan_bits {
                    b.resize(words, 0);
                }
                let mut bits = vec![0u64; words];
                for &o in &plan.ops {
                    let i = bit_of[&task.ops[o as usize].name];
                    bits[i / 64] |= 1 << (i % 64);
                }
                plan_bits.push(bits);
                plans.push(plan);
            }
            Ok(None) => {
                return TopKResult {
                    proven: plans.len(),
                    plans,
                    exhausted: true,
                    stopped: None,
                    stats: Stats::default(),
                };
            }
            Err(o) => {
                return TopKResult {
                    proven: plans.len(),
                    plans,
                    exhausted: false,
                    stopped: Some(o),
                    stats: Stats::default(),
                };
            }
        }
    }
    TopKResult {
        proven: plans.len(),
        plans,
        exhausted: false,
        stopped: None,
        stats: Stats::default(),
    }
}

/// The cheapest plan whose action set contains no earlier plan's action set.
fn forbid_astar(
    cx: &mut Ctx,
    limits: &Limits,
    bit_of: &FxHashMap<u32, usize>,
    plan_bits: &[Vec<u64>],
    words: usize,
) -> Result<Option<Plan>, Outcome> {
    let task = cx.task;
    // Augmented state: [state id, used-bits...].
    let mut areg = StateRegistry::new(1 + words);
    let mut g_of: Vec<u64> = Vec::new();
    let mut back: Vec<(u32, u32)> = Vec::new();
    let mut closed: Vec<bool> = Vec::new();
    let (root, h0) = cx.intern(&task.init);
    if h0 == INF {
        return Ok(None);
    }
    let mut key = vec![0u64; 1 + words];
    key[0] = u64::from(root);
    let (a0, _) = areg.insert(&key);
    g_of.push(0);
    back.push((NONE, NONE));
    closed.push(false);
    let mut open = BinaryHeap::new();
    open.push(Reverse((u64::from(h0), u64::MAX, 0u64, a0)));
    let mut seq = 0u64;
    let mut succs = Vec::new();
    let covers = |bits: &[u64]| {
        plan_bits
            .iter()
            .any(|p| p.iter().zip(bits).all(|(&pw, &bw)| pw & !bw == 0))
    };
    while let Some(Reverse((_, neg_g, _, aid))) = open.pop() {
        let g = u64::MAX - neg_g;
        if closed[aid as usize] || g != g_of[aid as usize] {
            continue;
        }
        if let Some(o) = limits.check(cx.stats.expanded) {
            return Err(o);
        }
        closed[aid as usize] = true;
        let akey = areg.get(aid).to_vec();
        let sid = akey[0] as u32;
        let state = cx.reg.get(sid).to_vec();
        if task.is_goal(&state) {
            let mut ops = Vec::new();
            let mut i = aid;
            while back[i as usize].0 != NONE {
                ops.push(back[i as usize].1);
                i = back[i as usize].0;
            }
            ops.reverse();
            return Ok(Some(Plan { ops, cost: g }));
        }
        cx.stats.expanded += 1;
        cx.successors(sid, &mut succs);
        for &(o, cid, hv) in &succs {
            if hv == INF {
                continue;
            }
            key.copy_from_slice(&akey);
            key[0] = u64::from(cid);
            if let Some(&b) = bit_of.get(&task.ops[o as usize].name) {
                key[1 + b / 64] |= 1 << (b % 64);
                if covers(&key[1..]) {
                    continue;
                }
            }
            let cg = g + u64::from(task.ops[o as usize].cost);
            let (nid, new) = areg.insert(&key);
            if new {
                g_of.push(cg);
                back.push((aid, o));
                closed.push(false);
            } else if cg < g_of[nid as usize] {
                g_of[nid as usize] = cg;
                back[nid as usize] = (aid, o);
                closed[nid as usize] = false;
            } else {
                continue;
            }
            seq += 1;
            open.push(Reverse((cg + u64::from(hv), u64::MAX - cg, seq, nid)));
        }
    }
    Ok(None)
}
