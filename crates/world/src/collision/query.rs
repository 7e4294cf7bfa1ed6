//! The compiled checker's queries: placing the robot's parts at a configuration and testing
//! them against the environment (boolean, first hit, or every hit with names).

use nalgebra::Vector3;

use super::env::{max, min, sphere_aabb};
use super::fit::Part;
use super::narrow::{elements_hit, place_part};
use super::{CollisionWorld, Hit, MovingParts, Scratch};
use crate::geometry::{Aabb, Point};
use crate::kinematics::Rt;
use crate::model::LinkId;

impl CollisionWorld {
    /// Places every part at `q`: link transforms, bounds (the elements are placed lazily),
    /// and the moving groups near the robot.
    pub(super) fn prepare(&self, q: &[f64], s: &mut Scratch) {
        s.still = None;
        if s.links.len() < self.fk.link_count() {
            s.links.resize(self.fk.link_count(), Rt::identity());
        }
        let n = self.parts.len() + self.attached.len();
        if s.centers.len() < n {
            s.centers.resize(n, Vector3::zeros());
            s.spheres.resize(n, Vec::new());
            s.obbs.resize(n, Vec::new());
            s.placed.resize(n, false);
        }
        self.fk.compute(q, &Rt::identity(), &mut s.links);
        self.place_bounds(s, None);
    }

    /// The bounds of the parts `only` moves (every part when `None`) from the link transforms,
    /// their elements marked unplaced, and the moving groups those bounds reach.
    pub(super) fn place_bounds(&self, s: &mut Scratch, only: Option<&MovingParts>) {
        // Plain min / max (no branches: parts lie every way of each other), without the
        // NaN handling of `f64::min` (none here: the bounds are finite).
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let robot: &[u16] = only.map_or(&self.all_parts, |m| &m.parts);
        let n = self.parts.len();
        let held = self
            .attached
            .iter()
            .flatten()
            .enumerate()
            .filter(|(_, p)| only.is_none_or(|m| m.links[p.link]))
            .map(|(k, p)| (n + k, p));
        for (i, p) in robot
            .iter()
            .map(|&i| (i as usize, &self.parts[i as usize]))
            .chain(held)
        {
            let c = s.links[p.link].apply(&p.bound.c);
            s.centers[i] = c;
            s.placed[i] = false;
            for k in 0..3 {
                lo[k] = min(lo[k], c[k] - p.bound.r);
                hi[k] = max(hi[k], c[k] + p.bound.r);
            }
        }
        let bounds = Aabb {
            min: Point::from(lo),
            max: Point::from(hi),
        };
        s.groups.clear();
        for (gi, g) in self.groups.iter().enumerate() {
            if !self.ignored[g.body as usize] && g.aabb.intersects(&bounds) {
                s.groups.push(gi as u32);
            }
        }
    }

    /// True when the robot at `q` (or an object it holds) touches the environment.
    pub fn robot_collides(&self, q: &[f64], s: &mut Scratch) -> bool {
        self.prepare(q, s);
        let mut found = false;
        self.visit_env(s, None, &mut |_, _| {
            found = true;
            true
        });
        found
    }

    /// True when the robot at `q` touches the environment or itself (allowed pairs aside):
    /// [`CollisionWorld::robot_collides`] or [`CollisionWorld::self_collides`], with the
    /// forward kinematics and part placement done once for both.
    pub fn robot_or_self_collides(&self, q: &[f64], s: &mut Scratch) -> bool {
        self.prepare(q, s);
        let mut found = false;
        self.visit_env(s, None, &mut |_, _| {
            found = true;
            true
        });
        if !found {
            self.visit_self(s, &self.self_pairs, None, &mut |_, _| {
                found = true;
                true
            });
        }
        found
    }

    /// Every environment hit of the robot at `q`, with names.
    pub fn robot_collisions(&self, q: &[f64], s: &mut Scratch) -> Vec<Hit> {
        self.prepare(q, s);
        let mut raw: Vec<(usize, usize)> = Vec::new();
        self.visit_env(s, None, &mut |part, prim| {
            raw.push((part, prim));
            false
        });
        self.hits_of(raw)
    }

