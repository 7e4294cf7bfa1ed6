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
    /// It said it can produce nothing more.
    exhausted: bool,
    /// Why its calls failed.
    pub failures: Vec<StreamFailure>,
}

impl<S: Samplers> Refiner<'_, S> {
    /// The `c`-th candidate output of an instance, sampling more if needed.
    pub(super) fn candidate(
        &mut self,
        key: &(usize, Vec<Ref>, u64),
        c: usize,
        state: &S::State,
    ) -> Option<Vec<u32>> {
        if !self.cache.contains_key(key) {
            let mut h = std::collections::hash_map::DefaultHasher::new();
            key.hash(&mut h);
            self.settings.seed.hash(&mut h);
            self.cache.insert(
                key.clone(),
                Samples {
                    rng: ChaCha8Rng::seed_from_u64(h.finish()),
                    outputs: Vec::new(),
                    calls: 0,
                    exhausted: false,
                    failures: Vec::new(),
                },
            );
        }
        let stream = key.0;
        let name = self.streams[stream].name.clone();
        let max = self.settings.samples_for(&name);
        loop {
            let entry = self.cache.get(key)?;
            if let Some(o) = entry.outputs.get(c) {
                return Some(o.clone());
            }
            if entry.exhausted || entry.calls >= max || self.out_of_budget() {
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
