//! The validator's world: ground facts of one state, formulas evaluated over named objects,
//! effects applied, derived predicates to their stratified fixpoint.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ast::{Action, CostExpr, Effect, Formula, OBJECT, Term};
use crate::task::Task;

type Fact = (String, Vec<String>);

pub(super) struct World<'t> {
    task: &'t Task,
    pub(super) objects: Vec<(String, Vec<String>)>,
    parents: FxHashMap<String, Vec<String>>,
    facts: FxHashSet<Fact>,
    derived: FxHashSet<Fact>,
    derived_preds: FxHashSet<String>,
    strata: Vec<Vec<usize>>,
}

impl<'t> World<'t> {
    pub(super) fn new(task: &'t Task) -> Self {
        let d = &task.domain;
        let mut objects: Vec<(String, Vec<String>)> = Vec::new();
        for o in d.constants.iter().chain(&task.objects) {
            match objects.iter_mut().find(|(n, _)| *n == o.name) {
                Some((_, t)) => t.extend(o.types.iter().cloned()),
                None => objects.push((o.name.clone(), o.types.clone())),
            }
        }
        let mut parents: FxHashMap<String, Vec<String>> = FxHashMap::default();
        for t in &d.types {
            parents
                .entry(t.name.clone())
                .or_default()
                .extend(t.types.iter().cloned());
        }
        let facts = task
            .init
            .iter()
            .map(|a| {
                (
                    a.pred.clone(),
                    a.args.iter().map(|t| t.name().to_string()).collect(),
                )
            })
            .collect();
        let derived_preds: FxHashSet<String> = d.axioms.iter().map(|a| a.pred.clone()).collect();
        let strata = strata(task, &derived_preds);
        World {
            task,
            objects,
            parents,
            facts,
            derived: FxHashSet::default(),
            derived_preds,
            strata,
        }
    }

    pub(super) fn is_subtype(&self, t: &str, of: &str) -> bool {
        if of == OBJECT || t == of {
            return true;
        }
        let mut stack = vec![t.to_string()];
        let mut seen = FxHashSet::default();
        while let Some(x) = stack.pop() {
            if x == of {
                return true;
            }
            if seen.insert(x.clone()) {
                stack.extend(self.parents.get(&x).into_iter().flatten().cloned());
            }
        }
        false
    }

    pub(super) fn has_type(&self, obj: &str, types: &[String]) -> bool {
        self.objects
            .iter()
            .filter(|(o, _)| o == obj)
            .flat_map(|(_, ts)| ts)
            .any(|t| types.iter().any(|want| self.is_subtype(t, want)))
    }

    pub(super) fn of_types(&self, types: &[String]) -> Vec<String> {
        self.objects
            .iter()
            .filter(|(o, _)| self.has_type(o, types))
            .map(|(o, _)| o.clone())
            .collect()
    }

    pub(super) fn ground(&self, args: &[Term], env: &[(String, String)]) -> Vec<String> {
        args.iter()
            .map(|t| match t {
                Term::Var(v) => env
                    .iter()
                    .rev()
                    .find(|(n, _)| n == v)
                    .map_or_else(|| v.clone(), |(_, o)| o.clone()),
                Term::Const(c) => c.clone(),
            })
            .collect()
    }

    pub(super) fn holds(&self, f: &Formula, env: &mut Vec<(String, String)>) -> bool {
        match f {
            Formula::And(xs) => xs.iter().all(|x| self.holds(x, env)),
            Formula::Or(xs) => xs.iter().any(|x| self.holds(x, env)),
            Formula::Not(x) => !self.holds(x, env),
            Formula::Imply(a, b) => !self.holds(a, env) || self.holds(b, env),
            Formula::Exists(vs, b) | Formula::Forall(vs, b) => {
                let exists = matches!(f, Formula::Exists(..));
                self.quantify(vs, 0, b, env, exists)
            }
            Formula::Atom(a) => {
                let key = (a.pred.clone(), self.ground(&a.args, env));
                if self.derived_preds.contains(&a.pred) {
                    self.derived.contains(&key)
                } else {
                    self.facts.contains(&key)
                }
            }
            Formula::Eq(x, y, _) => {
                let g = self.ground(&[x.clone(), y.clone()], env);
                g[0] == g[1]
            }
        }
    }

