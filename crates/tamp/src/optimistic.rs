//! Optimistic stream instantiation: every stream instance reachable from the initial facts
//! (within a level bound) is assumed to succeed, with fresh placeholder objects as its outputs.

use std::collections::{HashMap, HashSet};

use pddl::ast::{Formula, StreamFile, StreamKind, Term};

use crate::error::TampError;
use crate::problem::Fact;

/// An object of the optimistic universe.
pub(crate) type ObjId = u32;

/// Where an object comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Origin {
    /// A discrete object of the problem.
    Discrete,
    /// A continuous object that exists, with its index among the problem's values.
    Real(usize),
    /// A placeholder output of a stream instance.
    Optimistic {
        /// The instance that produces it.
        instance: u32,
    },
}

/// An argument of a compiled stream atom: an input/output variable (by index) or a constant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Arg {
    Var(usize),
    Const(String),
}

/// A stream of the stream file, compiled for joins.
#[derive(Debug, Clone)]
pub(crate) struct CompiledStream {
    pub name: String,
    pub num_inputs: usize,
    pub num_outputs: usize,
    /// Output variable names without `?`, for placeholder names.
    pub output_names: Vec<String>,
    pub domain: Vec<(String, Vec<Arg>)>,
    pub certified: Vec<(String, Vec<Arg>)>,
    pub fluent: bool,
    pub is_test: bool,
    /// Added to the level of an instance's outputs (0 for deterministic functions of the
    /// inputs such as motion plans, 1 for samplers of new choices).
    pub level_cost: u32,
}

/// One optimistic stream instance.
#[derive(Debug, Clone)]
pub(crate) struct Instance {
    pub stream: usize,
    pub inputs: Vec<ObjId>,
    pub outputs: Vec<ObjId>,
}

/// The objects, instances and facts of the optimistic problem.
#[derive(Debug, Clone, Default)]
pub(crate) struct Optimistic {
    pub names: Vec<String>,
    pub origin: Vec<Origin>,
    pub level: Vec<u32>,
    pub by_name: HashMap<String, ObjId>,
    pub instances: Vec<Instance>,
    /// Every fact (initial and certified), by predicate.
    pub facts: HashMap<String, Vec<Vec<ObjId>>>,
    pub fact_set: HashSet<(String, Vec<ObjId>)>,
    /// The first instance certifying each certified fact.
    pub certified_by: HashMap<(String, Vec<ObjId>), u32>,
}

impl Optimistic {
    fn add_object(&mut self, name: String, origin: Origin, level: u32) -> ObjId {
        let id = self.names.len() as ObjId;
        self.by_name.insert(name.clone(), id);
        self.names.push(name);
        self.origin.push(origin);
        self.level.push(level);
        id
    }

    fn add_fact(&mut self, pred: &str, args: Vec<ObjId>) -> bool {
        if self.fact_set.insert((pred.to_string(), args.clone())) {
            self.facts.entry(pred.to_string()).or_default().push(args);
            true
        } else {
            false
        }
    }

    /// True when the fact is among the initial or certified facts.
    pub fn has(&self, pred: &str, args: &[ObjId]) -> bool {
        self.fact_set.contains(&(pred.to_string(), args.to_vec()))
    }

    /// The object id of a name.
    pub fn id(&self, name: &str) -> Option<ObjId> {
        self.by_name.get(name).copied()
    }
}

/// Compiles the stream file; `level_free` names streams whose outputs do not raise the level.
pub(crate) fn compile(
    streams: &StreamFile,
    level_free: &[String],
) -> Result<Vec<CompiledStream>, TampError> {
    let mut out = Vec::new();
    for s in &streams.streams {
        if s.kind != StreamKind::Stream {
            // Rules, functions and predicates are not used by this solver.
            continue;
        }
        let vars: Vec<String> = s
            .inputs
            .iter()
            .chain(&s.outputs)
            .map(|v| v.to_ascii_lowercase())
            .collect();
        let compile_atoms = |f: &Formula,
                             what: &str,
                             limit: usize|
         -> Result<Vec<(String, Vec<Arg>)>, TampError> {
            let mut atoms = Vec::new();
            conjunction(f, &mut atoms).map_err(|()| TampError::Stream {
                file: streams.file.clone(),
                stream: s.name.clone(),
                what: format!("its {what} must be a conjunction of atoms"),
            })?;
            atoms
                .into_iter()
                .map(|(pred, terms)| {
                    let args = terms
                        .iter()
                        .map(|t| match t {
                            Term::Var(v) => vars[..limit]
                                .iter()
                                .position(|x| *x == v.to_ascii_lowercase())
                                .map(Arg::Var)
                                .ok_or_else(|| TampError::Stream {
                                    file: streams.file.clone(),
                                    stream: s.name.clone(),
                                    what: format!(
                                        "its {what} uses `{v}`, which is not one of its variables"
                                    ),
                                }),
                            Term::Const(c) => Ok(Arg::Const(c.to_ascii_lowercase())),
                        })
                        .collect::<Result<Vec<_>, _>>()?;
                    Ok((pred.to_ascii_lowercase(), args))
                })
                .collect()
        };
        let domain = compile_atoms(&s.domain, ":domain", s.inputs.len())?;
        let certified = compile_atoms(&s.certified, ":certified", vars.len())?;
        let is_test = s.outputs.is_empty();
        out.push(CompiledStream {
            name: s.name.to_ascii_lowercase(),
            num_inputs: s.inputs.len(),
            num_outputs: s.outputs.len(),
            output_names: s
                .outputs
                .iter()
                .map(|o| o.trim_start_matches('?').to_ascii_lowercase())
                .collect(),
            domain,
            certified,
            fluent: !s.fluents.is_empty(),
            is_test,
            level_cost: if is_test || level_free.iter().any(|n| n.eq_ignore_ascii_case(&s.name)) {
                0
            } else {
                1
            },
        });
    }
    Ok(out)
}

