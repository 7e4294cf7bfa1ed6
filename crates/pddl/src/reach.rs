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

use std::time::Duration;

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ast::{
    Action, Atom, Axiom, Domain, Effect, Formula, PredicateDecl, StreamFile, Term, Typed,
};
use crate::error::TaskError;
use crate::search::{Outcome, SearchOptions};
use crate::task::Task;

/// Which argument positions of each predicate hold continuous values.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ContinuousSpec {
    /// Predicate name → one flag per argument position.
    pub positions: FxHashMap<String, Vec<bool>>,
}

impl ContinuousSpec {
    /// Whether argument `i` of `pred` is continuous.
    pub fn is_continuous(&self, pred: &str, i: usize) -> bool {
        self.positions
            .get(pred)
            .and_then(|v| v.get(i))
            .copied()
            .unwrap_or(false)
    }

    /// Marks argument `i` of `pred` continuous; returns whether that changed anything.
    pub fn mark(&mut self, pred: &str, arity: usize, i: usize) -> bool {
        let v = self
            .positions
            .entry(pred.to_string())
            .or_insert_with(|| vec![false; arity]);
        if v.len() <= i {
            v.resize(i + 1, false);
        }
        !std::mem::replace(&mut v[i], true)
    }

    /// Derives the continuous positions from the streams' outputs (see the module docs).
    pub fn from_streams(domain: &Domain, streams: &StreamFile) -> Self {
        let mut spec = ContinuousSpec::default();
        let arity = |p: &str, n: usize| {
            domain
                .predicates
                .iter()
                .find(|d| d.name == p)
                .map_or(n, |d| d.params.len())
        };
        for s in &streams.streams {
            for a in atoms_of(&s.certified) {
                for (i, t) in a.args.iter().enumerate() {
                    if matches!(t, Term::Var(v) if s.outputs.contains(v)) {
                        spec.mark(&a.pred, arity(&a.pred, a.args.len()), i);
                    }
                }
            }
        }
        // Each schema is a bag of atoms sharing variables.
        let mut schemas: Vec<Vec<&Atom>> = Vec::new();
        for a in &domain.actions {
            let mut v = atoms_of(&a.precondition);
            v.extend(effect_atoms(&a.effect));
            schemas.push(v);
        }
        for ax in &domain.axioms {
            schemas.push(atoms_of(&ax.body));
        }
        let heads: Vec<Atom> = domain
            .axioms
            .iter()
            .map(|ax| Atom {
                pred: ax.pred.clone(),
                args: ax
                    .params
                    .iter()
                    .map(|p| Term::Var(p.name.clone()))
                    .collect(),
                span: ax.span,
            })
            .collect();
        for (i, h) in heads.iter().enumerate() {
            schemas[domain.actions.len() + i].push(h);
        }
        for s in &streams.streams {
            let mut v = atoms_of(&s.domain);
            v.extend(atoms_of(&s.certified));
            schemas.push(v);
        }
        loop {
            let mut changed = false;
            for atoms in &schemas {
                let mut cont: FxHashSet<&str> = FxHashSet::default();
                for a in atoms {
                    for (i, t) in a.args.iter().enumerate() {
                        if let Term::Var(v) = t
                            && spec.is_continuous(&a.pred, i)
                        {
                            cont.insert(v);
                        }
                    }
                }
                for a in atoms {
                    for (i, t) in a.args.iter().enumerate() {
                        if matches!(t, Term::Var(v) if cont.contains(v.as_str())) {
                            changed |= spec.mark(&a.pred, arity(&a.pred, a.args.len()), i);
                        }
                    }
                }
            }
            if !changed {
                return spec;
            }
        }
    }
}

fn atoms_of(f: &Formula) -> Vec<&Atom> {
    let mut out = Vec::new();
    fn walk<'a>(f: &'a Formula, out: &mut Vec<&'a Atom>) {
        match f {
            Formula::And(xs) | Formula::Or(xs) => xs.iter().for_each(|x| walk(x, out)),
            Formula::Not(x) | Formula::Exists(_, x) | Formula::Forall(_, x) => walk(x, out),
            Formula::Imply(a, b) => {
                walk(a, out);
                walk(b, out);
            }
            Formula::Atom(a) => out.push(a),
            Formula::Eq(..) => {}
        }
    }
    walk(f, &mut out);
    out
}

