//! The input of one solve: objects, continuous values, initial facts, goal.

/// A ground fact `(pred arg ...)` over object names.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Fact {
    /// Predicate name (any case; compared lower-case).
    pub pred: String,
    /// Object names.
    pub args: Vec<String>,
}

impl Fact {
    /// Builds a fact.
    pub fn new(pred: &str, args: &[&str]) -> Self {
        Fact {
            pred: pred.to_ascii_lowercase(),
            args: args.iter().map(|a| a.to_ascii_lowercase()).collect(),
        }
    }
}

impl std::fmt::Display for Fact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.pred)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        write!(f, ")")
    }
}

/// One TAMP problem: what the symbolic planner sees, plus the values behind its continuous
/// objects.
#[derive(Debug, Clone)]
pub struct Problem<V> {
    /// Discrete objects (arms, movables, surfaces, joints ...).
    pub objects: Vec<String>,
    /// Continuous objects that exist already (current poses, grasps, configurations) with
    /// their values.
    pub values: Vec<(String, V)>,
    /// True initial facts (static and fluent).
    pub init: Vec<Fact>,
    /// The goal, a PDDL condition such as `(and (In chicken-leg pot-body))`.
    pub goal: String,
    /// When set, only operators of these schemas are allowed besides the motion actions,
    /// each restricted to the given discrete arguments (`None` = any): action-refinement mode.
    pub only_actions: Option<Vec<ActionPattern>>,
}

/// An action schema with some discrete arguments fixed, e.g. `pick(?, chicken-leg, ...)`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ActionPattern {
    /// Schema name.
    pub schema: String,
    /// Required argument values by parameter position (`None` = free).
    pub args: Vec<Option<String>>,
}
