//! Applicable-operator lookup and operator application.
//!
//! Each operator watches one of its positive preconditions (the one fewest operators share),
//! so finding the applicable operators of a state touches only operators whose watched atom
//! is true.

use crate::axioms::AxiomLayers;
use crate::ground::GroundTask;
use crate::state::{clear, ones, set, test};

/// Watch lists from atoms to operators.
#[derive(Debug, Clone)]
pub struct Successors {
    watch: Vec<Vec<u32>>,
    always: Vec<u32>,
}

impl Successors {
    /// Builds the watch lists for `task`.
    pub fn new(task: &GroundTask) -> Self {
        let mut uses = vec![0u32; task.atoms.len()];
        for op in &task.ops {
            for &p in &op.pre_pos {
                uses[p as usize] += 1;
            }
        }
        let mut watch = vec![Vec::new(); task.atoms.len()];
        let mut always = Vec::new();
        for (i, op) in task.ops.iter().enumerate() {
            match op.pre_pos.iter().min_by_key(|&&p| uses[p as usize]) {
                Some(&p) => watch[p as usize].push(i as u32),
                None => always.push(i as u32),
            }
        }
        Successors { watch, always }
    }

    /// Puts the operators applicable in `state` into `out`, in a deterministic order.
    pub fn applicable(&self, task: &GroundTask, state: &[u64], out: &mut Vec<u32>) {
        out.clear();
        let ok = |o: u32| {
            let op = &task.ops[o as usize];
            op.pre_pos.iter().all(|&p| test(state, p))
                && op.pre_neg.iter().all(|&p| !test(state, p))
        };
        for &o in &self.always {
            if ok(o) {
                out.push(o);
            }
        }
        for a in ones(state) {
            for &o in &self.watch[a as usize] {
                if ok(o) {
                    out.push(o);
                }
            }
        }
    }
}

/// Whether `op` is applicable in `state`.
pub fn is_applicable(task: &GroundTask, op: u32, state: &[u64]) -> bool {
    let op = &task.ops[op as usize];
    op.pre_pos.iter().all(|&p| test(state, p)) && op.pre_neg.iter().all(|&p| !test(state, p))
}

/// Writes the successor of `state` under `op` into `out` (deletes first, then adds, so an
/// atom both added and deleted ends up true), then re-evaluates derived atoms.
pub fn apply(
    task: &GroundTask,
    op: u32,
    state: &[u64],
    out: &mut Vec<u64>,
    axioms: &mut AxiomLayers,
) {
    let op = &task.ops[op as usize];
    out.clear();
    out.extend_from_slice(state);
    let fires = |c: &crate::ground::CondEffect| {
        c.pos.iter().all(|&p| test(state, p)) && c.neg.iter().all(|&p| !test(state, p))
    };
    for &d in &op.del {
        clear(out, d);
    }
    for c in op.cond.iter().filter(|c| !c.add) {
        if fires(c) {
            clear(out, c.atom);
        }
    }
    for &a in &op.add {
        set(out, a);
    }
    for c in op.cond.iter().filter(|c| c.add) {
        if fires(c) {
            set(out, c.atom);
        }
    }
    if !task.axioms.is_empty() {
        axioms.evaluate(&task.axioms, out);
    }
}
