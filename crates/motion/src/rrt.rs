//! RRT-Connect (Kuffner & LaValle 2000) over a [`JointSpace`] and a caller's validity test,
//! with shortcutting and a redundant-vertex pass.
//!
//! The validity test is a plain `FnMut(&[f64]) -> bool` (world's early-exit collision check
//! behind it); the planner keeps its trees in flat buffers it reuses, checks every edge in
//! bisection order at the space's resolution, tries the straight line first, and remembers a
//! few of the configurations it found invalid so that a failed call can name what blocked it.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::space::JointSpace;

mod lazy;
mod options;
mod shortcut;

pub use options::RrtOptions;

/// Counters of one call, for benchmarks and the failure report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RrtStats {
    /// Extensions tried.
    pub iterations: usize,
    /// Attempts started.
    pub restarts: usize,
    /// Validity tests called.
    pub checks: usize,
    /// Of those, the ones made by the search (not by shortening the path it found).
    pub search_checks: usize,
    /// Tree nodes at the end.
    pub nodes: usize,
    /// Tree edges found blocked by the lazy test of a found path (each cut its subtree off).
    pub pruned: usize,
    /// Shortcuts that passed their coarse test and failed the full one (each cost a retry).
    pub coarse_misses: usize,
    /// Edges of the returned path that grazed something at the dense check's resolution and
    /// were planned again on their own (see [`crate::plan::plan_dofs`]; their checks are in
    /// `checks`).
    pub repaired: usize,
}

/// What a failed call leaves for the caller to explain.
#[derive(Debug, Clone, PartialEq)]
pub struct RrtFailure {
    /// Counters.
    pub stats: RrtStats,
    /// A few configurations found invalid on the way (for naming the blockers).
    pub invalid: Vec<Vec<f64>>,
    /// The call stopped because [`RrtOptions::cancel`] was raised.
    pub cancelled: bool,
}

/// One tree: nodes stored flat (`dim` values each) with parent indices, how many bisection
/// levels of each node's edge to its parent were tested, and the nodes cut off because an edge
/// above them was found blocked.
#[derive(Debug, Clone, Default)]
struct Tree {
    q: Vec<f64>,
    parent: Vec<u32>,
    levels: Vec<u32>,
    dead: Vec<bool>,
    /// Edges are tested from the child to its parent: the goal's tree, whose edges a found
    /// path runs along toward the root. Every edge is then tested in the path's direction, on
    /// the lattice the dense check shares (its points are not tested again there).
    toward_root: bool,
}

impl Tree {
    fn reset(&mut self, root: &[f64], toward_root: bool) {
        self.toward_root = toward_root;
        self.q.clear();
        self.parent.clear();
        self.levels.clear();
        self.dead.clear();
        self.q.extend_from_slice(root);
        self.parent.push(u32::MAX);
        self.levels.push(u32::MAX);
        self.dead.push(false);
    }

    fn len(&self) -> usize {
        self.parent.len()
    }

    fn node(&self, i: usize, dim: usize) -> &[f64] {
        &self.q[i * dim..(i + 1) * dim]
    }

    fn push(&mut self, q: &[f64], parent: usize, levels: u32) -> usize {
        self.q.extend_from_slice(q);
        self.parent.push(parent as u32);
        self.levels.push(levels);
        self.dead.push(false);
        self.parent.len() - 1
    }

    /// Cuts node `i` and everything below it off (children come after their parents).
    fn prune(&mut self, i: usize) {
        self.dead[i] = true;
        for k in i + 1..self.len() {
            if !self.dead[k] && self.dead[self.parent[k] as usize] {
                self.dead[k] = true;
            }
        }
    }