    pub(super) fn quantify(
        &self,
        vs: &[crate::ast::Typed],
        i: usize,
        body: &Formula,
        env: &mut Vec<(String, String)>,
        exists: bool,
    ) -> bool {
        let Some(v) = vs.get(i) else {
            return self.holds(body, env);
        };
        let values = match exists
            .then(|| self.candidates(&v.name, body, env))
            .flatten()
        {
            Some(c) => c
                .into_iter()
                .filter(|o| self.has_type(o, &v.types))
                .collect(),
            None => self.of_types(&v.types),
        };
        for o in values {
            env.push((v.name.clone(), o));
            let r = self.quantify(vs, i + 1, body, env, exists);
            env.pop();
            if r == exists {
                return exists;
            }
        }
        !exists
    }

    /// Values `v` can take for `f` to hold, read off a positive atom of `f`'s conjunctive
    /// part that mentions `v` (matched against the current facts); `None` when there is none.
    pub(super) fn candidates(
        &self,
        v: &str,
        f: &Formula,
        env: &[(String, String)],
    ) -> Option<Vec<String>> {
        match f {
            Formula::And(xs) => xs.iter().find_map(|x| self.candidates(v, x, env)),
            Formula::Exists(vs, b) if !vs.iter().any(|q| q.name == v) => self.candidates(v, b, env),
            Formula::Atom(a) if a.args.iter().any(|t| matches!(t, Term::Var(x) if x == v)) => {
                let source = if self.derived_preds.contains(&a.pred) {
                    &self.derived
                } else {
                    &self.facts
                };
                let bound = |t: &Term| match t {
                    Term::Const(c) => Some(c.clone()),
                    Term::Var(x) => env
                        .iter()
                        .rev()
                        .find(|(n, _)| n == x)
                        .map(|(_, o)| o.clone()),
                };
                let pattern: Vec<Option<String>> = a
                    .args
                    .iter()
                    .map(|t| {
                        if matches!(t, Term::Var(x) if x == v) {
                            None
                        } else {
                            bound(t)
                        }
                    })
                    .collect();
                let pos = a
                    .args
                    .iter()
                    .position(|t| matches!(t, Term::Var(x) if x == v))?;
                let mut out: Vec<String> = source
                    .iter()
                    .filter(|(p, args)| *p == a.pred && args.len() == pattern.len())
                    .filter(|(_, args)| {
                        args.iter()
                            .zip(&pattern)
                            .all(|(x, want)| want.as_ref().is_none_or(|w| w == x))
                    })
                    .map(|(_, args)| args[pos].clone())
                    .collect();
                out.sort();
                out.dedup();
                Some(out)
            }
            _ => None,
        }
    }

    /// The first false conjunct of `f` under `env`, instantiated, or `None` if `f` holds.
    pub(super) fn failure(&self, f: &Formula, env: &mut Vec<(String, String)>) -> Option<String> {
        match f {
            Formula::And(xs) => xs.iter().find_map(|x| self.failure(x, env)),
            _ if self.holds(f, env) => None,
            _ => Some(show(f, env)),
        }
    }

    pub(super) fn apply(
        &mut self,
        action: &Action,
        env: &mut Vec<(String, String)>,
    ) -> Result<u64, String> {
        let (mut adds, mut dels, mut cost) = (Vec::new(), Vec::new(), 0.0f64);
        self.effects(&action.effect, env, &mut adds, &mut dels, &mut cost)?;
        for d in dels {
            self.facts.remove(&d);
        }
        self.facts.extend(adds);
        self.derive();
        if cost < 0.0 || cost.fract() != 0.0 {
            return Err(format!("cost {cost} is not a non-negative integer"));
        }
        Ok(cost as u64)
    }

