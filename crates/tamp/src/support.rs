//! What each step of a skeleton rests on: the stream instances certifying its preconditions,
//! and the test instances behind its negated derived preconditions (`not (UnsafePose ..)`).

use std::collections::{BTreeSet, HashMap};

use pddl::GroundTask;
use pddl::ast::{Axiom, Domain, Formula, Term};

use crate::optimistic::{ObjId, Optimistic};

/// Object bindings of a formula's variables.
type Env = HashMap<String, ObjId>;

/// Looks up facts in one symbolic state of the skeleton.
pub(crate) struct StateView<'a> {
    pub opt: &'a Optimistic,
    pub ground: &'a GroundTask,
    pub obj_to_ground: &'a [Option<u32>],
    pub atoms_by_pred: &'a HashMap<String, Vec<u32>>,
    pub state: &'a [u64],
}

impl StateView<'_> {
    /// Fluent and derived predicates are read from the state; only static ones from the facts
    /// (which also hold the initial values of fluents, no longer true later).
    fn is_state_pred(&self, pred: &str) -> bool {
        self.atoms_by_pred.contains_key(pred)
    }

    fn holds(&self, pred: &str, args: &[ObjId]) -> bool {
        if !self.is_state_pred(pred) {
            return self.opt.has(pred, args);
        }
        let names: Option<Vec<&str>> = args
            .iter()
            .map(|&a| {
                self.obj_to_ground
                    .get(a as usize)
                    .copied()
                    .flatten()
                    .map(|g| self.ground.objects[g as usize].as_str())
            })
            .collect();
        let Some(names) = names else { return false };
        self.ground
            .atom_id(pred, &names)
            .is_some_and(|id| pddl::state::test(self.state, id))
    }

    /// Every argument tuple of `pred` true here (static facts and fluent/derived atoms).
    fn tuples(&self, pred: &str) -> Vec<Vec<ObjId>> {
        if !self.is_state_pred(pred) {
            return self.opt.facts.get(pred).cloned().unwrap_or_default();
        }
        let mut out = Vec::new();
        if let Some(ids) = self.atoms_by_pred.get(pred) {
            for &id in ids {
                if pddl::state::test(self.state, id) {
                    let atom = &self.ground.atoms[id as usize];
                    let args: Option<Vec<ObjId>> = atom
                        .args
                        .iter()
                        .map(|&g| self.opt.id(&self.ground.objects[g as usize]))
                        .collect();
                    if let Some(a) = args {
                        out.push(a);
                    }
                }
            }
        }
        out
    }
}

/// Finds the certified facts a precondition rests on and the tests its negated derived atoms
/// need, under `env`.
pub(crate) struct Support<'a> {
    pub domain: &'a Domain,
    pub certified_preds: &'a BTreeSet<String>,
    pub test_preds: &'a BTreeSet<String>,
}

