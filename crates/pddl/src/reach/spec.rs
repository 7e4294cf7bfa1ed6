//! Which argument positions are continuous, derived from the stream file, and the formula
//! walks the projections share.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ast::{Atom, Domain, Effect, Formula, StreamFile, Term};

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

pub(super) fn atoms_of(f: &Formula) -> Vec<&Atom> {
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

pub(super) fn effect_atoms(e: &Effect) -> Vec<&Atom> {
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

pub(super) fn var_is_continuous(v: &str, f: &Formula, spec: &ContinuousSpec) -> bool {
    atoms_of(f).iter().any(|a| {
        a.args
            .iter()
            .enumerate()
            .any(|(i, t)| matches!(t, Term::Var(x) if x == v) && spec.is_continuous(&a.pred, i))
    })
}

pub(super) fn schema_cont_vars<'a>(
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
