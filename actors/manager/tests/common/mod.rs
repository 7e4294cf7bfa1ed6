//! The symbolic engine the manager's tests run episodes on: it achieves items by editing a
//! relation list (no geometry), and can execute ahead as the pipeline's engine does.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::PathBuf;

use manager::{
    Engine, EpisodeConfig, EpisodeFacts, EpisodeReport, Event, Job, JobFailure, Observation,
    Solved, Target, run_episode,
};
use prompter::backend::offline::Offline;
use prompter::backend::offline::recipes::RecipeBook;
use prompter::{Mode, Prompter, Settings};
use world::relations::Relation;
use world::{Scene, WorldState};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// One solver call: item, attempt, planning objects, seed.
pub type Call = (String, u32, Vec<String>, u64);

/// What the executor will answer for the execution ahead, and the relations to restore if it
/// rejects it.
type Pending = (Vec<Relation>, Result<(WorldState, EpisodeFacts), String>);

/// Achieves items by editing a relation list. `needs` makes an item fail with a collision
/// unless its planning objects include a given object; `impossible` items always fail;
/// the executor rejects `rejected` items; after a `surprising` item it reports one more
/// sprinkled fact than was predicted. With `ahead` the engine executes ahead; with `late` too,
/// its executor's answers come only when waited for (as when every check outlasts the next
/// solve), so the episode keeps as many executions unsettled as it may.
#[derive(Default)]
pub struct Symbolic {
    pub relations: Vec<Relation>,
    pub needs: BTreeMap<String, String>,
    pub impossible: Vec<String>,
    pub rejected: Vec<String>,
    pub surprising: Vec<String>,
    pub ahead: bool,
    pub late: bool,
    /// Every solve: item, attempt, planning objects, seed.
    pub calls: Vec<Call>,
    pending: std::collections::VecDeque<Pending>,
}

impl Symbolic {
    /// Plays `t` on the relations and facts, whatever the executor would say of it.
    fn apply(&mut self, facts: &mut EpisodeFacts, t: &Target) -> Result<(), String> {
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
        Ok(())
    }

    /// The executor's answer for `t`, played from `state` to `facts` (its prediction).
    fn verdict(
        &self,
        state: &WorldState,
        facts: &EpisodeFacts,
        t: &Target,
    ) -> Result<(WorldState, EpisodeFacts), String> {
        let item = t.item.to_string();
        if self.rejected.contains(&item) {
            return Err(format!("{item}: collision at step 1"));
        }
        let mut facts = facts.clone();
        if self.surprising.contains(&item) {
            facts.sprinkled.insert(("surprise".into(), item));
        }
        Ok((state.clone(), facts))
    }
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
            .push((item.clone(), job.attempt, job.objects.to_vec(), job.seed));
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
        let before = self.relations.clone();
        let mut after = facts.clone();
        self.apply(&mut after, t)?;
        match self.verdict(state, &after, t) {
            Ok((next, next_facts)) => {
                *facts = next_facts;
                Ok(next)
            }
            Err(e) => {
                self.relations = before;
                Err(e)
            }
        }
    }

    fn execute_ahead(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        t: &Target,
    ) -> Option<Result<(WorldState, EpisodeFacts), String>> {
        if !self.ahead {
            return None;
        }
        // The next item's execution is predicted before the oldest is settled.
        assert!(
            self.pending.len() <= manager::AHEAD_DEPTH,
            "at most {} executions ahead",
            manager::AHEAD_DEPTH
        );
        let before = self.relations.clone();
        let mut after = facts.clone();
        if let Err(e) = self.apply(&mut after, t) {
            return Some(Err(e));
        }
        let verdict = self.verdict(state, &after, t);
        self.pending.push_back((before, verdict));
        Some(Ok((state.clone(), after)))
    }

    fn settle(&mut self) -> Result<(WorldState, EpisodeFacts), String> {
        let (before, verdict) = self.pending.pop_front().expect("an execution is pending");
        if verdict.is_err() {
            self.relations = before;
            self.pending.clear();
        }
        verdict
    }

    fn ahead_answered(&mut self) -> bool {
        !self.late
    }

    fn discard_ahead(&mut self) {
        // The later executions were played on the relations: back to before the first of them.
        if let Some((before, _)) = self.pending.front() {
            self.relations = before.clone();
        }
        self.pending.clear();
    }
}

/// An engine with nothing scripted.
pub fn engine() -> Symbolic {
    Symbolic::default()
}

/// Runs "make chicken soup" on the obstacles-dual kitchen with the offline stand-in; returns
/// the report and every progress event as a line of text.
pub fn episode_with_events(
    engine: &mut Symbolic,
    mode: Mode,
    reprompts: u32,
    seed: u64,
) -> (EpisodeReport, Vec<String>) {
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
    let mut events = Vec::new();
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
        &mut |e| events.push(describe(&e)),
    )
    .expect("the offline stand-in always answers");
    (report, events)
}

/// [`episode_with_events`] without the events.
pub fn episode(engine: &mut Symbolic, mode: Mode, reprompts: u32, seed: u64) -> EpisodeReport {
    episode_with_events(engine, mode, reprompts, seed).0
}

fn describe(e: &Event<'_>) -> String {
    match e {
        Event::Plan { query, items } => format!("plan {query}: {} items", items.len()),
        Event::Attempt {
            item,
            attempt,
            objects,
        } => format!("attempt {item} #{attempt} with {objects:?}"),
        Event::Executed {
            item,
            actions,
            state: _,
        } => format!("executed {item}: {}", actions.join(" ")),
        Event::Skipped { item } => format!("skipped {item}"),
        Event::Failed { item, reason } => format!("failed {item}: {reason}"),
    }
}
