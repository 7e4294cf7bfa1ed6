//! Compact states (bitsets over the ground atoms) and a registry that stores each distinct
//! state once in one flat arena.

/// A state: one bit per ground atom (fluent and derived).
pub type State = Vec<u64>;

/// Words needed for `n` bits.
pub fn words_for(n: usize) -> usize {
    n.div_ceil(64).max(1)
}

/// Whether bit `i` is set.
#[inline]
pub fn test(s: &[u64], i: u32) -> bool {
    (s[(i >> 6) as usize] >> (i & 63)) & 1 == 1
}

/// Sets bit `i`.
#[inline]
pub fn set(s: &mut [u64], i: u32) {
    s[(i >> 6) as usize] |= 1 << (i & 63);
}

/// Clears bit `i`.
#[inline]
pub fn clear(s: &mut [u64], i: u32) {
    s[(i >> 6) as usize] &= !(1 << (i & 63));
}

/// Iterates the set bits of `s`.
pub fn ones(s: &[u64]) -> impl Iterator<Item = u32> + '_ {
    s.iter().enumerate().flat_map(|(w, &word)| {
        let mut x = word;
        std::iter::from_fn(move || {
            if x == 0 {
                return None;
            }
            let b = x.trailing_zeros();
            x &= x - 1;
            Some((w as u32) * 64 + b)
        })
    })
}

fn hash_words(s: &[u64]) -> u64 {
    let mut h: u64 = 0x9E37_79B9_7F4A_7C15;
    for &w in s {
        h = (h ^ w).wrapping_mul(0x0100_0000_01b3).rotate_left(29);
        h ^= h >> 32;
    }
    h
}

/// Stores distinct states in a flat arena and hands out dense ids (open addressing).
#[derive(Debug, Clone)]
pub struct StateRegistry {
    words: usize,
    data: Vec<u64>,
    slots: Vec<u32>,
    len: u32,
}

const EMPTY: u32 = u32::MAX;

impl StateRegistry {
    /// A registry for states of `words` words.
    pub fn new(words: usize) -> Self {
        StateRegistry {
            words,
            data: Vec::new(),
            slots: vec![EMPTY; 1024],
            len: 0,
        }
    }

    /// Number of stored states.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether no state is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The state with id `id`.
    pub fn get(&self, id: u32) -> &[u64] {
        let s = id as usize * self.words;
        &self.data[s..s + self.words]
    }

    /// Returns the id of `s` and whether it was newly inserted.
    pub fn insert(&mut self, s: &[u64]) -> (u32, bool) {
        if (self.len as usize + 1) * 2 > self.slots.len() {
            self.grow();
        }
        let mask = self.slots.len() - 1;
        let mut i = hash_words(s) as usize & mask;
        loop {
            let id = self.slots[i];
            if id == EMPTY {
                let new = self.len;
                self.data.extend_from_slice(s);
                self.slots[i] = new;
                self.len += 1;
                return (new, true);
            }
            if self.get(id) == s {
                return (id, false);
            }
            i = (i + 1) & mask;
        }
    }

    fn grow(&mut self) {
        let n = self.slots.len() * 2;
        let mut slots = vec![EMPTY; n];
        for id in 0..self.len {
            let mut i = hash_words(self.get(id)) as usize & (n - 1);
            while slots[i] != EMPTY {
                i = (i + 1) & (n - 1);
            }
            slots[i] = id;
        }
        self.slots = slots;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_deduplicates_and_grows() {
        let mut r = StateRegistry::new(2);
        for i in 0..5000u64 {
            let (id, new) = r.insert(&[i, i * 7]);
            assert!(new);
            assert_eq!(id as u64, i);
        }
        assert_eq!(r.insert(&[42, 294]), (42, false));
        assert_eq!(r.get(4999), &[4999, 4999 * 7]);
    }

    #[test]
    fn bit_helpers() {
        let mut s = vec![0u64; 2];
        set(&mut s, 3);
        set(&mut s, 70);
        assert!(test(&s, 70));
        assert_eq!(ones(&s).collect::<Vec<_>>(), vec![3, 70]);
        clear(&mut s, 3);
        assert!(!test(&s, 3));
    }
}
