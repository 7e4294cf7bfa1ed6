//! Symbolic reachability for the prompter: can a goal literal be reached in the discrete-only
//! relaxation of a PDDLStream domain?
//!
//! Continuous argument positions are derived from the stream file: every position where a
//! stream *output* is certified is continuous, and so is every position that shares a variable
//! with a continuous one in some action, axiom or stream (to a fixpoint).
//!
//! [`discrete_domain`] drops those arguments outright (the "symbolic domain" a prompt can show:
//! `pick(?a ?o)`). For the check itself, dropping them loses too much: `On(o, r) <- exists p.
//! Supported(o, p, r) and AtPose(o, p)` would hold as soon as `o` is anywhere. So
//! [`check_reachable`] keeps the values the problem names (initial poses, confs) and collapses
//! every value a stream could produce into one object, [`SAMPLED`]: each stream is applied as a
//! rule, its outputs bound to [`SAMPLED`], until no new certified fact appears (tests assumed to
//! succeed). Equalities over continuous values and negated fluents over them are assumed to hold
//! (another value will do). This over-approximates what TAMP can reach, so a "no" is a real no
//! for the discrete part of the problem. The result is an ordinary task, planned on with a time
//! limit; its plan is printed with the continuous arguments dropped.

mod project;
mod relax;
mod spec;

use std::time::Duration;

use rustc_hash::FxHashSet;

use crate::ast::{Atom, Domain, Effect, Formula, StreamFile, Term, Typed};
use crate::error::TaskError;
use crate::search::{Outcome, SearchOptions};
use crate::task::Task;

pub use project::discrete_domain;
use relax::{optimistic_init, relaxed_domain};
pub use spec::ContinuousSpec;
use spec::{atoms_of, effect_atoms, schema_cont_vars};

/// The one object standing for every value a stream could sample.
pub const SAMPLED: &str = "#sampled";

/// Answer of [`check_reachable`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reachability {
    /// Whether the literal is reachable in the relaxation.
    pub reachable: bool,
    /// A discrete plan reaching it (continuous arguments dropped), when reachable.
    pub plan: Vec<String>,
    /// Why not, when not reachable (or why the answer is unknown).
    pub reason: Option<String>,
}

/// Decides whether `goal` (a literal or small condition over discrete objects) can be reached
/// from `task`'s initial state in the discrete-only relaxation. `task.goal` is ignored;
/// `streams` supplies the continuous positions (via [`ContinuousSpec::from_streams`]) unless
/// `spec` is given. Returns a reason when it cannot be reached.
pub fn check_reachable(
    task: &Task,
    streams: Option<&StreamFile>,
    spec: Option<&ContinuousSpec>,
    goal: &Formula,
    time_limit: Duration,
) -> Result<Reachability, TaskError> {
    let derived;
    let spec = match (spec, streams) {
        (Some(s), _) => s,
        (None, Some(st)) => {
            derived = ContinuousSpec::from_streams(&task.domain, st);
            &derived
        }
        (None, None) => {
            derived = ContinuousSpec::default();
            &derived
        }
    };
    let domain = relaxed_domain(&task.domain, spec);
    let declared: FxHashSet<&str> = domain.predicates.iter().map(|p| p.name.as_str()).collect();
    let mut init = optimistic_init(&task.init, streams);
    init.retain(|a| declared.contains(a.pred.as_str()));
    let mut relaxed = Task::new(domain);
    relaxed.objects = task.objects.clone();
    if !relaxed.objects.iter().any(|o| o.name == SAMPLED) {
        relaxed.objects.push(Typed::untyped(SAMPLED));
    }
    relaxed.init = init;
    relaxed.goal = goal.clone();
    relaxed.problem_file = task.problem_file.clone();
    relaxed.use_costs = false;
    let ground = relaxed.ground()?;
    if ground.goal_unreachable {
        return Ok(Reachability {
            reachable: false,
            plan: Vec::new(),
            reason: Some(explain(&relaxed, goal)),
        });
    }
    let opts = SearchOptions {
        time_limit: Some(time_limit),
        // Only reachability is asked; a shorter witness is not worth the extra search.
        improve_effort: 0,
        ..SearchOptions::default()
    };
    let r = crate::search::search(&ground, &opts);
    Ok(match r.outcome {
        Outcome::Plan(p) => Reachability {
            reachable: true,
            plan: discrete_steps(&relaxed.domain, spec, &ground, &p),
            reason: None,
        },
        Outcome::Unsolvable => Reachability {
            reachable: false,
            plan: Vec::new(),
            reason: Some(format!(
                "no sequence of actions reaches it: all {} reachable discrete states were searched",
                r.stats.expanded
            )),
        },
        Outcome::TimedOut | Outcome::Cancelled => Reachability {
            reachable: false,
            plan: Vec::new(),
            reason: Some(format!(
                "unknown: the search stopped after {:.1} s without an answer",
                r.stats.wall_s
            )),
        },
    })
}

