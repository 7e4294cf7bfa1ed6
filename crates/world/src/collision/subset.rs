//! Checks for planning in a sub-space: when only some joints move (one arm, say), the parts
//! they do not move keep the contacts they had, so a planner that has checked its start
//! configuration in full tests only the parts that move, against the environment and the
//! rest of the robot.
//!
//! The still parts do not even need placing again: the scratch keeps their link transforms,
//! bounds and placed balls and boxes from the last full placement, and a check of the moving
//! parts evaluates only the kinematic steps below the moving joints — as long as the joints
//! that do not move hold the values they had then (compared on every call) and the checker
//! has not changed what the hands hold since.

use std::sync::atomic::{AtomicU64, Ordering};

use super::self_check::Pair;
use super::still_pairs::StillPairs;
use super::{CollisionWorld, Scratch};
use crate::kinematics::CompiledFk;
use crate::model::LinkId;
use crate::scene::Scene;

/// Source of ids that tell a scratch's cached still parts whose they are.
pub(super) static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// Which robot parts a set of joints moves, and the self-collision pairs that involve them.
#[derive(Debug, Clone)]
pub struct MovingParts {
    dofs: Vec<usize>,
    /// Per robot link: moved by one of `dofs` (directly or through a joint mimicking one).
    pub(super) links: Vec<bool>,
    /// The robot parts of those links.
    pub(super) parts: Vec<u16>,
    pairs: Vec<Pair>,
    /// The forward kinematics of the moving links alone.
    fk: CompiledFk,
    /// Configuration indices of the joints that do not move the parts.
    still_dofs: Vec<usize>,
    /// `pairs` of two moving parts.
    both: Vec<Pair>,
    /// The other `pairs` (a moving part, a still one), laid out for one pass per moving part.
    against: StillPairs,
    /// Unique to this set (clones share it), for the scratch's cache.
    id: u64,
}

impl PartialEq for MovingParts {
    fn eq(&self, o: &MovingParts) -> bool {
        self.dofs == o.dofs && self.links == o.links && self.pairs == o.pairs
    }
}

impl Eq for MovingParts {}

impl MovingParts {
    /// The configuration indices this was computed for.
    pub fn dofs(&self) -> &[usize] {
        &self.dofs
    }
}

impl CollisionWorld {
    /// The parts that configuration indices `dofs` move (a link moves when one of them, or a
    /// joint mimicking one, is on its chain from the root; a held object moves with its hand's
    /// tool link).
    pub fn moving_parts(&self, scene: &Scene, dofs: &[usize]) -> MovingParts {
        let model = &scene.robot.model;
        let driven = |j: &crate::model::Joint| {
            j.dof.is_some_and(|d| dofs.contains(&d))
                || j.mimic
                    .is_some_and(|m| model.joint(m.master).dof.is_some_and(|d| dofs.contains(&d)))
        };
        let links: Vec<bool> = (0..model.links.len())
            .map(|l| {
                model
                    .chain_to(LinkId(l))
                    .iter()
                    .any(|&j| driven(model.joint(j)))
            })
            .collect();
        let pairs: Vec<Pair> = self
            .self_pairs
            .iter()
            .copied()
            .filter(|p| {
                links[self.parts[p.a as usize].link] || links[self.parts[p.b as usize].link]
            })
            .collect();
        let moves = |p: u16| links[self.parts[p as usize].link];
        let both = pairs
            .iter()
            .copied()
            .filter(|p| moves(p.a) && moves(p.b))
            .collect();
        let moving: Vec<u16> = (0..self.parts.len() as u16).filter(|&p| moves(p)).collect();
        let against: Vec<Pair> = pairs
            .iter()
            .filter(|p| moves(p.a) != moves(p.b))
            .map(|p| {
                let (m, st) = if moves(p.a) { (p.a, p.b) } else { (p.b, p.a) };
                Pair { a: m, b: st, ..*p }
            })
            .collect();
        // The same program with only the steps that place moving links: their parents are
        // either moving too (placed earlier in topological order) or still (cached).
        let mut sub = model.clone();
        sub.topological.retain(|&j| links[model.joint(j).child.0]);
        let still_dofs = (0..model.dofs.len())
            .filter(|d| !dofs.contains(d))
            .collect();
        MovingParts {
            dofs: dofs.to_vec(),
            links,
            parts: moving,
            pairs,
            fk: CompiledFk::new(&sub),
            still_dofs,
            both,
            against: StillPairs::new(&against),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        }
    }

    /// [`CollisionWorld::robot_or_self_collides`] for the parts in `moving` only: the same
    /// answer whenever the robot was collision-free with those joints somewhere else (the
    /// other parts have not moved since).
    pub fn moving_collides(&self, q: &[f64], s: &mut Scratch, moving: &MovingParts) -> bool {
        self.prepare_moving(q, s, moving);
        let mut found = false;
        self.visit_env(s, Some(moving), &mut |_, _| {
            found = true;
            true
        });
        if !found {
            found = self.moving_self_collides(s, moving);
        }
        found
    }

    /// The self pairs of `moving` (moving parts against each other, against the still parts
    /// whose bounding balls they reach, then held objects).
    fn moving_self_collides(&self, s: &mut Scratch, moving: &MovingParts) -> bool {
        let mut stop = |_: usize, _: usize| true;
        if self.visit_pairs(s, &moving.both, &mut stop) {
            return true;
        }
        moving.against.visit_near(s, |s, p| self.pair_touches(s, p))
            || self.visit_held(s, Some(&moving.links), &mut stop)
    }

