//! The relaxed domain and initial state the reachability check plans on: continuous values
//! the problem names are kept, every sampled one is [`SAMPLED`].

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ast::{Atom, Domain, Effect, Formula, StreamFile, Term};

use super::spec::{atoms_of, effect_atoms, schema_cont_vars, var_is_continuous};
use super::{ContinuousSpec, SAMPLED};

/// `domain` with equalities over continuous variables and negated fluents over continuous
/// arguments replaced by true (see the module docs); parameters are kept.
pub(super) fn relaxed_domain(domain: &Domain, spec: &ContinuousSpec) -> Domain {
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
pub(super) fn optimistic_init(init: &[Atom], streams: Option<&StreamFile>) -> Vec<Atom> {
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
