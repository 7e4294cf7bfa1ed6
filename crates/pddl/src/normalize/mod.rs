//! From the syntax tree to the normalised lifted task ([`crate::lifted`]): name resolution
//! and checks (with file:line:column), types to unary predicates, negation normal form,
//! DNF with action splitting, existentials to parameters, universals to derived predicates.

mod formula;
mod schemas;

use rustc_hash::{FxHashMap, FxHashSet};

use crate::ast::{self, OBJECT, Term, Typed};
use crate::error::{Span, TaskError};
use crate::lifted::{Arg, Cond, LAtom, Lifted, PredInfo, PredKind};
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
}
