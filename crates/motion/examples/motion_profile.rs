//! Where the time of the suite's reach into the cabinet (and base + arm into it) goes:
//! `cargo run --release -p motion --example motion_profile -- [TRIALS] [PART...]`, parts
//! `arm`, `search`, `base-arm`, `none` (setup only) — every part when none is named: run one
//! under `perf stat -e task-clock` and subtract `none` for CPU time free of the machine's load.
//!
//! Per kind: wall-clock median per call, and the mean thread CPU time over all calls (from
//! `/proc/thread-self/schedstat`, which ticks too coarsely here to time one call; the mean is
//! what stays meaningful on a loaded machine). Then the arm searches run by hand on the planner
//! with a counting validity test: checks of the search and of shortcutting, and what one costs.

use std::path::PathBuf;
use std::time::Instant;

use motion::config::arm_space;
use motion::{BaseConf, Rrt, RrtOptions, plan_base_arm};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// CPU time of this thread in nanoseconds (0 where the kernel does not say).
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Runs `f(t)` for t in 0..trials: (successes, wall p50 ms, wall p90 ms, mean CPU ms).
fn timed_trials(trials: usize, mut f: impl FnMut(usize) -> bool) -> (usize, f64, f64, f64) {
    let (mut wall, mut ok) = (Vec::new(), 0);
    let cpu0 = cpu_ns();
    for t in 0..trials {
        let t0 = Instant::now();
        ok += usize::from(f(t));
        wall.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let cpu = (cpu_ns() - cpu0) as f64 * 1e-6 / trials.max(1) as f64;
    wall.sort_by(f64::total_cmp);
    let at = |p: f64| {
        wall.get((wall.len() as f64 * p) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    (ok, at(0.5), at(0.9), cpu)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// The default options with `range=`, `eager=`, `shortcuts=` settings applied (for tuning).
fn options(settings: &[String]) -> Result<RrtOptions, Box<dyn std::error::Error>> {
    let mut o = RrtOptions::default();
    for s in settings {
        let (k, v) = s.split_once('=').unwrap_or((s, ""));
        match k {
            "range" => o.range = v.parse()?,
            "eager" => o.eager_levels = v.parse()?,
            "shortcuts" => o.shortcuts = v.parse()?,
            _ => return Err(format!("unknown setting `{k}`").into()),
        }
    }
    Ok(o)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let trials: usize = std::env::args()
        .nth(1)
        .map(|t| t.parse())
        .transpose()?
        .unwrap_or(100);
    let (settings, parts): (Vec<String>, Vec<String>) =
        std::env::args().skip(2).partition(|a| a.contains('='));
    let want = |p: &str| parts.is_empty() || parts.iter().any(|x| x == p);
    let opts = options(&settings)?;
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    let scene = world::Scene::load(path)?;
    let (mut env, goals) = motion::bench::reach_problem(&scene, "cabinet", 40)?;
    if goals.is_empty() {
        return Err("no cabinet goal".into());
    }
    let start = env.state().clone();

    if want("arm") {
        // `plan_arm` by its parts, for the counters.
        let (mut checks, mut repaired) = (0, 0);
        let (ok, p50, p90, cpu) = timed_trials(trials, |t| {
            let (arm, goal) = &goals[t % goals.len()];
            let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
            let dofs = scene.robot.arms[*arm].dofs.clone();
            let space = arm_space(&scene, *arm);
            let kind = motion::TrajectoryKind::Arm;
            let r = motion::plan::plan_dofs(&mut env, kind, &dofs, &space, goal, &opts, &mut rng);
            if let Ok((_, stats)) = &r {
                checks += stats.checks;
                repaired += stats.repaired;
            }
            r.is_ok()
        });
        println!(
            "cabinet plan_arm: {ok}/{trials} ok, wall p50 {p50:.3} ms, p90 {p90:.3} ms, CPU \
             mean {cpu:.3} ms; planner checks {checks} (of the attempts returned, repairs \
             included, the dense check aside), edges repaired {repaired}"
        );
    }
    if want("search") {
        search_by_hand(&scene, &mut env, &goals, trials, &opts);
    }
    if want("base-arm") {
        // Base + arm from back in the room.
        let stance = BaseConf::of(&scene, &start);
        let back = motion::bench::back_in_the_room(&scene, &start);
        let (ok, p50, p90, cpu) = timed_trials(trials, |t| {
            env.set_state(&back);
            let (arm, goal) = &goals[t % goals.len()];
            let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
            plan_base_arm(&mut env, *arm, &stance, goal, &opts, &mut rng).is_ok()
        });
        println!(
            "base+arm (back in the room): {ok}/{trials} ok, wall p50 {p50:.3} ms, p90 {p90:.3} \
             ms, CPU mean {cpu:.3} ms"
        );
    }
    Ok(())
}

/// The arm searches by hand: check counts by phase, and the cost of one check.
fn search_by_hand(
    scene: &world::Scene,
    env: &mut motion::Env,
    goals: &[motion::bench::ArmGoal],
    trials: usize,
    opts: &RrtOptions,
) {
    let start = env.state().clone();

    // The search by hand: counts, and the configurations checked (replayed below).
    let (mut search, mut short, mut dense, mut plan_ms) = (vec![], vec![], vec![], vec![]);
    let mut length = vec![];
    let mut seen: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut rrt = Rrt::new();
    for t in 0..trials {
        let (arm, goal) = &goals[t % goals.len()];
        let dofs = scene.robot.arms[*arm].dofs.clone();
        let space = arm_space(scene, *arm);
        let q0: Vec<f64> = dofs.iter().map(|&d| start.robot[d]).collect();
        env.set_buffer(&start.robot);
        let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
        let t0 = Instant::now();
        let r = rrt.plan(&space, &q0, goal, opts, &mut rng, &mut |x| {
            seen.push((*arm, x.to_vec()));
            env.sub_moving_valid(&dofs, x)
        });
        plan_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        if let Ok((path, stats)) = r {
            search.push(stats.search_checks as f64);
            short.push((stats.checks - stats.search_checks) as f64);
            // The dense check tests one new point per interval of an edge tested on its own
            // lattice, two per interval of the others (pieces of split edges).
            let n: usize = path
                .windows(2)
                .zip(rrt.own_lattice())
                .map(|(w, &own)| space.intervals(&w[0], &w[1]) * if own { 1 } else { 2 })
                .sum();
            dense.push(n as f64);
            length.push(motion::rrt::path_length(&space, &path));
        }
    }
    println!(
        "search by hand: checks p50 search {:.0}, shortcut {:.0}, dense check ≈ {:.0}; path \
         length p50 {:.1} (mean {:.1}) steps; plan wall p50 {:.3} ms",
        median(&mut search),
        median(&mut short),
        median(&mut dense),
        median(&mut length),
        length.iter().sum::<f64>() / length.len().max(1) as f64,
        median(&mut plan_ms)
    );
    // Replay of every configuration checked, best of three: the cost of one check.
    let (mut free, mut free_ns, mut hit_ns) = (0usize, f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let (mut f_ns, mut h_ns) = (0u128, 0u128);
        free = 0;
        for (arm, x) in &seen {
            let dofs = &scene.robot.arms[*arm].dofs;
            env.set_buffer(&start.robot);
            let t0 = Instant::now();
            let v = env.sub_moving_valid(dofs, x);
            let ns = t0.elapsed().as_nanos();
            if v {
                free += 1;
                f_ns += ns;
            } else {
                h_ns += ns;
            }
        }
        free_ns = free_ns.min(f_ns as f64 / free.max(1) as f64);
        hit_ns = hit_ns.min(h_ns as f64 / (seen.len() - free).max(1) as f64);
    }
    println!(
        "one check (replayed, with set_buffer and a timer call): free {:.2} µs ({free}), \
         blocked {:.2} µs ({})",
        free_ns * 1e-3,
        hit_ns * 1e-3,
        seen.len() - free
    );
}
