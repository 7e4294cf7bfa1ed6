//! The agenda of a skeleton: the stream instances to bind and the tests to run before each
//! step, in the order the search walks them.

use std::collections::{BTreeSet, HashMap, HashSet};

use pddl::GroundTask;

use super::Refiner;
use crate::optimistic::{ObjId, Origin};
use crate::samplers::Samplers;
use crate::support::{StateView, Support};

/// One entry of the refinement agenda.
#[derive(Debug, Clone, Copy)]
pub(super) enum Task {
    /// Bind the outputs of an instance, evaluated in the state before step `at`, on behalf of
    /// step `owner` (the next step when bound ahead of a motion step).
    Bind {
        instance: u32,
        at: usize,
        owner: usize,
    },
    /// Run a test instance in the state before step `at`.
    Test { instance: u32, at: usize },
    /// Advance the world by step `step`.
    Apply { step: usize },
}

impl<'a, S: Samplers> Refiner<'a, S> {
    /// The action schema of an operator.
    fn schema(&self, ground: &GroundTask, op: u32) -> Option<&'a pddl::ast::Action> {
        let schema = ground.ops.get(op as usize)?.schema as usize;
        let name = ground.schema_names.get(schema)?;
        self.domain.actions.iter().find(|a| &a.name == name)
    }

    /// The operator's parameters bound to optimistic-universe objects.
    fn op_env(&self, ground: &GroundTask, op: u32) -> Option<HashMap<String, ObjId>> {
        let action = self.schema(ground, op)?;
        let o = &ground.ops[op as usize];
        action
            .params
            .iter()
            .zip(&o.args)
            .map(|(p, &g)| Some((p.name.clone(), self.opt.id(&ground.objects[g as usize])?)))
            .collect()
    }

    /// The agenda of a skeleton: which instances to bind and test before each step.
    pub(super) fn agenda(
        &self,
        ground: &GroundTask,
        plan: &[u32],
        symbolic: &[Vec<u64>],
    ) -> Option<Vec<Task>> {
        let support = Support {
            domain: self.domain,
            certified_preds: &self.certified_preds,
            test_preds: &self.test_preds,
        };
        let mut needs: Vec<Vec<u32>> = Vec::with_capacity(plan.len());
        let mut tests: Vec<Vec<u32>> = Vec::with_capacity(plan.len());
        for (i, &op) in plan.iter().enumerate() {
            let action = self.schema(ground, op)?;
            let env = self.op_env(ground, op)?;
            let view = StateView {
                opt: self.opt,
                ground,
                obj_to_ground: &self.obj_to_ground,
                atoms_by_pred: &self.atoms_by_pred,
                state: &symbolic[i],
            };
            let mut facts = Vec::new();
            if !support.certified(&action.precondition, &env, &view, &mut facts) {
                return None;
            }
            let mut test_facts = Vec::new();
            support.tests(&action.precondition, &env, &view, &mut test_facts);
            let mut inst: Vec<u32> = facts
                .iter()
                .filter_map(|f| self.opt.certified_by.get(f).copied())
                .collect();
            let test_inst: Vec<u32> = test_facts
                .iter()
                .filter_map(|f| self.opt.certified_by.get(f).copied())
                .collect();
            // Tests need their optimistic inputs bound too.
            for &t in &test_inst {
                inst.extend(self.producers(t));
            }
            needs.push(self.closure(&inst));
            tests.push(test_inst);
        }
        let mut agenda = Vec::new();
        let mut bound: HashSet<u32> = HashSet::new();
        for i in 0..plan.len() {
            let is_motion = self.is_motion(ground, plan[i]);
            let mut group: Vec<(bool, u32, usize)> = Vec::new();
            let next: HashSet<u32> = if is_motion && i + 1 < plan.len() {
                needs[i + 1].iter().copied().collect()
            } else {
                HashSet::new()
            };
            for &n in needs[i].iter().chain(next.iter()) {
                if bound.insert(n) {
                    // Instances only the motion step needs (its trajectory) go last, once the
                    // next step's configuration is known to work.
                    let ahead = next.contains(&n);
                    let defer = is_motion && !ahead;
                    group.push((defer, n, if ahead { i + 1 } else { i }));
                }
            }
            group.sort_unstable();
            for (_, n, owner) in group {
                if !self.streams[self.opt.instances[n as usize].stream].is_test {
                    agenda.push(Task::Bind {
                        instance: n,
                        at: i,
                        owner,
                    });
                }
            }
            for &t in &tests[i] {
                agenda.push(Task::Test { instance: t, at: i });
            }
            agenda.push(Task::Apply { step: i });
        }
        Some(agenda)
    }

    /// The operator only moves the base.
    fn is_motion(&self, ground: &GroundTask, op: u32) -> bool {
        let schema = ground.ops[op as usize].schema as usize;
        let name = &ground.schema_names[schema];
        self.settings
            .motion_actions
            .iter()
            .any(|m| m.eq_ignore_ascii_case(name))
    }

    /// Instances producing the optimistic inputs of `inst` (not `inst` itself).
    fn producers(&self, inst: u32) -> Vec<u32> {
        self.opt.instances[inst as usize]
            .inputs
            .iter()
            .filter_map(|&o| match self.opt.origin[o as usize] {
                Origin::Optimistic { instance } => Some(instance),
                _ => None,
            })
            .collect()
    }

    /// `insts` and everything they transitively need, in topological (creation) order.
    fn closure(&self, insts: &[u32]) -> Vec<u32> {
        let mut seen: BTreeSet<u32> = BTreeSet::new();
        let mut stack: Vec<u32> = insts.to_vec();
        while let Some(i) = stack.pop() {
            if seen.insert(i) {
                stack.extend(self.producers(i));
            }
        }
        seen.into_iter().collect()
    }

    /// The agenda, one line per task, on the `trace` level.
    pub(super) fn trace_agenda(&self, agenda: &[Task]) {
        if !tracing::enabled!(tracing::Level::TRACE) {
            return;
        }
        for t in agenda {
            match t {
                Task::Bind {
                    instance,
                    at,
                    owner,
                } => {
                    let inst = &self.opt.instances[*instance as usize];
                    let ins: Vec<&str> = inst
                        .inputs
                        .iter()
                        .map(|&o| self.opt.names[o as usize].as_str())
                        .collect();
                    tracing::trace!(
                        "bind {} {:?} at {at} for {owner}",
                        self.streams[inst.stream].name,
                        ins
                    );
                }
                Task::Test { instance, at } => tracing::trace!("test {instance} at {at}"),
                Task::Apply { step } => tracing::trace!("apply {step}"),
            }
        }
    }
}
