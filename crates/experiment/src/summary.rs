//! Per-cell aggregates of the episode reports, and the markdown table.

use std::collections::BTreeMap;

use manager::EpisodeReport;
use serde::{Deserialize, Serialize};

use crate::study::{Cell, Study};

/// Mean and standard deviation of one metric over a cell's trials.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one trial).
    pub std: f64,
}

impl Stat {
    fn of(xs: &[f64]) -> Stat {
        if xs.is_empty() {
            return Stat::default();
        }
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = if xs.len() > 1 {
            xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        Stat {
            mean,
            std: var.sqrt(),
        }
    }
}

/// The aggregates of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellSummary {
    /// The cell.
    pub cell: Cell,
    /// Trials that ran.
    pub trials: usize,
    /// Trials that could not run (errors), with their messages.
    pub errors: Vec<String>,
    /// Task success rate (0..1).
    pub success: f64,
    /// Task completion (0..1).
    pub completion: Stat,
    /// Subproblems generated (solved + unfinished of the last query).
    pub subproblems: Stat,
    /// Subproblems solved.
    pub solved: Stat,
    /// Plan length (actions executed).
    pub actions: Stat,
    /// Actions TAMP inserted.
    pub inserted: Stat,
    /// Reprompts used.
    pub reprompts: Stat,
    /// Planning seconds per episode.
    pub planning_s: Stat,
    /// Wall seconds per episode.
    pub wall_s: Stat,
}

/// Aggregates reports (with the cell each belongs to) per cell, in study order.
pub fn summarise(
    study: &Study,
    results: &[(Cell, Result<EpisodeReport, String>)],
) -> Vec<CellSummary> {
    let mut by_cell: BTreeMap<&Cell, (Vec<&EpisodeReport>, Vec<String>)> = BTreeMap::new();
    for (cell, r) in results {
        let e = by_cell.entry(cell).or_default();
        match r {
            Ok(rep) => e.0.push(rep),
            Err(msg) => e.1.push(msg.clone()),
        }
    }
    let mut out = Vec::new();
    for variant in &study.variants {
        for method in &study.methods {
            let cell = Cell {
                method: *method,
                variant: variant.clone(),
            };
            let (reps, errors) = by_cell.get(&cell).cloned().unwrap_or_default();
            let col = |f: &dyn Fn(&EpisodeReport) -> f64| {
                Stat::of(&reps.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            out.push(CellSummary {
                trials: reps.len(),
                success: if reps.is_empty() {
                    0.0
                } else {
                    reps.iter().filter(|r| r.success).count() as f64 / reps.len() as f64
                },
                completion: col(&|r| r.completion),
                subproblems: col(&|r| r.subproblems as f64),
                solved: col(&|r| r.solved as f64),
                actions: col(&|r| r.actions as f64),
                inserted: col(&|r| r.inserted as f64),
                reprompts: col(&|r| f64::from(r.reprompts)),
                planning_s: col(&|r| r.planning_s),
                wall_s: col(&|r| r.wall_s),
                errors,
                cell,
            });
        }
    }
    out
}

/// The markdown table: one row per cell.
pub fn markdown(summaries: &[CellSummary], note: &str) -> String {
    let mut s = String::new();
    if !note.is_empty() {
        s.push_str(note);
        s.push_str("\n\n");
    }
    s.push_str(
        "| variant | method | trials | success | completion | subproblems | solved | plan length | TAMP added | reprompts | planning s | wall s |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for c in summaries {
        s.push_str(&format!(
            "| {} | {} | {}{} | {:.0} % | {:.0} ± {:.0} % | {:.1} | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} | {:.2} |\n",
            c.cell.variant,
            c.cell.method.label(),
            c.trials,
            if c.errors.is_empty() {
                String::new()
            } else {
                format!(" ({} errors)", c.errors.len())
            },
            100.0 * c.success,
            100.0 * c.completion.mean,
            100.0 * c.completion.std,
            c.subproblems.mean,
            c.solved.mean,
            c.actions.mean,
            c.inserted.mean,
            c.reprompts.mean,
            c.planning_s.mean,
            c.wall_s.mean,
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sample_std() {
        let s = Stat::of(&[1.0, 2.0, 3.0]);
        assert!((s.mean - 2.0).abs() < 1e-12 && (s.std - 1.0).abs() < 1e-12);
        assert_eq!(Stat::of(&[]), Stat::default());
        assert_eq!(Stat::of(&[4.0]).std, 0.0);
    }
}
