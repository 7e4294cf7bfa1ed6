//! Shortening a path the trees found: a greedy pass dropping the vertices a straight line can
//! skip, then random shortcuts between points on the path.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::{Checker, Rrt, RrtOptions};
use crate::space::JointSpace;

impl Rrt {
    /// A greedy pass that drops every vertex the straight line can skip, then random
    /// shortcuts between points on the path (not only its vertices). `own[k]`: edge `k` of
    /// `path` was tested on its own lattice (from its first vertex to its second); kept up to
    /// date for the returned path in [`Rrt::own_lattice`].
    pub(super) fn shortcut<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        mut path: Vec<Vec<f64>>,
        own: Vec<bool>,
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        self.own = own;
        let dim = space.dim();
        // The greedy pass first: it drops most of a tree path's vertices with a few long
        // edges, so the random shortcuts after it work on a short path and need few attempts
        // (every accepted shortcut costs a check per resolution step of its edge).
        path = self.skip_vertices(space, path, checker, opts, rng);
        let attempts = opts.shortcuts.min(3 * path.len());
        let mut changed = false;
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
            let mut p = vec![0.0; dim];
            let mut r = vec![0.0; dim];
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
            // `p` and `r` are new vertices: an edge check covers only its interior.
            if checker.check(&p)
                && checker.check(&r)
                && self.edge(space, &p, &r, checker, opts, rng)
            {
                let mut next = Vec::with_capacity(path.len());
                next.extend_from_slice(&path[..=i]);
                next.push(p);
                next.push(r);
                next.extend_from_slice(&path[j + 1..]);
                path = next;
                // The pieces of the two cut edges were tested on their old edges' lattices.
                let mut own = Vec::with_capacity(path.len());
                own.extend_from_slice(&self.own[..i]);
                own.extend([false, true, false]);
                own.extend_from_slice(&self.own[j + 1..]);
                self.own = own;
                changed = true;
            }
        }
        if changed {
            path = self.skip_vertices(space, path, checker, opts, rng);
        }
        path
    }

    /// Greedy: from each kept vertex jump to the farthest one the straight line reaches.
    fn skip_vertices<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        path: Vec<Vec<f64>>,
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        let mut out = vec![path[0].clone()];
        let mut own = Vec::with_capacity(self.own.len());
        let mut at = 0;
        while at < path.len() - 1 {
            let mut next = at + 1;
            let mut tested = self.own[at];
            for k in (at + 2..path.len()).rev() {
                if self.edge(space, &path[at], &path[k], checker, opts, rng) {
                    next = k;
                    tested = true;
                    break;
                }
            }
            out.push(path[next].clone());
            own.push(tested);
            at = next;
        }
        self.own = own;
        out
    }
}
