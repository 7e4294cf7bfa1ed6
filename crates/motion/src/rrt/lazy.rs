//! The path the trees found, shortened before its edges are tested in full.
//!
//! Tree edges are tested coarsely when added (see [`super::RrtOptions::eager_levels`]). Testing
//! every edge of a found path in full and then letting the greedy vertex skipping replace most
//! of them by a few long chords tested in full again paid for the path twice. Here the greedy
//! pass runs on coarse tests of the chords, and only the edges it keeps are then tested in
//! full (coarse points of every edge before fine ones). A chord that fails its full test is
//! remembered as blocked and the greedy pass runs again; a tree edge that fails cuts its
//! subtree off and the search goes on, as before.

use rand_chacha::ChaCha8Rng;

use super::{Checker, Rrt, RrtOptions};
use crate::space::JointSpace;

/// A chord's status: a chord found blocked (any other value: bisection levels tested).
const BLOCKED: u32 = u32::MAX - 1;
/// A chord or tree edge tested in full.
pub(super) const FULL: u32 = u32::MAX;
/// Chords are tested coarsely with points this many resolution steps apart (a power of two).
const COARSE_SPACING: u32 = 4;

/// The bisection levels of a coarse test of the edge `a → b`: points [`COARSE_SPACING`]
/// resolution steps apart at most (at least the midpoint).
pub(super) fn coarse_levels(space: &JointSpace, a: &[f64], b: &[f64]) -> u32 {
    space
        .edge_levels(a, b)
        .saturating_sub(COARSE_SPACING.trailing_zeros())
        .max(1)
}

/// Why the full test of a shortened path stopped.
enum Blocked {
    /// A chord: try another shortening.
    Chord,
    /// A tree edge: its subtree is cut off, the search goes on.
    Tree,
}

/// One edge of the shortened path: its end points (indices into the tree path) and, for an
/// edge of the trees, which (`in a`, node whose parent edge it is).
#[derive(Clone, Copy)]
struct Edge {
    u: usize,
    v: usize,
    tree: Option<(bool, usize)>,
}

/// The tree path through node `i` of tree `a` and node `j` of tree `b` (same configuration):
/// vertices from `a`'s root to `b`'s, and per edge the tree node whose parent edge it is.
struct TreePath {
    q: Vec<Vec<f64>>,
    edges: Vec<(bool, usize)>,
}

impl Rrt {
    fn tree_path(&self, i: usize, j: usize, dim: usize) -> TreePath {
        let chain = |in_a: bool, mut k: usize| {
            let t = if in_a { &self.a } else { &self.b };
            let mut out = vec![k];
            while t.parent[k] != u32::MAX {
                k = t.parent[k] as usize;
                out.push(k);
            }
            out
        };
        let mut a = chain(true, i);
        a.reverse();
        let b = chain(false, j);
        let mut q: Vec<Vec<f64>> = a.iter().map(|&k| self.a.node(k, dim).to_vec()).collect();
        q.extend(b[1..].iter().map(|&k| self.b.node(k, dim).to_vec()));
        let mut edges: Vec<(bool, usize)> = a[1..].iter().map(|&k| (true, k)).collect();
        edges.extend(b[..b.len() - 1].iter().map(|&k| (false, k)));
        TreePath { q, edges }
    }

    /// The path through node `i` of tree `a` and node `j` of tree `b`, greedily shortened and
    /// tested in full, from `a`'s root to `b`'s, with per edge whether it was tested on its
    /// own lattice from the start's side (all are, see [`Rrt::own_lattice`]); `None` when an edge of the
    /// trees on it is blocked (its subtree is then cut off).
    pub(super) fn lazy_path<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        i: usize,
        j: usize,
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Option<(Vec<Vec<f64>>, Vec<bool>)> {
        let tp = self.tree_path(i, j, space.dim());
        let n = tp.q.len();
        // Levels tested per chord (u, v), u < v, at u * n + v.
        let mut status = vec![0u32; n * n];
        loop {
            let mut chosen = Vec::new();
            let mut at = 0;
            while at + 1 < n {
                let mut next = at + 1;
                for k in (at + 2..n).rev() {
                    let st = &mut status[at * n + k];
                    if self.chord_coarse(space, &tp.q, (at, k), st, checker, opts, rng) {
                        next = k;
                        break;
                    }
                }
                chosen.push(Edge {
                    u: at,
                    v: next,
                    tree: (next == at + 1).then(|| tp.edges[at]),
                });
                at = next;
            }
            match self.finish_edges(space, &tp.q, &chosen, &mut status, n, checker, opts, rng) {
                Ok(()) => {
                    let mut path = vec![tp.q[0].clone()];
                    path.extend(chosen.iter().map(|e| tp.q[e.v].clone()));
                    // Every edge was tested from the start's side to the goal's (the goal's
                    // tree toward its root, chords likewise).
                    return Some((path, vec![true; chosen.len()]));
                }
                Err(Blocked::Chord) => checker.coarse_misses += 1,
                Err(Blocked::Tree) => return None,
            }
        }
    }

