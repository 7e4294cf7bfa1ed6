//! The self pairs of moving parts against still ones, laid out for a branch-free pass.
//!
//! A check of the moving parts tests each of them against the bounding balls of the still parts
//! it may touch: about 130 pairs for a PR2 arm, nearly all far apart, on every check. The still
//! parts' centres do not change while the scratch's cache holds them, so they are copied once
//! per cache fill into flat lists (one per axis, padded to whole lanes), and a check runs one
//! pass per moving part over its partners without a branch per pair; the compiler packs it into
//! SIMD registers. Only a moving part with some partner's ball within reach goes on to the pairs
//! one by one (and their elements, in f64).
//!
//! The pass runs in f32, four lanes to a register, and stays conservative: the coordinates are
//! taken relative to an anchor near the still parts (so their magnitude is the robot's size, not
//! the room's), and every reach is grown by more than the rounding of the casts and of the
//! arithmetic can take off a distance. It can only let through a pair f64 would not (to be
//! rejected by the exact element tests after it), never skip one f64 would test.

use nalgebra::Vector3;

use super::Scratch;
use super::self_check::Pair;

/// Pairs per pass step; the lists of each moving part are padded to a multiple of it.
const LANES: usize = 8;

/// The (moving part, still part) pairs of a [`super::MovingParts`], grouped by moving part.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct StillPairs {
    /// (moving part, start, end) into the slot lists, one per moving part with partners;
    /// `start` and `end` are multiples of [`LANES`].
    runs: Vec<(u16, u32, u32)>,
    /// The pair in each slot; padding slots repeat the run's last pair (never tested: their
    /// squared reach is negative).
    pairs: Vec<Pair>,
    /// Whether each slot holds a pair (false for padding).
    real: Vec<bool>,
}

/// The still partners' centres relative to `anchor`, slot by slot, one list per axis, and the
/// grown squared reach per slot (negative for padding); kept in the scratch with the still parts.
#[derive(Debug, Clone, Default)]
pub(super) struct Centres {
    anchor: Vector3<f64>,
    xyz: [Vec<f32>; 3],
    reach2: Vec<f32>,
}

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
                out.real.push(true);
            }
            let last = out.pairs[out.pairs.len() - 1];
            while !out.pairs.len().is_multiple_of(LANES) {
                out.pairs.push(last);
                out.real.push(false);
            }
            out.runs.push((m, start as u32, out.pairs.len() as u32));
        }
        out
    }

    /// Copies the still parts' centres into `into`, slot by slot, relative to their mean, with
    /// each reach grown by the f32 pass's worst rounding.
    pub fn fill(&self, centers: &[Vector3<f64>], into: &mut Centres) {
        let n = self.pairs.len().max(1) as f64;
        let anchor = self
            .pairs
            .iter()
            .fold(Vector3::zeros(), |a, p| a + centers[p.b as usize])
            / n;
        // A pair within reach has both centres within `far` of the anchor: the casts are off by
        // at most 2^-24 of that per coordinate, the difference and the sum of squares by a few
        // more ulps, so the f32 distance is below the f64 one plus 8 * 2^-24 * far + 2 ulps of the
        // reach; the slack here is more than twice that.
        let far = self
            .pairs
            .iter()
            .map(|p| (centers[p.b as usize] - anchor).norm() + p.reach)
            .fold(0.0f64, f64::max);
        let slack = 1e-6 * far + 1e-7;
        into.anchor = anchor;
        for (k, axis) in into.xyz.iter_mut().enumerate() {
            axis.clear();
            axis.extend(
                self.pairs
                    .iter()
                    .map(|p| (centers[p.b as usize][k] - anchor[k]) as f32),
            );
        }
        into.reach2.clear();
        into.reach2
            .extend(self.pairs.iter().zip(&self.real).map(|(p, &real)| {
                if real {
                    // Grown before the cast too, so rounding it to f32 cannot shrink it.
                    let r = (p.reach * (1.0 + 1e-6) + slack) * (1.0 + 1e-6);
                    (r * r) as f32
                } else {
                    -1.0
                }
            }));
    }

    /// Calls `f` on every pair whose bounding balls may overlap (moving centres from the
    /// scratch's `centers`, the still ones from its `still_centres` as [`StillPairs::fill`]
    /// left them) until it returns true; true when it did.
    #[inline]
    pub fn visit_near(
        &self,
        s: &mut Scratch,
        mut f: impl FnMut(&mut Scratch, &Pair) -> bool,
    ) -> bool {
        let mut flags = [false; BLOCK];
        for &(m, start, end) in &self.runs {
            let Some(&c) = s.centers.get(m as usize) else {
                continue;
            };
            let c = (c - s.still_centres.anchor).map(|v| v as f32);
            // Blocks of at most BLOCK slots (a PR2 arm link has at most a few dozen partners).
            let mut from = start as usize;
            while from < end as usize {
                let to = (from + BLOCK).min(end as usize);
                let st = &s.still_centres;
                let [xs, ys, zs] = &st.xyz;
                let (Some(x), Some(y), Some(z), Some(r2)) = (
                    xs.get(from..to),
                    ys.get(from..to),
                    zs.get(from..to),
                    st.reach2.get(from..to),
                ) else {
                    break;
                };
                if within(&c, x, y, z, r2, &mut flags) {
                    for (k, &near) in flags[..to - from].iter().enumerate() {
                        if near && f(s, &self.pairs[from + k]) {
                            return true;
                        }
                    }
                }
                from = to;
            }
        }
        false
    }
}

