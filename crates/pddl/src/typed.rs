//! Type-based exploration (Xie, Müller, Holte and Imai, AAAI 2014): an open list that groups
//! entries by a "type" (here the pair h, g) and takes a random entry of a random type. Greedy
//! lists keep returning to the lowest h; on a plateau or a misleading basin this list still
//! samples every depth and heuristic band evenly, so the search leaves it. The generator is
//! seeded, so a search with the same seed makes the same choices.

use rustc_hash::FxHashMap;

/// Entries `(a, b)` (a state, or a lazy (parent, operator) pair) bucketed by type.
pub(crate) struct TypeBuckets {
    /// Position in `buckets` of each type present.
    index: FxHashMap<(u32, u32), u32>,
    /// The type of each bucket, parallel to `buckets`.
    types: Vec<(u32, u32)>,
    buckets: Vec<Vec<(u32, u32)>>,
    rng: u64,
}

impl TypeBuckets {
    /// An empty list whose random choices follow `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        TypeBuckets {
            index: FxHashMap::default(),
            types: Vec::new(),
            buckets: Vec::new(),
            // A zero seed is as good as any other: splitmix64 mixes the counter.
            rng: seed,
        }
    }

    /// Whether no entry is left.
    pub(crate) fn is_empty(&self) -> bool {
        self.buckets.is_empty()
    }

    /// Adds entry `(a, b)` of type `ty`.
    pub(crate) fn push(&mut self, ty: (u32, u32), a: u32, b: u32) {
        let next = self.buckets.len() as u32;
        let at = *self.index.entry(ty).or_insert(next);
        if at == next {
            self.types.push(ty);
            self.buckets.push(Vec::new());
        }
        self.buckets[at as usize].push((a, b));
    }

    /// Removes and returns a uniformly random entry of a uniformly random type.
    pub(crate) fn pop(&mut self) -> Option<(u32, u32)> {
        if self.buckets.is_empty() {
            return None;
        }
        let at = self.below(self.buckets.len());
        let i = self.below(self.buckets[at].len());
        let bucket = &mut self.buckets[at];
        let entry = bucket.swap_remove(i);
        if bucket.is_empty() {
            let ty = self.types[at];
            self.index.remove(&ty);
            self.buckets.swap_remove(at);
            self.types.swap_remove(at);
            if let Some(&moved) = self.types.get(at) {
                self.index.insert(moved, at as u32);
            }
        }
        Some(entry)
    }

    /// A number in `0..n` (`n > 0`) from splitmix64.
    fn below(&mut self, n: usize) -> usize {
        self.rng = self.rng.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        // Multiply-shift: unbiased enough for sampling and cheaper than a modulo.
        ((u128::from(z) * n as u128) >> 64) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::TypeBuckets;

    #[test]
    fn pops_every_entry_once_and_repeats_under_a_seed() {
        let run = |seed| {
            let mut t = TypeBuckets::new(seed);
            for i in 0..100u32 {
                t.push((i % 7, i % 3), i, i * 2);
            }
            let mut out = Vec::new();
            while let Some(e) = t.pop() {
                out.push(e);
            }
            out
        };
        let a = run(5);
        assert_eq!(a, run(5));
        let mut sorted: Vec<u32> = a
            .iter()
            .map(|&(x, y)| {
                assert_eq!(y, 2 * x);
                x
            })
            .collect();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..100).collect::<Vec<_>>());
        assert_ne!(a, run(6));
    }

    #[test]
    fn a_lone_entry_of_a_rare_type_is_drawn_as_often_as_a_crowded_type() {
        // One entry of type A against 99 of type B: the first pop picks A half of the time.
        let mut hits = 0;
        for seed in 0..400 {
            let mut t = TypeBuckets::new(seed);
            t.push((0, 0), 1, 0);
            for i in 0..99 {
                t.push((1, 0), 2, i);
            }
            if t.pop() == Some((1, 0)) {
                hits += 1;
            }
        }
        assert!((150..250).contains(&hits), "{hits} of 400");
    }
}
