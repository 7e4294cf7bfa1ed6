//! `vlm-tamp solve --recording run.mcap --job N [--slot S]`: the TAMP call of one recorded
//! subproblem made again, exactly as its worker made it (the job's world, planning objects,
//! goal, budget and split, the slot's seed), to study a slow or failed subgoal of a run
//! without re-running the episode.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use schema::Message;

use super::episode::load;
use super::solve::{SolveArgs, print_result};

/// What a recording holds about its jobs.
struct Recorded {
    /// Every Subproblem message, decoded, in recording order.
    jobs: Vec<schema::Subproblem>,
    /// Every Solution message.
    solutions: Vec<schema::Solution>,
    /// Every Failure message.
    failures: Vec<schema::Failure>,
}

/// The recorded answer to a job's slot, as step lines (`text ; detail`) or a failure reason.
fn recorded_answer(rec: &Recorded, job: u64, slot: u32) -> Option<Result<Vec<String>, String>> {
    if let Some(s) = rec
        .solutions
        .iter()
        .find(|s| s.job_id == job && s.slot == slot)
    {
        return Some(
            solver::convert::plan_from_wire(s)
                .map(|p| step_lines(&p))
                .map_err(|e| format!("unreadable recorded solution: {e}")),
        );
    }
    rec.failures
        .iter()
        .find(|f| f.job_id == job && f.slot == slot && !f.cancelled)
        .map(|f| Err(f.reason.clone()))
}

fn step_lines(plan: &tamp::kitchen::KitchenPlan) -> Vec<String> {
    plan.steps
        .iter()
        .map(|s| format!("{} ; {}", s.text(), s.detail()))
        .collect()
}

/// Reads the jobs and answers of the recording at `path`.
fn recorded_jobs(path: &Path) -> anyhow::Result<Recorded> {
    let rec = bus::record::Recording::open(path)
        .with_context(|| format!("reading the recording {}", path.display()))?;
    if let Some(why) = &rec.incomplete {
        eprintln!(
            "solve: {} was cut off ({why}); using what it holds",
            path.display()
        );
    }
    let mut out = Recorded {
        jobs: Vec::new(),
        solutions: Vec::new(),
        failures: Vec::new(),
    };
    for m in &rec.messages {
        let what = || {
            format!(
                "{}: the {} message #{} of {}",
                path.display(),
                m.schema,
                m.sequence,
                m.topic
            )
        };
        match m.schema.as_str() {
            schema::Subproblem::NAME => out
                .jobs
                .push(schema::Subproblem::decode(&m.data).with_context(what)?),
            schema::Solution::NAME => out
                .solutions
                .push(schema::Solution::decode(&m.data).with_context(what)?),
            schema::Failure::NAME => out
                .failures
                .push(schema::Failure::decode(&m.data).with_context(what)?),
            _ => {}
        }
    }
    Ok(out)
}

/// Re-solves job `job` (slot `args.slot`) of the recording at `path`.
pub fn run(args: &SolveArgs, path: &Path, job: u64) -> anyhow::Result<ExitCode> {
    if !args.goal.is_empty() || args.action.is_some() || !args.objects.is_empty() {
        bail!(
            "--recording takes the goal, action and objects from the recorded job: drop --goal, --action and --objects"
        );
    }
    let rec = recorded_jobs(path)?;
    let jobs = &rec.jobs;
    let Some(sub) = jobs.iter().find(|j| j.job_id == job && j.slot == args.slot) else {
        let mut listed: Vec<String> = jobs
            .iter()
            .filter(|j| j.slot == 0)
            .map(|j| format!("  job {} (attempt {}): {}", j.job_id, j.attempt, j.item))
            .collect();
        listed.dedup();
        bail!(
            "{}: no job {job} slot {} recorded; its jobs (slot 0):\n{}",
            path.display(),
            args.slot,
            if listed.is_empty() {
                "  none".to_string()
            } else {
                listed.join("\n")
            }
        );
    };
    let (scene, mut kitchen) = load(&args.scene)?;
    super::solve::apply_limits(args, &mut kitchen)?;
    eprintln!(
        "solve: job {} slot {} of {}: {} (attempt {}, objects {}, seed {}{})",
        sub.job_id,
        sub.slot,
        path.display(),
        sub.item,
        sub.attempt,
        sub.objects.join(","),
        solver::portfolio::slot_seed(sub.seed, sub.slot),
        if sub.split_slots > 1 {
            format!(", first round split {} ways", sub.split_slots)
        } else {
            String::new()
        }
    );
    let started = Instant::now();
    let result = solver::solve_plan(&scene, &kitchen, sub, None, None)
        .map_err(|e| anyhow::anyhow!("job {job}: {e}"))?;
    let wall_s = started.elapsed().as_secs_f64();
    let state = scene_actor::wire::from_wire(&scene, &sub.world)
        .with_context(|| format!("job {job}: its world"))?;
    let goal = solver::goal_of(sub);
    // The same job, slot and seed give the same answer: say whether this one is the recorded.
    let now = match &result {
        Ok(plan) => Ok(step_lines(plan)),
        Err(f) => Err(f.reason.clone()),
    };
    match recorded_answer(&rec, job, args.slot) {
        Some(then) if then == now => {
            eprintln!("solve: the same answer as the recorded run's worker")
        }
        Some(Ok(_)) => eprintln!(
            "solve: the recorded run's worker solved it differently (another build or other settings?)"
        ),
        Some(Err(why)) => eprintln!("solve: the recorded run's worker answered otherwise: {why}"),
        None => eprintln!(
            "solve: the recording holds no answer of this slot (cancelled, or the run was cut off)"
        ),
    }
    print_result(args, &scene, &state, &goal, None, result, wall_s)
}
