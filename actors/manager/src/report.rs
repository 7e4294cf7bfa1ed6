//! The episode report: the paper's metrics, plus a record of every subproblem.

use std::collections::BTreeMap;

use prompter::{Item, Mode, Vlm};
use serde::{Deserialize, Serialize};

use crate::episode::EpisodeConfig;

/// What happened to one subproblem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubproblemRecord {
    /// The item, as `On(a, b)`.
    pub item: String,
    /// `solved`, `skipped` (already held) or `failed`.
    pub outcome: String,
    /// TAMP attempts made.
    pub attempts: u32,
    /// The actions executed for it.
    pub actions: Vec<String>,
    /// Actions TAMP inserted beyond what the item itself needs.
    pub inserted: usize,
    /// Skeletons tried in the successful attempt.
    pub skeletons: usize,
    /// Seconds of planning in the successful attempt.
    pub planning_s: f64,
    /// Why it failed.
    pub reason: Option<String>,
    /// Objects in the way when it failed.
    pub collided: BTreeMap<String, u32>,
}

impl SubproblemRecord {
    /// A skipped item.
    pub fn skipped(item: &Item) -> Self {
        Self::base(item, "skipped")
    }

    /// A solved item.
    pub fn solved(
        item: &Item,
        attempts: u32,
        actions: Vec<String>,
        inserted: usize,
        skeletons: usize,
        planning_s: f64,
    ) -> Self {
        SubproblemRecord {
            attempts,
            actions,
            inserted,
            skeletons,
            planning_s,
            ..Self::base(item, "solved")
        }
    }

    /// A failed item.
    pub fn failed(
        item: &Item,
        reason: &str,
        attempts: u32,
        collided: BTreeMap<String, u32>,
    ) -> Self {
        SubproblemRecord {
            attempts,
            reason: Some(reason.to_string()),
            collided,
            ..Self::base(item, "failed")
        }
    }

    fn base(item: &Item, outcome: &str) -> Self {
        SubproblemRecord {
            item: item.to_string(),
            outcome: outcome.to_string(),
            attempts: 0,
            actions: Vec::new(),
            inserted: 0,
            skeletons: 0,
            planning_s: 0.0,
            reason: None,
            collided: BTreeMap::new(),
        }
    }
}

/// How an episode was planned: the VLM's subgoals or actions, or one TAMP call without a VLM.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// VLM subgoals, each refined by full TAMP (the paper's method).
    Subgoals,
    /// VLM actions, each refined with only base motions added (the paper's baseline).
    Actions,
    /// The whole goal in one TAMP call (the pure-TAMP baseline).
    Tamp,
}

impl From<Mode> for Method {
    fn from(m: Mode) -> Self {
        match m {
            Mode::Subgoals => Method::Subgoals,
            Mode::Actions => Method::Actions,
        }
    }
}

/// The metrics of one episode, as the paper defines them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeReport {
    /// The goal.
    pub goal: String,
    /// Subgoals, actions or pure TAMP.
    pub mode: Method,
    /// Which VLM answered (the offline stand-in says so).
    pub vlm: String,
    /// True when the answers came from the offline stand-in, not a VLM.
    pub vlm_stand_in: bool,
    /// Task success: every item of the last plan was refined and executed.
    pub success: bool,
    /// Task completion: subproblems solved out of those solved plus those left unfinished in
    /// the last query's plan (0..1).
    pub completion: f64,
    /// Subproblems: solved (including skipped ones that already held) plus unfinished.
    pub subproblems: usize,
    /// Subproblems solved or skipped.
    pub solved: usize,
    /// Of those, skipped because they already held.
    pub skipped: usize,
    /// Actions executed (plan length).
    pub actions: usize,
    /// Actions TAMP inserted beyond what the items themselves need.
    pub inserted: usize,
    /// VLM queries made (the first plus reprompts).
    pub queries: u32,
    /// Reprompts made.
    pub reprompts: u32,
    /// Items the parser rejected (and the VLM did not fix).
    pub rejected_items: usize,
    /// Seconds of TAMP planning.
    pub planning_s: f64,
    /// Seconds waiting for the VLM.
    pub vlm_s: f64,
    /// Seconds in all.
    pub wall_s: f64,
    /// Why the episode failed.
    pub failure: Option<String>,
    /// Every subproblem, in order.
    pub subproblem_log: Vec<SubproblemRecord>,
    /// Items of the last plan not achieved when the episode ended.
    #[serde(skip)]
    pub last_plan_unfinished: usize,
}

impl EpisodeReport {
    /// An empty report for an episode about to run.
    pub fn new(config: &EpisodeConfig, prompter: &dyn Vlm) -> Self {
        Self::blank(
            &config.goal,
            config.mode.into(),
            prompter.describe(),
            prompter.is_stand_in(),
        )
    }

    /// An empty report for an episode without a VLM (the pure-TAMP baseline).
    pub fn without_vlm(goal: &str) -> Self {
        Self::blank(
            goal,
            Method::Tamp,
            "none (pure TAMP on the whole goal)".to_string(),
            false,
        )
    }

    fn blank(goal: &str, mode: Method, vlm: String, vlm_stand_in: bool) -> Self {
        EpisodeReport {
            goal: goal.to_string(),
            mode,
            vlm,
            vlm_stand_in,
            success: false,
            completion: 0.0,
            subproblems: 0,
            solved: 0,
            skipped: 0,
            actions: 0,
            inserted: 0,
            queries: 0,
            reprompts: 0,
            rejected_items: 0,
            planning_s: 0.0,
            vlm_s: 0.0,
            wall_s: 0.0,
            failure: None,
            subproblem_log: Vec::new(),
            last_plan_unfinished: 0,
        }
    }

    /// Adds one subproblem's record.
    pub fn record(&mut self, r: SubproblemRecord) {
        match r.outcome.as_str() {
            "solved" => {
                self.solved += 1;
                self.actions += r.actions.len();
                self.inserted += r.inserted;
            }
            "skipped" => {
                self.solved += 1;
                self.skipped += 1;
            }
            _ => {}
        }
        self.subproblem_log.push(r);
    }

    /// Computes the derived metrics at the end of the episode.
    pub fn finish(&mut self, wall_s: f64) {
        self.wall_s = wall_s;
        self.subproblems = self.solved + self.last_plan_unfinished;
        self.completion = if self.subproblems == 0 {
            0.0
        } else {
            self.solved as f64 / self.subproblems as f64
        };
    }
}
