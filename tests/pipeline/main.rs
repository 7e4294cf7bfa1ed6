//! `vlm-tamp run` as a pipeline of processes, end to end (one test binary, run with
//! `cargo test -p vlm-tamp --test pipeline`).
//!
//! Which tests play a whole episode and which a short one (CI runs this debug build on 2 cores):
//! - `whole`: the default goal, "make chicken soup" on obstacles-dual (15 subgoals, ~7 s of
//!   solving in a debug build), wherever the claim is about an episode as a whole: the local
//!   pipeline gives the in-process report, its recording replays to the same report, two
//!   workers over zenoh, a worker SIGKILLed in the middle of the episode. The references (the
//!   in-process episode for one worker, the local two-worker pipeline for two) are computed
//!   once and shared: six whole episodes in all, about a minute of CPU in a debug build.
//! - `short`: "get the chicken" (tests/data/short-recipes.toml, easy-dual, one subgoal) where the
//!   length adds nothing: a run SIGKILLed at its first subproblem (a longer episode would only
//!   be killed later) and the next run's cleanup, the pure-TAMP baseline through the pipeline
//!   (the whole chicken-soup goal in one TAMP call is 6–60 s and fails on obstacles-dual), the
//!   shipped recording.
//!
//! Every run has its own iceoryx2 prefix and zenoh port, so the tests run in parallel.

mod common;
mod short;
mod whole;
