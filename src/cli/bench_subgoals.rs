//! `vlm-tamp bench subgoals`: TAMP alone on the chicken-soup recipe, one subgoal at a time.
//!
//! A fixed, hand-written list of the recipe's subgoals (what a perfect VLM would answer) is
//! solved in order from each variant's start, every solution played by the executor's dense
//! check, each subgoal from the state the previous one reached. Planning objects are chosen as
//! the manager chooses them (Algorithm 1: the subgoal's objects first, then what was in the
//! way, then every joint of the furniture involved), so the numbers are those of an episode
//! whose VLM makes no mistake. Per subgoal: median and 90th percentile of the solve time over
//! the seeds, skeletons tried and samples drawn; per variant: the whole list's planning time.
//!
//! With `--kinds`, the subgoal kinds of issue 5 instead (`tamp::kitchen::scenarios`, the very
//! problems the tests pose): each from a state where it needs steps nobody asked for, one solve
//! call each with the scenario's planning objects, per kind and variant the same statistics.

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use manager::goal::target;
use manager::reduce::planning_objects;
use prompter::{Mode, parse_answer};
use serde::Serialize;
use world::WorldState;

use super::episode::{Setup, setup};

/// The recipe, subgoal by subgoal (scenes/kitchen/recipes.toml's steps, without mistakes).
pub const CHICKEN_SOUP: [&str; 16] = [
    "OpenedJoint(fridge-door)",
    "Holding(chicken-leg)",
    "On(pot-lid, left-counter)",
    "In(chicken-leg, pot-body)",
    "TurnedOn(faucet-handle)",
    "TurnedOff(faucet-handle)",
    "On(pot-body, left-stove)",
    "TurnedOn(left-knob)",
    "OpenedJoint(cabinet-left-door)",
    "OpenedJoint(cabinet-right-door)",
    "Holding(salt-shaker)",
    "SprinkledTo(salt-shaker, pot-body)",
    "Holding(pepper-shaker)",
    "SprinkledTo(pepper-shaker, pot-body)",
    "On(pot-lid, pot-body)",
    "ClosedJoint(fridge-door)",
];

/// TAMP attempts per subgoal with growing object sets (the manager's N_TAMP).
const ATTEMPTS: u32 = 3;

/// Flags of `vlm-tamp bench subgoals`.
#[derive(Debug, Args)]
pub struct SubgoalsArgs {
    /// Seeds per variant.
    #[arg(long, default_value_t = 20)]
    pub seeds: u64,
    /// Variants (default: the two Obstacles variants; all four with `--kinds`).
    #[arg(long, value_delimiter = ',')]
    pub variants: Vec<String>,
    /// Time limit of one TAMP call, seconds (default: the kitchen's setting).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Stop a seed's list at its first unsolved subgoal (else the list goes on from the same
    /// state).
    #[arg(long)]
    pub stop_on_failure: bool,
    /// Solve the subgoal kinds of `tamp::kitchen::scenarios` instead of the recipe's list.
    #[arg(long)]
    pub kinds: bool,
    /// Print the results as JSON.
    #[arg(long)]
    pub json: bool,
}

/// One subgoal solved (or not) in one seed's run.
#[derive(Debug, Clone, Serialize)]
struct Record {
    variant: String,
    seed: u64,
    index: usize,
    subgoal: String,
    solved: bool,
    attempts: u32,
    wall_s: f64,
    skeletons: usize,
    samples: u64,
    actions: Vec<String>,
    reason: Option<String>,
}

/// Statistics of one subgoal of the list over the seeds.
#[derive(Debug, Clone, Serialize)]
struct Row {
    variant: String,
    index: usize,
    subgoal: String,
    solved: usize,
    runs: usize,
    median_s: f64,
    p90_s: f64,
    median_skeletons: f64,
    median_samples: f64,
}

fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = ((v.len() - 1) as f64 * p).round() as usize;
    v[k.min(v.len() - 1)]
}

