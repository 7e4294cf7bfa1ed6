//! A bound on where a chain's tool can be, whatever its variables: IK skips the descents for
//! a target outside it (in a stance search that runs dry, most pre-grasps lie beyond the arm's
//! span from where the base stands).

use world::Vec3;
use world::kinematics::Rt;

use crate::chain::{Chain, Prefix, Segment};

/// Where a chain's tool can be, whatever its variables: the point the last joint's motion
/// ends at (tool pose minus the fixed tool offset) lies within `radius` of the segment
/// `start + dir * v`, `v` in `[lo, hi]`. See [`Chain::reach_bound`].
#[derive(Debug, Clone, Copy)]
pub struct ReachBound {
    start: Vec3,
    dir: Vec3,
    lo: f64,
    hi: f64,
    radius: f64,
    /// The tool frame's offset from that point, in tool axes.
    tool_offset: Vec3,
}

impl ReachBound {
    /// A lower bound on the position error of every configuration whose tool rotation is
    /// within `rotation_tolerance` (radians) of `target`'s; zero or less when the bound
    /// cannot rule the target out.
    pub fn least_miss(&self, target: &Rt, rotation_tolerance: f64) -> f64 {
        let anchor = target.t - target.r * self.tool_offset;
        let rel = anchor - self.start;
        let along = self.dir.norm_squared();
        let v = if along > 0.0 {
            (rel.dot(&self.dir) / along).clamp(self.lo, self.hi)
        } else {
            0.0
        };
        let gap = (rel - self.dir * v).norm();
        // A tool rotated by at most θ from the target's moves its offset by at most θ·|offset|.
        gap - self.radius - self.tool_offset.norm() * rotation_tolerance
    }
}

impl Chain {
    /// A region that holds the end of the last joint's motion at every configuration that
    /// agrees with `q` outside the variables and keeps variable `i` within `range(i)`: the
    /// leading slides (a torso lift) move a fixed point along a segment, the first revolute
    /// joint's origin rides on it, and the translations after it can at most add up.
    pub fn reach_bound(
        &self,
        prefix: &Prefix,
        q: &[f64],
        range: impl Fn(usize) -> (f64, f64),
    ) -> ReachBound {
        let value_range = |s: &Segment| -> (f64, f64) {
            let (lo, hi) = match s.var {
                Some(v) => range(v),
                None if self.vars.contains(&s.dof) => {
                    let i = self.vars.iter().position(|&d| d == s.dof).unwrap_or(0);
                    range(i)
                }
                None => {
                    let x = q.get(s.dof).copied().unwrap_or(0.0);
                    (x, x)
                }
            };
            let (a, b) = (s.multiplier * lo + s.offset, s.multiplier * hi + s.offset);
            (a.min(b), a.max(b))
        };
        let mut bound = ReachBound {
            start: prefix.0.t,
            dir: Vec3::zeros(),
            lo: 0.0,
            hi: 0.0,
            radius: 0.0,
            tool_offset: self.last_from_tip.r.transpose() * self.last_from_tip.t,
        };
        let mut rot = prefix.0.r;
        let mut rigid = true;
        for s in &self.segments[self.first_moving..] {
            let (lo, hi) = value_range(s);
            if rigid {
                // Up to the first revolute joint the frame's rotation is fixed, so its
                // translations are fixed vectors.
                bound.start += rot * s.prev_from_joint.t;
                rot *= s.prev_from_joint.r;
                match s.motion.slide() {
                    Some(a) if lo == hi => bound.start += rot * (a * lo),
                    Some(a) if bound.dir == Vec3::zeros() => {
                        bound.dir = rot * a;
                        bound.lo = lo;
                        bound.hi = hi;
                    }
                    Some(a) => bound.radius += a.norm() * lo.abs().max(hi.abs()),
                    None => rigid = false,
                }
            } else {
                bound.radius += s.prev_from_joint.t.norm();
                if let Some(a) = s.motion.slide() {
                    bound.radius += a.norm() * lo.abs().max(hi.abs());
                }
            }
        }
        bound
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;

    #[test]
    fn the_reach_bound_holds_every_configuration_and_rules_out_far_points() {
        use rand::{RngExt, SeedableRng};
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let robot = &scene.robot;
        let arm = &robot.arms[0];
        let mut with_torso = arm.dofs.clone();
        with_torso.push(robot.torso_dof);
        // Base x and y are two leading slides: the first one spans the segment, the second
        // widens the radius.
        let mut whole_body = arm.dofs.clone();
        whole_body.extend_from_slice(&robot.base_dofs);
        let limits = |d: usize| {
            let j = robot.model.joint(robot.model.dofs[d]);
            if j.lower.is_finite() {
                (j.lower, j.upper)
            } else {
                (-4.0, 4.0)
            }
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for vars in [arm.dofs.clone(), with_torso, whole_body] {
            let chain = Chain::new(&robot.model, arm.tool, &vars).expect("chain");
            let prefix = chain.fixed_prefix(&st.robot);
            let bound = chain.reach_bound(&prefix, &st.robot, |i| limits(vars[i]));
            let mut widest: f64 = 0.0;
            for _ in 0..2000 {
                let mut q = st.robot.clone();
                for &d in &vars {
                    let (lo, hi) = limits(d);
                    q[d] = rng.random_range(lo..=hi);
                }
                let tip = chain.tip_pose(&q);
                // Exact rotation: no slack, so the bound must not exceed round-off.
                let miss = bound.least_miss(&tip, 0.0);
                assert!(miss < 1e-12, "{vars:?}: a reached pose ruled out by {miss}");
                widest = widest.max(-miss);
                // Moved 0.1 m beyond the bound's edge, it must be ruled out.
                let far = Rt {
                    r: tip.r,
                    t: tip.t + (tip.t - bound.start).normalize() * (bound.radius * 3.0 + 2.0),
                };
                assert!(bound.least_miss(&far, 1e-3) > 0.1, "{vars:?}");
            }
            assert!(widest.is_finite(), "{vars:?}");
        }
    }
}
