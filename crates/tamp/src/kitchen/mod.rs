//! The kitchen domain wired up: `scenes/kitchen/{domain,stream}.pddl` over crates/world and
//! crates/motion. Facts come from a [`WorldState`], samples from the motion planners, and a
//! solution is a list of actions, each with the motion sequence the executor plays.

mod facts;
mod samplers;
pub mod scenarios;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use motion::{
    BaseConf, Grasp, ManipOptions, Manipulation, Placement, PullPlan, Sequence, Step as MotionStep,
    Trajectory,
};
use serde::{Deserialize, Serialize};
use world::{Scene, WorldState};

pub use facts::{BASE_NAME, pose_name, position_name, problem};
pub use samplers::KitchenSamplers;

use crate::{ActionPattern, Failure, Settings, Solver, Stats, TampError};

/// A continuous value of the kitchen domain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum KValue {
    /// An object pose (a placement, possibly relative to a movable target).
    Pose(Placement),
    /// A grasp of an object or a handle.
    Grasp(Grasp),
    /// Where the robot stands.
    Base(BaseConf),
    /// A joint position.
    Position(f64),
    /// A pick, place or sprinkle motion.
    Manipulation(Box<Manipulation>),
    /// A base motion.
    BaseMotion(Box<Trajectory>),
    /// A grasp-pull-release motion of a door, knob or faucet.
    Pull(Box<PullPlan>),
}

impl KValue {
    /// What kind of value this is, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            KValue::Pose(_) => "a pose",
            KValue::Grasp(_) => "a grasp",
            KValue::Base(_) => "a base configuration",
            KValue::Position(_) => "a joint position",
            KValue::Manipulation(_) => "a manipulation",
            KValue::BaseMotion(_) => "a base motion",
            KValue::Pull(_) => "a pull",
        }
    }

    /// The motion sequence of a manipulation or pull.
    pub fn sequence(&self) -> Option<&Sequence> {
        match self {
            KValue::Manipulation(m) => Some(&m.sequence),
            KValue::Pull(p) => Some(&p.sequence),
            _ => None,
        }
    }
}

/// A problem with the kitchen files or the request.
#[derive(Debug, thiserror::Error)]
pub enum KitchenError {
    /// A planning object the scene does not have.
    #[error("`{0}` is not a planning object of the scene")]
    UnknownObject(String),
    /// A domain or stream file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The solver rejected the input.
    #[error(transparent)]
    Tamp(#[from] TampError),
    /// The domain or stream file does not parse.
    #[error(transparent)]
    Parse(#[from] pddl::ParseError),
}

/// One action of a kitchen solution, with the motion the executor plays for it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanStep {
    /// Action schema (`pick`, `move_base` ...).
    pub action: String,
    /// Discrete arguments (`left`, `chicken-leg` ...).
    pub args: Vec<String>,
    /// The motion.
    pub sequence: Sequence,
}

impl PlanStep {
    /// `(pick left chicken-leg)`.
    pub fn text(&self) -> String {
        if self.args.is_empty() {
            format!("({})", self.action)
        } else {
            format!("({} {})", self.action, self.args.join(" "))
        }
    }

    /// The continuous values worth showing a user: where the base ends (`base_x_joint = 1.20`,
    /// the arms' 7 angles would drown the plan) and how long the step takes.
    pub fn detail(&self) -> String {
        let mut base = Vec::new();
        for t in self.sequence.trajectories() {
            if let Some(q) = t.waypoints.last() {
                base = t
                    .joints
                    .iter()
                    .zip(q)
                    .filter(|(j, _)| j.starts_with("base_") || j.starts_with("torso"))
                    .map(|(j, v)| format!("{j} = {v:.2}"))
                    .collect::<Vec<_>>();
            }
        }
        let motions = self.sequence.trajectories().count();
        let time = format!("{motions} motion(s), {:.1} s", self.sequence.duration());
        if base.is_empty() {
            time
        } else {
            format!("to {}; {time}", base.join(", "))
        }
    }
}

/// A solved kitchen subproblem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KitchenPlan {
    /// The actions in order.
    pub steps: Vec<PlanStep>,
    /// Objects collided with while searching.
    pub collided: BTreeMap<String, u32>,
    /// Solver counters.
    #[serde(skip)]
    pub stats: Stats,
}