    /// The named hits of raw `(robot part, primitive)` pairs, sorted, without repeats.
    pub(super) fn hits_of(&self, raw: Vec<(usize, usize)>) -> Vec<Hit> {
        let mut hits: Vec<Hit> = raw
            .into_iter()
            .map(|(part, prim)| {
                let p = &self.prims[prim];
                let (name, planning) = &self.names[self.prim_name[prim] as usize];
                let (link, held) = if part < self.parts.len() {
                    (self.parts[part].link, false)
                } else {
                    let arm_part = self.attached.iter().flatten().nth(part - self.parts.len());
                    (arm_part.map_or(0, |p| p.link), true)
                };
                Hit {
                    robot_link: LinkId(link),
                    by_held_object: held,
                    body: p.body as usize,
                    link: LinkId(p.link as usize),
                    name: name.clone(),
                    planning_object: *planning,
                }
            })
            .collect();
        hits.sort();
        hits.dedup();
        hits
    }

    /// Calls `f(part, prim)` for each touching pair until it returns true.
    /// `moving`: the parts that can have moved (the others are skipped: they were checked
    /// where they are); `None` visits every part.
    pub(super) fn visit_env(
        &self,
        s: &mut Scratch,
        moving: Option<&MovingParts>,
        f: &mut dyn FnMut(usize, usize) -> bool,
    ) {
        self.visit_env_where(s, moving, |_| true, f);
    }

    /// [`CollisionWorld::visit_env`] over the primitives `keep` accepts only; `keep` is tested
    /// first, so skipping most of the static grid (the furniture) costs almost nothing. Generic
    /// so that the unfiltered hot path compiles without the test.
    #[inline]
    pub(super) fn visit_env_where(
        &self,
        s: &mut Scratch,
        moving: Option<&MovingParts>,
        keep: impl Fn(usize) -> bool,
        f: &mut dyn FnMut(usize, usize) -> bool,
    ) {
        let n = self.parts.len();
        let robot: &[u16] = moving.map_or(&self.all_parts, |m| &m.parts);
        // Two flat loops, not the chained part iterator: this runs for ≈ 9 parts a check with
        // only a handful of candidates each, so the iterator's state was a good part of it.
        for &i in robot {
            let i = i as usize;
            if self.part_env(s, i, &self.parts[i], &keep, f) {
                return;
            }
        }
        for (k, p) in self.attached.iter().flatten().enumerate() {
            if moving.is_none_or(|m| m.links[p.link]) && self.part_env(s, n + k, p, &keep, f) {
                return;
            }
        }
    }

    /// One part of [`CollisionWorld::visit_env_where`] (scratch slot `i`): true when `f`
    /// asked to stop.
    #[inline(always)]
    fn part_env(
        &self,
        s: &mut Scratch,
        i: usize,
        part: &Part,
        keep: &impl Fn(usize) -> bool,
        f: &mut dyn FnMut(usize, usize) -> bool,
    ) -> bool {
        let Scratch {
            links,
            centers,
            groups,
            spheres,
            obbs,
            placed,
            ..
        } = s;
        let c = centers[i];
        let r = part.bound.r;
        let statics: &[u32] = match self.grids.get(self.part_level[i] as usize) {
            Some(g) => g.candidates(&c),
            None => &self.static_members,
        };
        // The bounding ball against the primitive's box before anything else: most
        // candidates fail it.
        let mut hit = |pi: usize| -> bool {
            if !placed[i] {
                place_part(part, &links[part.link], &mut spheres[i], &mut obbs[i]);
                placed[i] = true;
            }
            elements_hit(&spheres[i], &obbs[i], &self.prims[pi])
        };
        for &pi in statics {
            let prim = &self.prims[pi as usize];
            if keep(pi as usize)
                && sphere_aabb(&c, r, &prim.aabb)
                && !self.ignored[prim.body as usize]
                && hit(pi as usize)
                && f(i, pi as usize)
            {
                return true;
            }
        }
        for &gi in groups.iter() {
            let g = &self.groups[gi as usize];
            if !sphere_aabb(&c, r, &g.aabb) {
                continue;
            }
            for pi in g.start as usize..g.end as usize {
                if keep(pi) && sphere_aabb(&c, r, &self.prims[pi].aabb) && hit(pi) && f(i, pi) {
                    return true;
                }
            }
        }
        false
    }
}
