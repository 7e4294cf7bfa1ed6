//! Why a sampler or planner failed, and what it hit.
//!
//! Every failure carries a [`Collided`]: the movable or articulated objects (planning names,
//! or a body's name for static furniture) that blocked IK, sampling or planning, with counts.
//! The TAMP solver turns these into the paper's O_c.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

/// Names of the things hit while sampling or planning, with how often each was hit.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Collided(pub BTreeMap<String, u32>);

impl Collided {
    /// No collisions.
    pub fn new() -> Self {
        Collided(BTreeMap::new())
    }

    /// Counts one hit of `name`.
    pub fn add(&mut self, name: &str) {
        self.add_n(name, 1);
    }

    /// Counts `n` hits of `name`.
    pub fn add_n(&mut self, name: &str, n: u32) {
        if n == 0 {
            return;
        }
        match self.0.get_mut(name) {
            Some(c) => *c += n,
            None => {
                self.0.insert(name.to_string(), n);
            }
        }
    }

    /// Adds every count of `other`.
    pub fn merge(&mut self, other: &Collided) {
        for (k, &v) in &other.0 {
            self.add_n(k, v);
        }
    }

    /// True when nothing was hit.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// True when `name` was hit at least once.
    pub fn contains(&self, name: &str) -> bool {
        self.0.contains_key(name)
    }

    /// How often `name` was hit.
    pub fn count(&self, name: &str) -> u32 {
        self.0.get(name).copied().unwrap_or(0)
    }

    /// The names, most hit first (ties by name).
    pub fn ranked(&self) -> Vec<(&str, u32)> {
        let mut v: Vec<(&str, u32)> = self.0.iter().map(|(k, &c)| (k.as_str(), c)).collect();
        v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
        v
    }
}

impl fmt::Display for Collided {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return write!(f, "nothing");
        }
        let parts: Vec<String> = self
            .ranked()
            .iter()
            .map(|(k, c)| format!("{k} ×{c}"))
            .collect();
        write!(f, "{}", parts.join(", "))
    }
}

/// A request the motion layer cannot even start on: unknown names, bad sizes, a broken model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The robot or scene does not fit what the call needs.
    #[error("motion setup: {0}")]
    Setup(String),
    /// A name or value given by the caller is wrong.
    #[error("{0}")]
    Input(String),
}

impl From<world::Error> for MotionError {
    fn from(e: world::Error) -> Self {
        MotionError::Input(e.to_string())
    }
}

/// Why inverse kinematics found no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkFailure {
    /// No restart converged onto the target within the joint limits.
    #[error(
        "IK: target out of reach (best miss {position_error:.4} m, {rotation_error:.4} rad after {restarts} restarts)"
    )]
    Unreachable {
        /// Smallest position error reached, metres; when the target is provably out of
        /// reach (no attempt made), a lower bound on every configuration's.
        position_error: f64,
        /// Rotation error at that attempt, radians (0 when no attempt was made).
        rotation_error: f64,
        /// Restarts tried.
        restarts: usize,
    },
    /// Solutions exist, but every one found puts the robot in collision.
    #[error("IK: every solution found is in collision with {collided}")]
    InCollision {
        /// What the solutions hit.
        collided: Collided,
    },
    /// The call stopped because its cancel flag was raised ([`crate::IkOptions::cancel`]).
    #[error("IK: cancelled")]
    Cancelled,
    /// The request itself is wrong.
    #[error(transparent)]
    Invalid(#[from] MotionError),
}

impl IkFailure {
    /// What was hit (empty unless [`IkFailure::InCollision`]).
    pub fn collided(&self) -> Collided {
        match self {
            IkFailure::InCollision { collided } => collided.clone(),
            _ => Collided::new(),
        }
    }
}

/// Why a motion planner found no path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanFailure {
    /// The start configuration is in collision or outside the joint limits.
    #[error("motion plan: the start configuration is invalid (hits {collided})")]
    InvalidStart {
        /// What the start hits.
        collided: Collided,
    },
    /// The goal configuration is in collision or outside the joint limits.
    #[error("motion plan: the goal configuration is invalid (hits {collided})")]
    InvalidGoal {
        /// What the goal hits.
        collided: Collided,
    },
    /// The planner ran out of iterations.
    #[error(
        "motion plan: no path within {iterations} iterations ({restarts} restarts); blocked by {collided}"
    )]
    NoPath {
        /// Iterations used in total.
        iterations: usize,
        /// Restarts used.
        restarts: usize,
        /// What the rejected samples and edges hit.
        collided: Collided,
    },
    /// The caller raised [`crate::rrt::RrtOptions::cancel`] before a path was found.
    #[error("motion plan: cancelled")]
    Cancelled,
    /// The request itself is wrong.
    #[error(transparent)]
    Invalid(#[from] MotionError),
}

impl PlanFailure {
    /// What was hit.
    pub fn collided(&self) -> Collided {
        match self {
            PlanFailure::InvalidStart { collided }
            | PlanFailure::InvalidGoal { collided }
            | PlanFailure::NoPath { collided, .. } => collided.clone(),
            PlanFailure::Invalid(_) | PlanFailure::Cancelled => Collided::new(),
        }
    }
}

/// Why a sampler (grasp, placement, base pose, pull, sprinkle) produced nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleFailure {
    /// The request makes no sense for these objects (not a surface, placement forbidden...).
    #[error("{0}")]
    NotApplicable(String),
    /// Every candidate drawn was rejected.
    #[error("{what}: no valid sample in {attempts} attempts; blocked by {collided}")]
    Exhausted {
        /// What was being sampled.
        what: String,
        /// Candidates tried.
        attempts: usize,
        /// What the rejected candidates hit.
        collided: Collided,
    },
    /// Inverse kinematics failed on the way.
    #[error(transparent)]
    Ik(#[from] IkFailure),
    /// Motion planning failed on the way.
    #[error(transparent)]
    Plan(#[from] PlanFailure),
    /// The request itself is wrong.
    #[error(transparent)]
    Invalid(#[from] MotionError),
}

impl SampleFailure {
    /// What was hit.
    pub fn collided(&self) -> Collided {
        match self {
            SampleFailure::Exhausted { collided, .. } => collided.clone(),
            SampleFailure::Ik(e) => e.collided(),
            SampleFailure::Plan(e) => e.collided(),
            SampleFailure::NotApplicable(_) | SampleFailure::Invalid(_) => Collided::new(),
        }
    }
}

impl From<world::Error> for SampleFailure {
    fn from(e: world::Error) -> Self {
        SampleFailure::Invalid(e.into())
    }
}

impl From<world::Error> for PlanFailure {
    fn from(e: world::Error) -> Self {
        PlanFailure::Invalid(e.into())
    }
}

impl From<world::Error> for IkFailure {
    fn from(e: world::Error) -> Self {
        IkFailure::Invalid(e.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collided_counts_and_ranks() {
        let mut c = Collided::new();
        c.add("pot-lid");
        c.add("fridge-door");
        c.add("fridge-door");
        let mut d = Collided::new();
        d.add_n("pot-lid", 3);
        c.merge(&d);
        assert_eq!(c.count("pot-lid"), 4);
        assert_eq!(c.ranked()[0], ("pot-lid", 4));
        assert_eq!(c.to_string(), "pot-lid ×4, fridge-door ×2");
        assert!(!c.contains("sink"));
    }
}
