//! `vlm-tamp pddl solve|validate`: the task planner on its own, for PDDL files.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::{Subcommand, ValueEnum};
use pddl::{
    HeuristicKind, Outcome, SearchOptions, Strategy, Task, TopKMode, TopKOptions, Validation,
};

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
        /// With --top-k: exact (proven cheapest), satisficing (fast, no proof) or auto (exact
        /// within 1000 expansions, then satisficing).
        #[arg(long, value_enum, default_value_t = TopKModeArg::Exact, requires = "top_k")]
        top_k_mode: TopKModeArg,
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

/// Top-k modes (see `pddl::TopKMode`).
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TopKModeArg {
    /// The K cheapest plans, proven.
    Exact,
    /// K distinct plans in non-decreasing cost, fast, without proof.
    Satisficing,
    /// Exact within an expansion budget, then satisficing.
    Auto,
}

impl TopKModeArg {
    fn mode(self) -> TopKMode {
        match self {
            TopKModeArg::Exact => TopKMode::Exact,
            TopKModeArg::Satisficing => TopKMode::Satisficing,
            TopKModeArg::Auto => TopKMode::default(),
        }
    }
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
    let stdout = std::io::stdout();
    let code = execute(cmd, &mut stdout.lock())?;
    Ok(ExitCode::from(code))
}

