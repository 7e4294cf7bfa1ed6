//! Self-collision: robot part pairs that are not allowed, and held objects against the robot.

use super::fit::Part;
use super::narrow::{ball_reaches, elements_touch, place_part};
use super::prims::{Sphere, sphere_sphere};
use super::{CollisionWorld, Scratch};
use crate::model::LinkId;
use crate::scene::Scene;

/// A pair of robot parts to test, with the sum of their bounding radii (the pair loops run on
/// every check: the radii are not looked up per pair).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pair {
    pub a: u16,
    pub b: u16,
    pub reach: f64,
    /// `reach` squared, kept so the pair loop does not square it on every check.
    pub reach2: f64,
}

impl CollisionWorld {
    /// True when two robot links (or a held object and the robot) touch, allowed pairs aside.
    pub fn self_collides(&self, q: &[f64], s: &mut Scratch) -> bool {
        self.prepare(q, s);
        let mut found = false;
        self.visit_self(s, &self.self_pairs, None, &mut |_, _| {
            found = true;
            true
        });
        found
    }

    /// The robot link pairs in self-collision at `q` (a held object is reported as its tool link).
    pub fn self_collisions(&self, q: &[f64], s: &mut Scratch) -> Vec<(LinkId, LinkId)> {
        self.prepare(q, s);
        let mut out = Vec::new();
        self.visit_self(s, &self.self_pairs, None, &mut |a, b| {
            out.push((LinkId(a), LinkId(b)));
            false
        });
        out
    }

    /// Tests `pairs` of robot parts, then held objects against the robot (when `moving` is
    /// given, only pairs of which a part can have moved).
    pub(super) fn visit_self(
        &self,
        s: &mut Scratch,
        pairs: &[Pair],
        moving: Option<&[bool]>,
        f: &mut dyn FnMut(usize, usize) -> bool,
    ) {
        if !self.visit_pairs(s, pairs, f) {
            self.visit_held(s, moving, f);
        }
    }

    /// Tests `pairs` of robot parts; true when `f` asked to stop.
    pub(super) fn visit_pairs(
        &self,
        s: &mut Scratch,
        pairs: &[Pair],
        f: &mut dyn FnMut(usize, usize) -> bool,
    ) -> bool {
        for p in pairs {
            let (a, b) = (p.a as usize, p.b as usize);
            // The bounding balls here, not behind a call: most pairs are far apart.
            if (s.centers[a] - s.centers[b]).norm_squared() > p.reach2 {
                continue;
            }
            if self.pair_touches(s, p) && f(self.parts[a].link, self.parts[b].link) {
                return true;
            }
        }
        false
    }

    /// The elements of a pair of robot parts whose bounding balls overlap touch.
    pub(super) fn pair_touches(&self, s: &mut Scratch, p: &Pair) -> bool {
        let (a, b) = (p.a as usize, p.b as usize);
        let (pa, pb) = (&self.parts[a], &self.parts[b]);
        let ba = Sphere {
            c: s.centers[a],
            r: pa.bound.r,
        };
        let bb = Sphere {
            c: s.centers[b],
            r: pb.bound.r,
        };
        self.elements_near(s, (a, pa, &ba), (b, pb, &bb))
    }

    /// Tests held objects against the robot and each other (when `moving` is given, only
    /// pairs of which a part can have moved); true when `f` asked to stop.
    pub(super) fn visit_held(
        &self,
        s: &mut Scratch,
        moving: Option<&[bool]>,
        f: &mut dyn FnMut(usize, usize) -> bool,
    ) -> bool {
        let still = |link: usize| moving.is_some_and(|m| !m[link]);
        let n = self.parts.len();
        let mut k = n;
        for (arm, held) in self.attached.iter().enumerate() {
            let Some(h) = held else { continue };
            for (pi, p) in self.parts.iter().enumerate() {
                if self.hand_parts[arm][pi] || (still(h.link) && still(p.link)) {
                    continue;
                }
                if self.parts_touch(s, k, h, pi, p) && f(h.link, p.link) {
                    return true;
                }
            }
            let mut k2 = n;
            for (arm2, other) in self.attached.iter().enumerate() {
                if let Some(o) = other {
                    if arm2 > arm
                        && !(still(h.link) && still(o.link))
                        && self.parts_touch(s, k, h, k2, o)
                        && f(h.link, o.link)
                    {
                        return true;
                    }
                    k2 += 1;
                }
            }
            k += 1;
        }
        false
    }

    /// Two parts touch (their bounding balls first).
    pub(super) fn parts_touch(
        &self,
        s: &mut Scratch,
        ia: usize,
        a: &Part,
        ib: usize,
        b: &Part,
    ) -> bool {
        let ca = Sphere {
            c: s.centers[ia],
            r: a.bound.r,
        };
        let cb = Sphere {
            c: s.centers[ib],
            r: b.bound.r,
        };
        sphere_sphere(&ca, &cb) && self.elements_near(s, (ia, a, &ca), (ib, b, &cb))
    }

