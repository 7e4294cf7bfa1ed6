//! Conditions: negation normal form, DNF, and the derived predicates that keep DNF small.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ast::{Formula, OBJECT};
use crate::error::TaskError;
use crate::lifted::{Arg, Cond, LAtom, LAxiom};

use super::{MAX_DNF, Nf, Norm, Scope};

impl Norm<'_> {
    pub(super) fn nf(
        &mut self,
        f: &Formula,
        scope: &mut Scope,
        neg: bool,
        file: &str,
    ) -> Result<Nf, TaskError> {
        Ok(match f {
            Formula::And(xs) | Formula::Or(xs) => {
                let kids = xs
                    .iter()
                    .map(|x| self.nf(x, scope, neg, file))
                    .collect::<Result<Vec<_>, _>>()?;
                if matches!(f, Formula::And(_)) != neg {
                    Nf::And(kids)
                } else {
                    Nf::Or(kids)
                }
            }
            Formula::Not(x) => self.nf(x, scope, !neg, file)?,
            Formula::Imply(a, b) => {
                let a = self.nf(a, scope, true, file)?;
                let b = self.nf(b, scope, false, file)?;
                let or = Nf::Or(vec![a, b]);
                if neg { negate(or) } else { or }
            }
            Formula::Exists(vs, body) | Formula::Forall(vs, body) => {
                let depth = scope.names.len();
                let ids = self.declare(scope, vs)?;
                let b = self.nf(body, scope, neg, file);
                scope.names.truncate(depth);
                let b = Box::new(b?);
                if matches!(f, Formula::Exists(..)) != neg {
                    Nf::Exists(ids, b)
                } else {
                    Nf::Forall(ids, b)
                }
            }
            Formula::Atom(a) => Nf::Lit(Cond::Lit(self.atom_in(a, scope, file)?, !neg)),
            Formula::Eq(x, y, span) => Nf::Lit(Cond::Eq(
                self.arg(x, scope, *span, file)?,
                self.arg(y, scope, *span, file)?,
                !neg,
            )),
        })
    }

    /// DNF of `f`; each disjunct carries the type literals of the existential variables it uses.
    pub(super) fn dnf(&mut self, f: &Nf, scope: &Scope) -> Vec<Vec<Cond>> {
        match f {
            Nf::Lit(c) => vec![vec![c.clone()]],
            Nf::Exists(vs, b) => {
                let mut d = self.dnf(b, scope);
                for conj in &mut d {
                    for &v in vs {
                        conj.push(type_lit(scope, v));
                    }
                }
                d
            }
            Nf::Forall(..) => vec![vec![self.aux(f, scope, true)]],
            Nf::Or(kids) => {
                let mut out = Vec::new();
                for k in kids {
                    out.extend(self.dnf(k, scope));
                }
                out
            }
            Nf::And(kids) => {
                let mut acc: Vec<Vec<Cond>> = vec![Vec::new()];
                for k in kids {
                    let mut d = self.dnf(k, scope);
                    if acc.len() * d.len() > MAX_DNF && d.len() > 1 {
                        d = vec![vec![self.aux(k, scope, false)]];
                    }
                    let mut next = Vec::with_capacity(acc.len() * d.len());
                    for a in &acc {
                        for b in &d {
                            let mut c = a.clone();
                            c.extend(b.iter().cloned());
                            next.push(c);
                        }
                    }
                    acc = next;
                }
                acc
            }
        }
    }

    /// Compiles `f` into a fresh derived predicate over its free variables and returns the
    /// literal standing for it. A universal `forall x. g` becomes `not aux` with
    /// `aux <- exists x. not g` (Fast Downward's compilation).
    pub(super) fn aux(&mut self, f: &Nf, scope: &Scope, universal: bool) -> Cond {
        let mut free: Vec<u32> = free_vars(f).into_iter().collect();
        free.sort_unstable();
        self.aux_count += 1;
        let name = format!(
            "aux:{}{}",
            if universal { "forall" } else { "or" },
            self.aux_count
        );
        let pred = self.add_pred(name, free.len());
        let body = if universal {
            match f {
                Nf::Forall(vs, b) => Nf::Exists(vs.clone(), Box::new(negate((**b).clone()))),
                other => negate(other.clone()),
            }
        } else {
            f.clone()
        };
        let head_args: Vec<Arg> = free.iter().map(|&v| Arg::Var(v)).collect();
        for conj in self.dnf(&body, scope) {
            let mut conds: Vec<Cond> = free.iter().map(|&v| type_lit(scope, v)).collect();
            conds.extend(conj);
            let mut map = FxHashMap::default();
            for (i, &v) in free.iter().enumerate() {
                map.insert(v, i as u32);
            }
            let (body, num_vars) = renumber(&conds, &mut map, free.len() as u32);
            self.out.axioms.push(LAxiom {
                head: LAtom {
                    pred,
                    args: (0..free.len() as u32).map(Arg::Var).collect(),
                },
                num_vars,
                body: drop_redundant_object_types(body, &self.type_preds),
            });
        }
        Cond::Lit(
            LAtom {
                pred,
                args: head_args,
            },
            !universal,
        )
    }
}

