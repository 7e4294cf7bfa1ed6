//! The compound subgoal kinds over seeds, CPU seconds of the solving thread: a quick loop for
//! solver work, since only this crate rebuilds (`vlm-tamp bench subgoals --kinds` is the
//! reference; it poses the same problems from the same seeded starts).
//!
//! `cargo run -p tamp --release --example compound -- VARIANT FIRST_SEED SEEDS [chicken|shaker]`
//! (default `easy-dual 0 5`, both kinds). `TAMP_PROBE_SAMPLES`, `TAMP_DRY_SIBLING_CALLS`,
//! `TAMP_PROBE_PAUSE_DRY`, `TAMP_COLLISION_CONFLICTS` (0 or 1) and `TAMP_TWIN_CALLS` (a number,
//! or `none`) override the settings of the same names; `TAMP_LOG=tamp=debug` shows skeleton
//! failures.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tamp::kitchen::{Kitchen, default_settings, scenarios};
use world::Scene;

fn env_number<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let _ = tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_env("TAMP_LOG"))
        .with_writer(std::io::stderr)
        .try_init();
    let args: Vec<String> = std::env::args().collect();
    let variant = args.get(1).cloned().unwrap_or_else(|| "easy-dual".into());
    let first: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let seeds: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(5);
    let only = args.get(4).cloned();
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = repo.join("scenes/kitchen");
    let mut k = Kitchen::load(
        &dir.join("domain.pddl"),
        &dir.join("stream.pddl"),
        default_settings(),
    )?;
    if let Some(v) = env_number("TAMP_DRY_SIBLING_CALLS") {
        k.settings_mut().dry_sibling_calls = v;
    }
    if let Some(v) = env_number::<u8>("TAMP_PROBE_PAUSE_DRY") {
        k.settings_mut().probe_pause_dry = v != 0;
    }
    if let Ok(v) = std::env::var("TAMP_TWIN_CALLS") {
        k.settings_mut().twin_calls = v.parse().ok();
    }
    if let Some(v) = env_number::<u8>("TAMP_COLLISION_CONFLICTS") {
        k.settings_mut().collision_conflicts = v != 0;
    }
    if let Some(v) = env_number("TAMP_PROBE_SAMPLES") {
        k.settings_mut().probe_samples = v;
    }
    let scene = Scene::load(repo.join("scenes/chicken-soup.toml"))?;
    let mut times: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for seed in first..first + seeds {
        let state = scene.state(&variant, Some(seed))?;
        let mut env = motion::Env::new(&scene, &state)?;
        let ready = motion::ready(&mut env, &mut ChaCha8Rng::seed_from_u64(0))?;
        let start = motion::validate(&scene, &state, &ready)?;
        let mut kinds = Vec::new();
        if only.as_deref().is_none_or(|o| o == "chicken") {
            kinds.push(scenarios::chicken_into_covered_pot(&scene, &start, seed)?);
        }
        if only.as_deref().is_none_or(|o| o == "shaker") {
            let held = scenarios::holding_the_lid(&k, &scene, &start, seed)?;
            kinds.push(scenarios::shaker_with_full_hand(&held));
        }
        for sc in kinds {
            let began = tamp::clock::thread_cpu_seconds();
            let result = sc.solve(&k, &scene, seed)?;
            let cpu = tamp::clock::thread_cpu_seconds() - began;
            times.entry(sc.kind).or_default().push(cpu);
            match result {
                Ok(plan) => println!(
                    "{variant} {seed:2} {:<26} {} {cpu:6.3} cpu {:2} skel {:4} samples {:4} confirm  {}",
                    sc.kind,
                    if sc.check(&scene, &plan).is_ok() {
                        "ok  "
                    } else {
                        "BAD "
                    },
                    plan.stats.skeletons,
                    plan.stats.refine.samples,
                    plan.stats.refine.confirm_samples,
                    scenarios::steps_text(&plan)
                ),
                Err(f) => println!(
                    "{variant} {seed:2} {:<26} FAIL {cpu:6.3} cpu {:2} skel {:4} samples {:4} confirm  {}",
                    sc.kind,
                    f.stats.skeletons,
                    f.stats.refine.samples,
                    f.stats.refine.confirm_samples,
                    f.reason
                ),
            }
        }
    }
    for (kind, mut v) in times {
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        println!(
            "{variant} {kind}: median {:.3} p90 {:.3} CPU s over {} seeds",
            at(0.5),
            at(0.9),
            v.len()
        );
    }
    Ok(())
}
