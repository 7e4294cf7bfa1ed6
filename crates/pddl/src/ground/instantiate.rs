//! Builds the ground task from the reachable facts.

use rustc_hash::{FxHashMap, FxHashSet};

use super::datalog::{Facts, Rule, fixpoint, ground_args};
use super::{CondEffect, GroundAtom, GroundAxiom, GroundTask, Op, strata};
use crate::axioms::AxiomLayers;
use crate::error::TaskError;
use crate::lifted::{Arg, Cond, LAtom, LCost, Lifted, PredKind};
use crate::state::{set, words_for};

/// Identity of a ground operator: name, preconditions and effects.
type OpKey = (u32, Vec<u32>, Vec<u32>, Vec<u32>, Vec<u32>, Vec<CondEffect>);

struct Ctx<'l> {
    lifted: &'l Lifted,
    statics: Facts,
    table: FxHashMap<(u32, Box<[u32]>), u32>,
}

impl Ctx<'_> {
    fn kind(&self, pred: u32) -> PredKind {
        self.lifted
            .preds
            .get(pred as usize)
            .map_or(PredKind::Static, |p| p.kind)
    }

    /// Grounds a conjunction: `None` when it is false in every reachable state.
    fn conds(&self, conds: &[Cond], binding: &[Option<u32>]) -> Option<(Vec<u32>, Vec<u32>)> {
        let (mut pos, mut neg) = (Vec::new(), Vec::new());
        for c in conds {
            match c {
                Cond::Eq(a, b, p) => {
                    let v = |x: &Arg| match x {
                        Arg::Obj(o) => Some(*o),
                        Arg::Var(i) => binding[*i as usize],
                    };
                    if (v(a) == v(b)) != *p {
                        return None;
                    }
                }
                Cond::Lit(atom, p) => {
                    let args = ground_args(atom, binding);
                    if self.kind(atom.pred) == PredKind::Static {
                        if self.statics.contains(atom.pred, &args) != *p {
                            return None;
                        }
                        continue;
                    }
                    match (self.table.get(&(atom.pred, args.into_boxed_slice())), p) {
                        (Some(&id), true) => pos.push(id),
                        (Some(&id), false) => neg.push(id),
                        (None, true) => return None,
                        (None, false) => {}
                    }
                }
            }
        }
        pos.sort_unstable();
        pos.dedup();
        neg.sort_unstable();
        neg.dedup();
        if pos.iter().any(|a| neg.binary_search(a).is_ok()) {
            return None;
        }
        Some((pos, neg))
    }
}

fn positives(conds: &[Cond]) -> Vec<LAtom> {
    conds
        .iter()
        .filter_map(|c| match c {
            Cond::Lit(a, true) => Some(a.clone()),
            _ => None,
        })
        .collect()
}

fn filters(conds: &[Cond], lifted: &Lifted) -> Vec<Cond> {
    conds
        .iter()
        .filter(|c| match c {
            Cond::Eq(..) => true,
            Cond::Lit(a, false) => lifted.preds[a.pred as usize].kind == PredKind::Static,
            Cond::Lit(_, true) => false,
        })
        .cloned()
        .collect()
}