impl KitchenPlan {
    /// Base motions among the steps.
    pub fn motions(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| s.action == "move_base")
            .count()
    }
}

/// The kitchen solver: domain, streams and settings, loaded once.
#[derive(Debug, Clone)]
pub struct Kitchen {
    solver: Solver,
    streams: pddl::ast::StreamFile,
    /// Settings of the manipulation planners.
    pub manip: ManipOptions,
}

/// The solver settings the kitchen domain wants (budgets of the paper's scale). Every budget
/// that decides a result counts work; the 120 s time limit is a safety net that a solve within
/// these budgets does not reach on this machine, even loaded.
pub fn default_settings() -> Settings {
    let mut samples = BTreeMap::new();
    samples.insert("sample-grasp".to_string(), 6);
    samples.insert("sample-handle-grasp".to_string(), 2);
    samples.insert("sample-pose-on".to_string(), 5);
    samples.insert("sample-pose-in".to_string(), 5);
    samples.insert("sample-pose-sprinkle".to_string(), 3);
    samples.insert("inverse-reachability".to_string(), 4);
    samples.insert("inverse-kinematics".to_string(), 2);
    samples.insert("plan-sprinkle".to_string(), 2);
    samples.insert("plan-base-motion".to_string(), 2);
    // Opening wants several targets: a pull along a wide door's arc (the fridge's, one arm)
    // fails for most of them, the target matters more than retrying one.
    samples.insert("sample-joint-open".to_string(), 6);
    samples.insert("sample-joint-closed".to_string(), 1);
    samples.insert("inverse-kinematics-pull".to_string(), 6);
    Settings {
        level_free: [
            "inverse-kinematics",
            "plan-sprinkle",
            "plan-base-motion",
            "inverse-kinematics-pull",
            "inverse-reachability",
            "sample-handle-grasp",
        ]
        .map(String::from)
        .to_vec(),
        samples,
        max_level: 2,
        time_limit: Some(Duration::from_secs(120)),
        ..Settings::default()
    }
}