    fn nearest(&self, space: &JointSpace, q: &[f64]) -> usize {
        let dim = q.len();
        let mut best = (f64::INFINITY, 0);
        for i in 0..self.len() {
            if self.dead[i] {
                continue;
            }
            let n = self.node(i, dim);
            let mut s = 0.0;
            for k in 0..dim {
                let d = space.delta(k, n[k], q[k]) / space.resolution[k];
                s += d * d;
                if s >= best.0 {
                    break;
                }
            }
            if s < best.0 {
                best = (s, i);
            }
        }
        best.1
    }
}

/// Extensions between two looks at the cancel flag: a few hundred checks at most, tens of
/// microseconds.
const CANCEL_EVERY: usize = 32;

/// Reusable buffers of the planner: keep one per thread to plan without allocating.
#[derive(Debug, Clone, Default)]
pub struct Rrt {
    a: Tree,
    b: Tree,
    target: Vec<f64>,
    new: Vec<f64>,
    buf: Vec<f64>,
    invalid: Vec<Vec<f64>>,
    seen_invalid: usize,
    /// Per edge of the last returned path: tested on its own lattice.
    own: Vec<bool>,
}

/// The validity test with its counters and the keeper of invalid samples.
struct Checker<'v, V> {
    valid: &'v mut V,
    checks: usize,
    /// Of those, made while shortening a path.
    shortening: usize,
    in_shortening: bool,
    /// Shortcuts that passed their coarse test and failed the full one.
    coarse_misses: usize,
}

impl<V: FnMut(&[f64]) -> bool> Checker<'_, V> {
    fn check(&mut self, q: &[f64]) -> bool {
        self.checks += 1;
        self.shortening += usize::from(self.in_shortening);
        (self.valid)(q)
    }

    /// Runs `f` counting its checks as shortening ones.
    fn shortening<R>(&mut self, f: impl FnOnce(&mut Self) -> R) -> R {
        let was = std::mem::replace(&mut self.in_shortening, true);
        let r = f(self);
        self.in_shortening = was;
        r
    }
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

impl Rrt {
    /// Fresh buffers.
    pub fn new() -> Rrt {
        Rrt::default()
    }

    /// Plans from `start` to `goal` (both assumed valid; check them first to report which is
    /// not). Returns the waypoints, start and goal included, shortcut.
    pub fn plan(
        &mut self,
        space: &JointSpace,
        start: &[f64],
        goal: &[f64],
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
        valid: &mut impl FnMut(&[f64]) -> bool,
    ) -> Result<(Vec<Vec<f64>>, RrtStats), RrtFailure> {
        let dim = space.dim();
        self.target.resize(dim, 0.0);
        self.new.resize(dim, 0.0);
        self.buf.resize(dim, 0.0);
        self.invalid.clear();
        self.seen_invalid = 0;
        let mut stats = RrtStats::default();
        if opts.cancelled() {
            return Err(self.failure(stats, true));
        }
        let mut checker = Checker {
            valid,
            checks: 0,
            shortening: 0,
            in_shortening: false,
            coarse_misses: 0,
        };

        // The straight line first: many kitchen motions need nothing more.
        if self.edge(space, start, goal, &mut checker, opts, rng) {
            self.own = vec![true];
            stats.checks = checker.checks;
            stats.nodes = 2;
            return Ok((vec![start.to_vec(), goal.to_vec()], stats));
        }
        for attempt in 0..opts.restarts.max(1) {
            stats.restarts = attempt + 1;
            self.a.reset(start, false);
            self.b.reset(goal, true);
            let mut a_is_start = true;
            for _ in 0..opts.iterations {
                if stats.iterations % CANCEL_EVERY == 0 && opts.cancelled() {
                    stats.checks = checker.checks;
                    return Err(self.failure(stats, true));
                }
                stats.iterations += 1;
                let mut target = std::mem::take(&mut self.target);
                space.sample(rng, &mut target);
                let found = match self.extend(true, space, &target, &mut checker, opts, rng) {
                    Extend::Trapped => None,
                    Extend::Advanced(i) | Extend::Reached(i) => {
                        let q = self.a.node(i, dim).to_vec();
                        self.connect(space, &q, &mut checker, opts, rng)
                            .map(|j| (i, j))
                    }
                };
                self.target = target;
                // Lazy edges: the path is returned only once its edges are tested in full.
                let found = found.and_then(|(i, j)| {
                    let r = self.lazy_path(space, i, j, &mut checker, opts, rng);
                    stats.pruned += usize::from(r.is_none());
                    r
                });
                if let Some((mut path, mut own)) = found {
                    if !a_is_start {
                        path.reverse();
                        own.reverse();
                    }
                    stats.nodes = self.a.len() + self.b.len();
                    let path =
                        checker.shortening(|c| self.shortcut(space, path, own, c, opts, rng));
                    stats.checks = checker.checks;
                    stats.search_checks = checker.checks - checker.shortening;
                    stats.coarse_misses = checker.coarse_misses;
                    return Ok((path, stats));
                }
                std::mem::swap(&mut self.a, &mut self.b);
                a_is_start = !a_is_start;
            }
        }
        stats.checks = checker.checks;
        Err(self.failure(stats, false))
    }

