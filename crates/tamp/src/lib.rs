//! A PDDLStream-style task-and-motion planner.
//!
//! One solve: the streams of a stream file are instantiated *optimistically* (placeholder
//! outputs) from the problem's facts; crates/pddl enumerates plan skeletons over the optimistic
//! facts in order of increasing length (top-k); each skeleton is refined by calling the real
//! samplers in order, simulating the world along it, backtracking over sampled values. A skeleton
//! that fails teaches the symbolic task something before the next skeletons are drawn: when the
//! samplers at the failing step collided with objects of the task, that step's operator (and its
//! siblings with the same objects) now requires those objects to have moved away first; when
//! nothing was in the way, the operator is disabled. This is how the solver inserts "open the
//! fridge door" or "move the lid" that nobody asked for, and it is what makes 12 skeletons enough.
//!
//! The solver is generic over [`Samplers`]: the kitchen's samplers live in crates/motion, wired up
//! by the caller. Everything random flows from [`Settings::seed`].

mod blame;
pub mod clock;
mod error;
pub mod kitchen;
mod learn;
mod optimistic;
mod problem;
mod progress;
mod refine;
mod samplers;
mod share;
mod skeletons;
mod solver;
mod support;

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

pub use error::TampError;
pub use problem::{ActionPattern, Fact, Problem};
pub use refine::RefineStats;
pub use samplers::{Input, Samplers, StreamFailure, TestOutcome};
pub use share::{Share, ShareEvent, ShareSink};
pub use solver::Solver;

/// Budgets and knobs of one solve.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Plan skeletons tried at most (the paper: 12).
    pub max_skeletons: usize,
    /// Optimistic level bound: how many sampler applications may chain.
    pub max_level: u32,
    /// Streams whose outputs are functions of their inputs (motion plans, IK), which do not
    /// raise the level.
    pub level_free: Vec<String>,
    /// Sampler calls per stream instance, unless [`Settings::samples`] says otherwise.
    pub samples_per_instance: u32,
    /// Per-stream overrides of the sampler calls per instance.
    pub samples: BTreeMap<String, u32>,
    /// Sampler calls in all.
    pub max_samples: u64,
    /// Sampler calls spent on one skeleton before moving on to the next.
    pub max_samples_per_skeleton: u64,
    /// Sampler calls of a first, brief try of each skeleton among several of the same length
    /// before any gets the rest of its [`Settings::max_samples_per_skeleton`] (0: no probe).
    pub probe_samples: u64,
    /// Actions that only move the robot's base (refined after the step they lead to).
    pub motion_actions: Vec<String>,
    /// Fluent predicates whose atoms may be learned as blockers, `(pred object ...)`.
    pub blocker_fluents: Vec<String>,
    /// Static predicates whose objects are interchangeable as far as blockers go (the arms,
    /// `(Controllable ?a)`): a door in the way of one arm's reach is in the way of the other's,
    /// so a blocker learned for a step is learned for its siblings with any of these objects.
    pub blocker_wildcards: Vec<String>,
    /// Fluent predicates saying a hand holds something: when a step fails with nothing named
    /// in the way while one holds, the step is made to wait for the release (not disabled).
    pub hand_fluents: Vec<String>,
    /// Optimistic stream instances at most.
    pub max_instances: usize,
    /// Wall-clock safety net of the whole solve. The budgets that shape a solve count work
    /// (skeletons, samples, expansions), so that a seed gives the same result on a loaded
    /// machine; this limit only stops a solve whose work budgets are far too large, and a
    /// solve it stops is reported as aborted.
    pub time_limit: Option<Duration>,
    /// Stops the solve when set (from another thread).
    pub cancel: Option<Arc<AtomicBool>>,
    /// Seed of every sampler call.
    pub seed: u64,
    /// States exact top-k may expand per round before satisficing plans fill the round.
    pub skeleton_expansions: u64,
    /// States the greedy search may expand when top-k offers no fresh skeleton.
    pub greedy_expansions: u64,
    /// Give up when this many skeletons fail at the same discrete action (0: never):
    /// a subgoal whose last step cannot be refined, whatever is moved out of its way first,
    /// fails in a few skeletons instead of its whole time budget.
    pub max_stuck: usize,
    /// Give a skeleton up as soon as a step's fluent samplers, dry in two states, are confirmed
    /// blocked by an object no earlier step acts on (see `refine/structural.rs`).
    pub give_up_blocked: bool,
    /// Sampler calls for an instance of a fluent stream whose sibling (another grasp of the
    /// same object, in the same state) ran dry with objects in its way (0: no cap, the
    /// stream's own count).
    pub dry_sibling_calls: u32,
    /// Sampler calls for an instance of a fluent stream that the samplers call interchangeable
    /// with one that ran dry with objects in its way, in the same state (a stance for a grasp
    /// and for its half-turn twin, see [`Samplers::interchangeable`]), in every search, probed
    /// or not (`None`: no cap). 0 by default: the twin's calls would draw from the very set of
    /// stances that just ran dry, and, left uncalled, it is not among the failed calls the
    /// blame test re-runs either (their re-runs then cover more approaches).
    pub twin_calls: Option<u32>,
    /// While a skeleton is probed, a step whose fluent sampler ran dry with objects in its way
    /// (every grasp tried) pauses the probe instead of re-sampling earlier steps' values: the
    /// arm variants get their brief try before this skeleton backtracks for its marginal reach.
    pub probe_pause_dry: bool,
    /// A fluent sampler or test that failed only on collisions rests on the choices behind the
    /// objects it names (their poses, positions and the held objects' grasps), not on every
    /// earlier choice: the search jumps back to those (`refine/search.rs`).
    pub collision_conflicts: bool,
    /// Split mode: the part of the first round of skeletons this solve refines first.
    pub share: Option<Share>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_skeletons: 12,
            max_level: 2,
            level_free: Vec::new(),
            samples_per_instance: 4,
            samples: BTreeMap::new(),
            max_samples: 5_000,
            max_samples_per_skeleton: 400,
            probe_samples: 40,
            motion_actions: vec!["move_base".into()],
            blocker_fluents: vec!["atpose".into(), "atposition".into()],
            blocker_wildcards: vec!["controllable".into()],
            hand_fluents: vec!["atgrasp".into()],
            max_instances: 50_000,
            time_limit: Some(Duration::from_secs(120)),
            cancel: None,
            seed: 0,
            skeleton_expansions: 1_000,
            greedy_expansions: 100_000,
            max_stuck: 4,
            give_up_blocked: true,
            dry_sibling_calls: 1,
            twin_calls: Some(0),
            probe_pause_dry: true,
            collision_conflicts: true,
            share: None,
        }
    }
}