/// Solves `text` from `state` as the manager would; returns the record and the state reached.
fn solve_one(
    s: &Setup,
    state: &WorldState,
    sprinkled: &mut std::collections::BTreeSet<(String, String)>,
    text: &str,
    seed: u64,
    time_limit: Option<f64>,
) -> anyhow::Result<(Record, Option<WorldState>)> {
    let scene = &s.scene;
    let objects = scene_actor::prompt_objects(scene)?;
    let parsed = parse_answer(text, Mode::Subgoals, &objects);
    if let Some(e) = parsed.errors.first() {
        bail!("subgoal `{text}`: {}", e.reason);
    }
    let [item] = parsed.items.as_slice() else {
        bail!("subgoal `{text}`: expected one literal");
    };
    let arms = state.usable_arms.clone();
    let tg = target(
        item,
        Mode::Subgoals,
        &arms,
        |n| scene_actor::is_surface(scene, n),
        |n| scene_actor::is_space(scene, n),
    )
    .map_err(|e| anyhow::anyhow!("subgoal `{text}`: {e}"))?;
    let mut kitchen = s.kitchen.clone();
    if let Some(t) = time_limit {
        kitchen.settings_mut().time_limit = Some(std::time::Duration::from_secs_f64(t.max(0.01)));
    }
    let (relations, _) = scene_actor::observe(scene, state);
    let mut hits: BTreeMap<String, u32> = BTreeMap::new();
    let started = Instant::now();
    let (mut skeletons, mut samples) = (0, 0);
    let mut reason = String::new();
    for attempt in 1..=ATTEMPTS {
        let planning = planning_objects(scene, &relations, &tg.objects, attempt, &hits);
        let result = kitchen
            .solve(
                scene,
                state,
                sprinkled,
                &planning,
                &tg.goal,
                tg.only.clone(),
                seed.wrapping_mul(31).wrapping_add(u64::from(attempt)),
                None,
            )
            .with_context(|| format!("the solver rejected `{text}`"))?;
        match result {
            Ok(plan) => {
                skeletons += plan.stats.skeletons;
                samples += plan.stats.refine.samples;
                let end = match tamp::kitchen::execute(scene, state, &plan) {
                    Ok(end) => end,
                    Err(e) => {
                        reason = format!("the solution failed the dense check: {e}");
                        break;
                    }
                };
                for step in plan.steps.iter().filter(|p| p.action == "sprinkle") {
                    if let [_, shaker, region, ..] = step.args.as_slice() {
                        sprinkled.insert((shaker.clone(), region.clone()));
                    }
                }
                let record = Record {
                    variant: s.variant.clone(),
                    seed,
                    index: 0,
                    subgoal: text.to_string(),
                    solved: true,
                    attempts: attempt,
                    wall_s: started.elapsed().as_secs_f64(),
                    skeletons,
                    samples,
                    actions: plan.steps.iter().map(|p| p.text()).collect(),
                    reason: None,
                };
                return Ok((record, Some(end)));
            }
            Err(f) => {
                skeletons += f.stats.skeletons;
                samples += f.stats.refine.samples;
                for (k, v) in f.collided {
                    *hits.entry(k).or_insert(0) += v;
                }
                reason = f.reason;
            }
        }
    }
    let record = Record {
        variant: s.variant.clone(),
        seed,
        index: 0,
        subgoal: text.to_string(),
        solved: false,
        attempts: ATTEMPTS,
        wall_s: started.elapsed().as_secs_f64(),
        skeletons,
        samples,
        actions: Vec::new(),
        reason: Some(reason),
    };
    Ok((record, None))
}

/// One scenario of `--kinds` solved (or not) with one seed.
#[derive(Debug, Clone, Serialize)]
struct KindRecord {
    variant: String,
    seed: u64,
    kind: String,
    name: String,
    solved: bool,
    wall_s: f64,
    skeletons: usize,
    samples: u64,
    actions: Vec<String>,
    reason: Option<String>,
}

