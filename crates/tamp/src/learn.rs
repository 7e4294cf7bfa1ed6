//! What a failed skeleton teaches the symbolic task before the next skeletons are drawn.

use std::collections::{HashMap, HashSet};

use pddl::GroundTask;

use crate::refine::SkeletonFailure;

/// What was learned from one failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Learned {
    /// Operators now require these many blockers to be gone first.
    Blockers(usize),
    /// The failing operator can no longer be used.
    Disabled,
    /// Nothing new (the operator was already disabled, or the failure names no step).
    Nothing,
}

/// True for placeholder objects of the optimistic task.
fn optimistic(name: &str) -> bool {
    name.starts_with('#')
}

/// Keeps, of the candidate blockers, those that block the failed step (with no swaps) or
/// the step with each `(from, to)` wildcard object substituted (another arm).
pub(crate) type Confirm<'c> = &'c mut dyn FnMut(&[String], &[(String, String)]) -> Vec<String>;

/// Learns from the failure of `plan` at `failure.step`, in the symbolic states `states`.
///
/// When the samplers at the failing step collided with objects that are in the task, the
/// failing operator and its siblings (same schema, same non-placeholder arguments) get a
/// precondition that those objects are no longer where they are now (`not (AtPose o p)`, `not
/// (AtPosition j x)`); siblings may differ in `wildcards` objects (the arms) too, when `confirm`
/// keeps the blocker for that substitution (see `refine/arms.rs`). Objects the
/// operator itself acts on are not blockers of it, and only the
/// objects `confirm` keeps are (it re-tests the step without each, see `blame.rs`). Otherwise,
/// when a hand held something (`hand_preds` atoms true in that state), the failing operator
/// requires it released first; else it is disabled.
#[allow(clippy::too_many_arguments)]
pub(crate) fn learn(
    ground: &mut GroundTask,
    plan: &[u32],
    states: &[Vec<u64>],
    failure: &SkeletonFailure,
    blocker_preds: &[String],
    hand_preds: &[String],
    motion_actions: &[String],
    wildcards: &HashSet<String>,
    confirm: Confirm<'_>,
) -> Learned {
    let (Some(&op), Some(state)) = (plan.get(failure.step), states.get(failure.step)) else {
        return Learned::Nothing;
    };
    let target = ground.ops[op as usize].clone();
    let own: HashSet<u32> = target.args.iter().copied().collect();
    let collided: HashSet<u32> = failure
        .collided
        .keys()
        .filter_map(|n| ground.objects.iter().position(|o| o == n).map(|i| i as u32))
        .filter(|o| !own.contains(o))
        .collect();
    let mut blockers: Vec<u32> = (0..ground.num_fluents as u32)
        .filter(|&a| pddl::state::test(state, a))
        .filter(|&a| {
            let atom = &ground.atoms[a as usize];
            blocker_preds
                .iter()
                .any(|p| p.eq_ignore_ascii_case(&atom.pred))
                && atom.args.first().is_some_and(|o| collided.contains(o))
        })
        .filter(|a| !target.pre_pos.contains(a))
        .collect();
    if !blockers.is_empty() {
        let names = blocker_names(ground, &blockers);
        let confirmed = confirm(&names, &[]);
        blockers.retain(|&a| {
            ground.atoms[a as usize]
                .args
                .first()
                .is_some_and(|&o| confirmed.contains(&ground.objects[o as usize]))
        });
    }
    // A base motion's failure says little about other motions: constrain only the operator.
    let schema = &ground.schema_names[target.schema as usize];
    let generalise = !motion_actions
        .iter()
        .any(|m| m.eq_ignore_ascii_case(schema));
    if !blockers.is_empty() {
        let fixed: Vec<Option<u32>> = target
            .args
            .iter()
            .map(|&g| {
                let name = &ground.objects[g as usize];
                (!optimistic(name) && !wildcards.contains(name)).then_some(g)
            })
            .collect();
        let wild: Vec<bool> = target
            .args
            .iter()
            .map(|&g| wildcards.contains(&ground.objects[g as usize]))
            .collect();
        // Per substitution of wildcard objects (the other arm), the blockers that hold for it.
        let mut for_swap: HashMap<Vec<(u32, u32)>, Vec<u32>> = HashMap::new();
        let mut added = 0;
        for i in 0..ground.ops.len() {
            let o = &ground.ops[i];
            let sibling = if !generalise {
                i == op as usize
            } else {
                o.schema == target.schema
                    && o.args.len() == fixed.len()
                    && o.args
                        .iter()
                        .zip(&fixed)
                        .all(|(a, f)| f.is_none_or(|f| f == *a))
            };
            if !sibling {
                continue;
            }
            let swap: Vec<(u32, u32)> = target
                .args
                .iter()
                .zip(&o.args)
                .zip(&wild)
                .filter(|&((a, b), &w)| w && a != b)
                .map(|((&a, &b), _)| (a, b))
                .collect();
            let mine: Vec<u32> = if swap.is_empty() {
                blockers.clone()
            } else {
                for_swap
                    .entry(swap)
                    .or_insert_with_key(|swap| {
                        let pairs: Vec<(String, String)> = swap
                            .iter()
                            .map(|&(a, b)| {
                                (
                                    ground.objects[a as usize].clone(),
                                    ground.objects[b as usize].clone(),
                                )
                            })
                            .collect();
                        let names = blocker_names(ground, &blockers);
                        let kept = confirm(&names, &pairs);
                        blockers
                            .iter()
                            .copied()
                            .filter(|&a| {
                                ground.atoms[a as usize]
                                    .args
                                    .first()
                                    .is_some_and(|&o| kept.contains(&ground.objects[o as usize]))
                            })
                            .collect()
                    })
                    .clone()
            };
            let o = &mut ground.ops[i];
            for b in mine {
                if !o.pre_neg.contains(&b) && !o.pre_pos.contains(&b) {
                    o.pre_neg.push(b);
                    added += 1;
                }
            }
        }
        if added > 0 {
            return Learned::Blockers(added);
        }
    }
    // Nothing named in the way, but a hand was full: the held object (at its carry pose) may
    // be what failed the step, so the operator waits for the hands to be free first rather
    // than being lost for every state.
    let holding: Vec<u32> = (0..ground.num_fluents as u32)
        .filter(|&a| pddl::state::test(state, a))
        .filter(|&a| {
            hand_preds
                .iter()
                .any(|p| p.eq_ignore_ascii_case(&ground.atoms[a as usize].pred))
        })
        .filter(|a| !target.pre_pos.contains(a) && !target.pre_neg.contains(a))
        .collect();
    if !holding.is_empty() {
        let o = &mut ground.ops[op as usize];
        o.pre_neg.extend(&holding);
        return Learned::Blockers(holding.len());
    }
    if disable(&mut ground.ops[op as usize]) {
        Learned::Disabled
    } else {
        Learned::Nothing
    }
}

/// The objects of blocker atoms, sorted, once each.
fn blocker_names(ground: &GroundTask, blockers: &[u32]) -> Vec<String> {
    let mut names: Vec<String> = blockers
        .iter()
        .filter_map(|&a| ground.atoms[a as usize].args.first())
        .map(|&o| ground.objects[o as usize].clone())
        .collect();
    names.sort();
    names.dedup();
    names
}

/// Makes an operator inapplicable (an atom and its negation as preconditions); false when it
/// already was, or has no atom to use.
pub(crate) fn disable(o: &mut pddl::Op) -> bool {
    let Some(&atom) = o.pre_pos.first().or(o.add.first()).or(o.del.first()) else {
        return false;
    };
    if o.pre_pos.contains(&atom) && o.pre_neg.contains(&atom) {
        return false;
    }
    if !o.pre_pos.contains(&atom) {
        o.pre_pos.push(atom);
    }
    o.pre_neg.push(atom);
    true
}
