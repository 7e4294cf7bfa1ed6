//! Relaxed reachability as a Datalog fixpoint, and the join that enumerates rule bindings.
//!
//! Every fact is processed once from a queue; when it is taken, each rule with a body atom of
//! its predicate is joined with the facts already processed. A binding of a rule is therefore
//! found when the last of its body facts is processed (semi-naive evaluation).

use std::collections::VecDeque;

use rustc_hash::{FxHashMap, FxHashSet};

use crate::lifted::{Arg, Cond, LAtom};

/// Next atom to join: its index, candidate count, and the (position, object) index key.
type Choice = (usize, usize, Option<(u32, u32)>);

/// A rule `head <- body` with filters ((in)equalities, negated static atoms).
#[derive(Debug, Clone)]
pub(crate) struct Rule {
    pub head: LAtom,
    pub body: Vec<LAtom>,
    pub filters: Vec<Cond>,
    pub num_vars: u32,
}

/// A set of ground facts, indexed by (predicate, argument position, object).
#[derive(Debug, Default, Clone)]
pub(crate) struct Facts {
    /// Tuples of each predicate, in insertion order.
    pub tuples: Vec<Vec<Box<[u32]>>>,
    set: Vec<FxHashSet<Box<[u32]>>>,
    index: FxHashMap<(u32, u32, u32), Vec<u32>>,
}

impl Facts {
    pub fn new(num_preds: usize) -> Self {
        Facts {
            tuples: vec![Vec::new(); num_preds],
            set: vec![FxHashSet::default(); num_preds],
            index: FxHashMap::default(),
        }
    }

    pub fn contains(&self, pred: u32, args: &[u32]) -> bool {
        self.set[pred as usize].contains(args)
    }

    /// Inserts a fact; returns whether it was new.
    pub fn insert(&mut self, pred: u32, args: &[u32]) -> bool {
        if self.set[pred as usize].contains(args) {
            return false;
        }
        let key: Box<[u32]> = Box::from(args);
        self.set[pred as usize].insert(key.clone());
        let list = &mut self.tuples[pred as usize];
        let idx = list.len() as u32;
        for (pos, &o) in args.iter().enumerate() {
            self.index
                .entry((pred, pos as u32, o))
                .or_default()
                .push(idx);
        }
        list.push(key);
        true
    }

    /// Enumerates every binding of `atoms` (conjunction) over these facts, extending `binding`,
    /// such that `filters` hold; `statics` answers negated static atoms in filters.
    pub fn join(
        &self,
        atoms: &[&LAtom],
        filters: &[Cond],
        statics: &Facts,
        binding: &mut Vec<Option<u32>>,
        f: &mut dyn FnMut(&[Option<u32>]),
    ) {
        let mut done = vec![false; atoms.len()];
        self.join_rec(atoms, &mut done, filters, statics, binding, f);
    }

    fn join_rec(
        &self,
        atoms: &[&LAtom],
        done: &mut [bool],
        filters: &[Cond],
        statics: &Facts,
        binding: &mut Vec<Option<u32>>,
        f: &mut dyn FnMut(&[Option<u32>]),
    ) {
        if !filters_ok(filters, binding, statics) {
            return;
        }
        // Next atom: the one with the fewest candidate tuples given the current binding.
        // (atom index, candidate count, index key to use)
        let mut best: Option<Choice> = None;
        for (i, a) in atoms.iter().enumerate() {
            if done[i] {
                continue;
            }
            let mut cand = self.tuples[a.pred as usize].len();
            let mut key = None;
            for (pos, arg) in a.args.iter().enumerate() {
                let val = match arg {
                    Arg::Obj(o) => Some(*o),
                    Arg::Var(v) => binding[*v as usize],
                };
                if let Some(o) = val {
                    let n = self.index.get(&(a.pred, pos as u32, o)).map_or(0, Vec::len);
                    if n < cand || key.is_none() {
                        cand = n;
                        key = Some((pos as u32, o));
                    }
                }
            }
            if best.is_none_or(|(_, c, _)| cand < c) {
                best = Some((i, cand, key));
            }
            if cand == 0 {
                break;
            }
        }
        let Some((i, cand, key)) = best else {
            f(binding);
            return;
        };
        if cand == 0 {
            return;
        }
        let atom = atoms[i];
        done[i] = true;
        let tuples = &self.tuples[atom.pred as usize];
        let mut newly: Vec<u32> = Vec::with_capacity(atom.args.len());
        let mut visit = |t: &[u32], binding: &mut Vec<Option<u32>>, done: &mut [bool]| {
            newly.clear();
            let mut ok = true;
            for (arg, &o) in atom.args.iter().zip(t) {
                match arg {
                    Arg::Obj(x) => {
                        if *x != o {
                            ok = false;
                            break;
                        }
                    }
                    Arg::Var(v) => match binding[*v as usize] {
                        Some(b) if b != o => {
                            ok = false;
                            break;
                        }
                        Some(_) => {}
                        None => {
                            binding[*v as usize] = Some(o);
                            newly.push(*v);
                        }
                    },
                }
            }
            if ok {
                self.join_rec(atoms, done, filters, statics, binding, f);
            }
            for v in &newly {
                binding[*v as usize] = None;
            }
        };
        match key {
            Some((pos, o)) => {
                if let Some(ids) = self.index.get(&(atom.pred, pos, o)) {
                    for &id in ids {
                        visit(&tuples[id as usize], binding, done);
                    }
                }
            }
            None => {
                for t in tuples {
                    visit(t, binding, done);
                }
            }
        }
        done[i] = false;
    }
}

