//! Self pairs proven unable to touch anywhere within the joint limits, so the checker never
//! tests them (a check runs dozens of pair tests; the pairs between links one to three joints
//! apart, like the upper arm and the palm, pass their bounding balls often and never touch).
//!
//! The proof is a branch and bound over the joints on the tree path between the two links
//! (the only joints their relative pose depends on): at the centre of a box of joint values
//! the two parts' elements are at least `m` apart (a lower bound: exact for balls, a
//! separating axis for two boxes), and no point of an element moves by more than
//! `Σ_d w_d W_d` within the box (`w_d` the box's half width in joint `d`, `W_d` the distance
//! from `d`'s axis to the farthest element point it carries, bounded by the link offsets
//! below it: a configuration-independent Lipschitz bound). A box with `m` above that bound
//! is free; otherwise it is split, and a pair is dropped only when every box is proven free
//! within a budget of evaluations. Results are cached per robot geometry.

use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::Mutex;

use nalgebra::Vector3;

use super::fit::Part;
use super::narrow::place_part;
use super::prims::{Obb, Sphere};
use crate::kinematics::{CompiledFk, Rt};
use crate::model::{JointKind, LinkId, Model};

/// Pairs whose links are more joints apart are not tried (the boxes to prove grow fast).
const MAX_FREE: usize = 3;
/// Box evaluations per pair before giving up (and keeping the pair).
const BUDGET: usize = 2000;
/// Distance kept on top of the bound (metres), for rounding.
const MARGIN: f64 = 1e-4;

/// Pairs of part indices.
type Pairs = Vec<(u16, u16)>;

/// Proven pairs per robot geometry (a hash of the parts and the joints).
static CACHE: Mutex<Vec<(u64, Pairs)>> = Mutex::new(Vec::new());

/// The pairs of `candidates` (indices into `parts`) that cannot touch at any configuration
/// within the joint limits.
pub(super) fn never_touching(
    model: &Model,
    fk: &CompiledFk,
    parts: &[Part],
    candidates: &[(u16, u16)],
) -> Vec<(u16, u16)> {
    let key = fingerprint(model, parts, candidates);
    if let Ok(cache) = CACHE.lock()
        && let Some((_, v)) = cache.iter().find(|(k, _)| *k == key)
    {
        return v.clone();
    }
    let mut prover = Prover {
        model,
        parts,
        links: vec![Rt::identity(); fk.link_count()],
        q: model.zero_configuration(),
        buf: [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())],
    };
    let out: Vec<(u16, u16)> = candidates
        .iter()
        .copied()
        .filter(|&(a, b)| prover.apart(a as usize, b as usize))
        .collect();
    if let Ok(mut cache) = CACHE.lock() {
        cache.push((key, out.clone()));
    }
    out
}

fn fingerprint(model: &Model, parts: &[Part], candidates: &[(u16, u16)]) -> u64 {
    let mut h = DefaultHasher::new();
    let mut f = |x: f64| x.to_bits().hash(&mut h);
    for p in parts {
        for s in &p.spheres {
            s.c.iter().chain([&s.r]).for_each(|&x| f(x));
        }
        for o in &p.obbs {
            o.c.iter()
                .chain(o.rot.iter())
                .chain(o.h.iter())
                .for_each(|&x| f(x));
        }
    }
    for j in &model.joints {
        let t = j.parent_from_joint.translation.vector;
        let r = j.parent_from_joint.rotation.coords;
        t.iter()
            .chain(r.iter())
            .chain(j.axis.iter())
            .chain([&j.lower, &j.upper])
            .for_each(|&x| f(x));
        if let Some(m) = j.mimic {
            f(m.multiplier);
            f(m.offset);
        }
    }
    let mut h2 = DefaultHasher::new();
    h.finish().hash(&mut h2);
    for p in parts {
        p.link.hash(&mut h2);
    }
    for j in &model.joints {
        (j.parent.0, j.child.0, j.dof, j.mimic.map(|m| m.master.0)).hash(&mut h2);
        (j.kind as u8).hash(&mut h2);
    }
    candidates.hash(&mut h2);
    h2.finish()
}

struct Prover<'a> {
    model: &'a Model,
    parts: &'a [Part],
    links: Vec<Rt>,
    q: Vec<f64>,
    buf: [(Vec<Sphere>, Vec<Obb>); 2],
}

/// One free degree of freedom of a pair: configuration index, range, Lipschitz weight.
struct Free {
    dof: usize,
    lo: f64,
    hi: f64,
    weight: f64,
}