fn conjunction(f: &Formula, out: &mut Vec<(String, Vec<Term>)>) -> Result<(), ()> {
    match f {
        Formula::And(parts) => parts.iter().try_for_each(|p| conjunction(p, out)),
        Formula::Atom(a) => {
            out.push((a.pred.clone(), a.args.clone()));
            Ok(())
        }
        _ => Err(()),
    }
}

/// Builds the optimistic universe: problem objects and values, then every stream instance
/// reachable within `max_level`, with placeholder outputs.
pub(crate) fn instantiate(
    streams: &[CompiledStream],
    objects: &[String],
    values: &[String],
    init: &[Fact],
    max_level: u32,
    max_instances: usize,
) -> Result<Optimistic, TampError> {
    let mut opt = Optimistic::default();
    for o in objects {
        opt.add_object(o.to_ascii_lowercase(), Origin::Discrete, 0);
    }
    for (i, v) in values.iter().enumerate() {
        opt.add_object(v.to_ascii_lowercase(), Origin::Real(i), 0);
    }
    for f in init {
        let mut args = Vec::with_capacity(f.args.len());
        for a in &f.args {
            let id = match opt.id(a) {
                Some(id) => id,
                None => {
                    return Err(TampError::UnknownObject {
                        object: a.clone(),
                        fact: f.to_string(),
                    });
                }
            };
            args.push(id);
        }
        opt.add_fact(&f.pred, args);
    }
    let mut seen: HashSet<(usize, Vec<ObjId>)> = HashSet::new();
    let mut counter = 0usize;
    loop {
        let mut changed = false;
        for (si, s) in streams.iter().enumerate() {
            for binding in join(&opt, &s.domain, s.num_inputs) {
                if !seen.insert((si, binding.clone())) {
                    continue;
                }
                let level = binding
                    .iter()
                    .map(|&o| opt.level[o as usize])
                    .max()
                    .unwrap_or(0)
                    + s.level_cost;
                if level > max_level {
                    continue;
                }
                if opt.instances.len() >= max_instances {
                    return Err(TampError::TooManyInstances {
                        limit: max_instances,
                    });
                }
                let inst = opt.instances.len() as u32;
                let mut outputs = Vec::with_capacity(s.num_outputs);
                for name in &s.output_names {
                    counter += 1;
                    let letters: String =
                        name.chars().filter(|c| c.is_ascii_alphabetic()).collect();
                    outputs.push(opt.add_object(
                        format!("#{letters}{counter}"),
                        Origin::Optimistic { instance: inst },
                        level,
                    ));
                }
                let vars: Vec<ObjId> = binding.iter().chain(&outputs).copied().collect();
                for (pred, args) in &s.certified {
                    let Some(ground) = ground_args(&opt, args, &vars) else {
                        continue;
                    };
                    if opt.add_fact(pred, ground.clone()) {
                        changed = true;
                    }
                    opt.certified_by
                        .entry((pred.clone(), ground))
                        .or_insert(inst);
                }
                opt.instances.push(Instance {
                    stream: si,
                    inputs: binding,
                    outputs,
                });
            }
        }
        if !changed {
            break;
        }
    }
    Ok(opt)
}

fn ground_args(opt: &Optimistic, args: &[Arg], vars: &[ObjId]) -> Option<Vec<ObjId>> {
    args.iter()
        .map(|a| match a {
            Arg::Var(i) => vars.get(*i).copied(),
            Arg::Const(c) => opt.id(c),
        })
        .collect()
}

/// Every binding of `n` input variables under which all `atoms` are facts, in a fixed order.
fn join(opt: &Optimistic, atoms: &[(String, Vec<Arg>)], n: usize) -> Vec<Vec<ObjId>> {
    let mut out = Vec::new();
    let mut binding: Vec<Option<ObjId>> = vec![None; n];
    join_rec(opt, atoms, 0, &mut binding, &mut out);
    out
}

fn join_rec(
    opt: &Optimistic,
    atoms: &[(String, Vec<Arg>)],
    k: usize,
    binding: &mut Vec<Option<ObjId>>,
    out: &mut Vec<Vec<ObjId>>,
) {
    if k == atoms.len() {
        if binding.iter().all(Option::is_some) {
            out.push(binding.iter().flatten().copied().collect());
        }
        return;
    }
    let (pred, args) = &atoms[k];
    let Some(facts) = opt.facts.get(pred) else {
        return;
    };
    'facts: for fact in facts {
        if fact.len() != args.len() {
            continue;
        }
        let mut newly = Vec::new();
        for (a, &v) in args.iter().zip(fact) {
            match a {
                Arg::Const(c) => {
                    if opt.id(c) != Some(v) {
                        for i in newly {
                            binding[i] = None;
                        }
                        continue 'facts;
                    }
                }
                Arg::Var(i) => match binding[*i] {
                    Some(b) if b != v => {
                        for j in newly {
                            binding[j] = None;
                        }
                        continue 'facts;
                    }
                    Some(_) => {}
                    None => {
                        binding[*i] = Some(v);
                        newly.push(*i);
                    }
                },
            }
        }
        join_rec(opt, atoms, k + 1, binding, out);
        for i in newly {
            binding[i] = None;
        }
    }
}