    fn failure(&mut self, mut stats: RrtStats, cancelled: bool) -> RrtFailure {
        stats.nodes = self.a.len() + self.b.len();
        RrtFailure {
            stats,
            invalid: std::mem::take(&mut self.invalid),
            cancelled,
        }
    }

    /// Per edge of the path the last successful [`Rrt::plan`] returned: true when the edge
    /// was tested from its first vertex to its second at the space's resolution, every point
    /// of [`JointSpace::edge_valid`] (a dense check may skip those points).
    pub fn own_lattice(&self) -> &[bool] {
        &self.own
    }

    /// Remembers an invalid configuration (reservoir sampling keeps a uniform few).
    fn keep_invalid(&mut self, q: &[f64], opts: &RrtOptions, rng: &mut ChaCha8Rng) {
        self.seen_invalid += 1;
        if self.invalid.len() < opts.keep_invalid {
            self.invalid.push(q.to_vec());
        } else if opts.keep_invalid > 0 {
            let k = rng.random_range(0..self.seen_invalid);
            if k < opts.keep_invalid {
                self.invalid[k] = q.to_vec();
            }
        }
    }

    fn edge<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        a: &[f64],
        b: &[f64],
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> bool {
        self.edge_levels(space, a, b, 0..u32::MAX, checker, opts, rng)
    }

    /// Tests bisection levels `levels` of the edge `a → b`, keeping a failing point.
    #[allow(clippy::too_many_arguments)] // the planner's state, threaded through
    fn edge_levels<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        a: &[f64],
        b: &[f64],
        levels: std::ops::Range<u32>,
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> bool {
        let mut buf = std::mem::take(&mut self.buf);
        let ok = space.edge_levels_valid(a, b, levels, &mut buf, &mut |q| checker.check(q));
        if !ok {
            self.keep_invalid(&buf, opts, rng);
        }
        self.buf = buf;
        ok
    }

