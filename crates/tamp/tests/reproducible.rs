//! Issue 5: a seed gives the same solve on a loaded machine as on a quiet one. Every budget
//! that shapes a solve counts work (skeletons, samples, task-planner expansions), the clock is
//! only a safety net; so the same subgoal solved twice with one seed, the second time with
//! every core kept busy, gives the same plan, trajectories included, and the same counters.

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use common::{setup, solve};

/// Keeps `n` threads spinning until the returned flag is cleared.
fn load(n: usize) -> (Arc<AtomicBool>, Vec<std::thread::JoinHandle<u64>>) {
    let on = Arc::new(AtomicBool::new(true));
    let threads = (0..n)
        .map(|_| {
            let on = on.clone();
            std::thread::spawn(move || {
                let mut x = 0u64;
                while on.load(Ordering::Relaxed) {
                    x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
                }
                x
            })
        })
        .collect();
    (on, threads)
}

#[test]
fn the_same_seed_gives_the_same_plan_under_load_and_another_seed_another() {
    let (scene, state, k) = setup("obstacles-dual");
    let objects = ["chicken-leg", "fridge-shelf", "fridge-door"];
    let goal = "(or (Holding left chicken-leg) (Holding right chicken-leg))";
    let quiet = solve(&scene, &state, &k, &objects, goal, 7).expect("solvable");
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let (on, threads) = load(cores);
    let busy = solve(&scene, &state, &k, &objects, goal, 7);
    on.store(false, Ordering::Relaxed);
    for t in threads {
        t.join().expect("load thread");
    }
    let busy = busy.expect("solvable under load");
    let text = |p: &tamp::kitchen::KitchenPlan| -> Vec<String> {
        p.steps.iter().map(|s| s.text()).collect()
    };
    assert_eq!(text(&quiet), text(&busy));
    assert!(quiet.steps == busy.steps, "same steps, different motions");
    assert_eq!(quiet.collided, busy.collided);
    assert_eq!(quiet.stats.skeletons, busy.stats.skeletons);
    assert_eq!(quiet.stats.refine, busy.stats.refine);
    assert_eq!(quiet.stats.expansions, busy.stats.expansions);
    let other = solve(&scene, &state, &k, &objects, goal, 8).expect("solvable");
    assert!(
        other.steps != quiet.steps,
        "another seed should sample other motions"
    );
}
