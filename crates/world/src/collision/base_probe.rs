//! The robot's hits on planning objects only: what a planner blames a rejected sample on.
//!
//! A stance search rejects most of its base draws in collision and reports, for each, the
//! movable and articulated objects touched (the paper's O_c); the furniture it also touches is
//! dropped. Listing every hit and then dropping the furniture spends most of the work on the
//! static grid, so this query tests static primitives only when they belong to a planning
//! object, and gives the same planning hits as [`CollisionWorld::robot_collisions`].

use super::{CollisionWorld, Hit, Scratch};

impl CollisionWorld {
    /// The hits of [`CollisionWorld::robot_collisions`] whose `planning_object` is true, in
    /// the same order, at a fraction of the cost when furniture is in the way.
    pub fn robot_planning_collisions(&self, q: &[f64], s: &mut Scratch) -> Vec<Hit> {
        self.prepare(q, s);
        let planning = |pi: usize| self.names[self.prim_name[pi] as usize].1;
        let mut raw: Vec<(usize, usize)> = Vec::new();
        self.visit_env_where(s, None, planning, &mut |part, prim| {
            raw.push((part, prim));
            false
        });
        self.hits_of(raw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planning_hits_are_the_full_list_without_the_furniture() {
        let scene = super::super::test_kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let world = CollisionWorld::new(&scene, &st).expect("world");
        let mut s = world.scratch();
        let mut q = st.robot.clone();
        let mut seen_planning = 0;
        let mut seen_furniture = 0;
        // A sweep of base positions across the kitchen, so that both doors and counters get hit.
        let mut b = crate::Aabb::empty();
        for i in 0..scene.bodies.len() {
            b = b.merged(&scene.body_aabb(&st, i));
        }
        let n = 30;
        for ix in 0..=n {
            for iy in 0..=n {
                let x = b.min.x + (b.max.x - b.min.x) * ix as f64 / n as f64;
                let y = b.min.y + (b.max.y - b.min.y) * iy as f64 / n as f64;
                scene.robot.set_base(&mut q, x, y, 0.4);
                let full: Vec<Hit> = world
                    .robot_collisions(&q, &mut s)
                    .into_iter()
                    .filter(|h| h.planning_object)
                    .collect();
                let all = world.robot_collisions(&q, &mut s).len();
                seen_planning += full.len();
                seen_furniture += all - full.len();
                assert_eq!(world.robot_planning_collisions(&q, &mut s), full);
            }
        }
        assert!(
            seen_planning > 0 && seen_furniture > 0,
            "{seen_planning} planning hits, {seen_furniture} others"
        );
    }
}
