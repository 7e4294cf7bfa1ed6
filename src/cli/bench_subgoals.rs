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
    /// The first seed (seeds `first_seed .. first_seed + seeds`): one seed's list again, e.g.
    /// with `VLM_TAMP_LOG=tamp=debug`.
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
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
    /// With `--kinds`: only these kinds (`chicken-into-covered-pot,shaker-with-full-hand`).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Print the results as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What one solved (or unsolved) subproblem took; the same fields in both modes.
#[derive(Debug, Clone, Serialize)]
struct Outcome {
    solved: bool,
    /// Wall-clock seconds.
    wall_s: f64,
    /// CPU seconds of this thread over the same span (what a loaded machine inflates less).
    cpu_s: f64,
    skeletons: usize,
    samples: u64,
    actions: Vec<String>,
    reason: Option<String>,
}

/// One subgoal of the list solved (or not) in one seed's run.
#[derive(Debug, Clone, Serialize)]
struct Record {
    variant: String,
    seed: u64,
    index: usize,
    subgoal: String,
    attempts: u32,
    #[serde(flatten)]
    outcome: Outcome,
}

/// One scenario of `--kinds` solved (or not) with one seed.
#[derive(Debug, Clone, Serialize)]
struct KindRecord {
    variant: String,
    seed: u64,
    kind: String,
    name: String,
    #[serde(flatten)]
    outcome: Outcome,
}

/// Statistics of one subgoal (or kind) over the seeds.
#[derive(Debug, Clone, Serialize)]
struct Summary {
    solved: usize,
    runs: usize,
    median_s: f64,
    p90_s: f64,
    median_cpu_s: f64,
    p90_cpu_s: f64,
    median_skeletons: f64,
    median_samples: f64,
}

impl Summary {
    fn of(outcomes: &[&Outcome]) -> Self {
        let col =
            |f: &dyn Fn(&Outcome) -> f64| -> Vec<f64> { outcomes.iter().map(|o| f(o)).collect() };
        Summary {
            solved: outcomes.iter().filter(|o| o.solved).count(),
            runs: outcomes.len(),
            median_s: percentile(col(&|o| o.wall_s), 0.5),
            p90_s: percentile(col(&|o| o.wall_s), 0.9),
            median_cpu_s: percentile(col(&|o| o.cpu_s), 0.5),
            p90_cpu_s: percentile(col(&|o| o.cpu_s), 0.9),
            median_skeletons: percentile(col(&|o| o.skeletons as f64), 0.5),
            median_samples: percentile(col(&|o| o.samples as f64), 0.5),
        }
    }
}

/// One row of a table: what it is about, and its statistics.
#[derive(Debug, Clone, Serialize)]
struct Row {
    #[serde(flatten)]
    labels: BTreeMap<&'static str, serde_json::Value>,
    #[serde(flatten)]
    summary: Summary,
}

