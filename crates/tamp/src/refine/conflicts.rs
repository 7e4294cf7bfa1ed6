//! What a collision-only failure of a fluent sampler or test rests on.
//!
//! A fluent stream looks at the whole state before its step, so by default its failure rests
//! on every earlier choice, and the search backtracks over each of them in turn. When every
//! call failed on collisions with named objects, only the choices that put those objects
//! where they are can change the outcome: the place an earlier step set one down, the angle
//! a door was pulled to, and the grasps of whatever the hands hold (a held object's
//! collisions are named after what it hits). The robot's own configuration is not among
//! them: every kitchen motion starts from the arms' carry configuration at a base given as
//! an input (see the kitchen's `digest`). Re-sampling anything else re-runs the same dry
//! searches against the same obstacles: a pepper shaker set down next to the lid blocked
//! every stance for picking the lid, and the search tried every other stance and base motion
//! for setting the shaker down (four states, 200 samples) before it tried another place.

use std::collections::BTreeSet;

use pddl::GroundTask;

use super::Refiner;
use super::search::{Conflict, Search};
use crate::samplers::{Samplers, StreamFailure};

impl<S: Samplers> Refiner<'_, S> {
    /// The part of a fluent failure's conflict that comes from the state before step `at`,
    /// for the agenda position `k`: the bindings behind the objects `failures` name when
    /// each of them names some (`Settings::collision_conflicts`), else every binding before
    /// `k`; `produced`: the sampler gave candidates (a sampler that gave none and said
    /// nothing, stopped by a budget, explains nothing).
    pub(super) fn state_conflict(
        &self,
        ground: &GroundTask,
        search: &Search<'_, S::State>,
        failures: &[StreamFailure],
        produced: bool,
        at: usize,
        k: usize,
    ) -> Conflict {
        let unexplained = failures.iter().any(|f| f.collided.is_empty());
        if !self.settings.collision_conflicts || unexplained || (failures.is_empty() && !produced) {
            return search.binds_before(k);
        }
        let names: BTreeSet<&str> = failures
            .iter()
            .flat_map(|f| f.collided.keys().map(String::as_str))
            .collect();
        self.behind(ground, search, &names, at)
    }

    /// The same for a test that failed on collisions with `names`.
    pub(super) fn test_conflict(
        &self,
        ground: &GroundTask,
        search: &Search<'_, S::State>,
        names: &[String],
        at: usize,
        k: usize,
    ) -> Conflict {
        if !self.settings.collision_conflicts || names.is_empty() {
            return search.binds_before(k);
        }
        let names: BTreeSet<&str> = names.iter().map(String::as_str).collect();
        self.behind(ground, search, &names, at)
    }

    /// Agenda positions of the bindings behind the values the state before step `at` holds
    /// for `names`: the value arguments (pose, position) of the last earlier step that sets
    /// one of theirs and of every value-setting step after it (a pot set down later carries
    /// the lid that was put on it), and every grasp taken before `at`. When some name is set
    /// by no earlier step it may still have moved, riding on something the skeleton moves:
    /// then every value-setting step before `at` counts.
    fn behind(
        &self,
        ground: &GroundTask,
        search: &Search<'_, S::State>,
        names: &BTreeSet<&str>,
        at: usize,
    ) -> Conflict {
        let s = self.settings;
        let is_value = |p: &str| s.blocker_fluents.iter().any(|f| f == p);
        let is_hand = |p: &str| s.hand_fluents.iter().any(|f| f == p);
        let prefix = &search.plan[..at.min(search.plan.len())];
        let mut conflict = Conflict::new();
        let bound = |conflict: &mut Conflict, args: &[u32]| {
            for &g in args {
                let id = self.opt.id(&ground.objects[g as usize]);
                if let Some(&p) = id.and_then(|id| search.bound_at.get(&id)) {
                    conflict.insert(p);
                }
            }
        };
        // Per step, its value atoms' arguments; grasps go in at once.
        let mut values: Vec<Vec<&[u32]>> = Vec::with_capacity(prefix.len());
        for &op in prefix {
            let mut v = Vec::new();
            for &a in &ground.ops[op as usize].add {
                let atom = &ground.atoms[a as usize];
                if is_hand(&atom.pred) {
                    bound(&mut conflict, &atom.args);
                } else if is_value(&atom.pred) {
                    v.push(atom.args.as_slice());
                }
            }
            values.push(v);
        }
        let mut from = prefix.len();
        for name in names {
            let last = values.iter().rposition(|v| {
                v.iter()
                    .any(|args| args.iter().any(|&g| ground.objects[g as usize] == *name))
            });
            from = from.min(last.unwrap_or(0));
        }
        for v in &values[from..] {
            for args in v {
                bound(&mut conflict, args);
            }
        }
        conflict
    }
}
