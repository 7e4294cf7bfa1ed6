//! `vlm-tamp solve`: one TAMP call on a scene, for a goal (or one action).

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use manager::goal::{direct_actions, target};
use prompter::{Item, Mode, parse_answer};
use serde_json::json;

use super::episode::setup;

/// Flags of `vlm-tamp solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// Scene name (in the scenes folder) or scene file.
    #[arg(long, default_value = "chicken-soup")]
    pub scene: String,
    /// Scene variant.
    #[arg(long)]
    pub variant: Option<String>,
    /// The goal: a literal such as `In(chicken-leg, pot-body)`, a conjunction
    /// `And(On(a, b), ClosedJoint(fridge-door))`, or a PDDL condition `(and ...)`; repeat the
    /// flag for a conjunction.
    #[arg(long)]
    pub goal: Vec<String>,
    /// Instead of a goal: one action to refine, e.g. `pick(chicken-leg)` (only base motions may
    /// be added, the paper's action mode).
    #[arg(long)]
    pub action: Option<String>,
    /// Planning objects, comma-separated (default: every planning object of the scene).
    #[arg(long, value_delimiter = ',')]
    pub objects: Vec<String>,
    /// Seed of every sampler.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Wall-clock safety net, seconds (default: the kitchen's). The budgets that decide the
    /// result count work (skeletons, samples, expansions), so a seed gives the same plan on a
    /// busy machine; a solve this limit stops is reported as aborted.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Sampler calls in all (default: the kitchen's).
    #[arg(long)]
    pub max_samples: Option<u64>,
    /// Plan skeletons tried at most (default: the kitchen's, the paper's 12).
    #[arg(long)]
    pub max_skeletons: Option<usize>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Instead of --goal or --action: re-solve a subproblem recorded in a run's `run.mcap`,
    /// exactly as its worker did (its world, objects, goal, budget and seed); needs --job.
    #[arg(long, requires = "job")]
    pub recording: Option<std::path::PathBuf>,
    /// The recorded job to re-solve (`job N` in the run's log; a wrong number lists them).
    #[arg(long, requires = "recording")]
    pub job: Option<u64>,
    /// The portfolio slot of the recorded job (slot i has the job's i-th seed).
    #[arg(long, default_value_t = 0)]
    pub slot: u32,
}

/// Splits `And(x, y(z, w), v)` into its top-level arguments.
fn split_and(text: &str) -> Option<Vec<String>> {
    let t = text.trim();
    let lower = t.to_ascii_lowercase();
    let inner = lower.strip_prefix("and")?.trim_start();
    let inner = inner.strip_prefix('(')?.strip_suffix(')')?;
    let offset = t.len() - lower.len() + (lower.len() - inner.len() - 1);
    let original = &t[offset.min(t.len())..t.len().saturating_sub(1)];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0i32, 0usize);
    for (i, c) in original.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(original[start..i].trim().to_string());
                start = i + 1;
            }
            _ => {}
        }
        if depth < 0 {
            return None;
        }
    }
    parts.push(original[start..].trim().to_string());
    Some(parts.into_iter().filter(|p| !p.is_empty()).collect())
}

/// Runs `vlm-tamp solve`.
pub fn run(args: SolveArgs) -> anyhow::Result<ExitCode> {
    if let (Some(path), Some(job)) = (&args.recording, args.job) {
        return super::solve_recorded::run(&args, path, job);
    }
    let s = setup(&args.scene, args.variant.as_deref(), args.seed)?;
    let scene = &s.scene;
    let objects = scene_actor::prompt_objects(scene)?;
    let arms = s.state.usable_arms.clone();
    let surf = |n: &str| scene_actor::is_surface(scene, n);
    let space = |n: &str| scene_actor::is_space(scene, n);
    // Goal literals (or the action) as items, checked like a VLM answer.
    let (mode, texts): (Mode, Vec<String>) = match (&args.action, args.goal.is_empty()) {
        (Some(a), true) => (Mode::Actions, vec![a.clone()]),
        (None, false) => {
            let mut parts = Vec::new();
            for g in &args.goal {
                match split_and(g) {
                    Some(p) if !p.is_empty() => parts.extend(p),
                    Some(_) => bail!("--goal `{g}`: an empty conjunction"),
                    None => parts.push(g.clone()),
                }
            }
            (Mode::Subgoals, parts)
        }
        (Some(_), false) => bail!("give either --goal or --action, not both"),
        (None, true) => bail!(
            "give a --goal (e.g. \"In(chicken-leg, pot-body)\") or an --action (e.g. \"pick(chicken-leg)\")"
        ),
    };
    let mut goals = Vec::new();
    let mut only = None;
    let mut items: Vec<Item> = Vec::new();
    for t in &texts {
        if t.trim_start().starts_with('(') {
            pddl::parse_formula("--goal", t).map_err(|e| anyhow::anyhow!("{e}"))?;
            goals.push(t.clone());
            continue;
        }
        let parsed = parse_answer(t, mode, &objects);
        if let Some(e) = parsed.errors.first() {
            bail!(
                "--{} `{t}`: {}",
                if mode == Mode::Actions {
                    "action"
                } else {
                    "goal"
                },
                e.reason
            );
        }
        let [item] = parsed.items.as_slice() else {
            bail!("--goal `{t}`: expected one literal such as In(chicken-leg, pot-body)");
        };
        let tg = target(item, mode, &arms, surf, space).map_err(|e| anyhow::anyhow!("{e}"))?;
        goals.push(tg.goal);
        only = tg.only;
        items.push(item.clone());
    }
    let goal = if goals.len() == 1 {
        goals[0].clone()
    } else {
        format!("(and {})", goals.join(" "))
    };
    let planning: Vec<String> = if args.objects.is_empty() {
        scene.objects.iter().map(|o| o.name.clone()).collect()
    } else {
        for o in &args.objects {
            if scene.object(o).is_err() {
                bail!(
                    "--objects: `{o}` is not a planning object of {}",
                    scene.name
                );
            }
        }
        args.objects.clone()
    };
    let mut kitchen = s.kitchen.clone();
    apply_limits(&args, &mut kitchen)?;
    let started = Instant::now();
    let result = kitchen
        .solve(
            scene,
            &s.state,
            &Default::default(),
            &planning,
            &goal,
            only,
            args.seed,
            None,
        )
        .context("the solver rejected the problem")?;
    let wall_s = started.elapsed().as_secs_f64();
    print_result(
        &args,
        scene,
        &s.state,
        &goal,
        Some((mode, &items)),
        result,
        wall_s,
    )
}