impl Kitchen {
    /// Loads the domain and stream files.
    pub fn load(domain: &Path, streams: &Path, settings: Settings) -> Result<Self, KitchenError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|e| KitchenError::Io {
                path: p.display().to_string(),
                message: e.to_string(),
            })
        };
        let d = pddl::parse_domain(&domain.display().to_string(), &read(domain)?)?;
        let s = pddl::parse_stream_file(&streams.display().to_string(), &read(streams)?)?;
        Ok(Kitchen {
            solver: Solver::new(d, &s, settings)?,
            streams: s,
            manip: ManipOptions::default(),
        })
    }

    /// The solver's settings.
    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.solver.settings
    }

    /// The symbolic check of a goal (the prompter's semantic check): can it be reached from
    /// `state` in the discrete-only relaxation of the domain, with every planning object?
    pub fn reachable(
        &self,
        scene: &Scene,
        state: &WorldState,
        sprinkled: &BTreeSet<(String, String)>,
        goal: &str,
    ) -> Result<Result<(), String>, KitchenError> {
        let all: Vec<String> = scene.objects.iter().map(|o| o.name.clone()).collect();
        let p = problem(scene, state, sprinkled, &all, goal, None)?;
        let mut task = pddl::Task::new(self.solver.domain().clone());
        for o in p.objects.iter().chain(p.values.iter().map(|(n, _)| n)) {
            task.add_object(o, "object");
        }
        for f in &p.init {
            let args: Vec<&str> = f.args.iter().map(String::as_str).collect();
            task.add_fact(&f.pred, &args);
        }
        let formula = pddl::parse_formula("<goal>", goal)?;
        let r = pddl::check_reachable(
            &task,
            Some(&self.streams),
            None,
            &formula,
            Duration::from_secs(2),
        )
        .map_err(TampError::from)?;
        Ok(if r.reachable {
            Ok(())
        } else {
            Err(r.reason.unwrap_or_else(|| "not reachable".to_string()))
        })
    }

    /// Solves one subproblem: reach `goal` from `state` acting on `objects` only.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &self,
        scene: &Scene,
        state: &WorldState,
        sprinkled: &BTreeSet<(String, String)>,
        objects: &[String],
        goal: &str,
        only: Option<Vec<ActionPattern>>,
        seed: u64,
        cancel: Option<Arc<AtomicBool>>,
    ) -> Result<Result<KitchenPlan, Failure>, KitchenError> {
        let objects = with_put_down_places(scene, state, objects);
        let problem = problem(scene, state, sprinkled, &objects, goal, only)?;
        let mut solver = self.solver.clone();
        solver.settings.seed = seed;
        // The motion planners look at the flag too: a cancelled worker stops inside a long
        // RRT search, not only between sampler calls.
        let mut manip = self.manip.clone();
        manip.rrt.cancel = cancel.clone();
        solver.settings.cancel = cancel;
        let mut samplers = KitchenSamplers::new(scene, manip);
        let result = solver.solve(&problem, &mut samplers, state.clone())?;
        Ok(result.map(|sol| {
            let steps = sol
                .steps
                .iter()
                .map(|s| {
                    let sequence = s
                        .values
                        .iter()
                        .rev()
                        .flatten()
                        .find_map(|v| match v {
                            KValue::BaseMotion(t) => Some(Sequence {
                                steps: vec![MotionStep::Move((**t).clone())],
                            }),
                            other => other.sequence().cloned(),
                        })
                        .unwrap_or_default();
                    let args = s
                        .args
                        .iter()
                        .zip(&s.values)
                        .filter(|(_, v)| v.is_none())
                        .map(|(a, _)| a.clone())
                        .collect();
                    PlanStep {
                        action: s.action.clone(),
                        args,
                        sequence,
                    }
                })
                .collect();
            KitchenPlan {
                steps,
                collided: sol.collided,
                stats: sol.stats,
            }
        }))
    }
}

/// `objects`, and when every usable hand is full, the surfaces what they hold may be put down
/// on: nothing can be done with full hands, and a subgoal that needs a hand (closing the fridge
/// while holding both shakers) would otherwise be unreachable whatever the samplers do.
fn with_put_down_places(scene: &Scene, state: &WorldState, objects: &[String]) -> Vec<String> {
    let mut out = objects.to_vec();
    let usable: Vec<usize> = (0..scene.robot.arms.len())
        .filter(|&a| state.usable_arms.contains(&scene.robot.arms[a].name))
        .collect();
    let held: Vec<&str> = usable
        .iter()
        .filter_map(|&a| scene.held_by(state, a))
        .collect();
    if usable.is_empty() || held.len() < usable.len() {
        return out;
    }
    for h in &held {
        if !out.iter().any(|o| o == h) {
            out.push(h.to_string());
        }
    }
    for s in scene
        .objects
        .iter()
        .filter(|o| o.roles.surface && !o.roles.movable)
    {
        if held.iter().any(|h| scene.may_place(h, &s.name)) && !out.contains(&s.name) {
            out.push(s.name.clone());
        }
    }
    out
}

/// Why the executor rejected a plan.
#[derive(Debug, thiserror::Error)]
#[error("step {step} {action}: {violation}")]
pub struct ExecutionError {
    /// 1-based step.
    pub step: usize,
    /// The action.
    pub action: String,
    /// What the dense check found.
    pub violation: motion::Violation,
}

/// Plays a plan on `state`, checking every motion densely; returns the world after it.
pub fn execute(
    scene: &Scene,
    state: &WorldState,
    plan: &KitchenPlan,
) -> Result<WorldState, ExecutionError> {
    let mut st = state.clone();
    for (i, step) in plan.steps.iter().enumerate() {
        st = motion::validate(scene, &st, &step.sequence).map_err(|violation| ExecutionError {
            step: i + 1,
            action: step.text(),
            violation,
        })?;
    }
    Ok(st)
}