    /// Chord `(u, v)` of the tree path from the start's side to the goal's (the tree path runs
    /// from tree `a`'s root to `b`'s), so that it is tested in the returned path's direction.
    fn along<'q>(&self, q: &'q [Vec<f64>], u: usize, v: usize) -> (&'q [f64], &'q [f64]) {
        if self.a.toward_root {
            (&q[v], &q[u])
        } else {
            (&q[u], &q[v])
        }
    }

    /// The coarse test of chord `(u, v)` of the tree path (points [`COARSE_SPACING`] steps
    /// apart at most), continuing from the levels `status` says were tested.
    #[allow(clippy::too_many_arguments)] // the planner's state, threaded through
    fn chord_coarse<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        q: &[Vec<f64>],
        (u, v): (usize, usize),
        status: &mut u32,
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> bool {
        if *status == BLOCKED {
            return false;
        }
        let coarse = coarse_levels(space, &q[u], &q[v]);
        if *status >= coarse {
            return true;
        }
        let (x, y) = self.along(q, u, v);
        let ok =
            checker.shortening(|c| self.edge_levels(space, x, y, *status..coarse, c, opts, rng));
        *status = if ok { coarse } else { BLOCKED };
        ok
    }

    /// Tests the untested levels of `edges`, one level of every edge at a time (coarse points
    /// of all edges before fine ones: a blocked edge shows up early).
    #[allow(clippy::too_many_arguments)] // the planner's state, threaded through
    fn finish_edges<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        q: &[Vec<f64>],
        edges: &[Edge],
        status: &mut [u32],
        n: usize,
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Result<(), Blocked> {
        let dim = space.dim();
        let mut pending: Vec<usize> = (0..edges.len()).collect();
        let (mut from, mut to) = (vec![0.0; dim], vec![0.0; dim]);
        while !pending.is_empty() {
            let mut kept = 0;
            for p in 0..pending.len() {
                let e = edges[pending[p]];
                let level = match e.tree {
                    Some((in_a, k)) => {
                        let t = if in_a { &self.a } else { &self.b };
                        let (child, parent) = (t.node(k, dim), t.node(t.parent[k] as usize, dim));
                        let (x, y) = if t.toward_root {
                            (child, parent)
                        } else {
                            (parent, child)
                        };
                        from.copy_from_slice(x);
                        to.copy_from_slice(y);
                        t.levels[k]
                    }
                    None => {
                        let (x, y) = self.along(q, e.u, e.v);
                        from.copy_from_slice(x);
                        to.copy_from_slice(y);
                        status[e.u * n + e.v]
                    }
                };
                let all = space.edge_levels(&from, &to);
                let passed = level >= all
                    || match e.tree {
                        Some(_) => self.edge_levels(
                            space,
                            &from,
                            &to,
                            level..level + 1,
                            checker,
                            opts,
                            rng,
                        ),
                        None => checker.shortening(|c| {
                            self.edge_levels(space, &from, &to, level..level + 1, c, opts, rng)
                        }),
                    };
                let done = level.saturating_add(1) >= all;
                match e.tree {
                    Some((in_a, k)) => {
                        let t = if in_a { &mut self.a } else { &mut self.b };
                        if !passed {
                            t.prune(k);
                            return Err(Blocked::Tree);
                        }
                        t.levels[k] = if done { FULL } else { level + 1 };
                    }
                    None => {
                        let s = &mut status[e.u * n + e.v];
                        if !passed {
                            *s = BLOCKED;
                            return Err(Blocked::Chord);
                        }
                        *s = if done { FULL } else { level + 1 };
                    }
                }
                if !done {
                    pending[kept] = pending[p];
                    kept += 1;
                }
            }
            pending.truncate(kept);
        }
        Ok(())
    }
}
