//! LM-cut discounts kept for states evaluated but not expanded at once.

use rustc_hash::FxHashMap;

/// Per state that was evaluated and put back into the open list: its LM-cut estimate and the
/// nonzero discounts of its applicable operators, so that expanding it later needs no second
/// evaluation to bound its children (see [`crate::lmcut::LmCut::discount`]).
#[derive(Debug, Default)]
pub(super) struct LmCache {
    /// State → (estimate, start in `data`, number of entries).
    at: FxHashMap<u32, (u32, u32, u32)>,
    /// (operator, discount) runs, one per state.
    data: Vec<(u32, u32)>,
}

impl LmCache {
    /// Records `state`'s estimate `h` and `discount(o)` for each of `ops` (zeros left out).
    pub(super) fn insert(
        &mut self,
        state: u32,
        h: u32,
        ops: &[u32],
        discount: impl Fn(u32) -> u32,
    ) {
        let start = self.data.len();
        self.data.extend(
            ops.iter()
                .map(|&o| (o, discount(o)))
                .filter(|&(_, d)| d > 0),
        );
        let len = self.data.len() - start;
        self.at.insert(state, (h, start as u32, len as u32));
    }

    /// The estimate and the nonzero discounts recorded for `state`.
    pub(super) fn get(&self, state: u32) -> Option<(u32, &[(u32, u32)])> {
        self.at
            .get(&state)
            .map(|&(h, s, n)| (h, &self.data[s as usize..(s + n) as usize]))
    }
}
