//! The pure-TAMP baseline (the paper's Fig. 1a): the whole goal in one TAMP call, all planning
//! objects, no VLM decomposition.

use std::time::{Duration, Instant};

use manager::goal::{EpisodeFacts, achieved, target};
use manager::{EpisodeReport, SubproblemRecord};
use prompter::{Item, Mode};
use world::WorldState;

use super::episode::Setup;

/// Runs the baseline: completion is the fraction of the goal's literals that hold at the end.
pub fn tamp_episode(
    setup: &Setup,
    goal: &str,
    literals: &[Item],
    seed: u64,
    time_limit: Duration,
) -> anyhow::Result<(EpisodeReport, WorldState)> {
    let started = Instant::now();
    let scene = &setup.scene;
    let arms = setup.state.usable_arms.clone();
    let surf = |n: &str| scene_actor::is_surface(scene, n);
    let space = |n: &str| scene_actor::is_space(scene, n);
    let mut parts = Vec::new();
    for l in literals {
        parts.push(target(l, Mode::Subgoals, &arms, surf, space)?.goal);
    }
    let formula = format!("(and {})", parts.join(" "));
    let objects: Vec<String> = scene.objects.iter().map(|o| o.name.clone()).collect();
    let mut kitchen = setup.kitchen.clone();
    kitchen.settings_mut().time_limit = Some(time_limit);
    kitchen.settings_mut().max_samples = u64::MAX;
    let facts = EpisodeFacts::default();
    let mut report = EpisodeReport::without_vlm(goal);
    let mut state = setup.state.clone();
    let planning = Instant::now();
    let r = kitchen.solve(
        scene,
        &state,
        &facts.sprinkled,
        &objects,
        &formula,
        None,
        seed,
        None,
    )?;
    report.planning_s = planning.elapsed().as_secs_f64();
    let whole = Item::new("And", &[]);
    let mut facts_after = facts.clone();
    match r {
        Ok(plan) => match tamp::kitchen::execute(scene, &state, &plan) {
            Ok(next) => {
                state = next;
                for s in &plan.steps {
                    if s.action == "sprinkle"
                        && let [_, shaker, region, ..] = s.args.as_slice()
                    {
                        facts_after
                            .sprinkled
                            .insert((shaker.clone(), region.clone()));
                    }
                }
                let actions: Vec<String> = plan.steps.iter().map(|s| s.text()).collect();
                report.actions = actions.len();
                report.record(SubproblemRecord::solved(
                    &whole,
                    1,
                    actions,
                    0,
                    plan.stats.skeletons,
                    report.planning_s,
                ));
                report.solved = 0;
            }
            Err(e) => report.failure = Some(format!("the executor rejected the plan: {e}")),
        },
        Err(f) => report.failure = Some(f.reason),
    }
    let (relations, _) = scene_actor::observe(scene, &state);
    let held = literals
        .iter()
        .filter(|l| achieved(l, Mode::Subgoals, &relations, &facts_after))
        .count();
    report.subproblems = literals.len();
    report.solved = held;
    report.success = held == literals.len() && report.failure.is_none();
    report.wall_s = started.elapsed().as_secs_f64();
    report.completion = if literals.is_empty() {
        0.0
    } else {
        held as f64 / literals.len() as f64
    };
    Ok((report, state))
}
