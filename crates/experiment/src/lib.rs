//! The paper's experiment (Sec. V): methods x problem variants x trials, run in parallel, and
//! summarised as a markdown table and a figure in the layout of the paper's Fig. 4.

pub mod plot;
pub mod runner;
pub mod study;
pub mod summary;

pub use plot::figure;
pub use runner::run_trials;
pub use study::{Cell, Method, Study, Trial};
pub use summary::{CellSummary, Stat, markdown, summarise};
