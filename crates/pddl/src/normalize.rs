//! From the syntax tree to the normalised lifted task ([`crate::lifted`]): name resolution
//! and checks (with file:line:column), types to unary predicates, negation normal form,
//! DNF with action splitting, existentials to parameters, universals to derived predicates.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ast::{self, CostExpr, Effect, Formula, OBJECT, Term, Typed};
use crate::error::{Span, TaskError};
use crate::lifted::{
    Arg, Cond, LAction, LAtom, LAxiom, LCost, LEffect, Lifted, PredInfo, PredKind,
};
use crate::task::Task;

/// Above this many disjuncts a disjunction is compiled into a derived predicate instead of
/// multiplying out (keeps DNF from exploding).
const MAX_DNF: usize = 32;

/// Negation normal form over allocated variable ids.
#[derive(Debug, Clone)]
enum Nf {
    And(Vec<Nf>),
    Or(Vec<Nf>),
    Lit(Cond),
    Exists(Vec<u32>, Box<Nf>),
    Forall(Vec<u32>, Box<Nf>),
}

/// Variables of the schema being normalised: names in scope and every allocated var's type.
#[derive(Default)]
struct Scope {
    names: Vec<(String, u32)>,
    types: Vec<u32>,
}

impl Scope {
    fn lookup(&self, name: &str) -> Option<u32> {
        self.names
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
}

struct Norm<'t> {
    task: &'t Task,
    file: String,
    out: Lifted,
    pred_ids: FxHashMap<String, u32>,
    obj_ids: FxHashMap<String, u32>,
    /// Declared types (names) of each object.
    obj_types: Vec<Vec<String>>,
    type_parents: FxHashMap<String, Vec<String>>,
    type_preds: FxHashMap<Vec<String>, u32>,
    aux_count: usize,
}

/// Normalises `task`.
pub(crate) fn normalize(task: &Task) -> Result<Lifted, TaskError> {
    let d = &task.domain;
    let mut n = Norm {
        task,
        file: d.file.clone(),
        out: Lifted::default(),
        pred_ids: FxHashMap::default(),
        obj_ids: FxHashMap::default(),
        obj_types: Vec::new(),
        type_parents: FxHashMap::default(),
        type_preds: FxHashMap::default(),
        aux_count: 0,
    };
    n.out.use_costs = task.use_costs;
    for t in &d.types {
        n.type_parents
            .entry(t.name.clone())
            .or_default()
            .extend(t.types.iter().cloned());
    }
    n.type_parents.entry(OBJECT.to_string()).or_default();
    for p in &d.predicates {
        if n.pred_ids.contains_key(&p.name) {
            return Err(n.err(p.span, format!("predicate `{}` is declared twice", p.name)));
        }
        for prm in &p.params {
            n.check_types(&prm.types, prm.span)?;
        }
        n.add_pred(p.name.clone(), p.params.len());
    }
    let objects: Vec<(Typed, bool)> = d
        .constants
        .iter()
        .map(|c| (c.clone(), true))
        .chain(task.objects.iter().map(|o| (o.clone(), false)))
        .collect();
    for (o, constant) in objects {
        let file = if constant {
            d.file.clone()
        } else {
            task.problem_file.clone()
        };
        for t in &o.types {
            if !n.type_parents.contains_key(t) {
                return Err(TaskError::semantic(
                    &file,
                    o.span,
                    format!(
                        "unknown type `{t}` of object `{}`; declare it in :types",
                        o.name
                    ),
                ));
            }
        }
        let id = match n.obj_ids.get(&o.name) {
            Some(&id) => id,
            None => {
                let id = n.out.objects.len() as u32;
                n.out.objects.push(o.name.clone());
                n.obj_types.push(Vec::new());
                n.obj_ids.insert(o.name.clone(), id);
                id
            }
        };
        n.obj_types[id as usize].extend(o.types.iter().cloned());
    }
    let derived: FxHashSet<&str> = d.axioms.iter().map(|a| a.pred.as_str()).collect();
    let pfile = task.problem_file.clone();
    for a in &task.init {
        let atom = n.atom_in(a, &Scope::default(), &pfile)?;
        if derived.contains(a.pred.as_str()) {
            return Err(TaskError::semantic(
                &pfile,
                a.span,
                format!(
                    "`{}` is a derived predicate and cannot be listed in :init",
                    a.pred
                ),
            ));
        }
        let args = atom
            .args
            .iter()
            .map(|x| match x {
                Arg::Obj(o) => *o,
                Arg::Var(_) => 0,
            })
            .collect();
        n.out.init.push((atom.pred, args));
    }
    for (a, v) in &task.numeric_init {
        let mut args = Vec::new();
        for t in &a.args {
            args.push(n.object(t.name(), a.span, &pfile)?);
        }
        n.out.numeric.insert((a.pred.clone(), args), *v);
    }
    for ax in &d.axioms {
        n.axiom(ax)?;
    }
    for act in &d.actions {
        n.action(act)?;
    }
    n.goal()?;
    n.classify()?;
    Ok(n.out)
}