/// The budget flags over the kitchen's settings.
pub(super) fn apply_limits(
    args: &SolveArgs,
    kitchen: &mut tamp::kitchen::Kitchen,
) -> anyhow::Result<()> {
    if let Some(t) = args.time_limit {
        if !t.is_finite() || t <= 0.0 {
            bail!("--time-limit must be a positive number of seconds, not {t}");
        }
        kitchen.settings_mut().time_limit = Some(std::time::Duration::from_secs_f64(t));
    }
    if let Some(n) = args.max_samples {
        kitchen.settings_mut().max_samples = n;
    }
    if let Some(n) = args.max_skeletons {
        if n == 0 {
            bail!("--max-skeletons must be at least 1");
        }
        kitchen.settings_mut().max_skeletons = n;
    }
    Ok(())
}

/// Prints a solve's result (checked densely first when solved) and gives the exit code: 0
/// solved, 1 not. `direct`: the mode and items of the goal, to count inserted actions (the
/// goal's own actions otherwise counted as one).
pub(super) fn print_result(
    args: &SolveArgs,
    scene: &world::Scene,
    state: &world::WorldState,
    goal: &str,
    direct: Option<(Mode, &[Item])>,
    result: Result<tamp::kitchen::KitchenPlan, tamp::Failure>,
    wall_s: f64,
) -> anyhow::Result<ExitCode> {
    let held: Vec<String> = scene_actor::observe(scene, state)
        .0
        .iter()
        .filter_map(|r| match r {
            world::Relation::Holding(_, o) => Some(o.clone()),
            _ => None,
        })
        .collect();
    match result {
        Ok(plan) => {
            tamp::kitchen::execute(scene, state, &plan)
                .context("the solution failed the executor's dense check")?;
            let manipulations = plan.steps.len() - plan.motions();
            let direct: usize = match direct {
                Some((Mode::Actions, _)) => manipulations,
                Some((_, items)) => items
                    .iter()
                    .map(|i| direct_actions(i, &held))
                    .sum::<usize>()
                    .max(1),
                None => 1,
            };
            let inserted = manipulations.saturating_sub(direct);
            if args.json {
                let v = json!({
                    "solved": true,
                    "actions": plan.steps.iter().map(|s| s.text()).collect::<Vec<_>>(),
                    "details": plan.steps.iter().map(|s| s.detail()).collect::<Vec<_>>(),
                    "inserted": inserted,
                    "collided": plan.collided,
                    "skeletons": plan.stats.skeletons,
                    "samples": plan.stats.refine.samples,
                    "expansions": plan.stats.expansions,
                    "wall_s": wall_s,
                });
                println!("{}", serde_json::to_string(&v)?);
            } else {
                println!(
                    "solved {goal} in {wall_s:.2} s ({} skeletons, {} samples):",
                    plan.stats.skeletons, plan.stats.refine.samples
                );
                for step in &plan.steps {
                    println!("  {:<40} ; {}", step.text(), step.detail());
                }
                println!("{inserted} action(s) inserted beyond what the goal itself needs");
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(f) => {
            if args.json {
                let v = json!({
                    "solved": false,
                    "actions": [],
                    "inserted": 0,
                    "collided": f.collided,
                    "skeletons": f.stats.skeletons,
                    "samples": f.stats.refine.samples,
                    "expansions": f.stats.expansions,
                    "reason": f.reason,
                    "aborted": f.aborted,
                    "wall_s": wall_s,
                });
                println!("{}", serde_json::to_string(&v)?);
            } else {
                println!(
                    "not solved in {wall_s:.2} s ({} skeletons, {} samples{}): {}",
                    f.stats.skeletons,
                    f.stats.refine.samples,
                    if f.aborted {
                        "; stopped by its budget or time limit"
                    } else {
                        ""
                    },
                    f.reason
                );
                let mut c: Vec<_> = f.collided.iter().collect();
                c.sort_by(|a, b| b.1.cmp(a.1));
                let names: Vec<String> =
                    c.iter().take(8).map(|(k, v)| format!("{k} ×{v}")).collect();
                println!(
                    "in the way: {}",
                    if names.is_empty() {
                        "nothing".into()
                    } else {
                        names.join(", ")
                    }
                );
            }
            Ok(ExitCode::from(1))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::split_and;

    #[test]
    fn conjunctions_split_at_top_level_commas() {
        assert_eq!(
            split_and("And(On(a, b), ClosedJoint(fridge-door))"),
            Some(vec![
                "On(a, b)".to_string(),
                "ClosedJoint(fridge-door)".to_string()
            ])
        );
        assert_eq!(split_and("On(a, b)"), None);
        assert_eq!(split_and("and(x(y))"), Some(vec!["x(y)".to_string()]));
        assert_eq!(split_and("And(x))"), None);
    }
}