pub(super) fn build(mut lifted: Lifted) -> Result<GroundTask, TaskError> {
    let level = strata(&lifted)?;
    let num_real = lifted.preds.len();
    let mut statics = Facts::new(num_real);
    for (p, args) in &lifted.init {
        if lifted.preds[*p as usize].kind == PredKind::Static {
            statics.insert(*p, args);
        }
    }
    // One "applicable" predicate per action, so each effect rule starts from its bindings.
    let num_preds = num_real + lifted.actions.len();
    let mut rules = Vec::new();
    for (i, a) in lifted.actions.iter().enumerate() {
        let app = LAtom {
            pred: (num_real + i) as u32,
            args: (0..a.num_vars).map(Arg::Var).collect(),
        };
        rules.push(Rule {
            head: app.clone(),
            body: positives(&a.pre),
            filters: filters(&a.pre, &lifted),
            num_vars: a.num_vars,
        });
        for e in a.effects.iter().filter(|e| e.add) {
            let mut body = vec![app.clone()];
            body.extend(positives(&e.cond));
            rules.push(Rule {
                head: e.atom.clone(),
                body,
                filters: filters(&e.cond, &lifted),
                num_vars: e.num_vars,
            });
        }
    }
    for ax in &lifted.axioms {
        rules.push(Rule {
            head: ax.head.clone(),
            body: positives(&ax.body),
            filters: filters(&ax.body, &lifted),
            num_vars: ax.num_vars,
        });
    }
    let facts = fixpoint(num_preds, &lifted.init, &rules, &statics);

    // State variables: fluent atoms first, then derived atoms.
    let mut atoms = Vec::new();
    let mut table = FxHashMap::default();
    let mut num_fluents = 0;
    for want in [PredKind::Fluent, PredKind::Derived] {
        if want == PredKind::Derived {
            num_fluents = atoms.len();
        }
        for (p, info) in lifted.preds.iter().enumerate() {
            if info.kind != want {
                continue;
            }
            for t in &facts.tuples[p] {
                table.insert((p as u32, t.clone()), atoms.len() as u32);
                atoms.push(GroundAtom {
                    pred: info.name.clone(),
                    args: t.to_vec(),
                });
            }
        }
    }
    let cx = Ctx {
        lifted: &lifted,
        statics,
        table,
    };

    let mut schema_names: Vec<String> = Vec::new();
    let mut op_names: Vec<String> = Vec::new();
    let mut name_ids: FxHashMap<String, u32> = FxHashMap::default();
    let mut ops: Vec<Op> = Vec::new();
    let mut seen_ops: FxHashSet<OpKey> = FxHashSet::default();
    for (i, a) in lifted.actions.iter().enumerate() {
        let schema = match schema_names.iter().position(|s| *s == a.name) {
            Some(s) => s as u32,
            None => {
                schema_names.push(a.name.clone());
                (schema_names.len() - 1) as u32
            }
        };
        for t in &facts.tuples[num_real + i] {
            let binding: Vec<Option<u32>> = t.iter().map(|&o| Some(o)).collect();
            let Some((pre_pos, pre_neg)) = cx.conds(&a.pre, &binding) else {
                continue;
            };
            let (mut add, mut del, mut cond) = (Vec::new(), Vec::new(), Vec::new());
            for e in &a.effects {
                let mut emit = |b: &[Option<u32>]| {
                    let Some((pos, neg)) = cx.conds(&e.cond, b) else {
                        return;
                    };
                    let args = ground_args(&e.atom, b).into_boxed_slice();
                    let Some(&atom) = cx.table.get(&(e.atom.pred, args)) else {
                        return;
                    };
                    if pos.is_empty() && neg.is_empty() {
                        if e.add {
                            add.push(atom)
                        } else {
                            del.push(atom)
                        }
                    } else {
                        cond.push(CondEffect {
                            pos,
                            neg,
                            add: e.add,
                            atom,
                        });
                    }
                };
                if e.num_vars == a.num_vars {
                    emit(&binding);
                } else {
                    let mut b = binding.clone();
                    b.resize(e.num_vars as usize, None);
                    let pos = positives(&e.cond);
                    let refs: Vec<&LAtom> = pos.iter().collect();
                    facts.join(
                        &refs,
                        &filters(&e.cond, &lifted),
                        &cx.statics,
                        &mut b,
                        &mut |full| emit(full),
                    );
                }
            }
            add.sort_unstable();
            add.dedup();
            del.sort_unstable();
            del.dedup();
            del.retain(|d| add.binary_search(d).is_err());
            cond.sort_by(|x, y| {
                (x.atom, x.add, &x.pos, &x.neg).cmp(&(y.atom, y.add, &y.pos, &y.neg))
            });
            cond.dedup();
            let mut name = format!("({}", a.name);
            for &o in &t[..a.printed as usize] {
                name.push(' ');
                name.push_str(&lifted.objects[o as usize]);
            }
            name.push(')');
            let cost = if lifted.use_costs {
                cost_of(&a.cost, &binding, &lifted, &name)?
            } else {
                1
            };
            let name_id = *name_ids.entry(name.clone()).or_insert_with(|| {
                op_names.push(name);
                (op_names.len() - 1) as u32
            });
            let key = (
                name_id,
                pre_pos.clone(),
                pre_neg.clone(),
                add.clone(),
                del.clone(),
                cond.clone(),
            );
            if !seen_ops.insert(key) {
                continue;
            }
            ops.push(Op {
                name: name_id,
                schema,
                args: t[..a.printed as usize].to_vec(),
                pre_pos,
                pre_neg,
                add,
                del,
                cond,
                cost,
            });
        }
    }

    let mut axioms: Vec<(u32, GroundAxiom)> = Vec::new();
    let mut seen_ax = FxHashSet::default();
    for ax in &lifted.axioms {
        let pos = positives(&ax.body);
        let refs: Vec<&LAtom> = pos.iter().collect();
        let mut b = vec![None; ax.num_vars as usize];
        facts.join(
            &refs,
            &filters(&ax.body, &lifted),
            &cx.statics,
            &mut b,
            &mut |full| {
                let Some((pos, neg)) = cx.conds(&ax.body, full) else {
                    return;
                };
                let args = ground_args(&ax.head, full).into_boxed_slice();
                let Some(&head) = cx.table.get(&(ax.head.pred, args)) else {
                    return;
                };
                let g = GroundAxiom { head, pos, neg };
                if seen_ax.insert(g.clone()) {
                    axioms.push((level[ax.head.pred as usize], g));
                }
            },
        );
    }
    axioms.sort_by_key(|(l, _)| *l);
    let mut strata_ranges = Vec::new();
    let mut start = 0;
    for i in 1..=axioms.len() {
        if i == axioms.len() || axioms[i].0 != axioms[start].0 {
            strata_ranges.push(start..i);
            start = i;
        }
    }
    let axioms: Vec<GroundAxiom> = axioms.into_iter().map(|(_, a)| a).collect();

    let no_binding: Vec<Option<u32>> = Vec::new();
    let goal = cx.conds(&lifted.goal, &no_binding);
    let mut init = vec![0u64; words_for(atoms.len())];
    for (p, args) in &lifted.init {
        if let Some(&id) = cx.table.get(&(*p, args.clone().into_boxed_slice()))
            && (id as usize) < num_fluents
        {
            set(&mut init, id);
        }
    }
    let atom_index = atoms
        .iter()
        .enumerate()
        .map(|(i, a)| (a.clone(), i as u32))
        .collect();
    let axiom_eval = AxiomLayers::new(atoms.len(), num_fluents, &axioms, &strata_ranges);
    let objects = std::mem::take(&mut lifted.objects);
    let mut task = GroundTask {
        objects,
        atoms,
        num_fluents,
        ops,
        op_names,
        axioms,
        strata: strata_ranges,
        init,
        goal_unreachable: goal.is_none(),
        goal_pos: goal.as_ref().map(|g| g.0.clone()).unwrap_or_default(),
        goal_neg: goal.map(|g| g.1).unwrap_or_default(),
        use_costs: lifted.use_costs,
        schema_names,
        atom_index,
        axiom_eval,
    };
    let mut init = std::mem::take(&mut task.init);
    task.axiom_eval.evaluate(&task.axioms, &mut init);
    task.init = init;
    Ok(task)
}

