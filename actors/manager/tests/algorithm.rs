//! Algorithm 1 with the offline VLM stand-in and a symbolic engine that stands in for TAMP:
//! what is tested here is the manager's bookkeeping (skips, attempts with growing object sets,
//! reprompts, metrics), not geometry.

use std::collections::BTreeMap;
use std::path::PathBuf;

use manager::{
    Engine, EpisodeConfig, EpisodeFacts, EpisodeReport, Job, JobFailure, Observation, Solved,
    Target, run_episode,
};
use prompter::backend::offline::Offline;
use prompter::backend::offline::recipes::RecipeBook;
use prompter::{Mode, Prompter, Settings};
use world::relations::Relation;
use world::{Scene, WorldState};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Achieves items by editing a relation list. `needs` makes an item fail with a collision
/// unless its planning objects include a given object; `impossible` items always fail.
struct Symbolic {
    relations: Vec<Relation>,
    needs: BTreeMap<String, String>,
    impossible: Vec<String>,
    calls: Vec<(String, u32, Vec<String>)>,
}

impl Engine for Symbolic {
    type Solution = Target;

    fn observe(&mut self, _: &WorldState, _: bool) -> Observation {
        let text = self
            .relations
            .iter()
            .map(|r| match r {
                Relation::On(a, b) => format!("the {a} is on the {b}"),
                Relation::In(a, b) => format!("the {a} is in the {b}"),
                Relation::OpenedJoint(j) => format!("the {j} is fully open"),
                Relation::ClosedJoint(j) => format!("the {j} is fully closed"),
                Relation::TurnedOn(j) => format!("the {j} is turned on"),
                Relation::TurnedOff(j) => format!("the {j} is turned off"),
                Relation::Holding(a, o) => format!("the {a} hand is holding the {o}"),
                Relation::HandEmpty(a) => format!("the {a} hand is empty"),
            })
            .collect();
        Observation {
            relations: self.relations.clone(),
            text,
            image_png: None,
        }
    }

    fn check(&mut self, _: &WorldState, _: &EpisodeFacts, _: &Target) -> Result<(), String> {
        Ok(())
    }

    fn solve(&mut self, job: &Job<'_>) -> Result<Solved<Target>, JobFailure> {
        let item = job.target.item.to_string();
        self.calls
            .push((item.clone(), job.attempt, job.objects.to_vec()));
        if self.impossible.contains(&item) {
            return Err(JobFailure {
                reason: "no skeleton refined".into(),
                ..Default::default()
            });
        }
        if let Some(needed) = self.needs.get(&item)
            && !job.objects.contains(needed)
        {
            return Err(JobFailure {
                reason: format!("collides with {needed}"),
                collided: [(needed.clone(), 9)].into_iter().collect(),
                planning_s: 0.01,
            });
        }
        Ok(Solved {
            solution: job.target.clone(),
            actions: vec![
                "(move_base)".into(),
                "(pick)".into(),
                "(move_base)".into(),
                "(place)".into(),
            ],
            motions: 2,
            skeletons: 1,
            planning_s: 0.01,
        })
    }

    fn execute(
        &mut self,
        state: &WorldState,
        facts: &mut EpisodeFacts,
        t: &Target,
    ) -> Result<WorldState, String> {
        let a = &t.item.args;
        let o = a.first().cloned().unwrap_or_default();
        let r = &mut self.relations;
        let place = |r: &mut Vec<Relation>| {
            r.retain(|x| !matches!(x, Relation::On(p, _) | Relation::In(p, _) | Relation::Holding(_, p) if *p == o));
        };
        match t.item.name.as_str() {
            "On" => {
                place(r);
                r.push(Relation::On(o.clone(), a[1].clone()));
            }
            "In" => {
                place(r);
                r.push(Relation::In(o.clone(), a[1].clone()));
            }
            "Holding" => {
                place(r);
                r.push(Relation::Holding("left".into(), o.clone()));
            }
            "OpenedJoint" | "TurnedOn" | "ClosedJoint" | "TurnedOff" => {
                r.retain(|x| !matches!(x, Relation::OpenedJoint(j) | Relation::ClosedJoint(j) | Relation::TurnedOn(j) | Relation::TurnedOff(j) if *j == o));
                r.push(match t.item.name.as_str() {
                    "OpenedJoint" => Relation::OpenedJoint(o.clone()),
                    "ClosedJoint" => Relation::ClosedJoint(o.clone()),
                    "TurnedOn" => Relation::TurnedOn(o.clone()),
                    _ => Relation::TurnedOff(o.clone()),
                });
            }
            "SprinkledTo" => {
                facts.sprinkled.insert((o.clone(), a[1].clone()));
            }
            _ => return Err(format!("cannot execute {}", t.item)),
        }
        Ok(state.clone())
    }
}