/// Runs a sub-command, writing its report to `out`; returns the exit code (errors are bad
/// input, exit code 2, reported by the caller).
fn execute(cmd: PddlCommand, out: &mut dyn Write) -> anyhow::Result<u8> {
    match cmd {
        PddlCommand::Solve {
            domain,
            problem,
            top_k,
            forbid_superset,
            top_k_mode,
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
            let mut proven = None;
            let (plans, status, expanded) = match top_k {
                Some(k) => {
                    let opts = TopKOptions {
                        k,
                        forbid_superset,
                        mode: top_k_mode.mode(),
                        time_limit: remaining,
                        ..TopKOptions::default()
                    };
                    let r = pddl::top_k(&ground, &opts);
                    proven = Some(r.proven);
                    // A stopped run is a time-out even with plans: they may not be all K.
                    let status = match (&r.stopped, r.plans.is_empty()) {
                        (Some(_), _) => EXIT_TIMEOUT,
                        (None, false) => 0,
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
                let mut json = serde_json::json!({"plans": plans, "expanded": expanded, "wall_s": wall_s, "status": status_name});
                if let Some(n) = proven {
                    // How many leading plans are proven cheapest (top-k only).
                    json["proven"] = n.into();
                }
                writeln!(out, "{json}")?;
            } else {
                for (i, p) in plans.iter().enumerate() {
                    if i > 0 {
                        writeln!(out)?;
                    }
                    for s in p.steps(&ground) {
                        writeln!(out, "{s}")?;
                    }
                    writeln!(out, "; cost = {}", p.cost)?;
                }
                match status {
                    EXIT_NO_PLAN => eprintln!("no plan: the search proved the goal unreachable"),
                    EXIT_TIMEOUT if plans.is_empty() => {
                        eprintln!("time limit reached before a plan was found")
                    }
                    EXIT_TIMEOUT => eprintln!(
                        "time limit reached: {} plans found, the first {} proven cheapest",
                        plans.len(),
                        proven.unwrap_or(0)
                    ),
                    _ => {}
                }
            }
            Ok(status)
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
                    writeln!(out, "plan valid: {} step(s), cost {cost}", steps.len())?;
                    Ok(0)
                }
                Validation::StepFailed {
                    step,
                    action,
                    reason,
                } => {
                    writeln!(out, "plan invalid: step {step} {action}: {reason}")?;
                    Ok(EXIT_NO_PLAN)
                }
                Validation::GoalNotReached { unmet } => {
                    writeln!(
                        out,
                        "plan invalid: goal not reached; false at the end: {}",
                        unmet.join(" ")
                    )?;
                    Ok(EXIT_NO_PLAN)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn domains() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("crates/pddl/tests/domains")
    }

    fn tmp(name: &str, text: &str) -> PathBuf {
        let p = std::env::temp_dir().join(format!("vlm-tamp-cli-{}-{name}", std::process::id()));
        if let Err(e) = std::fs::write(&p, text) {
            panic!("write {}: {e}", p.display());
        }
        p
    }

    fn solve(
        d: PathBuf,
        p: PathBuf,
        top_k: Option<usize>,
        optimal: bool,
        time_limit: Option<f64>,
        json: bool,
    ) -> (anyhow::Result<u8>, String) {
        let cmd = PddlCommand::Solve {
            domain: d,
            problem: p,
            top_k,
            forbid_superset: false,
            top_k_mode: TopKModeArg::Exact,
            optimal,
            search: Config::LazyGreedy,
            time_limit,
            json,
        };
        let mut buf = Vec::new();
        let r = execute(cmd, &mut buf);
        (r, String::from_utf8_lossy(&buf).into_owned())
    }

    fn validate(d: PathBuf, p: PathBuf, plan: PathBuf) -> (anyhow::Result<u8>, String) {
        let mut buf = Vec::new();
        let r = execute(
            PddlCommand::Validate {
                domain: d,
                problem: p,
                plan,
            },
            &mut buf,
        );
        (r, String::from_utf8_lossy(&buf).into_owned())
    }

    #[test]
    fn solve_prints_ipc_lines_then_cost_and_the_plan_validates() {
        let (d, p) = (
            domains().join("blocksworld/domain.pddl"),
            domains().join("blocksworld/p01.pddl"),
        );
        let (code, out) = solve(d.clone(), p.clone(), None, true, None, false);
        assert_eq!(code.ok(), Some(0));
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 7, "{out}");
        assert!(
            lines[..6]
                .iter()
                .all(|l| l.starts_with('(') && l.ends_with(')'))
        );
        assert_eq!(lines[6], "; cost = 6");
        let (code, report) = validate(d, p, tmp("plan.txt", &out));
        assert_eq!(code.ok(), Some(0), "{report}");
    }

    #[test]
    fn json_top_k_lists_plans_expansions_and_time() {
        let d = domains().join("roads-costs");
        let (code, out) = solve(
            d.join("domain.pddl"),
            d.join("p01.pddl"),
            Some(3),
            false,
            None,
            true,
        );
        assert_eq!(code.ok(), Some(0));
        let j: serde_json::Value = serde_json::from_str(&out).unwrap_or_default();
        let costs: Vec<u64> = j["plans"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|p| p["cost"].as_u64())
            .collect();
        assert_eq!(costs, vec![6, 10, 10]);
        assert!(j["expanded"].as_u64().is_some() && j["wall_s"].as_f64().is_some());
        assert_eq!(j["plans"][0]["actions"][0], "(drive a b)");
    }

    #[test]
    fn proven_unsolvable_is_exit_1() {
        let d = domains().join("roads-costs/domain.pddl");
        let p = tmp(
            "unsolvable.pddl",
            "(define (problem u) (:domain roads) (:objects a b - city) (:init (at a) (road b a)) (:goal (at b)))",
        );
        assert_eq!(
            solve(d.clone(), p.clone(), None, false, None, false).0.ok(),
            Some(EXIT_NO_PLAN)
        );
        assert_eq!(
            solve(d.clone(), p.clone(), None, true, None, false).0.ok(),
            Some(EXIT_NO_PLAN)
        );
        assert_eq!(
            solve(d, p, Some(2), false, None, false).0.ok(),
            Some(EXIT_NO_PLAN)
        );
    }

    #[test]
    fn bad_input_is_an_error_with_file_line_column() {
        let broken = tmp(
            "broken.pddl",
            "(define (domain bw)\n  (:predicates (on ?x ?y)\n",
        );
        let (r, _) = solve(
            broken,
            domains().join("blocksworld/p01.pddl"),
            None,
            false,
            None,
            false,
        );
        let msg = r.err().map(|e| format!("{e:#}")).unwrap_or_default();
        assert!(
            msg.contains("broken.pddl:3:1") && msg.contains("expected `)`"),
            "{msg}"
        );
        let (r, _) = solve(
            PathBuf::from("/nonexistent/d.pddl"),
            domains().join("blocksworld/p01.pddl"),
            None,
            false,
            None,
            false,
        );
        assert!(
            r.err()
                .is_some_and(|e| e.to_string().contains("cannot read /nonexistent/d.pddl"))
        );
        let (r, _) = solve(
            domains().join("blocksworld/domain.pddl"),
            domains().join("blocksworld/p01.pddl"),
            None,
            false,
            Some(-1.0),
            false,
        );
        assert!(r.is_err());
    }

    #[test]
    fn time_out_is_exit_3() {
        let n = 40;
        let big = tmp(
            "gripper-big.pddl",
            &format!(
                "(define (problem g) (:domain gripper-typed) (:objects rooma roomb - room {})
                   (:init (at-robby rooma) (free left) (free right) {}) (:goal (and {})))",
                (0..n)
                    .map(|i| format!("b{i} - ball"))
                    .collect::<Vec<_>>()
                    .join(" "),
                (0..n)
                    .map(|i| format!("(at b{i} rooma)"))
                    .collect::<Vec<_>>()
                    .join(" "),
                (0..n)
                    .map(|i| format!("(at b{i} roomb)"))
                    .collect::<Vec<_>>()
                    .join(" "),
            ),
        );
        let (code, _) = solve(
            domains().join("gripper/domain.pddl"),
            big,
            None,
            true,
            Some(0.3),
            false,
        );
        assert_eq!(code.ok(), Some(EXIT_TIMEOUT));
    }

    #[test]
    fn invalid_plan_is_exit_1_with_the_failing_literal() {
        let (d, p) = (
            domains().join("blocksworld/domain.pddl"),
            domains().join("blocksworld/p01.pddl"),
        );
        let (code, out) = validate(
            d.clone(),
            p.clone(),
            tmp("bad-plan.txt", "(unstack a b)\n(stack a c)\n"),
        );
        assert_eq!(code.ok(), Some(EXIT_NO_PLAN));
        assert_eq!(
            out.trim(),
            "plan invalid: step 2 (stack a c): precondition (clear c) is false"
        );
        let (code, _) = validate(d, p, tmp("garbage-plan.txt", "(unstack a b\n"));
        assert!(code.is_err());
    }
}
