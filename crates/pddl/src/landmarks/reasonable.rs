//! Reasonable orderings between fact landmarks (Hoffmann, Porteous and Sebastia 2004, in
//! the approximation LAMA uses): `A →r B` when achieving `A` after `B` would make `B` false
//! again, so `B` achieved first is wasted. Interference needs mutexes; Fast Downward takes
//! them from its translator's invariants, here they come from an inductive pairwise check
//! (an h²-like greatest fixpoint over the fluent atoms).
//!
//! The orderings only shape the landmark count (a landmark reached too early counts again),
//! never pruning, so a mutex missed or an ordering too many costs guidance, not plans.

use crate::ground::GroundTask;
use crate::state::test;

use super::generate::Found;

/// Tasks with more fluent atoms get no mutexes: the fixpoint grows quadratically (depot p22,
/// 1622 atoms, spent 6 s to run out of budget).
const MAX_ATOMS: usize = 1000;

/// Work allowed for the mutex fixpoint (adder visits); past it, no mutexes.
const MUTEX_BUDGET: u64 = 150_000_000;

/// Pairs of fluent atoms never true together in a reachable state.
struct Mutexes {
    n: usize,
    words: usize,
    bits: Vec<u64>,
}

impl Mutexes {
    fn get(&self, p: u32, q: u32) -> bool {
        let (p, q) = (p as usize, q as usize);
        p < self.n && q < self.n && (self.bits[p * self.words + q / 64] >> (q % 64)) & 1 == 1
    }

    fn clear(&mut self, p: usize, q: usize) {
        self.bits[p * self.words + q / 64] &= !(1 << (q % 64));
        self.bits[q * self.words + p / 64] &= !(1 << (p % 64));
    }

    /// Greatest fixpoint: a candidate pair {p, q} stays while neither holds initially with
    /// the other and every operator adding one deletes the other, or forbids it, or needs
    /// an atom mutex with it (and does not add it).
    fn new(task: &GroundTask) -> Option<Self> {
        let n = task.num_fluents;
        if n > MAX_ATOMS {
            return None;
        }
        let mut adders: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut conditional = vec![false; n];
        for (i, op) in task.ops.iter().enumerate() {
            for &a in &op.add {
                adders[a as usize].push(i as u32);
            }
            for c in op.cond.iter().filter(|c| c.add && (c.atom as usize) < n) {
                conditional[c.atom as usize] = true;
            }
        }
        let words = n.div_ceil(64).max(1);
        let mut m = Mutexes {
            n,
            words,
            bits: vec![0; n * words],
        };
        let init: Vec<bool> = (0..n).map(|a| test(&task.init, a as u32)).collect();
        for p in 0..n {
            if conditional[p] {
                continue;
            }
            for (q, (&cq, &iq)) in conditional.iter().zip(&init).enumerate() {
                if q != p && !cq && !(init[p] && iq) {
                    m.bits[p * words + q / 64] |= 1 << (q % 64);
                }
            }
        }
        let mut work = 0u64;
        let holds = |m: &Mutexes, p: usize, q: u32, work: &mut u64| -> bool {
            adders[p].iter().all(|&o| {
                *work += 1;
                let op = &task.ops[o as usize];
                op.del.contains(&q)
                    || op.pre_neg.contains(&q)
                    || (!op.add.contains(&q) && op.pre_pos.iter().any(|&r| m.get(r, q)))
            })
        };
        let mut changed = true;
        while changed {
            changed = false;
            for p in 0..n {
                for q in p + 1..n {
                    if !m.get(p as u32, q as u32) {
                        continue;
                    }
                    if !(holds(&m, p, q as u32, &mut work) && holds(&m, q, p as u32, &mut work)) {
                        m.clear(p, q);
                        changed = true;
                    }
                }
                if work > MUTEX_BUDGET {
                    return None;
                }
            }
        }
        Some(m)
    }
}

/// Atoms every adder of `atom` adds, and those every adder deletes (`None`: no adder, or a
/// conditional one).
fn shared_effects(task: &GroundTask, atom: u32) -> Option<(Vec<u32>, Vec<u32>)> {
    let mut adds: Option<Vec<u32>> = None;
    let mut dels: Vec<u32> = Vec::new();
    for op in &task.ops {
        if op.cond.iter().any(|c| c.add && c.atom == atom) {
            return None;
        }
        if !op.add.contains(&atom) {
            continue;
        }
        match &mut adds {
            None => {
                adds = Some(op.add.clone());
                dels = op.del.clone();
            }
            Some(a) => {
                a.retain(|x| op.add.contains(x));
                dels.retain(|x| op.del.contains(x));
            }
        }
    }
    adds.map(|a| (a, dels))
}

/// Adds reasonable orderings to `found` (fact landmarks only).
pub(super) fn add_orderings(task: &GroundTask, found: &mut Found) {
    let Some(mutex) = Mutexes::new(task) else {
        return;
    };
    let n = found.sets.len();
    let simple: Vec<Option<u32>> = found
        .sets
        .iter()
        .map(|s| (s.len() == 1 && (s[0] as usize) < task.num_fluents).then(|| s[0]))
        .collect();
    let effects: Vec<Option<(Vec<u32>, Vec<u32>)>> = simple
        .iter()
        .map(|s| s.and_then(|a| shared_effects(task, a)))
        .collect();
    // Does achieving landmark `x` make atom `b` false?
    let interferes = |x: usize, b: u32| -> bool {
        let Some(a) = simple[x] else { return false };
        if mutex.get(a, b) {
            return true;
        }
        let Some((adds, dels)) = &effects[x] else {
            return false;
        };
        if adds.contains(&b) {
            return false;
        }
        dels.contains(&b)
            || adds.iter().any(|&e| e != a && mutex.get(e, b))
            || found.before[x]
                .iter()
                .any(|&p| simple[p as usize].is_some_and(|pa| mutex.get(pa, b)))
    };
    let mut gn_children: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (then, firsts) in found.before.iter().enumerate() {
        for &f in firsts {
            gn_children[f as usize].push(then as u32);
        }
    }
    let mut reasonable: Vec<Vec<u32>> = vec![Vec::new(); n];
    for bl in 0..n {
        let Some(b) = simple[bl] else { continue };
        let candidates: Vec<u32> = if found.goal[bl] {
            (0..n as u32).collect()
        } else {
            let mut c: Vec<u32> = gn_children[bl]
                .iter()
                .flat_map(|&ch| found.before[ch as usize].iter().copied())
                .collect();
            c.sort_unstable();
            c.dedup();
            c
        };
        for al in candidates {
            let a = al as usize;
            if a == bl
                || simple[a].is_none()
                || found.before[bl].contains(&al)
                || found.before[a].contains(&(bl as u32))
                || reasonable[a].contains(&(bl as u32))
            {
                continue;
            }
            if interferes(a, b) {
                reasonable[bl].push(al);
            }
        }
    }
    found.reasonable = reasonable;
}
