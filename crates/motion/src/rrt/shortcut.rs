//! Shortening a path the trees found (already greedily shortened, see [`super::lazy`]):
//! random shortcuts between points on the path. A second greedy pass over the vertices after
//! them cost ≈ 4 % of a cabinet reach's instructions and shortened nothing measurable.
//!
//! The shortcuts test their new edges coarsely only, and the edges of the final path are tested in
//! full at the end: a shortcut later replaced by a better one is never paid for in full. When
//! that final test finds an edge blocked, the path as it came in (valid in full) is returned.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::lazy::{FULL, coarse_levels};
use super::{Checker, Rrt, RrtOptions};
use crate::space::JointSpace;

impl Rrt {
    /// Random shortcuts between points on the path (not only its vertices). `path` is valid in
    /// full; `own[k]`:
    /// edge `k` of `path` was tested on its own lattice (from its first vertex to its second),
    /// kept up to date for the returned path in [`Rrt::own_lattice`].
    pub(super) fn shortcut<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        path: Vec<Vec<f64>>,
        own: Vec<bool>,
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        let dim = space.dim();
        let (safe, safe_own) = (path.clone(), own.clone());
        let mut path = path;
        self.own = own;
        // Bisection levels tested per edge on the lattice it was tested on (`FULL`: all).
        let mut levels = vec![FULL; path.len().saturating_sub(1)];
        // The path has few vertices: the random shortcuts need few attempts.
        let attempts = opts.shortcuts.min(3 * path.len());
        let (mut p, mut r) = (vec![0.0; dim], vec![0.0; dim]);
        for _ in 0..attempts {
            if path.len() < 3 {
                break;
            }
            let n = path.len() - 1;
            let i = rng.random_range(0..n);
            let j = rng.random_range(0..n);
            let (i, j) = (i.min(j), i.max(j));
            if j <= i {
                continue;
            }
            let (ti, tj) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            space.interpolate(&path[i], &path[i + 1], ti, &mut p);
            space.interpolate(&path[j], &path[j + 1], tj, &mut r);
            let old = space.distance(&p, &path[i + 1])
                + (i + 1..j)
                    .map(|k| space.distance(&path[k], &path[k + 1]))
                    .sum::<f64>()
                + space.distance(&path[j], &r);
            if space.distance(&p, &r) >= old - 1e-9 {
                continue;
            }
            let coarse = coarse_levels(space, &p, &r);
            // `p` and `r` are new vertices: an edge check covers only its interior.
            if checker.check(&p)
                && checker.check(&r)
                && self.edge_levels(space, &p, &r, 0..coarse, checker, opts, rng)
            {
                let mut next = Vec::with_capacity(path.len());
                next.extend_from_slice(&path[..=i]);
                next.push(p.clone());
                next.push(r.clone());
                next.extend_from_slice(&path[j + 1..]);
                path = next;
                // A piece of an edge tested in full was tested on that edge's lattice; a piece
                // of one tested coarsely is tested on its own at the end.
                let piece = |e: usize| {
                    if levels[e] == FULL {
                        (FULL, false)
                    } else {
                        (0, true)
                    }
                };
                let (a, b) = (piece(i), piece(j));
                let mut lv = Vec::with_capacity(path.len());
                let mut own = Vec::with_capacity(path.len());
                lv.extend_from_slice(&levels[..i]);
                own.extend_from_slice(&self.own[..i]);
                lv.extend([a.0, coarse, b.0]);
                own.extend([a.1, true, b.1]);
                lv.extend_from_slice(&levels[j + 1..]);
                own.extend_from_slice(&self.own[j + 1..]);
                levels = lv;
                self.own = own;
            }
        }
        if self.finish(space, &path, &mut levels, checker, opts, rng) {
            path
        } else {
            checker.coarse_misses += 1;
            self.own = safe_own;
            safe
        }
    }

    /// Tests the untested levels of the path's edges, one level of every edge at a time;
    /// true when every edge is valid.
    fn finish<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        path: &[Vec<f64>],
        levels: &mut [u32],
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> bool {
        let mut pending: Vec<usize> = (0..levels.len()).filter(|&e| levels[e] != FULL).collect();
        while !pending.is_empty() {
            let mut kept = 0;
            for p in 0..pending.len() {
                let e = pending[p];
                let (a, b) = (&path[e], &path[e + 1]);
                let level = levels[e];
                let all = space.edge_levels(a, b);
                if level < all
                    && !self.edge_levels(space, a, b, level..level + 1, checker, opts, rng)
                {
                    return false;
                }
                if level + 1 >= all {
                    levels[e] = FULL;
                } else {
                    levels[e] = level + 1;
                    pending[kept] = e;
                    kept += 1;
                }
            }
            pending.truncate(kept);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rrt::tests::{plan_square, square};

    #[test]
    fn coarsely_tested_shortcuts_that_graze_a_thin_wall_are_not_returned() {
        // Thinner than the coarse tests' spacing, wider than the resolution: a coarse test of
        // a chord can miss it, a full one cannot.
        let thin = |q: &[f64]| !((q[0] - 0.5).abs() < 0.008 && q[1] < 0.85);
        let space = square();
        let opts = RrtOptions::default();
        let mut misses = 0;
        for seed in 0..24 {
            let ends = ([0.1, 0.1], [0.9, 0.1]);
            let (path, stats) =
                plan_square(&mut Rrt::new(), ends, &opts, seed, &mut { thin }).expect("path");
            misses += stats.coarse_misses;
            let mut buf = vec![0.0; 2];
            for w in path.windows(2) {
                assert!(thin(&w[0]) && thin(&w[1]));
                // At the planner's resolution, what it promises (a path may still graze the
                // wall's corner between those points: the dense check's business).
                assert!(
                    space.edge_valid(&w[0], &w[1], &mut buf, &mut { thin }),
                    "seed {seed}: {w:?}"
                );
            }
            // Shortened: close to the best length through the gap (about 2 x 0.8 + 0.8).
            assert!(
                super::super::path_length(&space, &path) < 300.0,
                "seed {seed}"
            );
        }
        assert!(misses > 0, "no coarse test ever passed a blocked shortcut");
    }
}