/// Slots a block of [`StillPairs::visit_near`] flags at once.
const BLOCK: usize = 64;

/// Flags in `out` the slots whose centre lies within their squared reach of `c`; true when
/// some does. No branch per slot, so the loop compiles to packed arithmetic.
#[inline]
fn within(
    c: &Vector3<f32>,
    xs: &[f32],
    ys: &[f32],
    zs: &[f32],
    r2: &[f32],
    out: &mut [bool; BLOCK],
) -> bool {
    let mut hit = false;
    for ((((&x, &y), &z), &r), o) in xs.iter().zip(ys).zip(zs).zip(r2).zip(out.iter_mut()) {
        let (dx, dy, dz) = (x - c.x, y - c.y, z - c.z);
        let w = dx * dx + dy * dy + dz * dz <= r;
        *o = w;
        hit |= w;
    }
    hit
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The f32 pass never misses a pair whose balls overlap in f64 (those exactly touching
    /// included, in room coordinates far from the origin), lets through only pairs within a
    /// hair of touching, never counts padding, and stops at the first pair the callback takes.
    #[test]
    fn the_f32_pass_finds_every_pair_f64_finds() {
        let pairs: Vec<Pair> = (0..22u16)
            .map(|k| {
                let reach = 0.05 + 0.02 * f64::from(k);
                Pair {
                    a: k % 3,
                    b: 3 + k,
                    reach,
                    reach2: reach * reach,
                }
            })
            .collect();
        let sp = StillPairs::new(&pairs);
        assert!(sp.runs.iter().all(|r| (r.1 as usize).is_multiple_of(LANES)));
        let scene = super::super::test_kitchen();
        let st = scene.state("easy-dual", Some(1)).expect("state");
        let world = super::super::CollisionWorld::new(&scene, &st).expect("compile");
        let mut s = world.scratch();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let room = Vector3::new(1.7, 7.3, 0.9);
        let (mut near, mut touching) = (0, 0);
        for trial in 0..400 {
            let mut centers: Vec<Vector3<f64>> = (0..25)
                .map(|_| room + Vector3::from_fn(|_, _| rng.random_range(-0.6..0.6)))
                .collect();
            // Some still parts exactly at (or a rounding step inside or outside) their reach.
            for p in &pairs {
                if !rng.random_bool(0.3) {
                    continue;
                }
                let dir = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0)).normalize();
                let scale = 1.0 + [-1e-12, 0.0, 1e-12][trial % 3];
                centers[p.b as usize] = centers[p.a as usize] + dir * p.reach * scale;
            }
            s.centers[..centers.len()].copy_from_slice(&centers);
            sp.fill(&centers, &mut s.still_centres);
            let mut found = Vec::new();
            sp.visit_near(&mut s, |_, p| {
                found.push((p.a, p.b, p.reach));
                false
            });
            let dist = |a: u16, b: u16| (centers[a as usize] - centers[b as usize]).norm();
            for p in &pairs {
                let d2 = (centers[p.a as usize] - centers[p.b as usize]).norm_squared();
                if d2 <= p.reach * p.reach {
                    near += 1;
                    touching += usize::from(d2 >= (p.reach * (1.0 - 1e-9)).powi(2));
                    assert!(
                        found.iter().any(|f| (f.0, f.1) == (p.a, p.b)),
                        "missed {p:?}"
                    );
                }
            }
            for &(a, b, reach) in &found {
                assert!(dist(a, b) <= reach + 1e-5, "far pair let through");
            }
            assert!(found.len() <= pairs.len(), "padding counted");
        }
        assert!(
            near > 500 && touching > 100,
            "{near} near, {touching} touching"
        );
        let mut calls = 0;
        assert!(sp.visit_near(&mut s, |_, _| {
            calls += 1;
            true
        }));
        assert_eq!(calls, 1);
    }
}