impl Norm<'_> {
    fn err(&self, span: Span, message: impl Into<String>) -> TaskError {
        TaskError::semantic(&self.file, span, message)
    }

    fn add_pred(&mut self, name: String, arity: usize) -> u32 {
        let id = self.out.preds.len() as u32;
        self.pred_ids.insert(name.clone(), id);
        self.out.preds.push(PredInfo {
            name,
            arity,
            kind: PredKind::Static,
        });
        id
    }

    fn check_types(&self, types: &[String], span: Span) -> Result<(), TaskError> {
        for t in types {
            if !self.type_parents.contains_key(t) {
                return Err(self.err(span, format!("unknown type `{t}`; declare it in :types")));
            }
        }
        Ok(())
    }

    fn object(&self, name: &str, span: Span, file: &str) -> Result<u32, TaskError> {
        self.obj_ids.get(name).copied().ok_or_else(|| {
            TaskError::semantic(
                file,
                span,
                format!("unknown object `{name}`; declare it in :objects or :constants"),
            )
        })
    }

    fn is_subtype(&self, t: &str, of: &str) -> bool {
        let mut stack = vec![t];
        let mut seen = FxHashSet::default();
        while let Some(x) = stack.pop() {
            if x == of {
                return true;
            }
            if seen.insert(x)
                && let Some(ps) = self.type_parents.get(x)
            {
                stack.extend(ps.iter().map(String::as_str));
            }
        }
        of == OBJECT
    }

    /// The unary static predicate holding the objects of (any of) `types`.
    fn type_pred(&mut self, types: &[String]) -> u32 {
        let mut key: Vec<String> = types.to_vec();
        key.sort();
        key.dedup();
        if key.iter().any(|t| t == OBJECT) {
            key = vec![OBJECT.to_string()];
        }
        if let Some(&p) = self.type_preds.get(&key) {
            return p;
        }
        let p = self.add_pred(format!("type:{}", key.join("|")), 1);
        self.type_preds.insert(key.clone(), p);
        for o in 0..self.out.objects.len() {
            let member = key[0] == OBJECT
                || self.obj_types[o]
                    .iter()
                    .any(|ot| key.iter().any(|k| self.is_subtype(ot, k)));
            if member {
                self.out.init.push((p, vec![o as u32]));
            }
        }
        p
    }

    fn arg(&self, t: &Term, scope: &Scope, span: Span, file: &str) -> Result<Arg, TaskError> {
        match t {
            Term::Var(v) => scope.lookup(v).map(Arg::Var).ok_or_else(|| {
                TaskError::semantic(
                    file,
                    span,
                    format!("unknown variable `{v}`; declare it as a parameter or quantify it"),
                )
            }),
            Term::Const(c) => Ok(Arg::Obj(self.object(c, span, file)?)),
        }
    }

    fn atom_in(&self, a: &ast::Atom, scope: &Scope, file: &str) -> Result<LAtom, TaskError> {
        let Some(&pred) = self.pred_ids.get(&a.pred) else {
            return Err(TaskError::semantic(
                file,
                a.span,
                format!("unknown predicate `{}`; declare it in :predicates", a.pred),
            ));
        };
        let arity = self.out.preds[pred as usize].arity;
        if a.args.len() != arity {
            return Err(TaskError::semantic(
                file,
                a.span,
                format!(
                    "`{}` takes {arity} argument(s), found {}",
                    a.pred,
                    a.args.len()
                ),
            ));
        }
        let args = a
            .args
            .iter()
            .map(|t| self.arg(t, scope, a.span, file))
            .collect::<Result<_, _>>()?;
        Ok(LAtom { pred, args })
    }

    fn declare(&mut self, scope: &mut Scope, vars: &[Typed]) -> Result<Vec<u32>, TaskError> {
        let mut ids = Vec::new();
        for v in vars {
            self.check_types(&v.types, v.span)?;
            let tp = self.type_pred(&v.types);
            let id = scope.types.len() as u32;
            scope.types.push(tp);
            scope.names.push((v.name.clone(), id));
            ids.push(id);
        }
        Ok(ids)
    }

    fn nf(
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
    fn dnf(&mut self, f: &Nf, scope: &Scope) -> Vec<Vec<Cond>> {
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
    fn aux(&mut self, f: &Nf, scope: &Scope, universal: bool) -> Cond {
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

    fn axiom(&mut self, ax: &ast::Axiom) -> Result<(), TaskError> {
        let file = self.file.clone();
        let Some(&pred) = self.pred_ids.get(&ax.pred) else {
            return Err(self.err(
                ax.span,
                format!(
                    "derived predicate `{}` is not declared in :predicates",
                    ax.pred
                ),
            ));
        };
        let decl = self
            .task
            .domain
            .predicates
            .iter()
            .find(|p| p.name == ax.pred)
            .map(|p| p.params.clone())
            .unwrap_or_default();
        if decl.len() != ax.params.len() {
            return Err(self.err(
                ax.span,
                format!(
                    "`{}` takes {} argument(s), found {}",
                    ax.pred,
                    decl.len(),
                    ax.params.len()
                ),
            ));
        }
        let params: Vec<Typed> = ax
            .params
            .iter()
            .zip(&decl)
            .map(|(p, d)| {
                let mut p = p.clone();
                if p.types == [OBJECT] {
                    p.types = d.types.clone();
                }
                p
            })
            .collect();
        let mut scope = Scope::default();
        let ids = self.declare(&mut scope, &params)?;
        let body = self.nf(&ax.body, &mut scope, false, &file)?;
        let arity = ids.len() as u32;
        for conj in self.dnf(&body, &scope) {
            let mut conds: Vec<Cond> = ids.iter().map(|&v| type_lit(&scope, v)).collect();
            conds.extend(conj);
            let mut map: FxHashMap<u32, u32> = ids.iter().map(|&v| (v, v)).collect();
            let (body, num_vars) = renumber(&conds, &mut map, arity);
            self.out.axioms.push(LAxiom {
                head: LAtom {
                    pred,
                    args: (0..arity).map(Arg::Var).collect(),
                },
                num_vars,
                body: drop_redundant_object_types(body, &self.type_preds),
            });
        }
        Ok(())
    }

    fn action(&mut self, act: &ast::Action) -> Result<(), TaskError> {
        let file = self.file.clone();
        let mut scope = Scope::default();
        let params = self.declare(&mut scope, &act.params)?;
        let nparams = params.len() as u32;
        let pre = self.nf(&act.precondition, &mut scope, false, &file)?;
        let mut effects: Vec<(Vec<Cond>, bool, LAtom)> = Vec::new();
        let mut cost = Vec::new();
        self.effect(
            &act.effect,
            &mut scope,
            &[],
            true,
            &mut effects,
            &mut cost,
            &file,
        )?;
        for conj in self.dnf(&pre, &scope) {
            let mut conds: Vec<Cond> = params.iter().map(|&v| type_lit(&scope, v)).collect();
            conds.extend(conj);
            let mut map: FxHashMap<u32, u32> = params.iter().map(|&v| (v, v)).collect();
            let (pre, num_vars) = renumber(&conds, &mut map, nparams);
            let mut les = Vec::new();
            for (cond, add, atom) in &effects {
                let mut emap: FxHashMap<u32, u32> = params.iter().map(|&v| (v, v)).collect();
                let mut all = cond.clone();
                all.push(Cond::Lit(atom.clone(), true));
                let (mut all, nv) = renumber(&all, &mut emap, num_vars);
                let Some(Cond::Lit(atom, _)) = all.pop() else {
                    continue;
                };
                les.push(LEffect {
                    num_vars: nv,
                    cond: drop_redundant_object_types(all, &self.type_preds),
                    add: *add,
                    atom,
                });
            }
            self.out.actions.push(LAction {
                name: act.name.clone(),
                printed: nparams,
                num_vars,
                pre: drop_redundant_object_types(pre, &self.type_preds),
                effects: les,
                cost: cost.clone(),
            });
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn effect(
        &mut self,
        e: &Effect,
        scope: &mut Scope,
        cond: &[Cond],
        top: bool,
        out: &mut Vec<(Vec<Cond>, bool, LAtom)>,
        cost: &mut Vec<LCost>,
        file: &str,
    ) -> Result<(), TaskError> {
        match e {
            Effect::And(es) => {
                for x in es {
                    self.effect(x, scope, cond, top, out, cost, file)?;
                }
            }
            Effect::Forall(vs, body) => {
                let depth = scope.names.len();
                let ids = self.declare(scope, vs)?;
                let mut c = cond.to_vec();
                c.extend(ids.iter().map(|&v| type_lit(scope, v)));
                let r = self.effect(body, scope, &c, false, out, cost, file);
                scope.names.truncate(depth);
                r?;
            }
            Effect::When(f, body) => {
                let nf = self.nf(f, scope, false, file)?;
                for conj in self.dnf(&nf, scope) {
                    let mut c = cond.to_vec();
                    c.extend(conj);
                    self.effect(body, scope, &c, false, out, cost, file)?;
                }
            }
            Effect::Add(a) | Effect::Del(a) => {
                let atom = self.atom_in(a, scope, file)?;
                out.push((cond.to_vec(), matches!(e, Effect::Add(_)), atom));
            }
            Effect::Cost(c, span) => {
                if !top {
                    return Err(self.err(*span, "a cost increase inside `when` or `forall` is not supported; make it unconditional"));
                }
                cost.push(match c {
                    CostExpr::Number(x) => LCost::Const(*x),
                    CostExpr::Function(f) => {
                        let args = f
                            .args
                            .iter()
                            .map(|t| self.arg(t, scope, f.span, file))
                            .collect::<Result<_, _>>()?;
                        LCost::Function(f.pred.clone(), args)
                    }
                });
            }
        }
        Ok(())
    }

    fn goal(&mut self) -> Result<(), TaskError> {
        let file = self.task.problem_file.clone();
        let mut scope = Scope::default();
        let g = self.nf(&self.task.goal.clone(), &mut scope, false, &file)?;
        let d = self.dnf(&g, &scope);
        if let [only] = d.as_slice()
            && scope.types.is_empty()
        {
            self.out.goal = only.clone();
            return Ok(());
        }
        let pred = self.add_pred("aux:goal".into(), 0);
        for conj in d {
            let mut map = FxHashMap::default();
            let (body, num_vars) = renumber(&conj, &mut map, 0);
            self.out.axioms.push(LAxiom {
                head: LAtom {
                    pred,
                    args: Vec::new(),
                },
                num_vars,
                body,
            });
        }
        self.out.goal = vec![Cond::Lit(
            LAtom {
                pred,
                args: Vec::new(),
            },
            true,
        )];
        Ok(())
    }

    fn classify(&mut self) -> Result<(), TaskError> {
        for ax in &self.out.axioms {
            self.out.preds[ax.head.pred as usize].kind = PredKind::Derived;
        }
        let mut fluent = Vec::new();
        for a in &self.out.actions {
            for e in &a.effects {
                fluent.push(e.atom.pred);
            }
        }
        for p in fluent {
            let info = &mut self.out.preds[p as usize];
            if info.kind == PredKind::Derived {
                let name = info.name.clone();
                return Err(self.err(Span::default(), format!("derived predicate `{name}` appears in an action effect; derived predicates can only be set by :derived rules")));
            }
            info.kind = PredKind::Fluent;
        }
        Ok(())
    }
}

fn type_lit(scope: &Scope, v: u32) -> Cond {
    Cond::Lit(
        LAtom {
            pred: scope.types[v as usize],
            args: vec![Arg::Var(v)],
        },
        true,
    )
}

fn negate(f: Nf) -> Nf {
    match f {
        Nf::And(xs) => Nf::Or(xs.into_iter().map(negate).collect()),
        Nf::Or(xs) => Nf::And(xs.into_iter().map(negate).collect()),
        Nf::Lit(Cond::Lit(a, p)) => Nf::Lit(Cond::Lit(a, !p)),
        Nf::Lit(Cond::Eq(a, b, p)) => Nf::Lit(Cond::Eq(a, b, !p)),
        Nf::Exists(v, b) => Nf::Forall(v, Box::new(negate(*b))),
        Nf::Forall(v, b) => Nf::Exists(v, Box::new(negate(*b))),
    }
}

fn free_vars(f: &Nf) -> FxHashSet<u32> {
    fn arg(a: &Arg, s: &mut FxHashSet<u32>) {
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
fn renumber(conds: &[Cond], map: &mut FxHashMap<u32, u32>, mut next: u32) -> (Vec<Cond>, u32) {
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
fn drop_redundant_object_types(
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