pub(super) fn type_lit(scope: &Scope, v: u32) -> Cond {
    Cond::Lit(
        LAtom {
            pred: scope.types[v as usize],
            args: vec![Arg::Var(v)],
        },
        true,
    )
}

pub(super) fn negate(f: Nf) -> Nf {
    match f {
        Nf::And(xs) => Nf::Or(xs.into_iter().map(negate).collect()),
        Nf::Or(xs) => Nf::And(xs.into_iter().map(negate).collect()),
        Nf::Lit(Cond::Lit(a, p)) => Nf::Lit(Cond::Lit(a, !p)),
        Nf::Lit(Cond::Eq(a, b, p)) => Nf::Lit(Cond::Eq(a, b, !p)),
        Nf::Exists(v, b) => Nf::Forall(v, Box::new(negate(*b))),
        Nf::Forall(v, b) => Nf::Exists(v, Box::new(negate(*b))),
    }
}

pub(super) fn free_vars(f: &Nf) -> FxHashSet<u32> {
    pub(super) fn arg(a: &Arg, s: &mut FxHashSet<u32>) {
        if let Arg::Var(v) = a {
            s.insert(*v);
        }
    }
    let mut s = FxHashSet::default();
    match f {
        Nf::And(xs) | Nf::Or(xs) => {
            for x in xs {
                s.extend(free_vars(x));
            }
        }
        Nf::Lit(Cond::Lit(a, _)) => a.args.iter().for_each(|x| arg(x, &mut s)),
        Nf::Lit(Cond::Eq(a, b, _)) => {
            arg(a, &mut s);
            arg(b, &mut s);
        }
        Nf::Exists(vs, b) | Nf::Forall(vs, b) => {
            s = free_vars(b);
            for v in vs {
                s.remove(v);
            }
        }
    }
    s
}

/// Renames variables: those already in `map` keep their image, the others get `next, next+1..`
/// in order of first appearance. Returns the renamed conditions and the variable count.
pub(super) fn renumber(
    conds: &[Cond],
    map: &mut FxHashMap<u32, u32>,
    mut next: u32,
) -> (Vec<Cond>, u32) {
    let mut ren = |a: &Arg| match a {
        Arg::Obj(o) => Arg::Obj(*o),
        Arg::Var(v) => Arg::Var(*map.entry(*v).or_insert_with(|| {
            next += 1;
            next - 1
        })),
    };
    let out = conds
        .iter()
        .map(|c| match c {
            Cond::Lit(a, p) => Cond::Lit(
                LAtom {
                    pred: a.pred,
                    args: a.args.iter().map(&mut ren).collect(),
                },
                *p,
            ),
            Cond::Eq(a, b, p) => Cond::Eq(ren(a), ren(b), *p),
        })
        .collect();
    (out, next)
}

/// Drops `type:object(?v)` literals whose variable is bound by another positive literal, and
/// duplicate literals.
pub(super) fn drop_redundant_object_types(
    conds: Vec<Cond>,
    type_preds: &FxHashMap<Vec<String>, u32>,
) -> Vec<Cond> {
    let object = type_preds.get(&vec![OBJECT.to_string()]).copied();
    let bound: FxHashSet<u32> = conds
        .iter()
        .filter_map(|c| match c {
            Cond::Lit(a, true) if Some(a.pred) != object => Some(a.args.iter()),
            _ => None,
        })
        .flatten()
        .filter_map(|a| if let Arg::Var(v) = a { Some(*v) } else { None })
        .collect();
    let mut seen = FxHashSet::default();
    conds
        .into_iter()
        .filter(|c| match c {
            Cond::Lit(a, true) if Some(a.pred) == object => {
                !matches!(a.args[..], [Arg::Var(v)] if bound.contains(&v))
            }
            _ => true,
        })
        .filter(|c| seen.insert(c.clone()))
        .collect()
}
