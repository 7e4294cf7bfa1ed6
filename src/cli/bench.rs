//! `vlm-tamp bench paper`: the paper's experiment.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, Subcommand};
use experiment::{Study, figure, markdown, run_trials, summarise};
use manager::EpisodeConfig;

use super::episode::{Setup, VlmArgs, episode, prompter, setup, tamp_goal};
use super::pure::tamp_episode;

/// Benchmarks of the whole system.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// The paper's study: {subgoals, actions} x N_reprompt {0, 1, 2} x four variants x trials.
    Paper(PaperArgs),
    /// Pure TAMP on tabletop rearrangements: N blocks onto a small tray in one call.
    Tabletop(TabletopArgs),
    /// TAMP alone on the chicken-soup recipe, subgoal by subgoal: times, skeletons, samples.
    Subgoals(super::bench_subgoals::SubgoalsArgs),
}

/// Flags of `vlm-tamp bench tabletop`.
#[derive(Debug, Args)]
pub struct TabletopArgs {
    /// Numbers of blocks (scenes `tabletop-N`).
    #[arg(long, value_delimiter = ',', default_value = "3,5,8,12")]
    pub n: Vec<u32>,
    /// Seeds per size.
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// Time limit of one call, seconds.
    #[arg(long, default_value_t = 120.0)]
    pub time_limit: f64,
    /// Print the results as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Flags of `vlm-tamp bench paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Trials per method and variant (the paper: 30).
    #[arg(long, default_value_t = 30)]
    pub trials: u32,
    /// Output folder for the table, the figure and every episode report.
    #[arg(long, default_value = "runs/bench-paper")]
    pub out: PathBuf,
    /// Parallel episodes (default: the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also run the pure-TAMP baseline (one TAMP call on the whole goal).
    #[arg(long)]
    pub with_tamp: bool,
    /// Time limit of a pure-TAMP call, seconds.
    #[arg(long, default_value_t = 120.0)]
    pub tamp_time_limit: f64,
    /// Only these variants (default: all four).
    #[arg(long, value_delimiter = ',')]
    pub variants: Vec<String>,
    /// The goal.
    #[arg(long, default_value = "make chicken soup")]
    pub goal: String,
    /// Seed of the plan draws and the samplers.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Where the VLM answers come from.
    #[command(flatten)]
    pub vlm: VlmArgs,
}

/// Runs a bench sub-command.
pub fn run(cmd: BenchCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        BenchCommand::Paper(args) => paper(args),
        BenchCommand::Tabletop(args) => tabletop(args),
        BenchCommand::Subgoals(args) => super::bench_subgoals::run(args),
    }
}

