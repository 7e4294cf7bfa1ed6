//! Schemas: axioms, actions (one per DNF disjunct), effects, the goal, and which predicates
//! are fluent, derived or static.

use rustc_hash::FxHashMap;

use crate::ast::{self, CostExpr, Effect, OBJECT, Typed};
use crate::error::{Span, TaskError};
use crate::lifted::{Arg, Cond, LAction, LAtom, LAxiom, LCost, LEffect, PredKind};

use super::formula::{drop_redundant_object_types, renumber, type_lit};
use super::{Norm, Scope};

impl Norm<'_> {
    pub(super) fn axiom(&mut self, ax: &ast::Axiom) -> Result<(), TaskError> {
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

    pub(super) fn action(&mut self, act: &ast::Action) -> Result<(), TaskError> {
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
    pub(super) fn effect(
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

    pub(super) fn goal(&mut self) -> Result<(), TaskError> {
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

    pub(super) fn classify(&mut self) -> Result<(), TaskError> {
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
