//! Top-k planning: K plans, pairwise distinct as action sequences, cheapest first.
//!
//! Exact mode (`kbest`) is exact, as SymK's top-k (loops included): A* with an admissible
//! heuristic explores every state that can lie on a plan within a cost bound, each state
//! once; a backward Dijkstra over the explored graph then gives exact goal distances, and the
//! K cheapest paths are read off with those as a perfect heuristic. Symmetric states
//! (interchangeable objects) are merged in a way that keeps every plan (`symmetry`).
//!
//! Satisficing mode (`satisficing`, [`TopKMode::Satisficing`]) is for tasks too large for
//! that proof (long TAMP skeletons): a first plan by lazy greedy search, then an A*-ordered
//! exploration on h_FF around it until the explored graph holds K loop-free plans, read off
//! cheapest first. [`TopKMode::Auto`] tries the exact way within an expansion budget first.
//!
//! `forbid_superset` mode (`forbid`) follows PDDLStream's diverse planner: no plan's action
//! set may contain an earlier plan's.
//!
//! Two limits, on purpose:
//! - `forbid_superset` ignores [`TopKOptions::mode`]: each round is the cheapest plan meeting
//!   the rule (exact A* over augmented states). PDDLStream runs a satisficing planner per
//!   round, but then a later round can return a cheaper plan than an earlier one, breaking
//!   [`TopKResult::plans`]' non-decreasing cost; and the rule's rounds are few and small
//!   (the tasks PDDLStream's diverse mode is used on), where the exact rounds are fast.
//! - Satisficing mode does not merge symmetric states. It returns loop-free plans, and over
//!   representatives "loop-free" means never meeting two states that are renamings of each
//!   other, a stricter rule that drops concrete plans (swapping two interchangeable items
//!   and going on). Tried: on an 8-item tray task it then found fewer than 12 plans within
//!   its effort budget, where without symmetry it finds 12 at once.

mod forbid;
mod kbest;
mod lmcache;
mod satisficing;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use crate::ground::GroundTask;
use crate::heuristic::HeuristicKind;
use crate::search::{Limits, Outcome, Plan, Stats};

/// How [`top_k`] searches (plain mode; `forbid_superset` is always exact under its rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopKMode {
    /// The K cheapest plans, proven (SymK's top-k semantics, loops included). On large tasks
    /// the proof may not finish in time; the plans found by then are returned.
    Exact,
    /// K distinct loop-free plans in non-decreasing cost, found fast, with no proof that they
    /// are the cheapest. Object symmetry is not used (module docs say why).
    Satisficing,
    /// Exact until `exact_expansions` states are expanded; if the K plans are not proven by
    /// then, the proven ones followed by satisficing plans (each plan is distinct, costs stay
    /// non-decreasing). Deterministic: the switch depends on expansions, not on time.
    Auto {
        /// Expansion budget of the exact search.
        exact_expansions: u64,
    },
}

impl Default for TopKMode {
    /// [`TopKMode::Auto`] with a budget that small tasks (the kitchen's) never reach.
    fn default() -> Self {
        TopKMode::Auto {
            exact_expansions: 1_000,
        }
    }
}

/// Settings of [`top_k`].
#[derive(Debug, Clone)]
pub struct TopKOptions {
    /// How many plans.
    pub k: usize,
    /// Exact, satisficing, or exact within a budget then satisficing (the default).
    pub mode: TopKMode,
    /// Reject a plan whose action set contains an earlier plan's (PDDLStream's diverse mode).
    /// Always exact, whatever `mode` says (see the module docs for why).
    pub forbid_superset: bool,
    /// Admissible heuristic guiding the search: [`HeuristicKind::LmCut`] (default; h_max on
    /// tasks with conditional effects or axioms), [`HeuristicKind::Max`] or
    /// [`HeuristicKind::Blind`]; others are replaced by LM-cut.
    pub heuristic: HeuristicKind,
    /// Merge states that differ only by a renaming of interchangeable objects (exact: every
    /// plan is still enumerated; exact search only, the satisficing one does not use it).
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
            mode: TopKMode::default(),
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
    /// Plans, in non-decreasing cost.
    pub plans: Vec<Plan>,
    /// How many leading plans are proven the cheapest (all of them in a finished exact run;
    /// fewer after a stop, after which the rest are valid plans found so far; 0 for
    /// satisficing plans).
    pub proven: usize,
    /// True when fewer than `k` plans exist (the search space was exhausted).
    pub exhausted: bool,
    /// Why the search stopped early, if it did (time-out, expansion budget or cancel).
    pub stopped: Option<Outcome>,
    /// Counters.
    pub stats: Stats,
}

/// Enumerates up to `opts.k` distinct plans of `task` in non-decreasing cost (see
/// [`TopKMode`]). Whatever plans are found by a time-out are returned.
pub fn top_k(task: &GroundTask, opts: &TopKOptions) -> TopKResult {
    let kind = match opts.heuristic {
        HeuristicKind::Blind => HeuristicKind::Blind,
        HeuristicKind::Max => HeuristicKind::Max,
        _ => HeuristicKind::LmCut,
    };
    let limits = Limits::new(opts.time_limit, opts.cancel.clone(), None);
    let mut result = if opts.forbid_superset {
        forbid::forbid(task, opts, &limits, kind)
    } else {
        match opts.mode {
            TopKMode::Exact => kbest::kbest(task, opts, &limits, kind),
            TopKMode::Satisficing => satisficing::satisficing(task, opts.k, &[], &limits),
            TopKMode::Auto { exact_expansions } => {
                let budget =
                    Limits::new(opts.time_limit, opts.cancel.clone(), Some(exact_expansions));
                let exact = kbest::kbest(task, opts, &budget, kind);
                if exact.stopped != Some(Outcome::TimedOut) || budget.past_deadline() {
                    exact
                } else {
                    // Out of budget, not of time: the proven plans, then satisficing ones.
                    let proven = &exact.plans[..exact.proven];
                    let mut rest = satisficing::satisficing(task, opts.k, proven, &limits);
                    let mut plans = proven.to_vec();
                    plans.append(&mut rest.plans);
                    rest.plans = plans;
                    rest.proven = exact.proven;
                    rest.stats.expanded += exact.stats.expanded;
                    rest.stats.generated += exact.stats.generated;
                    rest.stats.evaluated += exact.stats.evaluated;
                    rest
                }
            }
        }
    };
    result.stats.wall_s = limits.elapsed();
    result
}
