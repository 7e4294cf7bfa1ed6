//! LM-cut cuts kept per expanded state, for the incremental estimates of its successors.

use rustc_hash::FxHashMap;

/// Per expanded state: the cuts of its LM-cut evaluation (as [`crate::lmcut::LmCut::cuts`]
/// lists them), so that a successor evaluated later starts from those its step leaves
/// intact (see [`crate::lmcut::LmCut::eval_from`]).
#[derive(Debug, Default)]
pub(super) struct CutStore {
    /// State → (start in `data`, length); a re-expansion records anew.
    at: FxHashMap<u32, (usize, usize)>,
    data: Vec<u32>,
}

impl CutStore {
    /// Records `cuts` as the cuts of `state`.
    pub(super) fn insert(&mut self, state: u32, cuts: &[u32]) {
        let start = self.data.len();
        self.data.extend_from_slice(cuts);
        self.at.insert(state, (start, cuts.len()));
    }

    /// The cuts recorded for `state`.
    pub(super) fn get(&self, state: u32) -> Option<&[u32]> {
        self.at.get(&state).map(|&(s, n)| &self.data[s..s + n])
    }
}
