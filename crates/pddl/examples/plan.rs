//! Plans one PDDL problem and prints the time spent in each phase:
//! `cargo run --release -p pddl --example plan -- DOMAIN PROBLEM [K]`.
//! With K, `PDDL_MODE=exact|satisficing|auto` picks the top-k mode (default auto) and
//! `PDDL_H=blind|max|lmcut` its heuristic (default LM-cut); `PDDL_PLANS=1` prints the plans. Without K, `PDDL_CFG` (optimal,
//! eager, nopref, notb: no type-based list), `PDDL_SEED`, `PDDL_EFFORT`, `PDDL_TIME` (seconds) and `PDDL_EXP`
//! (expansions) set the search.

use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: plan DOMAIN PROBLEM [K]");
        std::process::exit(2);
    }
    let t0 = Instant::now();
    let task = match pddl::Task::from_files(Path::new(&args[1]), Path::new(&args[2])) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let t1 = Instant::now();
    let g = match task.ground() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let t2 = Instant::now();
    println!(
        "parse {:.3}s ground {:.3}s: {} atoms ({} fluent), {} ops, {} axioms",
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        g.atoms.len(),
        g.num_fluents,
        g.ops.len(),
        g.axioms.len()
    );
    let lms = pddl::landmarks::Landmarks::new(&g);
    println!(
        "landmarks {:.3}s: {} ({} disjunctive), orderings {:?}",
        t2.elapsed().as_secs_f64(),
        lms.len(),
        lms.disjunctive(),
        lms.orderings()
    );
    for kind in [
        pddl::HeuristicKind::Max,
        pddl::HeuristicKind::Add,
        pddl::HeuristicKind::Ff,
    ] {
        let mut h = pddl::heuristic::Relaxed::new(&g, kind, pddl::CostType::One);
        let mut pref = Vec::new();
        let v = h.eval(&g, &g.init, Some(&mut pref));
        println!("h{kind:?}(init) = {v}, {} preferred", pref.len());
    }
    match args.get(3).and_then(|k| k.parse::<usize>().ok()) {
        Some(k) => {
            let mode = match std::env::var("PDDL_MODE").as_deref() {
                Ok("exact") => pddl::TopKMode::Exact,
                Ok("satisficing") => pddl::TopKMode::Satisficing,
                Ok("auto") | Err(_) => pddl::TopKMode::default(),
                Ok(other) => {
                    eprintln!("PDDL_MODE={other}: expected exact, satisficing or auto");
                    std::process::exit(2);
                }
            };
            let r = pddl::top_k(
                &g,
                &pddl::TopKOptions {
                    k,
                    mode,
                    heuristic: match std::env::var("PDDL_H").as_deref() {
                        Ok("blind") => pddl::HeuristicKind::Blind,
                        Ok("max") => pddl::HeuristicKind::Max,
                        _ => pddl::HeuristicKind::LmCut,
                    },
                    ..Default::default()
                },
            );
            let costs: Vec<u64> = r.plans.iter().map(|p| p.cost).collect();
            println!("top-{k}: costs {costs:?}, {:?}", r.stats);
            if std::env::var_os("PDDL_PLANS").is_some() {
                for p in &r.plans {
                    println!("plan {}: {}", p.cost, p.steps(&g).join(" "));
                }
            }
        }
        None => {
            let cfg = std::env::var("PDDL_CFG").unwrap_or_default();
            let mut opts = if cfg.contains("optimal") {
                pddl::SearchOptions::optimal()
            } else {
                pddl::SearchOptions::default()
            };
            if let Some(e) = std::env::var("PDDL_EFFORT")
                .ok()
                .and_then(|e| e.parse().ok())
            {
                opts.improve_effort = e;
            }
            opts.time_limit = std::env::var("PDDL_TIME")
                .ok()
                .and_then(|t| t.parse().ok())
                .map(std::time::Duration::from_secs_f64);
            opts.max_expansions = std::env::var("PDDL_EXP").ok().and_then(|e| e.parse().ok());
            opts.seed = std::env::var("PDDL_SEED")
                .ok()
                .and_then(|e| e.parse().ok())
                .unwrap_or(0);
            opts.type_based = !cfg.contains("notb");
            if !cfg.contains("optimal") {
                opts.lazy = !cfg.contains("eager");
                opts.preferred = !cfg.contains("nopref");
            }
            let r = pddl::search(&g, &opts);
            match &r.outcome {
                pddl::Outcome::Plan(p) => {
                    let steps = pddl::parse_plan("<plan>", &p.steps(&g).join("\n"));
                    let check = steps.map(|s| pddl::validate(&task, &s));
                    println!(
                        "plan: {} steps, cost {}, {:?}, validator: {check:?}",
                        p.ops.len(),
                        p.cost,
                        r.stats
                    )
                }
                o => println!("{o:?} {:?}", r.stats),
            }
        }
    }
}