fn paper(args: PaperArgs) -> anyhow::Result<ExitCode> {
    let mut study = Study::paper(args.trials, args.with_tamp);
    study.seed = args.seed;
    if !args.variants.is_empty() {
        study.variants = args.variants.clone();
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let setups: Vec<(String, Setup)> = study
        .variants
        .iter()
        .map(|v| Ok((v.clone(), setup("chicken-soup", Some(v), args.seed)?)))
        .collect::<anyhow::Result<_>>()?;
    let literals = if args.with_tamp {
        Some(tamp_goal(&args.vlm, &args.goal)?)
    } else {
        None
    };
    let trials = study.trials();
    let threads = args.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    eprintln!(
        "bench paper: {} episodes on {threads} threads, output {}",
        trials.len(),
        args.out.display()
    );
    let bar = indicatif::ProgressBar::new(trials.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} episodes, {elapsed} elapsed, ~{eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let results = run_trials(
        &trials,
        threads,
        |t| {
            let s = &setups
                .iter()
                .find(|(v, _)| *v == t.cell.variant)
                .ok_or_else(|| format!("no setup for {}", t.cell.variant))?
                .1;
            let r = match t.cell.method.mode {
                None => {
                    let lits = literals.as_deref().unwrap_or_default();
                    tamp_episode(
                        s,
                        &args.goal,
                        lits,
                        t.seed,
                        Duration::from_secs_f64(args.tamp_time_limit),
                    )
                }
                Some(mode) => prompter(&args.vlm, u64::from(t.plan)).and_then(|mut p| {
                    let config = EpisodeConfig {
                        goal: args.goal.clone(),
                        mode,
                        max_reprompts: t.cell.method.reprompts,
                        n_tamp: 3,
                        seed: t.seed,
                        render: false,
                    };
                    episode(s, &config, &mut p, &mut |_| {})
                }),
            };
            r.map(|(report, _)| report).map_err(|e| format!("{e:#}"))
        },
        |_, _| bar.inc(1),
    );
    bar.finish_and_clear();
    let summaries = summarise(&study, &results);
    let stand_in = args.vlm.vlm == "offline";
    let note = if stand_in {
        format!(
            "VLM: the offline stand-in (not a real VLM; deterministic recipe player whose mistake rates come from the \
             published gpt-4o-mini conversations, see scenes/kitchen/recipes.toml). {} trials per cell, 5 VLM plans per task, seed {}.",
            args.trials, args.seed
        )
    } else {
        format!(
            "VLM: {}. {} trials per cell, seed {}.",
            args.vlm.vlm, args.trials, args.seed
        )
    };
    let table = markdown(&summaries, &note);
    std::fs::write(args.out.join("table.md"), &table)?;
    let methods: Vec<String> = study.methods.iter().map(|m| m.label()).collect();
    let title = format!("{} ({} trials per cell)", args.goal, args.trials);
    let (png, svg) = figure(&summaries, &study.variants, &methods, &title);
    png.save(args.out.join("figure.png"))
        .context("writing figure.png")?;
    std::fs::write(args.out.join("figure.svg"), svg)?;
    let all: Vec<serde_json::Value> = results
        .iter()
        .zip(&trials)
        .map(|((cell, r), t)| {
            serde_json::json!({
                "variant": cell.variant,
                "method": cell.method.label(),
                "trial": t.index,
                "plan": t.plan,
                "report": r.as_ref().ok(),
                "error": r.as_ref().err(),
            })
        })
        .collect();
    std::fs::write(
        args.out.join("results.json"),
        serde_json::to_string_pretty(&all)?,
    )?;
    println!("{table}");
    println!(
        "figure: {}, {}",
        args.out.join("figure.png").display(),
        args.out.join("figure.svg").display()
    );
    Ok(ExitCode::SUCCESS)
}

fn median(mut xs: Vec<f64>) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    Some(xs[xs.len() / 2])
}

fn tabletop(args: TabletopArgs) -> anyhow::Result<ExitCode> {
    let mut rows = Vec::new();
    for &n in &args.n {
        let s = setup(&format!("tabletop-{n}"), None, 0)?;
        let objects: Vec<String> = s.scene.objects.iter().map(|o| o.name.clone()).collect();
        let goal = format!(
            "(and {})",
            (1..=n)
                .map(|i| format!("(On block-{i} tray)"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let mut kitchen = s.kitchen.clone();
        kitchen.settings_mut().time_limit = Some(Duration::from_secs_f64(args.time_limit));
        kitchen.settings_mut().max_samples = u64::MAX;
        let (mut times, mut lengths, mut solved) = (Vec::new(), Vec::new(), 0u64);
        for seed in 0..args.seeds {
            let started = std::time::Instant::now();
            let r = kitchen.solve(
                &s.scene,
                &s.state,
                &Default::default(),
                &objects,
                &goal,
                None,
                seed,
                None,
            )?;
            let t = started.elapsed().as_secs_f64();
            let why = match &r {
                Ok(plan) => tamp::kitchen::execute(&s.scene, &s.state, plan)
                    .err()
                    .map(|e| format!("the executor rejected the plan: {e}")),
                Err(f) => Some(f.reason.clone()),
            };
            let ok = why.is_none();
            if ok {
                solved += 1;
                times.push(t);
                lengths.push(r.as_ref().map(|p| p.steps.len() as f64).unwrap_or(0.0));
            }
            match &why {
                None => eprintln!("tabletop-{n} seed {seed}: solved in {t:.2} s"),
                Some(why) => eprintln!("tabletop-{n} seed {seed}: not solved in {t:.2} s: {why}"),
            }
        }
        rows.push(serde_json::json!({
            "n": n,
            "seeds": args.seeds,
            "solved": solved,
            "solve_rate": solved as f64 / args.seeds.max(1) as f64,
            "median_s": median(times),
            "median_actions": median(lengths),
        }));
    }
    if args.json {
        println!("{}", serde_json::to_string(&rows)?);
    } else {
        println!("| blocks | solved | median time (solved) | median plan length |");
        println!("|---:|---:|---:|---:|");
        for r in &rows {
            let f = |k: &str| {
                r[k].as_f64()
                    .map(|x| format!("{x:.2}"))
                    .unwrap_or_else(|| "–".into())
            };
            println!(
                "| {} | {}/{} | {} s | {} |",
                r["n"],
                r["solved"],
                r["seeds"],
                f("median_s"),
                f("median_actions")
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