/// `vlm-tamp bench subgoals --kinds`.
fn run_kinds(args: &SubgoalsArgs) -> anyhow::Result<ExitCode> {
    let mut records: Vec<KindRecord> = Vec::new();
    for variant in &args.variants {
        for seed in 0..args.seeds {
            let s = setup("chicken-soup", Some(variant), seed)?;
            let mut kitchen = s.kitchen.clone();
            if let Some(t) = args.time_limit {
                kitchen.settings_mut().time_limit =
                    Some(std::time::Duration::from_secs_f64(t.max(0.01)));
            }
            let scenarios = tamp::kitchen::scenarios::all(&kitchen, &s.scene, &s.state, seed)
                .map_err(|e| anyhow::anyhow!("{variant} seed {seed}: posing the kinds: {e}"))?;
            for sc in scenarios {
                let started = Instant::now();
                let result = sc
                    .solve(&kitchen, &s.scene, seed)
                    .with_context(|| format!("the solver rejected `{}`", sc.name))?;
                let wall_s = started.elapsed().as_secs_f64();
                let r = match result {
                    Ok(plan) => {
                        let checked = sc.check(&s.scene, &plan);
                        KindRecord {
                            variant: variant.clone(),
                            seed,
                            kind: sc.kind.to_string(),
                            name: sc.name.clone(),
                            solved: checked.is_ok(),
                            wall_s,
                            skeletons: plan.stats.skeletons,
                            samples: plan.stats.refine.samples,
                            actions: plan.steps.iter().map(|p| p.text()).collect(),
                            reason: checked.err(),
                        }
                    }
                    Err(f) => KindRecord {
                        variant: variant.clone(),
                        seed,
                        kind: sc.kind.to_string(),
                        name: sc.name.clone(),
                        solved: false,
                        wall_s,
                        skeletons: f.stats.skeletons,
                        samples: f.stats.refine.samples,
                        actions: Vec::new(),
                        reason: Some(f.reason),
                    },
                };
                if !args.json {
                    eprintln!(
                        "{variant} seed {seed} {:<60} {} {:6.2} s {:>2} skel {:>4} samples{}",
                        r.name,
                        if r.solved { "ok  " } else { "FAIL" },
                        r.wall_s,
                        r.skeletons,
                        r.samples,
                        r.reason
                            .as_deref()
                            .map(|m| format!("  {}", m.chars().take(160).collect::<String>()))
                            .unwrap_or_default()
                    );
                }
                records.push(r);
            }
        }
    }
    let mut kinds: Vec<String> = records.iter().map(|r| r.kind.clone()).collect();
    kinds.dedup();
    kinds.sort();
    kinds.dedup();
    let mut rows = Vec::new();
    for variant in &args.variants {
        for kind in &kinds {
            let mine: Vec<&KindRecord> = records
                .iter()
                .filter(|r| &r.variant == variant && &r.kind == kind)
                .collect();
            if mine.is_empty() {
                continue;
            }
            let times: Vec<f64> = mine.iter().map(|r| r.wall_s).collect();
            rows.push(serde_json::json!({
                "variant": variant,
                "kind": kind,
                "solved": mine.iter().filter(|r| r.solved).count(),
                "runs": mine.len(),
                "median_s": percentile(times.clone(), 0.5),
                "p90_s": percentile(times, 0.9),
                "median_skeletons": percentile(mine.iter().map(|r| r.skeletons as f64).collect(), 0.5),
                "median_samples": percentile(mine.iter().map(|r| r.samples as f64).collect(), 0.5),
            }));
        }
    }
    if args.json {
        let v = serde_json::json!({ "rows": rows, "records": records });
        println!("{}", serde_json::to_string(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("| variant | kind | solved | median s | p90 s | skeletons | samples |");
    println!("|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {}/{} | {:.3} | {:.3} | {} | {} |",
            r["variant"].as_str().unwrap_or_default(),
            r["kind"].as_str().unwrap_or_default(),
            r["solved"],
            r["runs"],
            r["median_s"].as_f64().unwrap_or(f64::NAN),
            r["p90_s"].as_f64().unwrap_or(f64::NAN),
            r["median_skeletons"],
            r["median_samples"]
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs `vlm-tamp bench subgoals`.
pub fn run(args: SubgoalsArgs) -> anyhow::Result<ExitCode> {
    let mut args = args;
    if args.variants.is_empty() {
        args.variants = if args.kinds {
            vec![
                "easy-dual",
                "easy-single",
                "obstacles-dual",
                "obstacles-single",
            ]
        } else {
            vec!["obstacles-dual", "obstacles-single"]
        }
        .into_iter()
        .map(String::from)
        .collect();
    }
    if args.kinds {
        return run_kinds(&args);
    }
    let mut records: Vec<Record> = Vec::new();
    let mut totals: BTreeMap<String, Vec<(f64, bool)>> = BTreeMap::new();
    for variant in &args.variants {
        for seed in 0..args.seeds {
            let s = setup("chicken-soup", Some(variant), seed)?;
            let mut state = s.state.clone();
            let mut sprinkled = Default::default();
            let (mut total, mut all) = (0.0, true);
            for (index, text) in CHICKEN_SOUP.iter().enumerate() {
                let (mut r, end) =
                    solve_one(&s, &state, &mut sprinkled, text, seed, args.time_limit)?;
                r.index = index + 1;
                total += r.wall_s;
                all &= r.solved;
                if !args.json {
                    eprintln!(
                        "{variant} seed {seed} {:>2} {text:<40} {} {:6.2} s {:>2} skel {:>4} samples{}",
                        r.index,
                        if r.solved { "ok  " } else { "FAIL" },
                        r.wall_s,
                        r.skeletons,
                        r.samples,
                        r.reason
                            .as_deref()
                            .map(|m| format!("  {}", m.chars().take(160).collect::<String>()))
                            .unwrap_or_default()
                    );
                }
                let solved = r.solved;
                records.push(r);
                if let Some(end) = end {
                    state = end;
                } else if args.stop_on_failure {
                    break;
                }
                let _ = solved;
            }
            totals
                .entry(variant.clone())
                .or_default()
                .push((total, all));
        }
    }
    let mut rows = Vec::new();
    for variant in &args.variants {
        for (i, text) in CHICKEN_SOUP.iter().enumerate() {
            let mine: Vec<&Record> = records
                .iter()
                .filter(|r| &r.variant == variant && r.index == i + 1)
                .collect();
            if mine.is_empty() {
                continue;
            }
            let times: Vec<f64> = mine.iter().map(|r| r.wall_s).collect();
            rows.push(Row {
                variant: variant.clone(),
                index: i + 1,
                subgoal: text.to_string(),
                solved: mine.iter().filter(|r| r.solved).count(),
                runs: mine.len(),
                median_s: percentile(times.clone(), 0.5),
                p90_s: percentile(times, 0.9),
                median_skeletons: percentile(
                    mine.iter().map(|r| r.skeletons as f64).collect(),
                    0.5,
                ),
                median_samples: percentile(mine.iter().map(|r| r.samples as f64).collect(), 0.5),
            });
        }
    }
    if args.json {
        let v = serde_json::json!({ "rows": rows, "records": records, "totals": totals });
        println!("{}", serde_json::to_string(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("| variant | # | subgoal | solved | median s | p90 s | skeletons | samples |");
    println!("|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | `{}` | {}/{} | {:.3} | {:.3} | {} | {} |",
            r.variant,
            r.index,
            r.subgoal,
            r.solved,
            r.runs,
            r.median_s,
            r.p90_s,
            r.median_skeletons,
            r.median_samples
        );
    }
    println!();
    println!("| variant | whole list solved | median total s | p90 total s |");
    println!("|---|---|---|---|");
    for (v, t) in &totals {
        let times: Vec<f64> = t.iter().map(|x| x.0).collect();
        println!(
            "| {v} | {}/{} | {:.2} | {:.2} |",
            t.iter().filter(|x| x.1).count(),
            t.len(),
            percentile(times.clone(), 0.5),
            percentile(times, 0.9)
        );
    }
    Ok(ExitCode::SUCCESS)
}
