//! The discrete-only domain: continuous arguments dropped (what a prompt can show).

use rustc_hash::FxHashSet;

use crate::ast::{Action, Atom, Axiom, Domain, Effect, Formula, PredicateDecl, Term, Typed};

use super::ContinuousSpec;
use super::spec::{atoms_of, effect_atoms, schema_cont_vars, var_is_continuous};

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

/// The discrete-only version of `domain`: continuous arguments dropped as described in the
/// module docs. Stream rules are not part of it (see [`check_reachable`](super::check_reachable)).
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
