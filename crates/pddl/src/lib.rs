//! PDDL and PDDLStream front end, grounding, heuristic search, top-k plans and validation.
//!
//! Pipeline: text → [`sexpr`] (spans) → [`ast`] ([`parse_domain`], [`parse_problem`],
//! [`parse_stream_file`]) → [`Task`] (from files, or built by code) → [`GroundTask`]
//! (relaxed-reachability grounding, bitset states) → [`search()`] / [`top_k()`] → plans, checked
//! by [`validate()`]. [`check_reachable`] answers the prompter's "can this literal be reached in
//! the discrete part of the domain?".
//!
//! ```
//! let domain = "(define (domain d) (:predicates (at ?x) (road ?x ?y))
//!   (:action go :parameters (?x ?y) :precondition (and (at ?x) (road ?x ?y))
//!    :effect (and (at ?y) (not (at ?x)))))";
//! let problem = "(define (problem p) (:domain d) (:objects a b c)
//!   (:init (at a) (road a b) (road b c) (road a c)) (:goal (at c)))";
//! let task = pddl::Task::parse("d.pddl", domain, "p.pddl", problem)?;
//! let ground = task.ground()?;
//! let plans = pddl::top_k(&ground, &pddl::TopKOptions { k: 2, ..Default::default() });
//! let steps: Vec<Vec<String>> = plans.plans.iter().map(|p| p.steps(&ground)).collect();
//! assert_eq!(steps[0], ["(go a c)"]);
//! assert_eq!(steps[1], ["(go a b)", "(go b c)"]);
//! # Ok::<(), pddl::TaskError>(())
//! ```
//!
//! What is supported: `:strips :typing` (with `either`) `:negative-preconditions :equality
//! :disjunctive-preconditions :existential-preconditions :universal-preconditions
//! :conditional-effects :derived-predicates :action-costs` (constant or static-function
//! increases of `total-cost`, `:metric minimize (total-cost)`), constants, and PDDLStream
//! stream files (`:stream` with `:inputs :domain :outputs :certified :fluents`, tests with no
//! outputs, `:rule`, `:function`, `:predicate`). Numeric fluents other than `total-cost` are not.
//!
//! How it works, briefly (the design follows Fast Downward's translator and search):
//! - Normalisation: types become unary static predicates (`either` a union predicate),
//!   formulas go to negation normal form, preconditions to DNF (one action per disjunct,
//!   existentials become extra parameters), universals become derived predicates used
//!   negatively, complex goals a derived goal atom.
//! - Grounding: a Datalog fixpoint over the positive conditions (semi-naive, one queue) gives
//!   the relaxed-reachable atoms; only reachable actions and axioms are instantiated, static
//!   predicates are folded away, a state is a bitset over the fluent and derived atoms.
//! - Axioms: stratified (negation only on lower strata), each stratum evaluated to its least
//!   fixpoint with counters.
//! - Search: greedy best-first, weighted A* and A*, eager and lazy, h_FF / h_add / h_max /
//!   LM-cut, preferred operators in a boosted second open list; time limit and an
//!   `Arc<AtomicBool>` cancel flag checked in the loop. Plans found are shortened by greedy
//!   action elimination and, after a greedy search, by LAMA-style weighted A* restarts pruned
//!   at the best cost, within an expansion budget tied to the first search ([`improve`]).
//! - Top-k ([`TopKMode`]): exact (A* with LM-cut explores every state that can lie on a plan
//!   within a bound, once; the K cheapest paths are read off with exact goal distances; as
//!   SymK's top-k), satisficing (a lazy-greedy first plan, then an h_FF-ordered exploration
//!   around it until K loop-free plans are in the explored graph: for long TAMP skeletons), or
//!   auto (exact within an expansion budget, then satisficing; the default). PDDLStream's
//!   forbid-superset rule is A* over states augmented with the earlier plans' used actions.
//!   A time-out returns the plans found so far, with how many are proven cheapest. Grounding a small TAMP subproblem takes well under a
//!   millisecond, so the solver can rebuild a [`Task`] per subgoal and call [`top_k()`] each time.
//!
//! Written here rather than taken from crates.io: the `pddl` crate parses only (and is EUPL),
//! `miniplan` and `ferroplan` ground and search but neither reads PDDLStream stream files,
//! enumerates top-k plans with PDDLStream's forbid rule, nor can be cancelled from another
//! thread — and the TAMP solver needs all three, in-process, on many small tasks per second.
//! The only dependencies are `thiserror` and `rustc-hash` (fast hashing of integer keys).

pub mod ast;
mod axioms;
pub mod error;
pub mod ground;
pub mod heuristic;
pub mod improve;
pub mod landmarks;
mod lifted;
pub mod lmcut;
mod normalize;
pub mod parse;
pub mod reach;
pub mod search;
pub mod sexpr;
pub mod state;
pub mod successor;
mod symmetry;
mod task;
pub mod topk;
mod typed;
pub mod validate;

pub use error::{ParseError, Span, TaskError};
pub use ground::{GroundAtom, GroundTask, Op};
pub use heuristic::{CostType, HeuristicKind};
pub use parse::{parse_domain, parse_problem, parse_stream_file};
pub use reach::{ContinuousSpec, Reachability, check_reachable, discrete_domain};
pub use search::{Outcome, Plan, SearchOptions, SearchResult, Stats, Strategy, search};
pub use task::{Task, parse_formula, read_file};
pub use topk::{TopKMode, TopKOptions, TopKResult, top_k};
pub use validate::{PlanStep, Validation, parse_plan, validate};