fn value(a: &Arg, binding: &[Option<u32>]) -> Option<u32> {
    match a {
        Arg::Obj(o) => Some(*o),
        Arg::Var(v) => binding[*v as usize],
    }
}

/// Checks the filters whose variables are all bound.
fn filters_ok(filters: &[Cond], binding: &[Option<u32>], statics: &Facts) -> bool {
    let mut buf: Vec<u32> = Vec::new();
    for c in filters {
        match c {
            Cond::Eq(a, b, pos) => {
                if let (Some(x), Some(y)) = (value(a, binding), value(b, binding))
                    && (x == y) != *pos
                {
                    return false;
                }
            }
            Cond::Lit(atom, pos) => {
                buf.clear();
                let mut all = true;
                for a in &atom.args {
                    match value(a, binding) {
                        Some(x) => buf.push(x),
                        None => {
                            all = false;
                            break;
                        }
                    }
                }
                if all && statics.contains(atom.pred, &buf) != *pos {
                    return false;
                }
            }
        }
    }
    true
}

/// Grounds `atom` under a complete binding.
pub(crate) fn ground_args(atom: &LAtom, binding: &[Option<u32>]) -> Vec<u32> {
    atom.args
        .iter()
        .map(|a| value(a, binding).unwrap_or(u32::MAX))
        .collect()
}

/// Computes every fact reachable from `init` under `rules` (negative conditions ignored).
pub(crate) fn fixpoint(
    num_preds: usize,
    init: &[(u32, Vec<u32>)],
    rules: &[Rule],
    statics: &Facts,
) -> Facts {
    let mut triggers: Vec<Vec<(usize, usize)>> = vec![Vec::new(); num_preds];
    for (r, rule) in rules.iter().enumerate() {
        for (i, a) in rule.body.iter().enumerate() {
            triggers[a.pred as usize].push((r, i));
        }
    }
    let mut known = FxHashSet::default();
    let mut queue: VecDeque<(u32, Box<[u32]>)> = VecDeque::new();
    let push = |p: u32,
                args: Box<[u32]>,
                known: &mut FxHashSet<(u32, Box<[u32]>)>,
                queue: &mut VecDeque<_>| {
        if known.insert((p, args.clone())) {
            queue.push_back((p, args));
        }
    };
    for (p, args) in init {
        push(*p, args.clone().into_boxed_slice(), &mut known, &mut queue);
    }
    for rule in rules.iter().filter(|r| r.body.is_empty()) {
        let binding = vec![None; rule.num_vars as usize];
        if filters_ok(&rule.filters, &binding, statics) {
            push(
                rule.head.pred,
                ground_args(&rule.head, &binding).into_boxed_slice(),
                &mut known,
                &mut queue,
            );
        }
    }
    let mut processed = Facts::new(num_preds);
    let mut heads: Vec<(u32, Box<[u32]>)> = Vec::new();
    while let Some((p, args)) = queue.pop_front() {
        processed.insert(p, &args);
        for &(r, i) in &triggers[p as usize] {
            let rule = &rules[r];
            let mut binding = vec![None; rule.num_vars as usize];
            if !unify(&rule.body[i], &args, &mut binding) {
                continue;
            }
            let rest: Vec<&LAtom> = rule
                .body
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, a)| a)
                .collect();
            processed.join(&rest, &rule.filters, statics, &mut binding, &mut |b| {
                heads.push((
                    rule.head.pred,
                    ground_args(&rule.head, b).into_boxed_slice(),
                ));
            });
            for (hp, ha) in heads.drain(..) {
                push(hp, ha, &mut known, &mut queue);
            }
        }
    }
    processed
}

/// Binds the variables of `atom` to `args`; false on a clash.
pub(crate) fn unify(atom: &LAtom, args: &[u32], binding: &mut [Option<u32>]) -> bool {
    for (a, &o) in atom.args.iter().zip(args) {
        match a {
            Arg::Obj(x) if *x != o => return false,
            Arg::Obj(_) => {}
            Arg::Var(v) => match binding[*v as usize] {
                Some(b) if b != o => return false,
                _ => binding[*v as usize] = Some(o),
            },
        }
    }
    true
}
