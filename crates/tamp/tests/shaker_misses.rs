//! Issue 5, the single-arm shaker kind on the seeds it used to miss: the salt shaker out of the
//! closed cabinet while the left hand holds the lid. Posed exactly as
//! `vlm-tamp bench subgoals --kinds` poses it (the variant jittered by the seed, the lid
//! picked with the seed, the shaker solved with the seed), so a failure here is a miss there.
//! Release only (a few seconds); the seed sweeps are `vlm-tamp bench subgoals --kinds`.

use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tamp::kitchen::scenarios;
use tamp::kitchen::{Kitchen, default_settings};
use world::Scene;

fn solve(variant: &str, seed: u64) -> Result<(usize, u64), String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = Scene::load(root.join("scenes/chicken-soup.toml")).map_err(|e| e.to_string())?;
    let start = scene
        .state(variant, Some(seed))
        .map_err(|e| e.to_string())?;
    let mut env = motion::Env::new(&scene, &start).map_err(|e| e.to_string())?;
    let seq =
        motion::ready(&mut env, &mut ChaCha8Rng::seed_from_u64(0)).map_err(|e| e.to_string())?;
    let start = motion::validate(&scene, &start, &seq).map_err(|e| e.to_string())?;
    let dir = root.join("scenes/kitchen");
    let mut settings = default_settings();
    // The work budgets alone bound the solve: the outcome does not depend on the machine.
    settings.time_limit = None;
    let k = Kitchen::load(&dir.join("domain.pddl"), &dir.join("stream.pddl"), settings)
        .map_err(|e| e.to_string())?;
    let held = scenarios::holding_the_lid(&k, &scene, &start, seed)?;
    let sc = scenarios::shaker_with_full_hand(&held);
    match sc.solve(&k, &scene, seed).map_err(|e| e.to_string())? {
        Ok(plan) => {
            sc.check(&scene, &plan)?;
            Ok((plan.stats.skeletons, plan.stats.refine.samples))
        }
        Err(f) => Err(format!(
            "unsolved after {} skeletons, {} samples: {}",
            f.stats.skeletons, f.stats.refine.samples, f.reason
        )),
    }
}

/// Easy-single seeds 10, 15 and obstacles-single seeds 3, 15 missed before a hand in collision
/// failed its stance search at once and the blame test took the blockers the give-up probe had
/// found; obstacles-single seeds 6 and 7 (one door opened, the stance through it run dry) before
/// the grasps that come through the cabinet's back wall were tried last.
#[test]
#[cfg_attr(debug_assertions, ignore)]
fn the_shaker_is_taken_on_the_seeds_it_used_to_miss() {
    let mut missed = Vec::new();
    for (variant, seed) in [
        ("easy-single", 10),
        ("easy-single", 15),
        ("obstacles-single", 3),
        ("obstacles-single", 15),
        ("obstacles-single", 6),
        ("obstacles-single", 7),
    ] {
        match solve(variant, seed) {
            Ok((skeletons, samples)) => {
                eprintln!("{variant} seed {seed}: {skeletons} skeletons, {samples} samples")
            }
            Err(e) => missed.push(format!("{variant} seed {seed}: {e}")),
        }
    }
    assert!(missed.is_empty(), "{missed:#?}");
}