impl Settings {
    /// Sampler calls allowed per instance of `stream`.
    pub fn samples_for(&self, stream: &str) -> u32 {
        self.samples
            .get(stream)
            .copied()
            .unwrap_or(self.samples_per_instance)
    }
}

/// One step of a solution: an action with its arguments and, for continuous ones, their values.
#[derive(Debug, Clone)]
pub struct Step<V> {
    /// Action schema name.
    pub action: String,
    /// Argument names (placeholders such as `#q12` for sampled values).
    pub args: Vec<String>,
    /// The value of each argument (`None` for discrete objects).
    pub values: Vec<Option<V>>,
}

impl<V> Step<V> {
    /// `(pick left chicken-leg ...)`, discrete arguments only.
    pub fn discrete(&self) -> String {
        let args: Vec<&str> = self
            .args
            .iter()
            .zip(&self.values)
            .filter(|(_, v)| v.is_none())
            .map(|(a, _)| a.as_str())
            .collect();
        format!("({} {})", self.action, args.join(" "))
    }
}

/// Counters of one solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    /// Skeletons refined.
    pub skeletons: usize,
    /// Top-k calls.
    pub rounds: usize,
    /// Optimistic stream instances.
    pub instances: usize,
    /// Ground operators of the optimistic task.
    pub operators: usize,
    /// Blocker constraints learned.
    pub learned: usize,
    /// Operators disabled.
    pub disabled: usize,
    /// Sampler and test calls.
    pub refine: RefineStats,
    /// States the task planner expanded (top-k and greedy search).
    pub expansions: u64,
    /// Seconds in task planning (grounding and top-k).
    pub planning_s: f64,
    /// Seconds in all.
    pub wall_s: f64,
    /// Split mode: the first-round position of the skeleton that was refined, when the
    /// solution came from this solve's share (None: found after the first round, or unshared).
    pub share_position: Option<usize>,
}

/// A solved problem.
#[derive(Debug, Clone)]
pub struct Solution<V> {
    /// The steps, in order.
    pub steps: Vec<Step<V>>,
    /// What it took.
    pub stats: Stats,
    /// Objects collided with while searching (also when solved).
    pub collided: BTreeMap<String, u32>,
}

/// A problem the solver could not solve within its budget.
#[derive(Debug, Clone)]
pub struct Failure {
    /// Why, in a sentence.
    pub reason: String,
    /// The movable or articulated objects in the way, with counts (the paper's O_c).
    pub collided: BTreeMap<String, u32>,
    /// The budget or cancel flag ended the search (rather than running out of skeletons).
    pub aborted: bool,
    /// What it took.
    pub stats: Stats,
}
