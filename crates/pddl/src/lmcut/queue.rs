//! The h_max queue of LM-cut: a ring of `max_cost + 1` (rounded up to a power of two) LIFO
//! buckets, since every push lies within `max_cost` of the value being popped. It pops in
//! the order of [`BucketQueue`] (LIFO among equal values, whose heap part also pops the
//! latest push first), so supporters and cuts are unchanged. Tasks with large costs use
//! [`BucketQueue`] itself.

use crate::heuristic::BucketQueue;

/// Largest operator cost served by the ring.
const RING_MAX_COST: u32 = 4095;

#[derive(Debug, Clone)]
pub(super) struct Queue {
    ring: Vec<Vec<u32>>,
    mask: u32,
    /// No entry lies below `cur` (valid when `len > 0`).
    cur: u32,
    len: usize,
    wide: Option<BucketQueue>,
}

impl Queue {
    pub(super) fn new(max_cost: u32) -> Self {
        let wide = max_cost > RING_MAX_COST;
        let size = if wide {
            1
        } else {
            (max_cost + 1).next_power_of_two()
        };
        Queue {
            ring: vec![Vec::new(); size as usize],
            mask: size - 1,
            cur: 0,
            len: 0,
            wide: wide.then(BucketQueue::default),
        }
    }

    pub(super) fn clear(&mut self) {
        if let Some(w) = &mut self.wide {
            return w.clear();
        }
        if self.len > 0 {
            for b in &mut self.ring {
                b.clear();
            }
        }
        self.len = 0;
    }

    /// Pushes `prop` at `value`, which must not lie below the last popped value nor more
    /// than the largest cost above the lowest entry.
    #[inline]
    pub(super) fn push(&mut self, value: u32, prop: u32) {
        if let Some(w) = &mut self.wide {
            return w.push(value, prop);
        }
        if self.len == 0 || value < self.cur {
            self.cur = value;
        }
        self.len += 1;
        self.ring[(value & self.mask) as usize].push(prop);
    }

    #[inline]
    pub(super) fn pop(&mut self) -> Option<(u32, u32)> {
        if let Some(w) = &mut self.wide {
            return w.pop();
        }
        if self.len == 0 {
            return None;
        }
        loop {
            if let Some(p) = self.ring[(self.cur & self.mask) as usize].pop() {
                self.len -= 1;
                return Some((self.cur, p));
            }
            self.cur += 1;
        }
    }
}