    /// Places the moving parts at `q`, the still ones from the scratch's cache when it holds
    /// them for these parts at the same still joint values (else everything, cached after).
    fn prepare_moving(&self, q: &[f64], s: &mut Scratch, moving: &MovingParts) {
        let key = (self.generation, moving.id);
        let cached = s.still == Some(key)
            && moving
                .still_dofs
                .iter()
                .all(|&d| q.get(d) == s.still_q.get(d));
        if cached {
            moving
                .fk
                .compute(q, &crate::kinematics::Rt::identity(), &mut s.links);
        } else {
            self.prepare(q, s);
            s.still = Some(key);
            s.still_q.clear();
            s.still_q.extend_from_slice(q);
            moving.against.fill(&s.centers, &mut s.still_centres);
        }
        self.place_bounds(s, Some(moving));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose;
    use nalgebra::{Translation3, UnitQuaternion};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::super::test_kitchen as kitchen;

    /// `q` with the values of `dofs` drawn within their limits.
    fn draw(scene: &Scene, q: &[f64], dofs: &[usize], rng: &mut ChaCha8Rng) -> Vec<f64> {
        let m = &scene.robot.model;
        let mut out = q.to_vec();
        for &d in dofs {
            let j = m.joint(m.dofs[d]);
            out[d] = if j.lower.is_finite() {
                rng.random_range(j.lower..=j.upper)
            } else {
                rng.random_range(-3.0..3.0)
            };
        }
        out
    }

    /// `q` with `dofs` (and, when `base`, the base and torso in front of the counters) drawn
    /// until the robot is free in full in every world of `worlds`.
    fn free_near(
        scene: &Scene,
        q: &[f64],
        dofs: &[usize],
        base: bool,
        worlds: &[&CollisionWorld],
        rng: &mut ChaCha8Rng,
    ) -> Vec<f64> {
        for _ in 0..20_000 {
            let mut q = draw(scene, q, dofs, rng);
            if base {
                let (x, y) = (rng.random_range(1.2..2.0), rng.random_range(4.6..9.0));
                scene
                    .robot
                    .set_base(&mut q, x, y, rng.random_range(-3.0..3.0));
                q[scene.robot.torso_dof] = rng.random_range(0.0..0.3);
            }
            if worlds
                .iter()
                .all(|w| !w.robot_or_self_collides(&q, &mut w.scratch()))
            {
                return q;
            }
        }
        panic!("no free configuration found");
    }

    /// The cached moving-parts check must give the full check's answer for every
    /// configuration that differs from a free start in the moving joints only: in a world
    /// whose other hand holds something after a cache was filled in one where it does not,
    /// after the still joints changed under a cache (the base, the other arm), and after full
    /// queries on the same scratch.
    #[test]
    fn cached_moving_check_agrees_with_the_full_check() {
        let scene = kitchen();
        let st = scene.state("easy-dual", Some(3)).expect("state");
        let cw = CollisionWorld::new(&scene, &st).expect("compile");
        let mut held = st.clone();
        let grasp = Pose::from_parts(
            Translation3::new(0.0, 0.0, -0.1),
            UnitQuaternion::identity(),
        );
        scene
            .attach_with(&mut held, "right", "salt-shaker", grasp)
            .expect("attach");
        let mut cw_held = cw.clone();
        cw_held.sync(&scene, &held);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (left, right) = (
            scene.robot.arms[0].dofs.clone(),
            scene.robot.arms[1].dofs.clone(),
        );
        let moving = cw.moving_parts(&scene, &left);
        let (mut s, mut reference) = (cw.scratch(), cw.scratch());
        // (free, blocked) per phase.
        let mut counts = Vec::new();
        let mut agree = |w: &CollisionWorld, start: &[f64], s: &mut Scratch, n: usize| {
            assert!(!w.moving_collides(start, s, &moving));
            let (mut free, mut blocked) = (0, 0);
            for k in 0..n {
                let q = draw(&scene, start, &left, &mut rng);
                let full = w.robot_or_self_collides(&q, &mut reference);
                assert_eq!(full, w.moving_collides(&q, s, &moving), "{q:?}");
                if k % 100 == 50 {
                    // A full query on the same scratch drops the cache.
                    assert_eq!(full, w.robot_or_self_collides(&q, s));
                }
                if full {
                    blocked += 1;
                } else {
                    free += 1;
                }
            }
            counts.push((free, blocked));
        };
        // The right arm ahead, turned in front of the left one, which can reach its shaker.
        let mut ahead = st.robot.clone();
        for &d in &right {
            ahead[d] = 0.0;
        }
        ahead[right[0]] = 0.5;
        let mut pick = ChaCha8Rng::seed_from_u64(4);
        let start = free_near(&scene, &ahead, &left, true, &[&cw, &cw_held], &mut pick);
        // Left arm configurations that touch only the shaker: the one difference of the worlds.
        let touching: Vec<Vec<f64>> = (0..20_000)
            .map(|_| draw(&scene, &start, &left, &mut pick))
            .filter(|q| {
                cw_held.robot_or_self_collides(q, &mut cw.scratch())
                    && !cw.robot_or_self_collides(q, &mut cw.scratch())
            })
            .take(5)
            .collect();
        assert!(!touching.is_empty());
        agree(&cw, &start, &mut s, 300);
        for q in &touching {
            assert!(cw_held.moving_collides(q, &mut s, &moving), "{q:?}");
        }
        agree(&cw_held, &start, &mut s, 300);
        let mut start = start;
        for round in 0..4 {
            // Only the base and torso change, or only the other arm.
            let dofs: &[usize] = if round % 2 == 0 { &[] } else { &right };
            start = free_near(&scene, &start, dofs, round % 2 == 0, &[&cw], &mut pick);
            agree(&cw, &start, &mut s, 150);
        }
        assert!(
            counts.iter().all(|&(f, b)| f > 10 && b > 10),
            "(free, blocked) per phase: {counts:?}"
        );
    }
}
