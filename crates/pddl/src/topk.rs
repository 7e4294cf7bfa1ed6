//! Top-k planning: K plans, pairwise distinct as action sequences, cheapest first.
//!
//! Plain mode is the K-shortest-paths search on the state space: A* over *paths* (each path
//! node points to its parent), a path to a state is dropped once K earlier paths to it were
//! no more expensive, and the j-th time a goal state is taken gives the j-th cheapest plan.
//! With an admissible heuristic (LM-cut by default) and pathmax, plans come out in
//! non-decreasing cost and are exactly the K cheapest (loops included, as in SymK's top-k).
//!
//! `forbid_superset` mode follows PDDLStream's diverse planner: no plan's action set may
//! contain an earlier plan's. Each next plan is the cheapest plan meeting that rule, found by
//! A* over states augmented with which earlier-plan actions the path has used (the compilation
//! PDDLStream does with flag atoms and a dead-end axiom, without re-grounding). The rule only
//! removes plans, so costs are non-decreasing here too.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ground::GroundTask;
use crate::heuristic::{CostType, HeuristicKind, INF, Relaxed};
use crate::search::{Limits, Outcome, Plan, Stats};
use crate::state::StateRegistry;
use crate::successor::{Successors, apply};

/// Settings of [`top_k`].
#[derive(Debug, Clone)]
pub struct TopKOptions {
    /// How many plans.
    pub k: usize,
    /// Reject a plan whose action set contains an earlier plan's (PDDLStream's diverse mode).
    pub forbid_superset: bool,
    /// Admissible heuristic guiding the search: [`HeuristicKind::LmCut`] (default; h_max on
    /// tasks with conditional effects or axioms), [`HeuristicKind::Max`] or
    /// [`HeuristicKind::Blind`]; others are replaced by LM-cut.
    pub heuristic: HeuristicKind,
    /// Stop after this long, returning the plans found so far.
    pub time_limit: Option<Duration>,
    /// Stop when set (from another thread).
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Default for TopKOptions {
    fn default() -> Self {
        TopKOptions {
            k: 12,
            forbid_superset: false,
            heuristic: HeuristicKind::LmCut,
            time_limit: None,
            cancel: None,
        }
    }
}

/// Result of [`top_k`].
#[derive(Debug, Clone, PartialEq)]
pub struct TopKResult {
    /// Plans, cheapest first.
    pub plans: Vec<Plan>,
    /// True when fewer than `k` plans exist (the search space was exhausted).
    pub exhausted: bool,
    /// Why the search stopped early, if it did (time-out or cancel).
    pub stopped: Option<Outcome>,
    /// Counters.
    pub stats: Stats,
}

/// Enumerates up to `opts.k` plans of `task`, cheapest first.
pub fn top_k(task: &GroundTask, opts: &TopKOptions) -> TopKResult {
    let limits = Limits::new(opts.time_limit, opts.cancel.clone(), None);
    let kind = match opts.heuristic {
        HeuristicKind::Blind => HeuristicKind::Blind,
        HeuristicKind::Max => HeuristicKind::Max,
        _ => HeuristicKind::LmCut,
    };
    let mut ctx = Ctx {
        task,
        h: Relaxed::new(task, kind, CostType::Normal),
        succ: Successors::new(task),
        axioms: task.axiom_eval.clone(),
        reg: StateRegistry::new(task.words()),
        hcache: Vec::new(),
        children: Vec::new(),
        stats: Stats::default(),
    };
    let mut result = if opts.forbid_superset {
        forbid(&mut ctx, opts, &limits)
    } else {
        kshortest(&mut ctx, opts, &limits)
    };
    ctx.stats.wall_s = limits.elapsed();
    result.stats = ctx.stats;
    result
}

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

struct PathNode {
    state: u32,
    parent: u32,
    op: u32,
    g: u64,
}

const NONE: u32 = u32::MAX;

fn path_ops(nodes: &[PathNode], mut i: u32) -> Vec<u32> {
    let mut ops = Vec::new();
    while nodes[i as usize].parent != NONE {
        ops.push(nodes[i as usize].op);
        i = nodes[i as usize].parent;
    }
    ops.reverse();
    ops
}

/// The g values of the (at most k) cheapest paths taken from the open list at one state.
/// A new path to the state is useless once k earlier ones are no more expensive: each of them
/// extends with the new path's suffix into a plan at most as cheap. With a consistent
/// heuristic this is the classic "expand each state k times"; with an inconsistent one
/// (LM-cut) it stays exact.
fn dominated(popped: &[u64], k: usize, g: u64) -> bool {
    popped.len() >= k && popped.iter().all(|&x| x <= g)
}

fn record(popped: &mut Vec<u64>, k: usize, g: u64) {
    popped.push(g);
    if popped.len() > k {
        let (i, _) = popped
            .iter()
            .enumerate()
            .max_by_key(|(_, x)| **x)
            .unwrap_or((0, &0));
        popped.swap_remove(i);
    }
}

fn kshortest(cx: &mut Ctx, opts: &TopKOptions, limits: &Limits) -> TopKResult {
    let task = cx.task;
    let k = opts.k;
    let mut plans = Vec::new();
    let (root, h0) = cx.intern(&task.init);
    let mut nodes = vec![PathNode {
        state: root,
        parent: NONE,
        op: NONE,
        g: 0,
    }];
    let mut popped: Vec<Vec<u64>> = Vec::new();
    let mut open = BinaryHeap::new();
    if h0 != INF && k > 0 {
        open.push(Reverse((u64::from(h0), u64::MAX, 0u32)));
    }
    let mut succs = Vec::new();
    while let Some(Reverse((f, _, ni))) = open.pop() {
        if let Some(o) = limits.check(cx.stats.expanded) {
            return TopKResult {
                plans,
                exhausted: false,
                stopped: Some(o),
                stats: Stats::default(),
            };
        }
        let (sid, g) = (nodes[ni as usize].state, nodes[ni as usize].g);
        if popped.len() <= sid as usize {
            popped.resize(sid as usize + 1, Vec::new());
        }
        if dominated(&popped[sid as usize], k, g) {
            continue;
        }
        record(&mut popped[sid as usize], k, g);
        if task.is_goal(cx.reg.get(sid)) {
            plans.push(Plan {
                ops: path_ops(&nodes, ni),
                cost: g,
            });
            if plans.len() >= k {
                return TopKResult {
                    plans,
                    exhausted: false,
                    stopped: None,
                    stats: Stats::default(),
                };
            }
        }
        cx.stats.expanded += 1;
        cx.successors(sid, &mut succs);
        for &(o, cid, hv) in &succs {
            let cg = g + u64::from(task.ops[o as usize].cost);
            if hv == INF
                || popped
                    .get(cid as usize)
                    .is_some_and(|p| dominated(p, k, cg))
            {
                continue;
            }
            let id = nodes.len() as u32;
            nodes.push(PathNode {
                state: cid,
                parent: ni,
                op: o,
                g: cg,
            });
            // Pathmax keeps f monotone along paths, so plans leave the list cheapest first
            // even with an inconsistent heuristic. Ties: deeper first, then first generated.
            let cf = f.max(cg + u64::from(hv));
            open.push(Reverse((cf, u64::MAX - cg, id)));
        }
    }
    TopKResult {
        plans,
        exhausted: true,
        stopped: None,
        stats: Stats::default(),
    }
}

fn forbid(cx: &mut Ctx, opts: &TopKOptions, limits: &Limits) -> TopKResult {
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
                    plans,
                    exhausted: true,
                    stopped: None,
                    stats: Stats::default(),
                };
            }
            Err(o) => {
                return TopKResult {
                    plans,
                    exhausted: false,
                    stopped: Some(o),
                    stats: Stats::default(),
                };
            }
        }
    }
    TopKResult {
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
