//! The pure-TAMP baseline (the paper's Fig. 1a) in process: the whole goal in one TAMP call,
//! all planning objects, no VLM decomposition (`manager::pure`, here with the kitchen solver
//! given the baseline's time limit).

use std::time::Duration;

use manager::EpisodeReport;
use manager::pure::PureTamp;
use prompter::Item;
use world::WorldState;

use super::episode::Setup;
use crate::engine::InProcess;

/// Runs the baseline: completion is the fraction of the goal's literals that hold at the end.
pub fn tamp_episode(
    setup: &Setup,
    goal: &str,
    literals: &[Item],
    seed: u64,
    time_limit: Duration,
) -> anyhow::Result<(EpisodeReport, WorldState)> {
    let scene = &setup.scene;
    let objects: Vec<String> = scene.objects.iter().map(|o| o.name.clone()).collect();
    let mut kitchen = setup.kitchen.clone();
    apply_budget(kitchen.settings_mut(), time_limit);
    let mut engine = InProcess {
        scene,
        kitchen: &kitchen,
    };
    let surf = |n: &str| scene_actor::is_surface(scene, n);
    let space = |n: &str| scene_actor::is_space(scene, n);
    let p = PureTamp {
        goal,
        literals,
        objects: &objects,
        arms: &setup.state.usable_arms,
        is_surface: &surf,
        is_space: &space,
        seed,
    };
    Ok(manager::pure::tamp_episode(
        &mut engine,
        &p,
        setup.state.clone(),
    )?)
}

/// The baseline's budget: its own time limit and no cap on sampler calls (it has one call to
/// solve the whole goal in); the solver workers apply the same from a Subproblem's budget.
pub fn apply_budget(settings: &mut tamp::Settings, time_limit: Duration) {
    solver::apply_budget(
        settings,
        &schema::Budget {
            timeout_s: time_limit.as_secs_f64(),
            max_samples: u32::MAX,
            max_skeletons: 0,
        },
    );
}