    /// One step of tree `a` (or `b`) toward `target`.
    fn extend<V: FnMut(&[f64]) -> bool>(
        &mut self,
        use_a: bool,
        space: &JointSpace,
        target: &[f64],
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Extend {
        let dim = space.dim();
        let tree = if use_a { &self.a } else { &self.b };
        let near = tree.nearest(space, target);
        let from = tree.node(near, dim).to_vec();
        let toward_root = tree.toward_root;
        let d = space.distance(&from, target);
        let reached = d <= opts.range;
        let mut new = std::mem::take(&mut self.new);
        if reached {
            new.copy_from_slice(target);
        } else {
            space.interpolate(&from, target, opts.range / d, &mut new);
        }
        let ok = checker.check(&new);
        if !ok {
            self.keep_invalid(&new, opts, rng);
        }
        let eager = opts.eager_levels;
        let (u, v) = if toward_root {
            (&new, &from)
        } else {
            (&from, &new)
        };
        let result = if ok && self.edge_levels(space, u, v, 0..eager, checker, opts, rng) {
            let tree = if use_a { &mut self.a } else { &mut self.b };
            let i = tree.push(&new, near, eager);
            if reached {
                Extend::Reached(i)
            } else {
                Extend::Advanced(i)
            }
        } else {
            Extend::Trapped
        };
        self.new = new;
        result
    }

    /// Grows tree `b` toward `q` until it gets there (returns the node) or is blocked.
    fn connect<V: FnMut(&[f64]) -> bool>(
        &mut self,
        space: &JointSpace,
        q: &[f64],
        checker: &mut Checker<'_, V>,
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
    ) -> Option<usize> {
        loop {
            match self.extend(false, space, q, checker, opts, rng) {
                Extend::Reached(i) => return Some(i),
                Extend::Advanced(_) => continue,
                Extend::Trapped => return None,
            }
        }
    }
}

/// Length of a path in resolution steps.
pub fn path_length(space: &JointSpace, path: &[Vec<f64>]) -> f64 {
    path.windows(2).map(|w| space.distance(&w[0], &w[1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A unit square with a wall at x = 0.5 leaving a gap near y = 0.9.
    fn wall(q: &[f64]) -> bool {
        !((q[0] - 0.5).abs() < 0.05 && q[1] < 0.85)
    }

    /// The unit square at 1 cm resolution (also the cancel tests' space).
    pub(super) fn square() -> JointSpace {
        JointSpace {
            lower: vec![0.0, 0.0],
            upper: vec![1.0, 1.0],
            wrap: vec![false, false],
            resolution: vec![0.01, 0.01],
        }
    }

    /// Plans in [`square`] from `a` to `b` with a generator seeded with `seed`.
    pub(super) fn plan_square(
        rrt: &mut Rrt,
        (a, b): ([f64; 2], [f64; 2]),
        opts: &RrtOptions,
        seed: u64,
        valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Result<(Vec<Vec<f64>>, RrtStats), RrtFailure> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut valid = valid;
        rrt.plan(&square(), &a, &b, opts, &mut rng, &mut valid)
    }

    fn check_path(space: &JointSpace, path: &[Vec<f64>]) {
        let mut buf = vec![0.0; 2];
        for w in path.windows(2) {
            assert!(wall(&w[0]) && wall(&w[1]));
            assert!(space.edge_valid(&w[0], &w[1], &mut buf, &mut wall));
        }
    }

    #[test]
    fn finds_the_gap_and_every_edge_is_valid() {
        let space = square();
        let opts = RrtOptions::default();
        let ends = ([0.1, 0.1], [0.9, 0.1]);
        let (path, stats) = plan_square(&mut Rrt::new(), ends, &opts, 7, &mut wall).expect("path");
        assert_eq!(path[0], vec![0.1, 0.1]);
        assert_eq!(path.last(), Some(&vec![0.9, 0.1]));
        check_path(&space, &path);
        assert!(path.iter().any(|q| q[1] > 0.8), "goes through the gap");
        assert!(stats.checks > 0);
        // Shortcut: close to the best possible length (about 2 × 0.8 + 0.8).
        assert!(path_length(&space, &path) < 300.0);
    }

    #[test]
    fn straight_line_when_free() {
        let opts = RrtOptions::default();
        let ends = ([0.1, 0.1], [0.3, 0.9]);
        let (path, _) = plan_square(&mut Rrt::new(), ends, &opts, 7, &mut wall).expect("path");
        assert_eq!(path.len(), 2);
    }

    #[test]
    fn blocked_goal_region_fails_with_invalid_samples() {
        let space = square();
        let mut rrt = Rrt::new();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut closed = |q: &[f64]| (q[0] - 0.5).abs() >= 0.05;
        let opts = RrtOptions {
            iterations: 200,
            restarts: 1,
            ..RrtOptions::default()
        };
        let err = rrt
            .plan(
                &space,
                &[0.1, 0.5],
                &[0.9, 0.5],
                &opts,
                &mut rng,
                &mut closed,
            )
            .expect_err("no path through a closed wall");
        assert!(!err.invalid.is_empty());
        assert!(err.invalid.iter().all(|q| (q[0] - 0.5).abs() < 0.05));
    }

    #[test]
    fn lazy_edges_through_a_thin_wall_are_cut_and_the_path_is_valid() {
        // Thinner than the coarse levels' spacing: only the full test of an edge sees it.
        let thin = |q: &[f64]| !((q[0] - 0.5).abs() < 0.008 && q[1] < 0.85);
        let space = square();
        for eager in [0, 1, 2] {
            let opts = RrtOptions {
                eager_levels: eager,
                ..RrtOptions::default()
            };
            let mut pruned = 0;
            for seed in 0..8 {
                let mut rrt = Rrt::new();
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let (path, stats) = rrt
                    .plan(&space, &[0.1, 0.1], &[0.9, 0.1], &opts, &mut rng, &mut {
                        thin
                    })
                    .expect("path");
                pruned += stats.pruned;
                let mut buf = vec![0.0; 2];
                assert_eq!(rrt.own_lattice().len(), path.len() - 1);
                for (w, &own) in path.windows(2).zip(rrt.own_lattice()) {
                    assert!(thin(&w[0]) && thin(&w[1]));
                    // Pieces of cut edges were tested on their old edges' lattices only.
                    if own {
                        assert!(space.edge_valid(&w[0], &w[1], &mut buf, &mut { thin }));
                    }
                    // Whatever the lattice, the path crosses the wall through the gap.
                    let (a, b) = (&w[0], &w[1]);
                    if (a[0] - 0.5) * (b[0] - 0.5) < 0.0 {
                        let y = a[1] + (0.5 - a[0]) / (b[0] - a[0]) * (b[1] - a[1]);
                        assert!(y > 0.84, "seed {seed}: crosses the wall at y = {y}");
                    }
                }
            }
            assert!(pruned > 0, "eager levels {eager}: no edge was ever cut");
        }
    }

    #[test]
    fn own_lattice_points_were_all_tested_bit_for_bit() {
        // The dense check skips the lattice points of edges marked own: each of them must
        // have been tested exactly (same bits), whichever tree the edge came from.
        let thin = |q: &[f64]| !((q[0] - 0.5).abs() < 0.008 && q[1] < 0.85);
        let space = square();
        let mut own_edges = 0;
        for seed in 0..12 {
            let mut seen = std::collections::HashSet::new();
            let mut valid = |q: &[f64]| {
                seen.insert((q[0].to_bits(), q[1].to_bits()));
                thin(q)
            };
            let mut rrt = Rrt::new();
            let ends = ([0.1, 0.1], [0.9, 0.1]);
            let (path, _) = plan_square(&mut rrt, ends, &RrtOptions::default(), seed, &mut valid)
                .expect("path");
            let mut buf = vec![0.0; 2];
            for (w, &own) in path.windows(2).zip(rrt.own_lattice()) {
                if !own {
                    continue;
                }
                own_edges += 1;
                space.edge_valid(&w[0], &w[1], &mut buf, &mut |q: &[f64]| {
                    assert!(
                        seen.contains(&(q[0].to_bits(), q[1].to_bits())),
                        "seed {seed}: {q:?} on own edge {w:?} never tested"
                    );
                    true
                });
            }
        }
        assert!(own_edges > 12, "own edges: {own_edges}");
    }

    #[test]
    fn same_seed_same_path() {
        let opts = RrtOptions::default();
        let run = |seed| {
            let ends = ([0.1, 0.1], [0.9, 0.1]);
            plan_square(&mut Rrt::new(), ends, &opts, seed, &mut wall)
                .expect("path")
                .0
        };
        assert_eq!(run(11), run(11));
    }
}
