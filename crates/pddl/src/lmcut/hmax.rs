//! h_max explorations for LM-cut, logged so that the exploration after a cut can resume
//! where its result first differs instead of starting over.
//!
//! Only the cut operators' costs drop, so with `from` the cheapest value a cut operator now
//! pushes, every pop and push below `from` happens exactly as before, in the same order (the
//! bucket queue is monotone). Undoing the logged events from `from` on and replaying the
//! pushes into buckets at or above `from` made by operators settled earlier restores the
//! queue a full recomputation would hold when it reaches `from`, ties in the same order, so
//! supporters, and thus cuts and estimates, are identical.

use super::{LmCut, NONE};
use crate::heuristic::INF;

impl LmCut {
    /// Lowers the h_max value of `e` to `v` if that is an improvement.
    #[inline]
    fn lower(&mut self, e: usize, v: u32) {
        if v < self.hmax[e] {
            self.hmax[e] = v;
            self.queue.push(v, e as u32);
        }
    }

    /// h_max under the current costs, with each operator's h_max supporter.
    pub(super) fn compute_hmax(&mut self) {
        self.hmax.fill(INF);
        self.queue.clear();
        self.pop_log.clear();
        self.sat_log.clear();
        for i in 0..self.init.len() {
            let p = self.init[i];
            self.hmax[p as usize] = 0;
            self.queue.push(0, p);
        }
        self.unsat.copy_from_slice(&self.pre_len);
        self.sup_head.fill(NONE);
        self.run_queue();
    }

    /// What [`LmCut::compute_hmax`] would give after operator costs dropped such that no
    /// operator settled last time now pushes below `from`.
    pub(super) fn resume_hmax(&mut self, from: u32) {
        let hmax = &self.hmax;
        let i = self.pop_log.partition_point(|&p| hmax[p as usize] < from);
        #[cfg(test)]
        {
            self.settled_total += self.pop_log.len() as u64;
            self.settled_kept += i as u64;
        }
        // Undoing costs about what redoing costs, so resume only when most events are kept.
        // (At 0 nothing is kept: the state's propositions are pushed before anything else.)
        if from == 0 || 2 * i < self.pop_log.len() {
            return self.compute_hmax();
        }
        for &p in &self.pop_log[i..] {
            let p = p as usize;
            for &o in
                &self.pre_of.data[self.pre_of.start[p] as usize..self.pre_of.start[p + 1] as usize]
            {
                self.unsat[o as usize] += 1;
            }
            self.hmax[p] = INF;
        }
        self.pop_log.truncate(i);
        let op_h = &self.op_h;
        let j = self.sat_log.partition_point(|&o| op_h[o as usize] < from);
        for &o in self.sat_log[j..].iter().rev() {
            let o = o as usize;
            self.sup_head[self.supporter[o] as usize] = self.sup_next[o];
        }
        let lo = from.saturating_sub(self.max_cost);
        let k = self.sat_log[..j].partition_point(|&o| op_h[o as usize] < lo);
        self.queue.clear();
        for s in k..j {
            let o = self.sat_log[s] as usize;
            let v = self.op_h[o].saturating_add(self.cost[o]);
            if v >= from {
                for x in self.eff.start[o] as usize..self.eff.start[o + 1] as usize {
                    let e = self.eff.data[x] as usize;
                    self.lower(e, v);
                }
            }
        }
        self.sat_log.truncate(j);
        self.run_queue();
    }

    /// Settles propositions in order of h_max until the queue is empty.
    fn run_queue(&mut self) {
        let LmCut {
            queue,
            hmax,
            pop_log,
            sat_log,
            pre_of,
            unsat,
            op_h,
            supporter,
            sup_head,
            sup_next,
            cost,
            eff,
            goal,
            ..
        } = self;
        // Slices, not the vectors: their pointers stay in registers across the pushes.
        let (hmax, unsat, op_h, supporter) = (
            &mut hmax[..],
            &mut unsat[..],
            &mut op_h[..],
            &mut supporter[..],
        );
        let (sup_head, sup_next, cost) = (&mut sup_head[..], &mut sup_next[..], &cost[..]);
        let (pre_start, pre_data) = (&pre_of.start[..], &pre_of.data[..]);
        let (eff_start, eff_data) = (&eff.start[..], &eff.data[..]);
        while let Some((c, p)) = queue.pop() {
            let pu = p as usize;
            if c > hmax[pu] {
                continue;
            }
            if p == *goal && c == 0 {
                // The estimate is complete; the next evaluation starts afresh.
                queue.clear();
                return;
            }
            pop_log.push(p);
            for &o in &pre_data[pre_start[pu] as usize..pre_start[pu + 1] as usize] {
                let o = o as usize;
                unsat[o] -= 1;
                if unsat[o] == 0 {
                    // The last condition settled is one with maximal h_max: the supporter.
                    op_h[o] = c;
                    supporter[o] = p;
                    sup_next[o] = sup_head[pu];
                    sup_head[pu] = o as u32;
                    sat_log.push(o as u32);
                    let v = c.saturating_add(cost[o]);
                    for &e in &eff_data[eff_start[o] as usize..eff_start[o + 1] as usize] {
                        let e = e as usize;
                        if v < hmax[e] {
                            hmax[e] = v;
                            queue.push(v, e as u32);
                        }
                    }
                }
            }
        }
    }
}