fn effect_atoms(e: &Effect) -> Vec<&Atom> {
    match e {
        Effect::And(xs) => xs.iter().flat_map(effect_atoms).collect(),
        Effect::Forall(_, x) => effect_atoms(x),
        Effect::When(c, x) => {
            let mut v = atoms_of(c);
            v.extend(effect_atoms(x));
            v
        }
        Effect::Add(a) | Effect::Del(a) => vec![a],
        Effect::Cost(..) => Vec::new(),
    }
}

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

struct Projector<'d> {
    spec: &'d ContinuousSpec,
    fluents: FxHashSet<String>,
}

impl Projector<'_> {
    fn atom(&self, a: &Atom) -> (Atom, bool) {
        let mut dropped = false;
        let args = a
            .args
            .iter()
            .enumerate()
            .filter(|(i, _)| {
                let c = self.spec.is_continuous(&a.pred, *i);
                dropped |= c;
                !c
            })
            .map(|(_, t)| t.clone())
            .collect();
        (
            Atom {
                pred: a.pred.clone(),
                args,
                span: a.span,
            },
            dropped,
        )
    }

    /// Projects `f` read with polarity `pos` (false under an odd number of negations).
    fn formula(&self, f: &Formula, pos: bool, cont_vars: &FxHashSet<String>) -> Formula {
        let holds = || {
            if pos {
                Formula::truth()
            } else {
                Formula::Or(Vec::new())
            }
        };
        match f {
            Formula::And(xs) => {
                Formula::And(xs.iter().map(|x| self.formula(x, pos, cont_vars)).collect())
            }
            Formula::Or(xs) => {
                Formula::Or(xs.iter().map(|x| self.formula(x, pos, cont_vars)).collect())
            }
            Formula::Not(x) => Formula::Not(Box::new(self.formula(x, !pos, cont_vars))),
            Formula::Imply(a, b) => Formula::Imply(
                Box::new(self.formula(a, !pos, cont_vars)),
                Box::new(self.formula(b, pos, cont_vars)),
            ),
            Formula::Exists(vs, b) | Formula::Forall(vs, b) => {
                let mut cv = cont_vars.clone();
                let kept: Vec<Typed> = vs
                    .iter()
                    .filter(|v| {
                        let c = var_is_continuous(&v.name, b, self.spec);
                        if c {
                            cv.insert(v.name.clone());
                        }
                        !c
                    })
                    .cloned()
                    .collect();
                let body = Box::new(self.formula(b, pos, &cv));
                match (kept.is_empty(), f) {
                    (true, _) => *body,
                    (false, Formula::Exists(..)) => Formula::Exists(kept, body),
                    (false, _) => Formula::Forall(kept, body),
                }
            }
            Formula::Atom(a) => {
                let (p, dropped) = self.atom(a);
                // A negated fluent over continuous values holds for some other value.
                if dropped && !pos && self.fluents.contains(&a.pred) {
                    holds()
                } else {
                    Formula::Atom(p)
                }
            }
            Formula::Eq(x, y, _) => {
                let is_cont = |t: &Term| matches!(t, Term::Var(v) if cont_vars.contains(v));
                if is_cont(x) || is_cont(y) {
                    holds()
                } else {
                    f.clone()
                }
            }
        }
    }

    fn effect(&self, e: &Effect, cont_vars: &FxHashSet<String>) -> Effect {
        match e {
            Effect::And(xs) => Effect::And(xs.iter().map(|x| self.effect(x, cont_vars)).collect()),
            Effect::Forall(vs, b) => {
                let kept: Vec<Typed> = vs
                    .iter()
                    .filter(|v| !cont_vars.contains(&v.name))
                    .cloned()
                    .collect();
                let body = Box::new(self.effect(b, cont_vars));
                if kept.is_empty() {
                    *body
                } else {
                    Effect::Forall(kept, body)
                }
            }
            Effect::When(c, b) => Effect::When(
                self.formula(c, true, cont_vars),
                Box::new(self.effect(b, cont_vars)),
            ),
            Effect::Add(a) => Effect::Add(self.atom(a).0),
            Effect::Del(a) => Effect::Del(self.atom(a).0),
            Effect::Cost(..) => Effect::And(Vec::new()),
        }
    }
}

fn var_is_continuous(v: &str, f: &Formula, spec: &ContinuousSpec) -> bool {
    atoms_of(f).iter().any(|a| {
        a.args
            .iter()
            .enumerate()
            .any(|(i, t)| matches!(t, Term::Var(x) if x == v) && spec.is_continuous(&a.pred, i))
    })
}