    /// The elements of two parts whose bounding balls (`bound_a`, `bound_b`, placed) overlap
    /// touch; places the parts' elements when they are not yet.
    fn elements_near(
        &self,
        s: &mut Scratch,
        (ia, a, bound_a): (usize, &Part, &Sphere),
        (ib, b, bound_b): (usize, &Part, &Sphere),
    ) -> bool {
        // One part's elements against the other's bounding ball first: most pairs whose balls
        // overlap end there (an arm link over the base's box), without placing the other part.
        // The one placed already (a still part) or with fewer elements goes first.
        let size = |p: &Part| p.spheres.len() + p.obbs.len();
        let a_first =
            s.placed[ia] && !s.placed[ib] || s.placed[ia] == s.placed[ib] && size(a) <= size(b);
        let (first, fp, other_bound) = if a_first {
            (ia, a, bound_b)
        } else {
            (ib, b, bound_a)
        };
        if !s.placed[first] {
            place_part(
                fp,
                &s.links[fp.link],
                &mut s.spheres[first],
                &mut s.obbs[first],
            );
            s.placed[first] = true;
        }
        if !ball_reaches(other_bound, &s.spheres[first], &s.obbs[first]) {
            return false;
        }
        for (i, p) in [(ia, a), (ib, b)] {
            if !s.placed[i] {
                place_part(p, &s.links[p.link], &mut s.spheres[i], &mut s.obbs[i]);
                s.placed[i] = true;
            }
        }
        elements_touch(
            (&s.spheres[ia], &s.obbs[ia], bound_a),
            (&s.spheres[ib], &s.obbs[ib], bound_b),
        )
    }

    #[allow(clippy::needless_range_loop)] // an adjacency matrix reads best indexed
    pub(super) fn compute_self_pairs(&mut self, scene: &Scene) {
        let model = &scene.robot.model;
        let n = self.parts.len();
        let part_of_link: Vec<Option<usize>> = {
            let mut v = vec![None; model.links.len()];
            for (i, p) in self.parts.iter().enumerate() {
                v[p.link] = Some(i);
            }
            v
        };
        let mut allowed = vec![vec![false; n]; n];
        // Adjacent: a part and its nearest ancestor with geometry.
        for (i, p) in self.parts.iter().enumerate() {
            let mut at = LinkId(p.link);
            while let Some(j) = model.link(at).parent_joint {
                at = model.joint(j).parent;
                if let Some(k) = part_of_link[at.0] {
                    allowed[i][k] = true;
                    allowed[k][i] = true;
                    break;
                }
            }
        }
        for (a, b) in &scene.robot.allowed_extra {
            if let (Some(i), Some(k)) = (part_of_link[a.0], part_of_link[b.0]) {
                allowed[i][k] = true;
                allowed[k][i] = true;
            }
        }
        let mut s = self.scratch();
        let zero = model.zero_configuration();
        // Tucked with the torso raised: pairs that touch only because the torso is low are
        // real collisions (a tucked hand in the base), not neighbours.
        let mut tucked = scene.robot.tucked_configuration();
        let torso = model.joint(model.dofs[scene.robot.torso_dof]);
        if let Some(t) = tucked.get_mut(scene.robot.torso_dof) {
            *t = torso.upper;
        }
        for q in [&zero, &tucked] {
            self.prepare(q, &mut s);
            for i in 0..n {
                for k in i + 1..n {
                    if !allowed[i][k]
                        && self.parts_touch(&mut s, i, &self.parts[i], k, &self.parts[k])
                    {
                        allowed[i][k] = true;
                        allowed[k][i] = true;
                    }
                }
            }
        }
        let candidates: Vec<(u16, u16)> = (0..n)
            .flat_map(|i| (i + 1..n).map(move |k| (i, k)))
            .filter(|&(i, k)| !allowed[i][k])
            .map(|(i, k)| (i as u16, k as u16))
            .collect();
        self.proven_apart =
            super::self_prune::never_touching(model, &self.fk, &self.parts, &candidates);
        self.self_pairs.clear();
        self.allowed.clear();
        for i in 0..n {
            for k in i + 1..n {
                if allowed[i][k] {
                    self.allowed
                        .push((LinkId(self.parts[i].link), LinkId(self.parts[k].link)));
                } else if !self.proven_apart.contains(&(i as u16, k as u16)) {
                    let reach = self.parts[i].bound.r + self.parts[k].bound.r;
                    self.self_pairs.push(Pair {
                        a: i as u16,
                        b: k as u16,
                        reach,
                        reach2: reach * reach,
                    });
                }
            }
        }
    }
}
