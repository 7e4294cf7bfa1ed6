//! Landmark generation in the manner of RHW (Richter, Helmert and Westphal 2008), without
//! SAS+ domain transition graphs: back-chaining from the goals over the *possible first
//! achievers* of each landmark (achievers applicable in the relaxed task once every achiever
//! of the landmark is removed), their shared conditions as fact landmarks and, grouped by
//! predicate, small disjunctive landmarks.
//!
//! Taking only first achievers matters: in depot a crate reaches its goal place only by an
//! `unload` there (a `lift` there needs the crate there already), which makes "in some truck"
//! and "lifted at its first place" landmarks; over all achievers nothing is shared.

use rustc_hash::FxHashMap;

use crate::ground::GroundTask;
use crate::state::test;

/// Disjunctive landmarks hold at most this many atoms (as in Fast Downward).
const MAX_DISJUNCTION: usize = 4;

/// Work (condition and operator visits) allowed for the relaxed explorations; past it the
/// remaining landmarks use all achievers instead of the first ones.
const EXPLORATION_BUDGET: u64 = 40_000_000;

/// Landmarks found, before being packed for evaluation.
pub(super) struct Found {
    /// Atoms of each landmark (one atom, or a disjunction).
    pub sets: Vec<Vec<u32>>,
    /// Whether it is a goal atom.
    pub goal: Vec<bool>,
    /// Landmarks greedy-necessarily ordered before each landmark.
    pub before: Vec<Vec<u32>>,
    /// Landmarks reasonably ordered before each landmark.
    pub reasonable: Vec<Vec<u32>>,
}

/// Relaxed achievers (operator, conditional effect or axiom) with their positive conditions.
struct Relaxed {
    pre_start: Vec<u32>,
    pre: Vec<u32>,
    eff_start: Vec<u32>,
    eff: Vec<u32>,
    /// CSR from an atom to the achievers it is a condition of.
    cond_of_start: Vec<u32>,
    cond_of: Vec<u32>,
    /// Achievers adding each atom.
    adders: Vec<Vec<u32>>,
    // Scratch of one exploration.
    unsat: Vec<u32>,
    reached: Vec<bool>,
    excluded: Vec<bool>,
    queue: Vec<u32>,
}

