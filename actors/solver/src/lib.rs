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
//! Split mode (`[solver] split`, `vlm-tamp run --split`) also divides one subproblem's first
//! round of skeletons among the slots (`tamp::Share`): every worker lists the same round, slot
//! `i` of `n` refines positions `i, i + n, …` first and reports each that fails, and the manager
//! takes the solution of the lowest first-round position once every lower one has failed
//! ([`portfolio`] has the rule). After its share slot 0 goes on alone with what it learned, so
//! no solution is lost when every share fails; the other slots stop (`tamp::Share::alone_after`),
//! so a failure is decided once slot 0 has failed, not after every slot has tried every
//! skeleton again. The choice still depends on the seeds only.

pub mod convert;
pub mod portfolio;
pub mod process;
pub mod queue;
mod solve;

pub use solve::{apply_budget, goal_of, solve, solve_plan};