impl Prover<'_> {
    /// True when parts `a` and `b` are proven apart everywhere within the limits.
    fn apart(&mut self, a: usize, b: usize) -> bool {
        let Some(free) = self.free_dofs(a, b) else {
            return false;
        };
        let zero = self.model.zero_configuration();
        self.q.clone_from(&zero);
        // Only the steps that place the two links.
        let m = self.model;
        let mut chains = m.chain_to(LinkId(self.parts[a].link));
        chains.extend(m.chain_to(LinkId(self.parts[b].link)));
        let mut sub = m.clone();
        sub.topological.retain(|j| chains.contains(j));
        let fk = CompiledFk::new(&sub);
        let mut stack: Vec<Vec<(f64, f64)>> = vec![free.iter().map(|f| (f.lo, f.hi)).collect()];
        let mut evals = 0;
        while let Some(bx) = stack.pop() {
            evals += 1;
            if evals > BUDGET {
                return false;
            }
            for (f, &(lo, hi)) in free.iter().zip(&bx) {
                self.q[f.dof] = 0.5 * (lo + hi);
            }
            let m = self.gap_at(&fk, a, b);
            if m <= MARGIN {
                return false;
            }
            let spread: Vec<f64> = free
                .iter()
                .zip(&bx)
                .map(|(f, &(lo, hi))| 0.5 * (hi - lo) * f.weight)
                .collect();
            if m > spread.iter().sum::<f64>() + MARGIN {
                continue;
            }
            let Some(k) = (0..spread.len()).max_by(|&i, &j| spread[i].total_cmp(&spread[j])) else {
                return false;
            };
            let (lo, hi) = bx[k];
            let mid = 0.5 * (lo + hi);
            let mut left = bx.clone();
            left[k].1 = mid;
            let mut right = bx;
            right[k].0 = mid;
            stack.push(left);
            stack.push(right);
        }
        true
    }

    /// The degrees of freedom the relative pose of parts `a` and `b` depends on (`None` when
    /// more than [`MAX_FREE`], or one without finite limits).
    fn free_dofs(&self, a: usize, b: usize) -> Option<Vec<Free>> {
        let m = self.model;
        let (la, lb) = (self.parts[a].link, self.parts[b].link);
        let (ca, cb) = (m.chain_to(LinkId(la)), m.chain_to(LinkId(lb)));
        let mut free: Vec<Free> = Vec::new();
        for (chain, other, part) in [(&ca, &cb, a), (&cb, &ca, b)] {
            for (pos, &jid) in chain.iter().enumerate() {
                if other.contains(&jid) {
                    continue;
                }
                let j = m.joint(jid);
                let (dof, gain) = match (j.kind, j.dof, j.mimic) {
                    (JointKind::Fixed, _, _) => continue,
                    (_, Some(d), _) => (d, 1.0),
                    (_, None, Some(mm)) => match m.joint(mm.master).dof {
                        Some(d) => (d, mm.multiplier.abs()),
                        None => continue,
                    },
                    _ => continue,
                };
                // The farthest element point from this joint's axis: the offsets of the
                // joints below it on the chain, then the element in its link.
                let below: f64 = chain[pos + 1..].iter().map(|&k| offset_bound(m, k)).sum();
                let p = &self.parts[part];
                let reach = p
                    .spheres
                    .iter()
                    .map(|s| s.c.norm() + s.r)
                    .chain(p.obbs.iter().map(|o| o.c.norm() + o.h.norm()))
                    .fold(0.0, f64::max);
                let arm = match j.kind {
                    JointKind::Prismatic => 1.0,
                    _ => below + reach,
                };
                let master = m.joint(m.dofs[dof]);
                let (lo, hi) = if master.kind == JointKind::Continuous {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                } else {
                    (master.lower, master.upper)
                };
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return None;
                }
                match free.iter_mut().find(|f| f.dof == dof) {
                    Some(f) => f.weight += gain * arm,
                    None => free.push(Free {
                        dof,
                        lo,
                        hi,
                        weight: gain * arm,
                    }),
                }
            }
        }
        (free.len() <= MAX_FREE && free.iter().all(|f| f.weight.is_finite())).then_some(free)
    }

    /// A lower bound of the distance between the elements of parts `a` and `b` at `self.q`
    /// (at most 0 when they touch).
    fn gap_at(&mut self, fk: &CompiledFk, a: usize, b: usize) -> f64 {
        fk.compute(&self.q, &Rt::identity(), &mut self.links);
        let [(sa, oa), (sb, ob)] = &mut self.buf;
        let (pa, pb) = (&self.parts[a], &self.parts[b]);
        place_part(pa, &self.links[pa.link], sa, oa);
        place_part(pb, &self.links[pb.link], sb, ob);
        let mut m = f64::INFINITY;
        for x in sa.iter() {
            m = m.min(sb.iter().map(|y| ball_gap(x, y)).fold(m, f64::min));
            m = m.min(ob.iter().map(|y| ball_box_gap(x, y)).fold(m, f64::min));
        }
        for x in oa.iter() {
            m = m.min(sb.iter().map(|y| ball_box_gap(y, x)).fold(m, f64::min));
            m = m.min(ob.iter().map(|y| box_gap(x, y)).fold(m, f64::min));
        }
        m
    }
}

