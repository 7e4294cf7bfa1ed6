//! Plain Rust forms of the root messages that are not shared tables.

mod episode;
mod solver;

pub use episode::{
    EpisodeReport, Goal, Heartbeat, ImageRef, Plan, PlanItem, SceneImage, StateRequest, Turn,
    VlmExchange, VlmQuery,
};
pub use solver::{
    ActionPattern, Budget, Cancel, Execute, Executed, Failure, StepCheck, Subproblem,
};
