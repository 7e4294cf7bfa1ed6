//! Grounding: relaxed reachability, instantiation of reachable actions and axioms only,
//! static predicates folded away, stratification of derived predicates.

pub(crate) mod datalog;
mod instantiate;
mod simulate;

use rustc_hash::FxHashMap;

use crate::error::TaskError;
use crate::lifted::{Lifted, PredKind};
use crate::state::{State, words_for};
use crate::task::Task;

/// A ground atom (state variable): predicate name and object indices.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct GroundAtom {
    /// Predicate name.
    pub pred: String,
    /// Arguments, as indices into [`GroundTask::objects`].
    pub args: Vec<u32>,
}

/// A conditional effect of a ground operator.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct CondEffect {
    /// Atoms that must be true (in the state before the operator).
    pub pos: Vec<u32>,
    /// Atoms that must be false.
    pub neg: Vec<u32>,
    /// Add (true) or delete (false).
    pub add: bool,
    /// The affected atom.
    pub atom: u32,
}

/// A ground operator (an action with its arguments).
#[derive(Debug, Clone)]
pub struct Op {
    /// Index of its printed name in [`GroundTask::op_names`]; equal names mean equal effects.
    pub name: u32,
    /// Index of the action schema in the domain.
    pub schema: u32,
    /// Schema parameters' objects.
    pub args: Vec<u32>,
    /// Atoms required true.
    pub pre_pos: Vec<u32>,
    /// Atoms required false.
    pub pre_neg: Vec<u32>,
    /// Unconditional adds.
    pub add: Vec<u32>,
    /// Unconditional deletes.
    pub del: Vec<u32>,
    /// Conditional effects.
    pub cond: Vec<CondEffect>,
    /// Cost (1 when the task has no cost metric).
    pub cost: u32,
}

/// A ground axiom `head <- pos, not neg`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct GroundAxiom {
    /// The derived atom.
    pub head: u32,
    /// Atoms required true.
    pub pos: Vec<u32>,
    /// Atoms required false.
    pub neg: Vec<u32>,
}

/// A ground task: compact bitset states over the fluent and derived atoms.
#[derive(Debug, Clone)]
pub struct GroundTask {
    /// Object names.
    pub objects: Vec<String>,
    /// State variables: fluent atoms `0..num_fluents`, then derived atoms.
    pub atoms: Vec<GroundAtom>,
    /// Number of fluent (non-derived) atoms.
    pub num_fluents: usize,
    /// Operators.
    pub ops: Vec<Op>,
    /// Distinct printed operator names, `(pick a b)`.
    pub op_names: Vec<String>,
    /// Axioms, sorted by stratum.
    pub axioms: Vec<GroundAxiom>,
    /// Ranges of [`GroundTask::axioms`], one per stratum, lowest first.
    pub strata: Vec<std::ops::Range<usize>>,
    /// Initial state (derived atoms evaluated).
    pub init: State,
    /// Goal atoms required true.
    pub goal_pos: Vec<u32>,
    /// Goal atoms required false.
    pub goal_neg: Vec<u32>,
    /// The goal is false in every reachable state (found while grounding).
    pub goal_unreachable: bool,
    /// Whether costs come from the domain (otherwise all 1).
    pub use_costs: bool,
    /// Action schema names, by [`Op::schema`].
    pub schema_names: Vec<String>,
    /// Index of each atom, for lookups by name.
    pub(crate) atom_index: FxHashMap<GroundAtom, u32>,
    /// Axiom evaluation helper.
    pub(crate) axiom_eval: crate::axioms::AxiomLayers,
}

impl GroundTask {
    /// Words per state bitset.
    pub fn words(&self) -> usize {
        words_for(self.atoms.len())
    }

    /// `(pred a b)` for an atom.
    pub fn atom_name(&self, atom: u32) -> String {
        let a = &self.atoms[atom as usize];
        let mut s = format!("({}", a.pred);
        for &o in &a.args {
            s.push(' ');
            s.push_str(&self.objects[o as usize]);
        }
        s.push(')');
        s
    }

    /// The printed name of an operator, `(pick a b)`.
    pub fn op_name(&self, op: u32) -> &str {
        &self.op_names[self.ops[op as usize].name as usize]
    }

    /// The id of the atom `(pred args...)`, if it is a reachable state variable.
    pub fn atom_id(&self, pred: &str, args: &[&str]) -> Option<u32> {
        let args = args
            .iter()
            .map(|a| {
                self.objects
                    .iter()
                    .position(|o| o == &a.to_lowercase())
                    .map(|i| i as u32)
            })
            .collect::<Option<Vec<_>>>()?;
        self.atom_index
            .get(&GroundAtom {
                pred: pred.to_lowercase(),
                args,
            })
            .copied()
    }

    /// Whether `state` satisfies the goal.
    pub fn is_goal(&self, state: &[u64]) -> bool {
        !self.goal_unreachable
            && self.goal_pos.iter().all(|&a| crate::state::test(state, a))
            && self.goal_neg.iter().all(|&a| !crate::state::test(state, a))
    }
}

/// Grounds a normalised task.
pub(crate) fn ground(task: &Task, lifted: Lifted) -> Result<GroundTask, TaskError> {
    let _ = task;
    instantiate::build(lifted)
}

/// Checks that the derived predicates can be stratified and returns each one's stratum.
pub(crate) fn strata(lifted: &Lifted) -> Result<Vec<u32>, TaskError> {
    let n = lifted.preds.len();
    let mut level = vec![0u32; n];
    let derived = lifted
        .preds
        .iter()
        .filter(|p| p.kind == PredKind::Derived)
        .count() as u32;
    loop {
        let mut changed = false;
        for ax in &lifted.axioms {
            let h = ax.head.pred as usize;
            for c in &ax.body {
                if let crate::lifted::Cond::Lit(a, pos) = c {
                    if lifted.preds[a.pred as usize].kind != PredKind::Derived {
                        continue;
                    }
                    let need = level[a.pred as usize] + u32::from(!*pos);
                    if need > level[h] {
                        level[h] = need;
                        changed = true;
                        if need > derived {
                            return Err(TaskError::Grounding(format!(
                                "derived predicates cannot be stratified: `{}` depends on its own negation; rewrite the :derived rules so negation is not recursive",
                                lifted.preds[h].name
                            )));
                        }
                    }
                }
            }
        }
        if !changed {
            return Ok(level);
        }
    }
}