/// How far joint `j` can put its child link's origin from its parent link's (a prismatic
/// joint adds its travel; infinite when that is unbounded).
pub(super) fn offset_bound(model: &Model, j: crate::model::JointId) -> f64 {
    let j = model.joint(j);
    let t = j.parent_from_joint.translation.vector.norm();
    if j.kind == JointKind::Prismatic {
        let travel = j.lower.abs().max(j.upper.abs());
        if travel.is_finite() {
            t + travel
        } else {
            f64::INFINITY
        }
    } else {
        t
    }
}

fn ball_gap(a: &Sphere, b: &Sphere) -> f64 {
    (a.c - b.c).norm() - a.r - b.r
}

fn ball_box_gap(s: &Sphere, o: &Obb) -> f64 {
    let d = o.rot.tr_mul(&(s.c - o.c));
    let out = Vector3::from_fn(|i, _| (d[i].abs() - o.h[i]).max(0.0));
    out.norm() - s.r
}

/// The largest gap between the boxes' projections on the separating-axis candidates (a
/// lower bound of their distance; at most 0 exactly when they overlap).
fn box_gap(a: &Obb, b: &Obb) -> f64 {
    let t = b.c - a.c;
    let axes = (0..3)
        .map(|i| a.rot.column(i).into_owned())
        .chain((0..3).map(|j| b.rot.column(j).into_owned()))
        .chain((0..9).map(|k| {
            a.rot
                .column(k / 3)
                .into_owned()
                .cross(&b.rot.column(k % 3).into_owned())
        }));
    let mut best = f64::NEG_INFINITY;
    for n in axes {
        let len = n.norm();
        if len < 1e-9 {
            continue;
        }
        let n = n / len;
        let ra: f64 = (0..3).map(|i| a.h[i] * a.rot.column(i).dot(&n).abs()).sum();
        let rb: f64 = (0..3).map(|i| b.h[i] * b.rot.column(i).dot(&n).abs()).sum();
        best = best.max(t.dot(&n).abs() - ra - rb);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::super::CollisionWorld;
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::super::test_kitchen as kitchen;

    #[test]
    fn box_gap_is_the_distance_of_axis_aligned_boxes() {
        let b = |x: f64| Obb {
            c: Vector3::new(x, 0.0, 0.0),
            rot: nalgebra::Matrix3::identity(),
            h: Vector3::new(0.5, 0.5, 0.5),
        };
        assert!((box_gap(&b(0.0), &b(1.3)) - 0.3).abs() < 1e-12);
        assert!(box_gap(&b(0.0), &b(0.9)) <= 0.0);
    }

    /// No pair the proof dropped touches at any of many configurations drawn within the
    /// limits (every joint of the robot), while pairs that do touch there were kept.
    #[test]
    fn dropped_self_pairs_never_touch() {
        let scene = kitchen();
        let st = scene.state("easy-dual", None).expect("state");
        let cw = CollisionWorld::new(&scene, &st).expect("compile");
        let m = &scene.robot.model;
        let dropped = cw.proven_apart.clone();
        for &(a, b) in &dropped {
            let (la, lb) = (cw.parts[a as usize].link, cw.parts[b as usize].link);
            println!("dropped: {} - {}", m.links[la].name, m.links[lb].name);
        }
        assert!(dropped.len() >= 10, "only {} pairs dropped", dropped.len());
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut s = cw.scratch();
        let mut touching_kept = 0;
        for _ in 0..30_000 {
            let q: Vec<f64> = m
                .dofs
                .iter()
                .map(|&j| {
                    let j = m.joint(j);
                    if j.kind == JointKind::Continuous || !j.lower.is_finite() {
                        rng.random_range(-4.0..4.0)
                    } else {
                        rng.random_range(j.lower..=j.upper)
                    }
                })
                .collect();
            cw.prepare(&q, &mut s);
            for &(a, b) in &dropped {
                let (pa, pb) = (&cw.parts[a as usize], &cw.parts[b as usize]);
                assert!(
                    !cw.parts_touch(&mut s, a as usize, pa, b as usize, pb),
                    "{} and {} touch at {q:?}",
                    m.links[pa.link].name,
                    m.links[pb.link].name
                );
            }
            touching_kept += cw
                .self_pairs
                .iter()
                .filter(|p| {
                    let (pa, pb) = (&cw.parts[p.a as usize], &cw.parts[p.b as usize]);
                    cw.parts_touch(&mut s, p.a as usize, pa, p.b as usize, pb)
                })
                .count();
        }
        assert!(touching_kept > 100, "the kept pairs hardly ever touch");
    }
}