fn cost_of(
    cost: &[LCost],
    binding: &[Option<u32>],
    lifted: &Lifted,
    name: &str,
) -> Result<u32, TaskError> {
    let mut total = 0.0f64;
    for c in cost {
        total += match c {
            LCost::Const(x) => *x,
            LCost::Function(f, args) => {
                let key: Vec<u32> = args
                    .iter()
                    .map(|a| match a {
                        Arg::Obj(o) => *o,
                        Arg::Var(v) => binding[*v as usize].unwrap_or(u32::MAX),
                    })
                    .collect();
                let Some(v) = lifted.numeric.get(&(f.clone(), key.clone())) else {
                    let args: Vec<&str> = key
                        .iter()
                        .map(|&o| lifted.objects.get(o as usize).map_or("?", String::as_str))
                        .collect();
                    return Err(TaskError::Grounding(format!(
                        "action {name} needs the value of ({f} {}) but :init gives none; add `(= ({f} {}) N)`",
                        args.join(" "),
                        args.join(" ")
                    )));
                };
                *v
            }
        };
    }
    if total < 0.0 || total.fract() != 0.0 || total > f64::from(u32::MAX / 4) {
        return Err(TaskError::Grounding(format!(
            "action {name} costs {total}; costs must be non-negative integers"
        )));
    }
    Ok(total as u32)
}
