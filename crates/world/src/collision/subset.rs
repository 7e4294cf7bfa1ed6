//! Checks for planning in a sub-space: when only some joints move (one arm, say), the parts
//! they do not move keep the contacts they had, so a planner that has checked its start
//! configuration in full tests only the parts that move, against the environment and the
//! rest of the robot.

use super::{CollisionWorld, Scratch};
use crate::model::LinkId;
use crate::scene::Scene;

/// Which robot parts a set of joints moves, and the self-collision pairs that involve them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MovingParts {
    dofs: Vec<usize>,
    /// Per robot link: moved by one of `dofs`.
    links: Vec<bool>,
    pairs: Vec<(u16, u16)>,
}

impl MovingParts {
    /// The configuration indices this was computed for.
    pub fn dofs(&self) -> &[usize] {
        &self.dofs
    }
}

impl CollisionWorld {
    /// The parts that configuration indices `dofs` move (a link moves when one of them is on
    /// its chain from the root; a held object moves with its hand's tool link).
    pub fn moving_parts(&self, scene: &Scene, dofs: &[usize]) -> MovingParts {
        let model = &scene.robot.model;
        let joints: Vec<_> = dofs
            .iter()
            .filter_map(|&d| model.dofs.get(d).copied())
            .collect();
        let links: Vec<bool> = (0..model.links.len())
            .map(|l| model.chain_to(LinkId(l)).iter().any(|j| joints.contains(j)))
            .collect();
        let pairs = self
            .self_pairs
            .iter()
            .copied()
            .filter(|&(a, b)| {
                links[self.parts[a as usize].link] || links[self.parts[b as usize].link]
            })
            .collect();
        MovingParts {
            dofs: dofs.to_vec(),
            links,
            pairs,
        }
    }

    /// [`CollisionWorld::robot_or_self_collides`] for the parts in `moving` only: the same
    /// answer whenever the robot was collision-free with those joints somewhere else (the
    /// other parts have not moved since).
    pub fn moving_collides(&self, q: &[f64], s: &mut Scratch, moving: &MovingParts) -> bool {
        self.prepare(q, s);
        let mut found = false;
        self.visit_env(s, Some(&moving.links), &mut |_, _| {
            found = true;
            true
        });
        if !found {
            self.visit_self(s, &moving.pairs, Some(&moving.links), &mut |_, _| {
                found = true;
                true
            });
        }
        found
    }
}
