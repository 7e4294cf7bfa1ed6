//! Top-k planning: K plans, pairwise distinct as action sequences, cheapest first.
//!
//! Plain mode ([`kbest`]) is exact, as SymK's top-k (loops included): A* with an admissible
//! heuristic explores every state that can lie on a plan within a cost bound, each state
//! once; a backward Dijkstra over the explored graph then gives exact goal distances, and the
//! K cheapest paths are read off with those as a perfect heuristic. Symmetric states
//! (interchangeable objects) are merged in a way that keeps every plan ([`crate::symmetry`]).
//!
//! `forbid_superset` mode ([`forbid`]) follows PDDLStream's diverse planner: no plan's action
//! set may contain an earlier plan's.

mod forbid;
mod kbest;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use crate::ground::GroundTask;
use crate::heuristic::HeuristicKind;
use crate::search::{Limits, Outcome, Plan, Stats};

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
    /// Merge states that differ only by a renaming of interchangeable objects (exact: every
    /// plan is still enumerated; plain mode only).
    pub symmetry: bool,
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
            symmetry: true,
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
    /// Why the search stopped early, if it did (time-out or cancel). The plans returned then
    /// are still the cheapest ones, as far as they go.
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
    let mut result = if opts.forbid_superset {
        forbid::forbid(task, opts, &limits, kind)
    } else {
        kbest::kbest(task, opts, &limits, kind)
    };
    result.stats.wall_s = limits.elapsed();
    result
}