fn schema_cont_vars<'a>(
    atoms: impl Iterator<Item = &'a Atom>,
    spec: &ContinuousSpec,
) -> FxHashSet<String> {
    let mut out = FxHashSet::default();
    for a in atoms {
        for (i, t) in a.args.iter().enumerate() {
            if let Term::Var(v) = t
                && spec.is_continuous(&a.pred, i)
            {
                out.insert(v.clone());
            }
        }
    }
    out
}

/// The discrete-only version of `domain`: continuous arguments dropped as described in the
/// module docs. Stream rules are not part of it (see [`check_reachable`]).
pub fn discrete_domain(domain: &Domain, spec: &ContinuousSpec) -> Domain {
    let mut fluents = FxHashSet::default();
    for a in &domain.actions {
        for at in effect_atoms(&a.effect) {
            fluents.insert(at.pred.clone());
        }
    }
    let pj = Projector { spec, fluents };
    let decl = |p: &PredicateDecl| PredicateDecl {
        name: p.name.clone(),
        params: p
            .params
            .iter()
            .enumerate()
            .filter(|(i, _)| !spec.is_continuous(&p.name, *i))
            .map(|(_, t)| t.clone())
            .collect(),
        span: p.span,
    };
    let actions = domain
        .actions
        .iter()
        .map(|a| {
            let mut atoms = atoms_of(&a.precondition);
            atoms.extend(effect_atoms(&a.effect));
            let cv = schema_cont_vars(atoms.into_iter(), spec);
            Action {
                name: a.name.clone(),
                params: a
                    .params
                    .iter()
                    .filter(|p| !cv.contains(&p.name))
                    .cloned()
                    .collect(),
                precondition: pj.formula(&a.precondition, true, &cv),
                effect: pj.effect(&a.effect, &cv),
                span: a.span,
            }
        })
        .collect();
    let axioms = domain
        .axioms
        .iter()
        .map(|ax| {
            let cv: FxHashSet<String> = ax
                .params
                .iter()
                .enumerate()
                .filter(|(i, _)| spec.is_continuous(&ax.pred, *i))
                .map(|(_, p)| p.name.clone())
                .collect();
            let mut cv2 = schema_cont_vars(atoms_of(&ax.body).into_iter(), spec);
            cv2.extend(cv.iter().cloned());
            Axiom {
                pred: ax.pred.clone(),
                params: ax
                    .params
                    .iter()
                    .filter(|p| !cv.contains(&p.name))
                    .cloned()
                    .collect(),
                body: pj.formula(&ax.body, true, &cv2),
                span: ax.span,
            }
        })
        .collect();
    Domain {
        file: domain.file.clone(),
        name: domain.name.clone(),
        requirements: domain.requirements.clone(),
        types: domain.types.clone(),
        constants: domain.constants.clone(),
        predicates: domain.predicates.iter().map(decl).collect(),
        functions: Vec::new(),
        actions,
        axioms,
    }
}

/// `domain` with equalities over continuous variables and negated fluents over continuous
/// arguments replaced by true (see the module docs); parameters are kept.
fn relaxed_domain(domain: &Domain, spec: &ContinuousSpec) -> Domain {
    let mut fluents = FxHashSet::default();
    for a in &domain.actions {
        for at in effect_atoms(&a.effect) {
            fluents.insert(at.pred.clone());
        }
    }
    let r = Relaxer { spec, fluents };
    let mut d = domain.clone();
    for a in &mut d.actions {
        let mut atoms = atoms_of(&a.precondition);
        atoms.extend(effect_atoms(&a.effect));
        let cv = schema_cont_vars(atoms.into_iter(), spec);
        a.precondition = r.formula(&a.precondition, true, &cv);
        a.effect = r.effect(&a.effect, &cv);
    }
    for ax in &mut d.axioms {
        let mut cv = schema_cont_vars(atoms_of(&ax.body).into_iter(), spec);
        cv.extend(
            ax.params
                .iter()
                .enumerate()
                .filter(|(i, _)| spec.is_continuous(&ax.pred, *i))
                .map(|(_, p)| p.name.clone()),
        );
        ax.body = r.formula(&ax.body, true, &cv);
    }
    d
}

struct Relaxer<'d> {
    spec: &'d ContinuousSpec,
    fluents: FxHashSet<String>,
}

