//! The self pairs of moving parts against still ones, laid out for a branch-free pass.
//!
//! A check of the moving parts tests each of them against the bounding balls of the still parts
//! it may touch: about 130 pairs for a PR2 arm, nearly all far apart, on every check. The still
//! parts' centres do not change while the scratch's cache holds them, so they are copied once
//! per cache fill into flat coordinate lists (one per axis, padded to whole lanes), and a check
//! runs one pass per moving part over its partners without a branch per pair; the compiler packs
//! it into SIMD registers. Only a moving part with some partner's ball within reach goes on to
//! the pairs one by one (and their elements).

use nalgebra::Vector3;

use super::Scratch;
use super::self_check::Pair;

/// Pairs per pass step; the lists of each moving part are padded to a multiple of it.
const LANES: usize = 4;

/// The (moving part, still part) pairs of a [`super::MovingParts`], grouped by moving part.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct StillPairs {
    /// (moving part, start, end) into the slot lists, one per moving part with partners;
    /// `start` and `end` are multiples of [`LANES`].
    runs: Vec<(u16, u32, u32)>,
    /// The pair in each slot; padding slots repeat the run's last pair (never tested: their
    /// squared reach is negative).
    pairs: Vec<Pair>,
    /// Squared sum of the two bounding radii per slot; -1 for padding (no distance is below).
    reach2: Vec<f64>,
}

/// The still partners' bounding-ball centres, slot by slot, one list per axis (in the scratch).
pub(super) type Centres = [Vec<f64>; 3];

impl StillPairs {
    /// Groups `pairs` (each `a` a moving part, `b` a still one) by moving part, in the order of
    /// their first appearance.
    pub fn new(pairs: &[Pair]) -> StillPairs {
        let mut order: Vec<u16> = Vec::new();
        for p in pairs {
            if !order.contains(&p.a) {
                order.push(p.a);
            }
        }
        let mut out = StillPairs::default();
        for m in order {
            let start = out.pairs.len();
            for p in pairs.iter().filter(|p| p.a == m) {
                out.pairs.push(*p);
                out.reach2.push(p.reach * p.reach);
            }
            let last = out.pairs[out.pairs.len() - 1];
            while out.pairs.len() % LANES != 0 {
                out.pairs.push(last);
                out.reach2.push(-1.0);
            }
            out.runs.push((m, start as u32, out.pairs.len() as u32));
        }
        out
    }

    /// Copies the still parts' centres into `into`, slot by slot.
    pub fn fill(&self, centers: &[Vector3<f64>], into: &mut Centres) {
        for (k, axis) in into.iter_mut().enumerate() {
            axis.clear();
            axis.extend(self.pairs.iter().map(|p| centers[p.b as usize][k]));
        }
    }

    /// Calls `f` on every pair whose bounding balls overlap (moving centres from the scratch's
    /// `centers`, the still ones from its `still_centres` as [`StillPairs::fill`] left them)
    /// until it returns true; true when it did.
    #[inline]
    pub fn visit_near(
        &self,
        s: &mut Scratch,
        mut f: impl FnMut(&mut Scratch, &Pair) -> bool,
    ) -> bool {
        for &(m, start, end) in &self.runs {
            let (start, end) = (start as usize, end as usize);
            let Some(&c) = s.centers.get(m as usize) else {
                continue;
            };
            let [xs, ys, zs] = &s.still_centres;
            let (Some(x), Some(y), Some(z), Some(r2)) = (
                xs.get(start..end),
                ys.get(start..end),
                zs.get(start..end),
                self.reach2.get(start..end),
            ) else {
                continue;
            };
            if !any_within(&c, x, y, z, r2) {
                continue;
            }
            for k in start..end {
                let [xs, ys, zs] = &s.still_centres;
                let d = Vector3::new(xs[k], ys[k], zs[k]) - c;
                if d.norm_squared() <= self.reach2[k] && f(s, &self.pairs[k]) {
                    return true;
                }
            }
        }
        false
    }
}

/// True when some slot's centre lies within its squared reach of `c`: the flags are or-ed
/// without a branch, so the loop compiles to packed arithmetic over contiguous slots.
#[inline]
fn any_within(c: &Vector3<f64>, xs: &[f64], ys: &[f64], zs: &[f64], r2: &[f64]) -> bool {
    let mut hit = false;
    for (((&x, &y), &z), &r) in xs.iter().zip(ys).zip(zs).zip(r2) {
        let (dx, dy, dz) = (x - c.x, y - c.y, z - c.z);
        hit |= dx * dx + dy * dy + dz * dz <= r;
    }
    hit
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pass finds exactly the pairs a plain loop over them finds, padding never counts,
    /// and a pair on the boundary (distance = reach) counts as near.
    #[test]
    fn the_pass_finds_the_pairs_a_plain_loop_finds() {
        let pairs: Vec<Pair> = (0..22u16)
            .map(|k| Pair {
                a: k % 3,
                b: 3 + k,
                reach: 0.1 + 0.01 * f64::from(k),
            })
            .collect();
        let sp = StillPairs::new(&pairs);
        assert!(sp.runs.iter().all(|r| (r.1 as usize).is_multiple_of(LANES)));
        let mut centers: Vec<Vector3<f64>> = (0..25)
            .map(|k| {
                let t = f64::from(k);
                Vector3::new((t * 0.37).sin(), (t * 0.71).cos(), (t * 0.13).sin()) * 0.4
            })
            .collect();
        // Exactly touching: part 0 and part 3 at distance 0.1.
        centers[3] = centers[0] + Vector3::new(0.1, 0.0, 0.0);
        let scene = super::super::test_kitchen();
        let st = scene.state("easy-dual", Some(1)).expect("state");
        let world = super::super::CollisionWorld::new(&scene, &st).expect("compile");
        let mut s = world.scratch();
        s.centers[..centers.len()].copy_from_slice(&centers);
        sp.fill(&centers, &mut s.still_centres);
        let mut found = Vec::new();
        sp.visit_near(&mut s, |_, p| {
            found.push((p.a, p.b));
            false
        });
        let mut plain: Vec<(u16, u16)> = pairs
            .iter()
            .filter(|p| {
                (centers[p.a as usize] - centers[p.b as usize]).norm_squared() <= p.reach * p.reach
            })
            .map(|p| (p.a, p.b))
            .collect();
        found.sort_unstable();
        plain.sort_unstable();
        assert!(plain.contains(&(0, 3)));
        assert!(plain.len() < pairs.len(), "some pairs must be apart");
        assert_eq!(found, plain);
        // Stops at the first pair the callback accepts.
        let mut calls = 0;
        assert!(sp.visit_near(&mut s, |_, _| {
            calls += 1;
            true
        }));
        assert_eq!(calls, 1);
    }
}
