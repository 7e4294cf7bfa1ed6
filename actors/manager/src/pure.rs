//! The pure-TAMP baseline (the paper's Fig. 1a) over any [`Engine`]: the whole goal in one
//! TAMP call with every planning object, no VLM decomposition. In process the engine is the
//! kitchen solver; in the pipeline the one subproblem goes to the solver workers like any other
//! (as a portfolio), so the baseline's wall time is measured on the same path as the method's.
//!
//! The call's budget (the baseline's long time limit) is the engine's setting, not the job's:
//! the in-process kitchen is configured before the call, the bus engine sends
//! [`BusEngine::budget`](crate::bus::BusEngine::budget) with the subproblem.

use std::time::Instant;

use prompter::{Item, Mode};
use world::WorldState;

use crate::episode::{Engine, Job};
use crate::goal::{EpisodeFacts, NotATarget, Target, achieved, target};
use crate::report::{EpisodeReport, SubproblemRecord};

/// What the baseline needs to know about the scene.
pub struct PureTamp<'a> {
    /// The natural-language goal (for the report).
    pub goal: &'a str,
    /// The goal as literals (the recipe's `tamp_goal`); completion counts those that hold.
    pub literals: &'a [Item],
    /// Every planning object of the scene.
    pub objects: &'a [String],
    /// The robot's usable arms.
    pub arms: &'a [String],
    /// Whether a name is a surface.
    pub is_surface: &'a dyn Fn(&str) -> bool,
    /// Whether a name is a space.
    pub is_space: &'a dyn Fn(&str) -> bool,
    /// The seed of the call.
    pub seed: u64,
}

/// The conjunction of the literals' PDDL goals, as one target over every object.
pub fn whole_goal(p: &PureTamp<'_>) -> Result<Target, NotATarget> {
    let mut parts = Vec::new();
    for l in p.literals {
        parts.push(target(l, Mode::Subgoals, p.arms, p.is_surface, p.is_space)?.goal);
    }
    Ok(Target {
        item: Item::new("And", &[]),
        mode: Mode::Subgoals,
        goal: format!("(and {})", parts.join(" ")),
        only: None,
        objects: p.objects.to_vec(),
    })
}

/// Runs the baseline from `state`: completion is the fraction of the literals that hold at
/// the end. A literal the solver's goal language cannot express is an error (bad recipe).
pub fn tamp_episode<E: Engine>(
    engine: &mut E,
    p: &PureTamp<'_>,
    state: WorldState,
) -> Result<(EpisodeReport, WorldState), NotATarget> {
    let started = Instant::now();
    let whole = whole_goal(p)?;
    let mut report = EpisodeReport::without_vlm(p.goal);
    let mut facts = EpisodeFacts::default();
    let mut state = state;
    let r = engine.solve(&Job {
        state: &state,
        facts: &facts,
        objects: p.objects,
        target: &whole,
        attempt: 1,
        seed: p.seed,
    });
    match r {
        Ok(solved) => {
            report.planning_s = solved.planning_s;
            match engine.execute(&state, &mut facts, &solved.solution) {
                Ok(next) => {
                    state = next;
                    report.record(SubproblemRecord::solved(
                        &whole.item,
                        1,
                        solved.actions,
                        0,
                        solved.skeletons,
                        solved.planning_s,
                    ));
                }
                Err(e) => report.failure = Some(format!("the executor rejected the plan: {e}")),
            }
        }
        Err(f) => {
            report.planning_s = f.planning_s;
            report.failure = Some(f.reason);
        }
    }
    let relations = engine.observe(&state, false).relations;
    let held = p
        .literals
        .iter()
        .filter(|l| achieved(l, Mode::Subgoals, &relations, &facts))
        .count();
    report.subproblems = p.literals.len();
    report.solved = held;
    report.success = held == p.literals.len() && report.failure.is_none();
    report.wall_s = started.elapsed().as_secs_f64();
    report.completion = if p.literals.is_empty() {
        0.0
    } else {
        held as f64 / p.literals.len() as f64
    };
    Ok((report, state))
}