/// Prints `rows` as a Markdown table; `columns`: the labels shown before the statistics (key,
/// heading, shown as code).
fn print_table(columns: &[(&'static str, &str, bool)], rows: &[Row]) {
    let heads: Vec<&str> = columns.iter().map(|c| c.1).collect();
    println!(
        "| {} | solved | median s | p90 s | median CPU s | p90 CPU s | skeletons | samples |",
        heads.join(" | ")
    );
    println!("|{}", "---|".repeat(columns.len() + 7));
    for r in rows {
        let labels: Vec<String> = columns
            .iter()
            .map(|&(key, _, code)| {
                let text = match r.labels.get(key) {
                    Some(serde_json::Value::String(s)) => s.clone(),
                    Some(v) => v.to_string(),
                    None => String::new(),
                };
                if code { format!("`{text}`") } else { text }
            })
            .collect();
        let m = &r.summary;
        println!(
            "| {} | {}/{} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |",
            labels.join(" | "),
            m.solved,
            m.runs,
            m.median_s,
            m.p90_s,
            m.median_cpu_s,
            m.p90_cpu_s,
            m.median_skeletons,
            m.median_samples
        );
    }
}

/// The progress line of one record, on stderr.
fn progress(what: &str, o: &Outcome) {
    eprintln!(
        "{what} {} {:6.2} s {:6.2} cpu {:>2} skel {:>4} samples{}",
        if o.solved { "ok  " } else { "FAIL" },
        o.wall_s,
        o.cpu_s,
        o.skeletons,
        o.samples,
        o.reason
            .as_deref()
            .map(|m| format!("  {}", m.chars().take(160).collect::<String>()))
            .unwrap_or_default()
    );
}

/// A clock over wall and CPU time.
struct Clock {
    wall: Instant,
    cpu: f64,
}

impl Clock {
    fn start() -> Self {
        Clock {
            wall: Instant::now(),
            cpu: tamp::clock::thread_cpu_seconds(),
        }
    }

    /// Wall and CPU seconds since the start.
    fn read(&self) -> (f64, f64) {
        (
            self.wall.elapsed().as_secs_f64(),
            tamp::clock::thread_cpu_seconds() - self.cpu,
        )
    }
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
    let kitchen = with_time_limit(&s.kitchen, time_limit);
    let (relations, _) = scene_actor::observe(scene, state);
    let mut hits: BTreeMap<String, u32> = BTreeMap::new();
    let clock = Clock::start();
    let (mut skeletons, mut samples) = (0, 0);
    let mut reason = String::new();
    let mut solved = None;
    let mut attempts = 0;
    for attempt in 1..=ATTEMPTS {
        attempts = attempt;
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
                match tamp::kitchen::execute(scene, state, &plan) {
                    Ok(end) => solved = Some((plan, end)),
                    Err(e) => reason = format!("the solution failed the dense check: {e}"),
                }
                break;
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
    let (wall_s, cpu_s) = clock.read();
    let (actions, end) = match solved {
        Some((plan, end)) => {
            for step in plan.steps.iter().filter(|p| p.action == "sprinkle") {
                if let [_, shaker, region, ..] = step.args.as_slice() {
                    sprinkled.insert((shaker.clone(), region.clone()));
                }
            }
            (plan.steps.iter().map(|p| p.text()).collect(), Some(end))
        }
        None => (Vec::new(), None),
    };
    let record = Record {
        variant: s.variant.clone(),
        seed,
        index: 0,
        subgoal: text.to_string(),
        attempts,
        outcome: Outcome {
            solved: end.is_some(),
            wall_s,
            cpu_s,
            skeletons,
            samples,
            actions,
            reason: end.is_none().then_some(reason),
        },
    };
    Ok((record, end))
}

/// `kitchen` with its time limit set to `seconds`, when given.
fn with_time_limit(
    kitchen: &tamp::kitchen::Kitchen,
    seconds: Option<f64>,
) -> tamp::kitchen::Kitchen {
    let mut k = kitchen.clone();
    if let Some(t) = seconds {
        k.settings_mut().time_limit = Some(std::time::Duration::from_secs_f64(t.max(0.01)));
    }
    k
}

/// `vlm-tamp bench subgoals --kinds`.
fn run_kinds(args: &SubgoalsArgs) -> anyhow::Result<ExitCode> {
    let mut records: Vec<KindRecord> = Vec::new();
    for variant in &args.variants {
        for seed in args.first_seed..args.first_seed + args.seeds {
            let s = setup("chicken-soup", Some(variant), seed)?;
            let kitchen = with_time_limit(&s.kitchen, args.time_limit);
            let scenarios = tamp::kitchen::scenarios::all(&kitchen, &s.scene, &s.state, seed)
                .map_err(|e| anyhow::anyhow!("{variant} seed {seed}: posing the kinds: {e}"))?;
            for sc in scenarios
                .into_iter()
                .filter(|sc| args.only.is_empty() || args.only.iter().any(|k| k == sc.kind))
            {
                let clock = Clock::start();
                let result = sc
                    .solve(&kitchen, &s.scene, seed)
                    .with_context(|| format!("the solver rejected `{}`", sc.name))?;
                let (wall_s, cpu_s) = clock.read();
                let outcome = match result {
                    Ok(plan) => {
                        let checked = sc.check(&s.scene, &plan);
                        Outcome {
                            solved: checked.is_ok(),
                            wall_s,
                            cpu_s,
                            skeletons: plan.stats.skeletons,
                            samples: plan.stats.refine.samples,
                            actions: plan.steps.iter().map(|p| p.text()).collect(),
                            reason: checked.err(),
                        }
                    }
                    Err(f) => Outcome {
                        solved: false,
                        wall_s,
                        cpu_s,
                        skeletons: f.stats.skeletons,
                        samples: f.stats.refine.samples,
                        actions: Vec::new(),
                        reason: Some(f.reason),
                    },
                };
                if !args.json {
                    progress(&format!("{variant} seed {seed} {:<60}", sc.name), &outcome);
                }
                records.push(KindRecord {
                    variant: variant.clone(),
                    seed,
                    kind: sc.kind.to_string(),
                    name: sc.name.clone(),
                    outcome,
                });
            }
        }
    }
    let mut kinds: Vec<String> = records.iter().map(|r| r.kind.clone()).collect();
    kinds.sort();
    kinds.dedup();
    let mut rows = Vec::new();
    for variant in &args.variants {
        for kind in &kinds {
            let mine: Vec<&Outcome> = records
                .iter()
                .filter(|r| &r.variant == variant && &r.kind == kind)
                .map(|r| &r.outcome)
                .collect();
            if mine.is_empty() {
                continue;
            }
            rows.push(Row {
                labels: [
                    ("variant", variant.as_str().into()),
                    ("kind", kind.as_str().into()),
                ]
                .into_iter()
                .collect(),
                summary: Summary::of(&mine),
            });
        }
    }
    if args.json {
        let v = serde_json::json!({ "rows": rows, "records": records });
        println!("{}", serde_json::to_string(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    print_table(
        &[("variant", "variant", false), ("kind", "kind", false)],
        &rows,
    );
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
    // Per variant and seed: (wall s, CPU s, every subgoal solved).
    let mut totals: BTreeMap<String, Vec<(f64, f64, bool)>> = BTreeMap::new();
    for variant in &args.variants {
        for seed in args.first_seed..args.first_seed + args.seeds {
            let s = setup("chicken-soup", Some(variant), seed)?;
            let mut state = s.state.clone();
            let mut sprinkled = Default::default();
            let (mut wall, mut cpu, mut all) = (0.0, 0.0, true);
            for (index, text) in CHICKEN_SOUP.iter().enumerate() {
                let (mut r, end) =
                    solve_one(&s, &state, &mut sprinkled, text, seed, args.time_limit)?;
                r.index = index + 1;
                wall += r.outcome.wall_s;
                cpu += r.outcome.cpu_s;
                all &= r.outcome.solved;
                if !args.json {
                    progress(
                        &format!("{variant} seed {seed} {:>2} {text:<40}", r.index),
                        &r.outcome,
                    );
                }
                records.push(r);
                if let Some(end) = end {
                    state = end;
                } else if args.stop_on_failure {
                    break;
                }
            }
            totals
                .entry(variant.clone())
                .or_default()
                .push((wall, cpu, all));
        }
    }
    let mut rows = Vec::new();
    for variant in &args.variants {
        for (i, text) in CHICKEN_SOUP.iter().enumerate() {
            let mine: Vec<&Outcome> = records
                .iter()
                .filter(|r| &r.variant == variant && r.index == i + 1)
                .map(|r| &r.outcome)
                .collect();
            if mine.is_empty() {
                continue;
            }
            rows.push(Row {
                labels: [
                    ("variant", variant.as_str().into()),
                    ("index", (i + 1).into()),
                    ("subgoal", (*text).into()),
                ]
                .into_iter()
                .collect(),
                summary: Summary::of(&mine),
            });
        }
    }
    if args.json {
        let v = serde_json::json!({ "rows": rows, "records": records, "totals": totals });
        println!("{}", serde_json::to_string(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    print_table(
        &[
            ("variant", "variant", false),
            ("index", "#", false),
            ("subgoal", "subgoal", true),
        ],
        &rows,
    );
    println!();
    println!(
        "| variant | whole list solved | median total s | p90 total s | median total CPU s | p90 total CPU s |"
    );
    println!("|---|---|---|---|---|---|");
    for (v, t) in &totals {
        let wall: Vec<f64> = t.iter().map(|x| x.0).collect();
        let cpu: Vec<f64> = t.iter().map(|x| x.1).collect();
        println!(
            "| {v} | {}/{} | {:.2} | {:.2} | {:.2} | {:.2} |",
            t.iter().filter(|x| x.2).count(),
            t.len(),
            percentile(wall.clone(), 0.5),
            percentile(wall, 0.9),
            percentile(cpu.clone(), 0.5),
            percentile(cpu, 0.9)
        );
    }
    Ok(ExitCode::SUCCESS)
}