/// Plan steps with the continuous arguments dropped: `(pick left chicken)`.
fn discrete_steps(
    domain: &Domain,
    spec: &ContinuousSpec,
    g: &crate::ground::GroundTask,
    p: &crate::search::Plan,
) -> Vec<String> {
    p.ops
        .iter()
        .map(|&o| {
            let op = &g.ops[o as usize];
            let name = &g.schema_names[op.schema as usize];
            let keep: Vec<bool> = domain
                .actions
                .iter()
                .find(|a| &a.name == name)
                .map(|a| {
                    let mut atoms = atoms_of(&a.precondition);
                    atoms.extend(effect_atoms(&a.effect));
                    let cv = schema_cont_vars(atoms.into_iter(), spec);
                    a.params.iter().map(|p| !cv.contains(&p.name)).collect()
                })
                .unwrap_or_default();
            let mut s = format!("({name}");
            for (i, &obj) in op.args.iter().enumerate() {
                if keep.get(i).copied().unwrap_or(true) {
                    s.push(' ');
                    s.push_str(&g.objects[obj as usize]);
                }
            }
            s.push(')');
            s
        })
        .collect()
}

/// Why a goal is not even relaxed-reachable: which predicate has no achiever, or which
/// precondition of each achiever never holds.
fn explain(task: &Task, goal: &Formula) -> String {
    let d = &task.domain;
    let mut lits = Vec::new();
    fn positives<'a>(f: &'a Formula, out: &mut Vec<&'a Atom>) {
        match f {
            Formula::And(xs) => xs.iter().for_each(|x| positives(x, out)),
            Formula::Atom(a) => out.push(a),
            _ => {}
        }
    }
    positives(goal, &mut lits);
    let init: FxHashSet<&str> = task.init.iter().map(|a| a.pred.as_str()).collect();
    if let Some(a) = lits.into_iter().next() {
        let adders: Vec<&str> = d
            .actions
            .iter()
            .filter(|act| {
                effect_atoms(&act.effect).iter().any(|e| e.pred == a.pred)
                    && adds(&act.effect, &a.pred)
            })
            .map(|act| act.name.as_str())
            .collect();
        let derived = d.axioms.iter().any(|ax| ax.pred == a.pred);
        if adders.is_empty() && !derived {
            return format!(
                "({} {}) is false initially and no action makes `{}` true",
                a.pred,
                a.args.iter().map(Term::name).collect::<Vec<_>>().join(" "),
                a.pred
            );
        }
        let missing: Vec<String> = d
            .actions
            .iter()
            .filter(|act| adders.contains(&act.name.as_str()))
            .filter_map(|act| {
                atoms_of(&act.precondition)
                    .into_iter()
                    .find(|p| {
                        !init.contains(p.pred.as_str())
                            && !d.actions.iter().any(|x| adds(&x.effect, &p.pred))
                            && !d.axioms.iter().any(|x| x.pred == p.pred)
                    })
                    .map(|p| format!("`{}` needs `{}`, which never holds", act.name, p.pred))
            })
            .collect();
        let via = if derived {
            format!("derived predicate `{}`", a.pred)
        } else {
            format!("actions {}", adders.join(", "))
        };
        let detail = if missing.is_empty() {
            String::new()
        } else {
            format!(" ({})", missing.join("; "))
        };
        return format!(
            "({} {}) cannot be reached even ignoring delete effects: no applicable chain of {via} leads to it from this state{detail}",
            a.pred,
            a.args.iter().map(Term::name).collect::<Vec<_>>().join(" ")
        );
    }
    "the goal is false in every reachable state (a negative goal literal holds permanently or a static fact is missing)".to_string()
}

fn adds(e: &Effect, pred: &str) -> bool {
    match e {
        Effect::And(xs) => xs.iter().any(|x| adds(x, pred)),
        Effect::Forall(_, x) | Effect::When(_, x) => adds(x, pred),
        Effect::Add(a) => a.pred == pred,
        Effect::Del(_) | Effect::Cost(..) => false,
    }
}
