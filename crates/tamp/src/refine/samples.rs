//! The sampler calls behind each binding, cached per (stream, inputs, state digest) across
//! skeletons and seeded from that key, so a cached instance gives the same samples whichever
//! skeleton asks first.

use std::hash::{Hash, Hasher};
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::{Ref, Refiner, materialise};
use crate::samplers::{Samplers, StreamFailure};

/// What one instance's sampler produced so far, in one state.
#[derive(Debug)]
pub(crate) struct Samples {
    /// Where its next call continues the random stream.
    rng: ChaCha8Rng,
    /// The outputs of its successful calls, as value indices.
    outputs: Vec<Vec<u32>>,
    /// Calls made.
    pub calls: u32,
    /// Calls allowed (fewer than the stream's when a sibling ran dry, see
    /// [`Refiner::calls_allowed`]).
    pub max: u32,
    /// It said it can produce nothing more.
    exhausted: bool,
    /// Why its calls failed.
    pub failures: Vec<StreamFailure>,
}

impl<S: Samplers> Refiner<'_, S> {
    /// Calls allowed for a new instance of a fluent stream: `max`, or, while a skeleton is
    /// probed, [`Settings::dry_sibling_calls`] when a sibling (the same stream in the same state, its
    /// inputs differing in one value: another grasp of the same object) ran dry with objects in
    /// its way. Its sampler will most likely be blocked by the same objects, and what a dry step
    /// teaches (a blocker, then a skeleton that moves it) does not need every sibling to run
    /// dry in full; one call each still tries every sibling, so a grasp that alone reaches past
    /// the blocker is still found. In any search, [`Settings::twin_calls`] when the samplers call
    /// the instance interchangeable with one that ran dry (a half-turn twin grasp's stance:
    /// its calls would be more draws from the very same set of stances).
    fn calls_allowed(&self, key: &(usize, Vec<Ref>, u64), max: u32, state: &S::State) -> u32 {
        let Some(dry) = self.blocked_dry.get(&(key.0, key.2)) else {
            return max;
        };
        let cap = self.settings.dry_sibling_calls;
        if self.probing && cap > 0 && cap < max {
            let sibling = |other: &Vec<Ref>| {
                other.len() == key.1.len()
                    && other.iter().zip(&key.1).filter(|(a, b)| a != b).count() <= 1
            };
            if dry.iter().any(sibling) {
                return cap;
            }
        }
        match self.settings.twin_calls {
            Some(cap) if cap < max => {
                let name = &self.streams[key.0].name;
                let mine = materialise(self.opt, &self.values, &key.1);
                let twin = dry.iter().any(|other| {
                    let theirs = materialise(self.opt, &self.values, other);
                    self.samplers.interchangeable(name, &theirs, &mine, state)
                });
                if twin { cap } else { max }
            }
            _ => max,
        }
    }

    /// The `c`-th candidate output of an instance, sampling more if needed.
    pub(super) fn candidate(
        &mut self,
        key: &(usize, Vec<Ref>, u64),
        c: usize,
        state: &S::State,
    ) -> Option<Vec<u32>> {
        let stream = key.0;
        let name = self.streams[stream].name.clone();
        if !self.cache.contains_key(key) {
            let max = self.calls_allowed(key, self.settings.samples_for(&name), state);
            let mut h = std::collections::hash_map::DefaultHasher::new();
            key.hash(&mut h);
            self.settings.seed.hash(&mut h);
            self.cache.insert(
                key.clone(),
                Samples {
                    rng: ChaCha8Rng::seed_from_u64(h.finish()),
                    outputs: Vec::new(),
                    calls: 0,
                    max,
                    exhausted: false,
                    failures: Vec::new(),
                },
            );
        }
        loop {
            let entry = self.cache.get(key)?;
            if let Some(o) = entry.outputs.get(c) {
                return Some(o.clone());
            }
            if entry.exhausted || entry.calls >= entry.max || self.out_of_budget() {
                let blocked = entry.outputs.is_empty()
                    && !entry.failures.is_empty()
                    && entry.failures.iter().all(|f| !f.collided.is_empty());
                if blocked && self.streams[stream].fluent {
                    let dry = self.blocked_dry.entry((stream, key.2)).or_default();
                    if !dry.contains(&key.1) {
                        dry.push(key.1.clone());
                    }
                }
                return None;
            }
            let mut rng = entry.rng.clone();
            let attempt = entry.calls;
            self.stats.samples += 1;
            let began = Instant::now();
            let result = {
                let inputs = materialise(self.opt, &self.values, &key.1);
                self.samplers
                    .sample(&name, &inputs, state, attempt, &mut rng)
            };
            tracing::trace!(
                stream = %name,
                attempt,
                ms = began.elapsed().as_secs_f64() * 1e3,
                ok = result.is_ok(),
                reason = result.as_ref().err().map_or("", |f| f.reason.as_str()),
                "sample"
            );
            let entry = self.cache.get_mut(key)?;
            entry.rng = rng;
            entry.calls += 1;
            match result {
                Ok(values) => {
                    let mut ids = Vec::with_capacity(values.len());
                    for v in values {
                        ids.push(self.values.len() as u32);
                        self.values.push(v);
                    }
                    if let Some(e) = self.cache.get_mut(key) {
                        e.outputs.push(ids);
                    }
                }
                Err(f) => {
                    for (n, v) in &f.collided {
                        *self.collided.entry(n.clone()).or_insert(0) += v;
                    }
                    if f.exhausted {
                        entry.exhausted = true;
                    }
                    entry.failures.push(f);
                }
            }
        }
    }
}