    pub(super) fn effects(
        &self,
        e: &Effect,
        env: &mut Vec<(String, String)>,
        adds: &mut Vec<Fact>,
        dels: &mut Vec<Fact>,
        cost: &mut f64,
    ) -> Result<(), String> {
        match e {
            Effect::And(xs) => {
                for x in xs {
                    self.effects(x, env, adds, dels, cost)?;
                }
            }
            Effect::Forall(vs, body) => self.forall_effects(vs, 0, body, env, adds, dels, cost)?,
            Effect::When(c, body) => {
                if self.holds(c, env) {
                    self.effects(body, env, adds, dels, cost)?;
                }
            }
            Effect::Add(a) => adds.push((a.pred.clone(), self.ground(&a.args, env))),
            Effect::Del(a) => dels.push((a.pred.clone(), self.ground(&a.args, env))),
            Effect::Cost(CostExpr::Number(x), _) => *cost += x,
            Effect::Cost(CostExpr::Function(f), _) => {
                let args = self.ground(&f.args, env);
                let v = self.task.numeric_init.iter().find(|(a, _)| {
                    a.pred == f.pred
                        && a.args
                            .iter()
                            .map(Term::name)
                            .eq(args.iter().map(String::as_str))
                });
                match v {
                    Some((_, v)) => *cost += v,
                    None => {
                        return Err(format!(
                            "no value for ({} {}) in :init",
                            f.pred,
                            args.join(" ")
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn forall_effects(
        &self,
        vs: &[crate::ast::Typed],
        i: usize,
        body: &Effect,
        env: &mut Vec<(String, String)>,
        adds: &mut Vec<Fact>,
        dels: &mut Vec<Fact>,
        cost: &mut f64,
    ) -> Result<(), String> {
        let Some(v) = vs.get(i) else {
            return self.effects(body, env, adds, dels, cost);
        };
        for o in self.of_types(&v.types) {
            env.push((v.name.clone(), o));
            let r = self.forall_effects(vs, i + 1, body, env, adds, dels, cost);
            env.pop();
            r?;
        }
        Ok(())
    }

    /// Recomputes derived atoms, stratum by stratum, each to its least fixpoint.
    pub(super) fn derive(&mut self) {
        self.derived.clear();
        let axioms = &self.task.domain.axioms;
        for stratum in self.strata.clone() {
            loop {
                let mut new = Vec::new();
                for &i in &stratum {
                    let ax = &axioms[i];
                    let decl = self
                        .task
                        .domain
                        .predicates
                        .iter()
                        .find(|p| p.name == ax.pred);
                    let types: Vec<Vec<String>> = ax
                        .params
                        .iter()
                        .enumerate()
                        .map(|(k, p)| match (&p.types[..], decl) {
                            ([t], Some(d)) if t == OBJECT => d
                                .params
                                .get(k)
                                .map_or_else(|| p.types.clone(), |q| q.types.clone()),
                            _ => p.types.clone(),
                        })
                        .collect();
                    let mut env: Vec<(String, String)> = Vec::new();
                    self.heads(ax, &types, &mut env, &mut new);
                }
                if new.is_empty() {
                    break;
                }
                self.derived.extend(new);
            }
        }
    }

    /// Adds every new head instance of `ax` whose body holds, binding the head variables one
    /// by one (restricted to values some positive body atom allows).
    pub(super) fn heads(
        &self,
        ax: &crate::ast::Axiom,
        types: &[Vec<String>],
        env: &mut Vec<(String, String)>,
        new: &mut Vec<Fact>,
    ) {
        let i = env.len();
        let Some(p) = ax.params.get(i) else {
            let key = (
                ax.pred.clone(),
                env.iter().map(|(_, o)| o.clone()).collect(),
            );
            if !self.derived.contains(&key) && self.holds(&ax.body, env) {
                new.push(key);
            }
            return;
        };
        let values = match self.candidates(&p.name, &ax.body, env) {
            Some(c) => c
                .into_iter()
                .filter(|o| self.has_type(o, &types[i]))
                .collect(),
            None => self.of_types(&types[i]),
        };
        for o in values {
            env.push((p.name.clone(), o));
            self.heads(ax, types, env, new);
            env.pop();
        }
    }
}

/// Groups axiom indices by stratum of their head (negative dependencies go one stratum up).
fn strata(task: &Task, derived: &FxHashSet<String>) -> Vec<Vec<usize>> {
    pub(super) fn deps(f: &Formula, pos: bool, out: &mut Vec<(String, bool)>) {
        match f {
            Formula::And(xs) | Formula::Or(xs) => xs.iter().for_each(|x| deps(x, pos, out)),
            Formula::Not(x) => deps(x, !pos, out),
            Formula::Imply(a, b) => {
                deps(a, !pos, out);
                deps(b, pos, out);
            }
            Formula::Exists(_, b) => deps(b, pos, out),
            Formula::Forall(_, b) => deps(b, pos, out),
            Formula::Atom(a) => out.push((a.pred.clone(), pos)),
            Formula::Eq(..) => {}
        }
    }
    let axioms = &task.domain.axioms;
    let mut level: FxHashMap<String, usize> = derived.iter().map(|d| (d.clone(), 0)).collect();
    let dep_lists: Vec<Vec<(String, bool)>> = axioms
        .iter()
        .map(|a| {
            // Positive occurrences (under forall too) are monotone, so only negative ones
            // need a lower stratum for the naive fixpoint.
            let mut v = Vec::new();
            deps(&a.body, true, &mut v);
            v
        })
        .collect();
    for _ in 0..=derived.len() {
        let mut changed = false;
        for (a, ds) in axioms.iter().zip(&dep_lists) {
            for (p, pos) in ds {
                if let Some(&l) = level.get(p) {
                    let need = l + usize::from(!*pos);
                    if need > level[&a.pred] {
                        level.insert(a.pred.clone(), need);
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    let max = level.values().copied().max().unwrap_or(0);
    let mut out = vec![Vec::new(); max + 1];
    for (i, a) in axioms.iter().enumerate() {
        out[level[&a.pred]].push(i);
    }
    out
}

/// Writes a formula back as PDDL text, with variables replaced by their objects.
pub(super) fn show(f: &Formula, env: &[(String, String)]) -> String {
    let term = |t: &Term| match t {
        Term::Var(v) => env
            .iter()
            .rev()
            .find(|(n, _)| n == v)
            .map_or_else(|| v.clone(), |(_, o)| o.clone()),
        Term::Const(c) => c.clone(),
    };
    let list = |op: &str, xs: &[Formula]| {
        format!(
            "({op} {})",
            xs.iter()
                .map(|x| show(x, env))
                .collect::<Vec<_>>()
                .join(" ")
        )
    };
    match f {
        Formula::And(xs) => list("and", xs),
        Formula::Or(xs) => list("or", xs),
        Formula::Not(x) => format!("(not {})", show(x, env)),
        Formula::Imply(a, b) => format!("(imply {} {})", show(a, env), show(b, env)),
        Formula::Exists(vs, b) | Formula::Forall(vs, b) => {
            let q = if matches!(f, Formula::Exists(..)) {
                "exists"
            } else {
                "forall"
            };
            let vars: Vec<String> = vs
                .iter()
                .map(|v| format!("{} - {}", v.name, v.types.join("|")))
                .collect();
            format!("({q} ({}) {})", vars.join(" "), show(b, env))
        }
        Formula::Atom(a) => {
            let mut s = format!("({}", a.pred);
            for t in &a.args {
                s.push(' ');
                s.push_str(&term(t));
            }
            s.push(')');
            s
        }
        Formula::Eq(a, b, _) => format!("(= {} {})", term(a), term(b)),
    }
}
