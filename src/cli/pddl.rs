//! `vlm-tamp pddl solve|validate`: the task planner on its own, for PDDL files.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::{Subcommand, ValueEnum};
use pddl::{HeuristicKind, Outcome, SearchOptions, Strategy, Task, TopKOptions, Validation};

/// Exit code when the planner proves there is no plan (or a plan is invalid).
const EXIT_NO_PLAN: u8 = 1;
/// Exit code when the time limit is hit before an answer.
const EXIT_TIMEOUT: u8 = 3;

/// PDDL sub-commands.
#[derive(Debug, Subcommand)]
pub enum PddlCommand {
    /// Solve a PDDL problem; prints IPC plan lines then `; cost = N`.
    ///
    /// Exit codes: 0 plan found, 1 proven unsolvable, 2 bad input, 3 time-out.
    Solve {
        /// Domain file.
        domain: PathBuf,
        /// Problem file.
        problem: PathBuf,
        /// Enumerate the K cheapest plans (pairwise distinct, non-decreasing cost).
        #[arg(long, value_name = "K")]
        top_k: Option<usize>,
        /// With --top-k: no plan's action set may contain an earlier plan's (PDDLStream's rule).
        #[arg(long, requires = "top_k")]
        forbid_superset: bool,
        /// Find a cheapest plan (A* with h_max).
        #[arg(long, conflicts_with = "top_k")]
        optimal: bool,
        /// Search configuration for satisficing planning.
        #[arg(long, value_enum, default_value_t = Config::LazyGreedy)]
        search: Config,
        /// Give up after this many seconds (exit code 3).
        #[arg(long, value_name = "S")]
        time_limit: Option<f64>,
        /// Print `{"plans": [...], "expanded": N, "wall_s": X}` instead of plan lines.
        #[arg(long)]
        json: bool,
    },
    /// Check a plan file against a problem: reports the first failing precondition or unmet goal.
    ///
    /// Exit codes: 0 valid, 1 invalid, 2 bad input.
    Validate {
        /// Domain file.
        domain: PathBuf,
        /// Problem file.
        problem: PathBuf,
        /// Plan file (IPC format, one `(action arg ...)` per line).
        plan: PathBuf,
    },
}

/// Satisficing search configurations.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Config {
    /// Lazy greedy best-first, h_FF, preferred operators (like lama-first without landmarks).
    LazyGreedy,
    /// Eager greedy best-first, h_FF, preferred operators.
    EagerGreedy,
    /// Eager A* on h_FF with preferred operators, costs + 1 (PDDLStream's ff-astar).
    FfAstar,
    /// Lazy weighted A* (w = 3) on h_FF with preferred operators.
    LazyWastar,
    /// Eager greedy best-first on h_add.
    EagerAdd,
}

impl Config {
    fn options(self) -> SearchOptions {
        let d = SearchOptions::default();
        match self {
            Config::LazyGreedy => d,
            Config::EagerGreedy => SearchOptions { lazy: false, ..d },
            Config::FfAstar => SearchOptions::ff_astar(),
            Config::LazyWastar => SearchOptions {
                strategy: Strategy::Weighted(3),
                ..d
            },
            Config::EagerAdd => SearchOptions {
                lazy: false,
                heuristic: HeuristicKind::Add,
                preferred: false,
                ..d
            },
        }
    }
}

/// Runs a PDDL sub-command.
pub fn run(cmd: PddlCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        PddlCommand::Solve {
            domain,
            problem,
            top_k,
            forbid_superset,
            optimal,
            search,
            time_limit,
            json,
        } => {
            let start = Instant::now();
            let task = Task::from_files(&domain, &problem)?;
            let ground = task.ground()?;
            let limit = match time_limit {
                Some(s) if s.is_finite() && s > 0.0 => Some(Duration::from_secs_f64(s)),
                Some(s) => {
                    anyhow::bail!("--time-limit must be a positive number of seconds, got {s}")
                }
                None => None,
            };
            let remaining = limit.map(|l| l.saturating_sub(start.elapsed()));
            let (plans, status, expanded) = match top_k {
                Some(k) => {
                    let opts = TopKOptions {
                        k,
                        forbid_superset,
                        time_limit: remaining,
                        ..TopKOptions::default()
                    };
                    let r = pddl::top_k(&ground, &opts);
                    let status = match (&r.stopped, r.plans.is_empty()) {
                        (_, false) => 0,
                        (Some(_), true) => EXIT_TIMEOUT,
                        (None, true) => EXIT_NO_PLAN,
                    };
                    (r.plans, status, r.stats.expanded)
                }
                None => {
                    let mut opts = if optimal {
                        SearchOptions::optimal()
                    } else {
                        search.options()
                    };
                    opts.time_limit = remaining;
                    let r = pddl::search(&ground, &opts);
                    match r.outcome {
                        Outcome::Plan(p) => (vec![p], 0, r.stats.expanded),
                        Outcome::Unsolvable => (vec![], EXIT_NO_PLAN, r.stats.expanded),
                        Outcome::TimedOut | Outcome::Cancelled => {
                            (vec![], EXIT_TIMEOUT, r.stats.expanded)
                        }
                    }
                }
            };
            let wall_s = start.elapsed().as_secs_f64();
            if json {
                let plans: Vec<_> = plans
                    .iter()
                    .map(|p| serde_json::json!({"actions": p.steps(&ground), "cost": p.cost}))
                    .collect();
                let status_name = match status {
                    0 => "solved",
                    EXIT_NO_PLAN => "unsolvable",
                    _ => "timeout",
                };
                let out = serde_json::json!({"plans": plans, "expanded": expanded, "wall_s": wall_s, "status": status_name});
                println!("{out}");
            } else {
                for (i, p) in plans.iter().enumerate() {
                    if i > 0 {
                        println!();
                    }
                    for s in p.steps(&ground) {
                        println!("{s}");
                    }
                    println!("; cost = {}", p.cost);
                }
                match status {
                    EXIT_NO_PLAN => eprintln!("no plan: the search proved the goal unreachable"),
                    EXIT_TIMEOUT if plans.is_empty() => {
                        eprintln!("time limit reached before a plan was found")
                    }
                    _ => {}
                }
            }
            Ok(ExitCode::from(status))
        }
        PddlCommand::Validate {
            domain,
            problem,
            plan,
        } => {
            let task = Task::from_files(&domain, &problem)?;
            let text = std::fs::read_to_string(&plan)
                .with_context(|| format!("cannot read plan {}", plan.display()))?;
            let steps = pddl::parse_plan(&plan.display().to_string(), &text)?;
            match pddl::validate(&task, &steps)? {
                Validation::Valid { cost } => {
                    println!("plan valid: {} step(s), cost {cost}", steps.len());
                    Ok(ExitCode::SUCCESS)
                }
                Validation::StepFailed {
                    step,
                    action,
                    reason,
                } => {
                    println!("plan invalid: step {step} {action}: {reason}");
                    Ok(ExitCode::from(EXIT_NO_PLAN))
                }
                Validation::GoalNotReached { unmet } => {
                    println!(
                        "plan invalid: goal not reached; false at the end: {}",
                        unmet.join(" ")
                    );
                    Ok(ExitCode::from(EXIT_NO_PLAN))
                }
            }
        }
    }
}