impl Relaxed {
    fn new(task: &GroundTask) -> Self {
        let n = task.atoms.len();
        let (mut pre_start, mut pre, mut eff_start, mut eff) =
            (vec![0u32], Vec::new(), vec![0u32], Vec::new());
        let mut push = |conds: &mut dyn Iterator<Item = u32>,
                        adds: &mut dyn Iterator<Item = u32>| {
            let e0 = eff.len();
            eff.extend(adds);
            if eff.len() == e0 {
                return;
            }
            pre.extend(conds);
            pre_start.push(pre.len() as u32);
            eff_start.push(eff.len() as u32);
        };
        for op in &task.ops {
            push(&mut op.pre_pos.iter().copied(), &mut op.add.iter().copied());
            for c in op.cond.iter().filter(|c| c.add) {
                push(
                    &mut op.pre_pos.iter().chain(&c.pos).copied(),
                    &mut std::iter::once(c.atom),
                );
            }
        }
        for ax in &task.axioms {
            push(&mut ax.pos.iter().copied(), &mut std::iter::once(ax.head));
        }
        let m = pre_start.len() - 1;
        let mut count = vec![0u32; n + 1];
        let mut adders = vec![Vec::new(); n];
        for u in 0..m {
            for &p in &pre[pre_start[u] as usize..pre_start[u + 1] as usize] {
                count[p as usize + 1] += 1;
            }
            for &e in &eff[eff_start[u] as usize..eff_start[u + 1] as usize] {
                adders[e as usize].push(u as u32);
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut cond_of = vec![0u32; pre.len()];
        for u in 0..m {
            for &p in &pre[pre_start[u] as usize..pre_start[u + 1] as usize] {
                cond_of[fill[p as usize] as usize] = u as u32;
                fill[p as usize] += 1;
            }
        }
        Relaxed {
            pre_start,
            pre,
            eff_start,
            eff,
            cond_of_start: count,
            cond_of,
            adders,
            unsat: vec![0; m],
            reached: vec![false; n],
            excluded: vec![false; m],
            queue: Vec::new(),
        }
    }

    fn conds(&self, u: u32) -> &[u32] {
        &self.pre[self.pre_start[u as usize] as usize..self.pre_start[u as usize + 1] as usize]
    }

    fn work(&self) -> u64 {
        (self.pre.len() + self.unsat.len() + self.reached.len()) as u64
    }

    /// Relaxed reachability from `init` without the achievers of any atom of `without`.
    fn explore(&mut self, task: &GroundTask, without: &[u32]) {
        for &a in without {
            for &u in &self.adders[a as usize] {
                self.excluded[u as usize] = true;
            }
        }
        self.reached.fill(false);
        self.queue.clear();
        for (u, left) in self.unsat.iter_mut().enumerate() {
            *left = self.pre_start[u + 1] - self.pre_start[u];
        }
        for a in 0..task.atoms.len() as u32 {
            if test(&task.init, a) {
                self.reached[a as usize] = true;
                self.queue.push(a);
            }
        }
        for u in 0..self.unsat.len() {
            if self.unsat[u] == 0 && !self.excluded[u] {
                self.fire(u);
            }
        }
        while let Some(p) = self.queue.pop() {
            let (s, e) = (
                self.cond_of_start[p as usize] as usize,
                self.cond_of_start[p as usize + 1] as usize,
            );
            for k in s..e {
                let u = self.cond_of[k] as usize;
                self.unsat[u] -= 1;
                if self.unsat[u] == 0 && !self.excluded[u] {
                    self.fire(u);
                }
            }
        }
        for &a in without {
            for &u in &self.adders[a as usize] {
                self.excluded[u as usize] = false;
            }
        }
    }

    fn fire(&mut self, u: usize) {
        for k in self.eff_start[u] as usize..self.eff_start[u + 1] as usize {
            let e = self.eff[k] as usize;
            if !self.reached[e] {
                self.reached[e] = true;
                self.queue.push(e as u32);
            }
        }
    }
}

/// Landmarks under construction: each atom is in at most one live landmark.
struct Builder {
    found: Found,
    dead: Vec<bool>,
    simple: Vec<u32>,
    disjunctive: Vec<u32>,
    queue: Vec<u32>,
}

impl Builder {
    fn create(&mut self, atoms: Vec<u32>) -> u32 {
        let id = self.found.sets.len() as u32;
        self.found.sets.push(atoms);
        self.found.goal.push(false);
        self.found.before.push(Vec::new());
        self.dead.push(false);
        self.queue.push(id);
        id
    }

    /// The fact landmark of `atom`; a disjunctive landmark holding it is dropped (the fact
    /// one says more).
    fn simple(&mut self, atom: u32) -> u32 {
        let s = self.simple[atom as usize];
        if s != u32::MAX {
            return s;
        }
        let d = self.disjunctive[atom as usize];
        if d != u32::MAX {
            self.dead[d as usize] = true;
            for &a in &self.found.sets[d as usize] {
                self.disjunctive[a as usize] = u32::MAX;
            }
        }
        let id = self.create(vec![atom]);
        self.simple[atom as usize] = id;
        id
    }

    /// The disjunctive landmark of `atoms` (sorted); `None` when it overlaps another.
    fn disjunction(&mut self, atoms: Vec<u32>) -> Option<u32> {
        if atoms.iter().any(|&a| self.simple[a as usize] != u32::MAX) {
            return None;
        }
        let d = self.disjunctive[atoms[0] as usize];
        if d != u32::MAX {
            return (self.found.sets[d as usize] == atoms).then_some(d);
        }
        if atoms
            .iter()
            .any(|&a| self.disjunctive[a as usize] != u32::MAX)
        {
            return None;
        }
        let id = self.create(atoms);
        for &a in &self.found.sets[id as usize] {
            self.disjunctive[a as usize] = id;
        }
        Some(id)
    }

    fn order(&mut self, first: u32, then: u32) {
        let b = &mut self.found.before[then as usize];
        if first != then && !b.contains(&first) {
            b.push(first);
        }
    }
}

/// Finds landmarks of `task`, at most `max` of them.
pub(super) fn find(task: &GroundTask, max: usize) -> Found {
    let n = task.atoms.len();
    let mut relaxed = Relaxed::new(task);
    let mut b = Builder {
        found: Found {
            sets: Vec::new(),
            goal: Vec::new(),
            before: Vec::new(),
            reasonable: Vec::new(),
        },
        dead: Vec::new(),
        simple: vec![u32::MAX; n],
        disjunctive: vec![u32::MAX; n],
        queue: Vec::new(),
    };
    for &g in &task.goal_pos {
        let id = b.simple(g);
        b.found.goal[id as usize] = true;
    }
    let mut budget = EXPLORATION_BUDGET;
    let mut head = 0;
    let mut first: Vec<u32> = Vec::new();
    let mut groups: FxHashMap<&str, (Vec<u32>, usize)> = FxHashMap::default();
    while head < b.queue.len() && b.found.sets.len() < max {
        let l = b.queue[head];
        head += 1;
        if b.dead[l as usize] {
            continue;
        }
        let atoms = b.found.sets[l as usize].clone();
        if atoms.iter().any(|&a| test(&task.init, a)) {
            continue;
        }
        let restrict = budget >= relaxed.work();
        if restrict {
            budget -= relaxed.work();
            relaxed.explore(task, &atoms);
        }
        first.clear();
        for &a in &atoms {
            for &u in &relaxed.adders[a as usize] {
                if !restrict
                    || relaxed
                        .conds(u)
                        .iter()
                        .all(|&p| relaxed.reached[p as usize])
                {
                    first.push(u);
                }
            }
        }
        first.sort_unstable();
        first.dedup();
        if first.is_empty() {
            continue;
        }
        let mut shared: Vec<u32> = relaxed.conds(first[0]).to_vec();
        for &u in &first[1..] {
            let c = relaxed.conds(u);
            shared.retain(|p| c.contains(p));
        }
        shared.retain(|p| !atoms.contains(p));
        for &p in &shared {
            let pl = b.simple(p);
            b.order(pl, l);
        }
        // Conditions by predicate; a predicate every first achiever needs (by an atom false
        // initially) gives the disjunction of those atoms.
        groups.clear();
        let mut seen: Vec<&str> = Vec::new();
        for &u in &first {
            seen.clear();
            for &p in relaxed.conds(u) {
                if test(&task.init, p) || shared.contains(&p) {
                    continue;
                }
                let pred = task.atoms[p as usize].pred.as_str();
                let g = groups.entry(pred).or_default();
                if !g.0.contains(&p) {
                    g.0.push(p);
                }
                if !seen.contains(&pred) {
                    seen.push(pred);
                    g.1 += 1;
                }
            }
        }
        let mut disjunctions: Vec<Vec<u32>> = groups
            .values()
            .filter(|(set, users)| {
                *users == first.len() && (2..=MAX_DISJUNCTION).contains(&set.len())
            })
            .map(|(set, _)| {
                let mut s = set.clone();
                s.sort_unstable();
                s
            })
            .collect();
        // Deterministic order (the map's is not).
        disjunctions.sort_unstable();
        for set in disjunctions {
            if let Some(d) = b.disjunction(set) {
                b.order(d, l);
            }
        }
    }
    compact(b)
}

/// Drops the dead landmarks, renumbering the rest and their orderings.
fn compact(b: Builder) -> Found {
    let mut map = vec![u32::MAX; b.dead.len()];
    let mut out = Found {
        sets: Vec::new(),
        goal: Vec::new(),
        before: Vec::new(),
        reasonable: Vec::new(),
    };
    for (i, &dead) in b.dead.iter().enumerate() {
        if !dead {
            map[i] = out.sets.len() as u32;
            out.sets.push(b.found.sets[i].clone());
            out.goal.push(b.found.goal[i]);
        }
    }
    out.reasonable = vec![Vec::new(); out.sets.len()];
    for (i, before) in b.found.before.into_iter().enumerate() {
        if map[i] != u32::MAX {
            out.before.push(
                before
                    .into_iter()
                    .map(|p| map[p as usize])
                    .filter(|&m| m != u32::MAX)
                    .collect(),
            );
        }
    }
    out
}