impl Relaxer<'_> {
    fn formula(&self, f: &Formula, pos: bool, cv: &FxHashSet<String>) -> Formula {
        let holds = || {
            if pos {
                Formula::truth()
            } else {
                Formula::Or(Vec::new())
            }
        };
        match f {
            Formula::And(xs) => Formula::And(xs.iter().map(|x| self.formula(x, pos, cv)).collect()),
            Formula::Or(xs) => Formula::Or(xs.iter().map(|x| self.formula(x, pos, cv)).collect()),
            Formula::Not(x) => Formula::Not(Box::new(self.formula(x, !pos, cv))),
            Formula::Imply(a, b) => Formula::Imply(
                Box::new(self.formula(a, !pos, cv)),
                Box::new(self.formula(b, pos, cv)),
            ),
            Formula::Exists(vs, b) | Formula::Forall(vs, b) => {
                let mut inner = cv.clone();
                inner.extend(
                    vs.iter()
                        .filter(|v| var_is_continuous(&v.name, b, self.spec))
                        .map(|v| v.name.clone()),
                );
                let body = Box::new(self.formula(b, pos, &inner));
                if matches!(f, Formula::Exists(..)) {
                    Formula::Exists(vs.clone(), body)
                } else {
                    Formula::Forall(vs.clone(), body)
                }
            }
            Formula::Atom(a) => {
                let continuous = (0..a.args.len()).any(|i| self.spec.is_continuous(&a.pred, i));
                if continuous && !pos && self.fluents.contains(&a.pred) {
                    holds()
                } else {
                    f.clone()
                }
            }
            Formula::Eq(x, y, _) => {
                let is_cont = |t: &Term| matches!(t, Term::Var(v) if cv.contains(v));
                if is_cont(x) || is_cont(y) {
                    holds()
                } else {
                    f.clone()
                }
            }
        }
    }

    fn effect(&self, e: &Effect, cv: &FxHashSet<String>) -> Effect {
        match e {
            Effect::And(xs) => Effect::And(xs.iter().map(|x| self.effect(x, cv)).collect()),
            Effect::Forall(vs, b) => Effect::Forall(vs.clone(), Box::new(self.effect(b, cv))),
            Effect::When(c, b) => {
                Effect::When(self.formula(c, true, cv), Box::new(self.effect(b, cv)))
            }
            other => other.clone(),
        }
    }
}

/// Closes ground init facts under the streams applied as rules, outputs bound to [`SAMPLED`].
fn optimistic_init(init: &[Atom], streams: Option<&StreamFile>) -> Vec<Atom> {
    let mut facts: FxHashSet<(String, Vec<String>)> = init
        .iter()
        .map(|a| {
            (
                a.pred.clone(),
                a.args.iter().map(|t| t.name().to_string()).collect(),
            )
        })
        .collect();
    let rules: Vec<(Vec<&Atom>, Vec<&Atom>, &[String])> = streams
        .map(|s| {
            s.streams
                .iter()
                .map(|st| {
                    (
                        atoms_of(&st.domain),
                        atoms_of(&st.certified),
                        st.outputs.as_slice(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    loop {
        let mut new = Vec::new();
        for (body, heads, outputs) in &rules {
            let mut bindings: Vec<FxHashMap<String, String>> = vec![
                outputs
                    .iter()
                    .map(|o| (o.clone(), SAMPLED.to_string()))
                    .collect(),
            ];
            for b in body {
                let mut next = Vec::new();
                for env in &bindings {
                    for (p, args) in &facts {
                        if *p != b.pred || args.len() != b.args.len() {
                            continue;
                        }
                        let mut e = env.clone();
                        let ok = b.args.iter().zip(args).all(|(t, o)| match t {
                            Term::Const(c) => c == o,
                            Term::Var(v) => match e.get(v) {
                                Some(x) => x == o,
                                None => {
                                    e.insert(v.clone(), o.clone());
                                    true
                                }
                            },
                        });
                        if ok {
                            next.push(e);
                        }
                    }
                }
                bindings = next;
            }
            for env in &bindings {
                for h in heads {
                    let args: Option<Vec<String>> = h
                        .args
                        .iter()
                        .map(|t| match t {
                            Term::Const(c) => Some(c.clone()),
                            Term::Var(v) => env.get(v).cloned(),
                        })
                        .collect();
                    if let Some(args) = args {
                        let f = (h.pred.clone(), args);
                        if !facts.contains(&f) {
                            new.push(f);
                        }
                    }
                }
            }
        }
        if new.is_empty() {
            break;
        }
        facts.extend(new);
    }
    let mut out: Vec<Atom> = facts
        .into_iter()
        .map(|(pred, args)| Atom {
            pred,
            args: args.into_iter().map(Term::Const).collect(),
            span: Default::default(),
        })
        .collect();
    out.sort_by(|a, b| {
        (&a.pred, a.args.iter().map(Term::name).collect::<Vec<_>>())
            .cmp(&(&b.pred, b.args.iter().map(Term::name).collect()))
    });
    out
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
