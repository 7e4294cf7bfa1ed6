//! Goal zone and cut search on tasks of at most 128 propositions, with the zone and the
//! reached set as bit masks: an operator's effects join the reached set in one masked `or`
//! instead of a test per effect. The sets, and so the cut as a set, are those of the
//! general search (`find_cut`); only the order the cut is listed in differs, which nothing
//! depends on.

use super::{LmCut, NONE};

/// Most propositions a task may have to use the masks.
pub(super) const MAX_PROPS: usize = 128;

#[inline]
fn bit(p: u32) -> u128 {
    1u128 << p
}

impl LmCut {
    /// Per LM-cut operator, its effects as a mask (for tasks of at most [`MAX_PROPS`]).
    pub(super) fn effect_masks(&self) -> Vec<u128> {
        (0..self.base.len())
            .map(|o| self.eff.row(o).iter().fold(0, |m, &e| m | bit(e)))
            .collect()
    }

    /// [`LmCut::mark_goal_zone`] as a mask.
    pub(super) fn goal_zone_mask(&mut self) -> u128 {
        self.next_round();
        let LmCut {
            goal,
            stack,
            eff_of,
            unsat,
            cost,
            supporter,
            enters,
            round,
            ..
        } = self;
        let mut zone = bit(*goal);
        stack.clear();
        stack.push(*goal);
        while let Some(p) = stack.pop() {
            for &o in eff_of.row(p as usize) {
                let o = o as usize;
                enters[o] = *round;
                if unsat[o] != 0 || cost[o] != 0 {
                    continue;
                }
                let s = supporter[o];
                if zone & bit(s) == 0 {
                    zone |= bit(s);
                    stack.push(s);
                }
            }
        }
        zone
    }

    /// [`LmCut::find_cut`] outside the goal zone `zone`.
    pub(super) fn find_cut_mask(&mut self, zone: u128) {
        let LmCut {
            stack,
            cut,
            init,
            sup_head,
            sup_next,
            eff_mask,
            enters,
            round,
            ..
        } = self;
        stack.clear();
        cut.clear();
        let mut reached = init.iter().fold(0, |m, &p| m | bit(p)) & !zone;
        let mut fresh = reached;
        loop {
            while fresh != 0 {
                stack.push(fresh.trailing_zeros());
                fresh &= fresh - 1;
            }
            let Some(p) = stack.pop() else { break };
            let mut o = sup_head[p as usize];
            while o != NONE {
                let ou = o as usize;
                if enters[ou] == *round {
                    cut.push(o);
                } else {
                    fresh |= eff_mask[ou] & !(reached | zone);
                    reached |= fresh;
                }
                o = sup_next[ou];
            }
        }
    }
}