fn episode(engine: &mut Symbolic, mode: Mode, reprompts: u32, seed: u64) -> EpisodeReport {
    let scene = Scene::load(repo().join("scenes/chicken-soup.toml")).expect("scene loads");
    let state = scene.state("obstacles-dual", None).expect("variant");
    let book = RecipeBook::load(&repo().join("scenes/kitchen/recipes.toml")).expect("recipes");
    let mut prompter = Prompter::new(Box::new(Offline::new(book, seed)), Settings::default());
    let config = EpisodeConfig {
        goal: "make chicken soup".into(),
        mode,
        max_reprompts: reprompts,
        n_tamp: 3,
        seed,
        render: false,
    };
    let arms = vec!["left".to_string(), "right".to_string()];
    let surf = |n: &str| scene.objects.iter().any(|o| o.name == n && o.roles.surface);
    let space = |n: &str| scene.objects.iter().any(|o| o.name == n && o.roles.space);
    let objs = scene_actor::prompt_objects(&scene).expect("distinct names");
    engine.relations = world::relations::relations(&scene, &state);
    let (report, _) = run_episode(
        &config,
        &objs,
        &arms,
        &surf,
        &space,
        &scene,
        state,
        &mut prompter,
        engine,
        &mut |_| {},
    )
    .expect("the offline stand-in always answers");
    report
}

fn engine() -> Symbolic {
    Symbolic {
        relations: Vec::new(),
        needs: BTreeMap::new(),
        impossible: Vec::new(),
        calls: Vec::new(),
    }
}

#[test]
fn everything_solvable_means_success_and_full_completion() {
    let mut e = engine();
    let r = episode(&mut e, Mode::Subgoals, 0, 1);
    assert!(r.success, "{:?}", r.failure);
    assert_eq!(r.completion, 1.0);
    assert_eq!(r.queries, 1);
    assert_eq!(r.solved, r.subproblems);
    assert!(r.vlm_stand_in && r.vlm.contains("stand-in"));
    assert_eq!(
        r.inserted,
        r.subproblem_log.iter().map(|s| s.inserted).sum::<usize>()
    );
}

#[test]
fn a_blocker_reported_as_collided_joins_the_next_attempt() {
    let mut e = engine();
    e.needs
        .insert("In(chicken-leg, pot-body)".into(), "pot-lid".into());
    let r = episode(&mut e, Mode::Subgoals, 0, 1);
    assert!(r.success, "{:?}", r.failure);
    let tries: Vec<&(String, u32, Vec<String>)> = e
        .calls
        .iter()
        .filter(|c| c.0 == "In(chicken-leg, pot-body)")
        .collect();
    assert_eq!(tries.len(), 2, "{tries:?}");
    assert!(!tries[0].2.contains(&"pot-lid".to_string()));
    assert!(
        tries[1].2.contains(&"pot-lid".to_string()),
        "attempt 2 includes the collided lid"
    );
    let rec = r
        .subproblem_log
        .iter()
        .find(|s| s.item == "In(chicken-leg, pot-body)")
        .expect("recorded");
    assert_eq!(rec.attempts, 2);
}

#[test]
fn completion_counts_the_unfinished_items_of_the_last_query() {
    let mut e = engine();
    e.impossible.push("TurnedOn(faucet-handle)".into());
    let r = episode(&mut e, Mode::Subgoals, 0, 1);
    assert!(!r.success);
    assert_eq!(r.queries, 1);
    let faucet = r
        .subproblem_log
        .iter()
        .position(|s| s.item == "TurnedOn(faucet-handle)")
        .expect("tried");
    let tried_faucet = &e
        .calls
        .iter()
        .filter(|c| c.0 == "TurnedOn(faucet-handle)")
        .count();
    assert_eq!(*tried_faucet, 3, "N_TAMP = 3 attempts");
    // Items before the faucet were solved (or skipped); the faucet and everything after is unfinished.
    assert_eq!(r.solved, faucet);
    assert!(r.subproblems > r.solved);
    let expected = r.solved as f64 / r.subproblems as f64;
    assert!((r.completion - expected).abs() < 1e-12 && r.completion < 1.0);
    assert!(
        r.failure
            .as_deref()
            .unwrap_or_default()
            .contains("TurnedOn(faucet-handle)")
    );
}

#[test]
fn reprompting_after_a_failure_continues_from_the_current_state() {
    let mut e = engine();
    e.impossible.push("TurnedOn(faucet-handle)".into());
    let r = episode(&mut e, Mode::Subgoals, 2, 1);
    assert_eq!(r.queries, 3, "the first query and two reprompts");
    assert_eq!(r.reprompts, 2);
    // Achieved items are not solved again after a reprompt (the stand-in drops done steps).
    let fridge = e
        .calls
        .iter()
        .filter(|c| c.0 == "OpenedJoint(fridge-door)")
        .count();
    assert_eq!(fridge, 1);
}
