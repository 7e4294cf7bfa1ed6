//! Plan validation on the lifted task, independent of the grounder: the plan is applied step by
//! step to sets of ground atoms, derived predicates are evaluated by a naive stratified
//! fixpoint, and the first failing precondition literal (or unmet goal) is reported.

mod world;

use crate::ast::Formula;
use crate::error::{ParseError, Span, TaskError};
use crate::sexpr::{SExpr, read_all};
use crate::task::Task;

use world::{World, show};

/// One step of a plan file: `(name arg ...)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanStep {
    /// Action name, lower case.
    pub name: String,
    /// Argument object names, lower case.
    pub args: Vec<String>,
    /// Where the step is written.
    pub span: Span,
}

impl PlanStep {
    /// `(name a b)`.
    pub fn text(&self) -> String {
        let mut s = format!("({}", self.name);
        for a in &self.args {
            s.push(' ');
            s.push_str(a);
        }
        s.push(')');
        s
    }
}

/// Parses a plan in the IPC format: one `(action arg ...)` per line; `;` starts a comment.
pub fn parse_plan(file: &str, text: &str) -> Result<Vec<PlanStep>, ParseError> {
    let mut steps = Vec::new();
    for e in read_all(file, text)? {
        let err = |m: &str| ParseError {
            file: file.to_string(),
            span: e.span(),
            message: m.to_string(),
        };
        let Some(items) = e.as_list() else {
            return Err(err(&format!(
                "expected a plan step `(action arg ...)`, found {}",
                e.describe()
            )));
        };
        let names = items.iter().map(SExpr::as_atom).collect::<Option<Vec<_>>>();
        match names.as_deref() {
            Some([name, args @ ..]) => steps.push(PlanStep {
                name: name.to_string(),
                args: args.iter().map(|s| s.to_string()).collect(),
                span: e.span(),
            }),
            _ => {
                return Err(err(
                    "expected a plan step `(action arg ...)` of plain names",
                ));
            }
        }
    }
    Ok(steps)
}

/// Outcome of validating a plan.
#[derive(Debug, Clone, PartialEq)]
pub enum Validation {
    /// Every step applies and the goal holds at the end.
    Valid {
        /// Total cost (number of steps without a cost metric).
        cost: u64,
    },
    /// Step `step` (1-based) cannot be applied.
    StepFailed {
        /// 1-based index of the failing step.
        step: usize,
        /// The step as written.
        action: String,
        /// Which literal or check failed.
        reason: String,
    },
    /// All steps apply but the goal does not hold.
    GoalNotReached {
        /// Goal literals (conjuncts) that are false at the end.
        unmet: Vec<String>,
    },
}

/// Applies `plan` to `task` and reports the first failure, or the cost when valid.
pub fn validate(task: &Task, plan: &[PlanStep]) -> Result<Validation, TaskError> {
    // Grounding-free, but names must resolve: reuse the normaliser's checks.
    crate::normalize::normalize(task)?;
    let mut w = World::new(task);
    w.derive();
    let mut cost = 0u64;
    for (i, step) in plan.iter().enumerate() {
        let fail = |reason: String| {
            Ok(Validation::StepFailed {
                step: i + 1,
                action: step.text(),
                reason,
            })
        };
        let Some(action) = task.domain.actions.iter().find(|a| a.name == step.name) else {
            return fail(format!("no action named `{}` in the domain", step.name));
        };
        if action.params.len() != step.args.len() {
            return fail(format!(
                "`{}` takes {} argument(s), the plan gives {}",
                action.name,
                action.params.len(),
                step.args.len()
            ));
        }
        let mut env = Vec::new();
        for (k, (p, a)) in action.params.iter().zip(&step.args).enumerate() {
            if !w.objects.iter().any(|(o, _)| o == a) {
                return fail(format!(
                    "argument {} `{a}` is not an object of the problem",
                    k + 1
                ));
            }
            if !w.has_type(a, &p.types) {
                return fail(format!(
                    "argument {} `{a}` is not of type `{}` (parameter {})",
                    k + 1,
                    p.types.join("|"),
                    p.name
                ));
            }
            env.push((p.name.clone(), a.clone()));
        }
        if let Some(lit) = w.failure(&action.precondition, &mut env) {
            return fail(format!("precondition {lit} is false"));
        }
        match w.apply(action, &mut env) {
            Ok(c) => cost += if task.use_costs { c } else { 1 },
            Err(e) => return fail(e),
        }
    }
    let mut env = Vec::new();
    if w.holds(&task.goal, &mut env) {
        return Ok(Validation::Valid { cost });
    }
    let unmet = match &task.goal {
        Formula::And(xs) => xs
            .iter()
            .filter(|x| !w.holds(x, &mut Vec::new()))
            .map(|x| show(x, &[]))
            .collect(),
        g => vec![show(g, &env)],
    };
    Ok(Validation::GoalNotReached { unmet })
}
