//! PDDL and PDDLStream front end, grounding, heuristic search, top-k plans and validation.
//!
//! Pipeline: text → [`sexpr`] (spans) → [`ast`] (`parse_domain`, `parse_problem`,
//! `parse_stream_file`) → [`Task`] (from files or built by code) → [`GroundTask`]
//! (relaxed-reachability grounding, bitset states) → [`search()`] / [`top_k()`] → plans, checked
//! by [`validate()`].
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
mod lifted;
pub mod lmcut;
mod normalize;
pub mod parse;
pub mod sexpr;
pub mod state;
mod task;

pub use error::{ParseError, Span, TaskError};
pub use ground::{GroundAtom, GroundTask, Op};
pub use parse::{parse_domain, parse_problem, parse_stream_file};
pub use task::{Task, parse_formula, read_file};
pub mod heuristic;
pub mod reach;
pub mod search;
pub mod successor;
pub mod topk;
pub mod validate;

pub use heuristic::{CostType, HeuristicKind};
pub use reach::{ContinuousSpec, Reachability, check_reachable, discrete_domain};
pub use search::{Outcome, Plan, SearchOptions, SearchResult, Stats, Strategy, search};
pub use topk::{TopKOptions, TopKResult, top_k};
pub use validate::{PlanStep, Validation, parse_plan, validate};
