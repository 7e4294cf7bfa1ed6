//! The solver actor: a TAMP worker. Several run at once, each a process; the manager sends each
//! subproblem attempt to all of them as a deterministic portfolio (slot `i` seeded
//! [`portfolio::slot_seed`]`(seed, i)`, the lowest successful slot wins), cancels the slots a
//! lower success made useless, and re-sends the slots of a worker that died.
//!
//! - [`convert`]: `KitchenPlan` <-> `schema::Solution`, exact (the executor replays it densely);
//! - [`portfolio`]: the manager's side of the portfolio, a plain state machine;
//! - [`queue`]: a worker's queue of slots and its cancel flags;
//! - [`solve()`]: the step, one slot in, a Solution or a Failure out;
//! - [`process`]: the process wrapper (iceoryx2 or zenoh, liveliness token, two threads).
//!
//! Splitting one subproblem's skeletons across workers is not done: the solver refines
//! skeletons lazily while it searches (the next skeleton depends on what refinement learned),
//! so a split would change the result with the number of workers; seeds give the parallelism
//! without that.

pub mod convert;
pub mod portfolio;
pub mod process;
pub mod queue;
mod solve;

pub use solve::{apply_budget, goal_of, solve};
