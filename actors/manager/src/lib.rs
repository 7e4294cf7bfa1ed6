//! The problem manager: the paper's Algorithm 1 as a library.
//!
//! A goal goes to the VLM (through the prompter); each subgoal (or action) it answers is checked
//! symbolically, then given to the TAMP solver with a reduced set of planning objects, up to
//! N_TAMP attempts with the set growing by the objects that got in the way; a solution is
//! executed and the world observed again; a failure goes back to the VLM, at most N_reprompt
//! times. The geometric side is an [`Engine`]: the kitchen's solver and executor in process, or
//! messages to the solver and executor actors in the pipeline.

mod ahead;
pub mod bus;
mod episode;
pub mod goal;
pub mod pure;
pub mod reduce;
mod report;

pub use ahead::AHEAD_DEPTH;
pub use episode::{
    Engine, EpisodeConfig, EpisodeError, Event, Job, JobFailure, Observation, Solved, run_episode,
};
pub use goal::{EpisodeFacts, Target};
pub use report::{EpisodeReport, Method, SubproblemRecord};