impl Support<'_> {
    /// Certified facts `formula` rests on (for disjunctions: the first disjunct whose
    /// certified atoms all exist).
    pub fn certified(
        &self,
        f: &Formula,
        env: &Env,
        view: &StateView<'_>,
        out: &mut Vec<(String, Vec<ObjId>)>,
    ) -> bool {
        match f {
            Formula::And(parts) => parts.iter().all(|p| self.certified(p, env, view, out)),
            Formula::Or(parts) => {
                for p in parts {
                    let mut trial = Vec::new();
                    if self.certified(p, env, view, &mut trial) && self.fluents_hold(p, env, view) {
                        out.extend(trial);
                        return true;
                    }
                }
                false
            }
            Formula::Atom(a) if self.certified_preds.contains(&a.pred) => {
                match resolve(&a.args, env, view.opt) {
                    Some(args) if view.opt.has(&a.pred, &args) => {
                        out.push((a.pred.clone(), args));
                        true
                    }
                    _ => false,
                }
            }
            _ => true,
        }
    }

    /// True when the positive certified atoms of a disjunct hold (used to pick the disjunct).
    fn fluents_hold(&self, f: &Formula, env: &Env, view: &StateView<'_>) -> bool {
        match f {
            Formula::And(parts) => parts.iter().all(|p| self.fluents_hold(p, env, view)),
            Formula::Atom(a) => {
                resolve(&a.args, env, view.opt).is_some_and(|args| view.holds(&a.pred, &args))
            }
            _ => true,
        }
    }

    /// Test facts that must hold for the negated derived atoms of `f` to stay false.
    pub fn tests(
        &self,
        f: &Formula,
        env: &Env,
        view: &StateView<'_>,
        out: &mut Vec<(String, Vec<ObjId>)>,
    ) {
        match f {
            Formula::And(parts) | Formula::Or(parts) => {
                for p in parts {
                    self.tests(p, env, view, out);
                }
            }
            Formula::Not(inner) => {
                if let Formula::Atom(a) = inner.as_ref() {
                    for ax in self.domain.axioms.iter().filter(|ax| ax.pred == a.pred) {
                        if let Some(args) = resolve(&a.args, env, view.opt) {
                            self.axiom_tests(ax, &args, view, out);
                        }
                    }
                }
            }
            _ => {}
        }
    }

    fn axiom_tests(
        &self,
        ax: &Axiom,
        args: &[ObjId],
        view: &StateView<'_>,
        out: &mut Vec<(String, Vec<ObjId>)>,
    ) {
        if ax.params.len() != args.len() {
            return;
        }
        let env: Env = ax
            .params
            .iter()
            .map(|p| p.name.clone())
            .zip(args.iter().copied())
            .collect();
        let (vars, body) = match &ax.body {
            Formula::Exists(vars, body) => {
                (vars.iter().map(|v| v.name.clone()).collect(), body.as_ref())
            }
            other => (Vec::new(), other),
        };
        let mut lits = Vec::new();
        flatten(body, &mut lits);
        let mut env = env;
        self.enumerate(&lits, &vars, 0, &mut env, view, out);
    }

    /// Binds the existential variables through the positive literals; at a full binding where
    /// every non-test literal holds, the negated test atoms are the tests to run.
    fn enumerate(
        &self,
        lits: &[&Formula],
        vars: &[String],
        k: usize,
        env: &mut Env,
        view: &StateView<'_>,
        out: &mut Vec<(String, Vec<ObjId>)>,
    ) {
        if let Some(var) = vars.get(k) {
            // Candidate values: from the first positive atom mentioning the variable.
            let source = lits.iter().find_map(|l| match l {
                Formula::Atom(a) => a
                    .args
                    .iter()
                    .position(|t| matches!(t, Term::Var(v) if v == var))
                    .map(|pos| (a, pos)),
                _ => None,
            });
            let Some((atom, pos)) = source else { return };
            let mut values: Vec<ObjId> = view
                .tuples(&atom.pred)
                .into_iter()
                .filter_map(|t| t.get(pos).copied())
                .collect();
            values.sort_unstable();
            values.dedup();
            for v in values {
                env.insert(var.clone(), v);
                self.enumerate(lits, vars, k + 1, env, view, out);
            }
            env.remove(var);
            return;
        }
        let mut tests = Vec::new();
        for l in lits {
            match l {
                Formula::Atom(a) => match resolve(&a.args, env, view.opt) {
                    Some(args) if view.holds(&a.pred, &args) => {}
                    _ => return,
                },
                Formula::Eq(x, y, _) => {
                    if resolve(std::slice::from_ref(x), env, view.opt)
                        != resolve(std::slice::from_ref(y), env, view.opt)
                    {
                        return;
                    }
                }
                Formula::Not(inner) => match inner.as_ref() {
                    Formula::Eq(x, y, _) => {
                        if resolve(std::slice::from_ref(x), env, view.opt)
                            == resolve(std::slice::from_ref(y), env, view.opt)
                        {
                            return;
                        }
                    }
                    Formula::Atom(a) if self.test_preds.contains(&a.pred) => {
                        if let Some(args) = resolve(&a.args, env, view.opt) {
                            tests.push((a.pred.clone(), args));
                        }
                    }
                    Formula::Atom(a) => {
                        if let Some(args) = resolve(&a.args, env, view.opt)
                            && view.holds(&a.pred, &args)
                        {
                            return;
                        }
                    }
                    _ => return,
                },
                _ => return,
            }
        }
        out.extend(tests);
    }
}

fn flatten<'f>(f: &'f Formula, out: &mut Vec<&'f Formula>) {
    match f {
        Formula::And(parts) => parts.iter().for_each(|p| flatten(p, out)),
        other => out.push(other),
    }
}

/// Object ids of terms under `env`.
pub(crate) fn resolve(terms: &[Term], env: &Env, opt: &Optimistic) -> Option<Vec<ObjId>> {
    terms
        .iter()
        .map(|t| match t {
            Term::Var(v) => env.get(v).copied(),
            Term::Const(c) => opt.id(c),
        })
        .collect()
}
