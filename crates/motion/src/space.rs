//! A joint space to plan in: limits, which dimensions wrap around (continuous joints, base
//! yaw), and the resolution edges are checked at.
//!
//! Tree edges are checked at [`ANGLE_RESOLUTION`] / [`LINEAR_RESOLUTION`]; a path the planner
//! returns is checked again at twice that density ([`FINAL_REFINEMENT`]), the density the
//! executor's validator uses, so a plan never fails the executor's check for resolution alone.
//!
//! Distances are measured in *resolution steps*: dimension `i` contributes `Δ_i / res_i`, so a
//! distance of 1 is one collision check along an edge, whatever mixes of metres and radians the
//! space holds.

use std::f64::consts::{PI, TAU};

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Edge-check resolution of arm, torso and base-yaw joints: 2 degrees.
pub const ANGLE_RESOLUTION: f64 = 2.0 * PI / 180.0;
/// Edge-check resolution of base translation and prismatic joints: 1 cm.
pub const LINEAR_RESOLUTION: f64 = 0.01;
/// Returned paths (and the validator) are checked this many times more finely: 1° / 5 mm.
pub const FINAL_REFINEMENT: f64 = 2.0;

/// Limits, wrap-around and resolution of each dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpace {
    /// Lower limit per dimension (for wrapping dimensions: where sampling starts).
    pub lower: Vec<f64>,
    /// Upper limit per dimension.
    pub upper: Vec<f64>,
    /// Wrapping dimensions take the short way round and have no limits.
    pub wrap: Vec<bool>,
    /// Largest change per dimension between two consecutive checked states.
    pub resolution: Vec<f64>,
}

impl JointSpace {
    /// The same space checked `factor` times more finely.
    pub fn refined(&self, factor: f64) -> JointSpace {
        let mut s = self.clone();
        for r in &mut s.resolution {
            *r /= factor;
        }
        s
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Signed difference `b - a` in dimension `i` (the short way round when wrapping).
    #[inline]
    pub fn delta(&self, i: usize, a: f64, b: f64) -> f64 {
        let d = b - a;
        if self.wrap[i] {
            // Already the short way (most steps): `rem_euclid` would return `x` as it is, and
            // its `fmod` costs more than the rest of a nearest-neighbour scan.
            let x = d + PI;
            if (0.0..TAU).contains(&x) {
                x - PI
            } else {
                x.rem_euclid(TAU) - PI
            }
        } else {
            d
        }
    }

    /// Distance in resolution steps.
    #[inline]
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..a.len() {
            let d = self.delta(i, a[i], b[i]) / self.resolution[i];
            s += d * d;
        }
        s.sqrt()
    }

    /// Number of intervals an edge from `a` to `b` is checked in (at least 1).
    #[inline]
    pub fn intervals(&self, a: &[f64], b: &[f64]) -> usize {
        let mut m: f64 = 0.0;
        for i in 0..a.len() {
            m = m.max((self.delta(i, a[i], b[i]) / self.resolution[i]).abs());
        }
        (m.ceil() as usize).max(1)
    }

    /// `a + t (b - a)` into `out` (the short way round when wrapping).
    #[inline]
    pub fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
        for i in 0..a.len() {
            out[i] = a[i] + t * self.delta(i, a[i], b[i]);
        }
    }

    /// A uniform sample into `out`.
    pub fn sample(&self, rng: &mut ChaCha8Rng, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = if self.wrap[i] {
                rng.random_range(-PI..PI)
            } else if self.upper[i] > self.lower[i] {
                rng.random_range(self.lower[i]..=self.upper[i])
            } else {
                self.lower[i]
            };
        }
    }

    /// True when every non-wrapping value is within its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.iter().enumerate().all(|(i, &v)| {
            v.is_finite()
                && (self.wrap[i] || (v >= self.lower[i] - 1e-9 && v <= self.upper[i] + 1e-9))
        })
    }

    /// Checks the edge `a → b` at the space's resolution in bisection order (midpoint first,
    /// then quarter points...), so a blocked edge is usually found after a few checks. The end
    /// points are not checked; true when every point is valid. `buf` must have
    /// [`JointSpace::dim`] entries (it holds the failing point on return false).
    pub fn edge_valid(
        &self,
        a: &[f64],
        b: &[f64],
        buf: &mut [f64],
        valid: &mut impl FnMut(&[f64]) -> bool,
    ) -> bool {
        self.edge_levels_valid(a, b, 0..u32::MAX, buf, valid)
    }

    /// The bisection levels `levels` of [`JointSpace::edge_valid`]: level 0 is the point
    /// nearest the middle, level `l` the odd multiples of `2^-(l+1)` of the edge (rounded to
    /// the resolution lattice). Checking levels `0..k` and later `k..` checks every point
    /// exactly once, so a planner can test an edge coarsely and finish the test only for the
    /// edges of a path it is about to return.
    pub fn edge_levels_valid(
        &self,
        a: &[f64],
        b: &[f64],
        levels: std::ops::Range<u32>,
        buf: &mut [f64],
        valid: &mut impl FnMut(&[f64]) -> bool,
    ) -> bool {
        let n = self.intervals(a, b);
        let m = n.next_power_of_two();
        for level in levels {
            let stride = m.checked_shr(level).unwrap_or(0);
            if stride < 2 {
                break;
            }
            let half = stride / 2;
            let mut k = half;
            while k < n {
                self.interpolate(a, b, k as f64 / n as f64, buf);
                if !valid(buf) {
                    return false;
                }
                k += stride;
            }
        }
        true
    }

    /// Number of bisection levels of the edge `a → b` (see [`JointSpace::edge_levels_valid`]).
    pub fn edge_levels(&self, a: &[f64], b: &[f64]) -> u32 {
        self.intervals(a, b).next_power_of_two().trailing_zeros()
    }
}

impl JointSpace {
    /// The second pass of a path check at twice the density: the midpoints of the intervals
    /// [`JointSpace::edge_valid`] checked (those end points were checked already), coarse to
    /// fine.
    pub fn edge_midpoints_valid(
        &self,
        a: &[f64],
        b: &[f64],
        buf: &mut [f64],
        valid: &mut impl FnMut(&[f64]) -> bool,
    ) -> bool {
        let n = self.intervals(a, b);
        let m = n.next_power_of_two();
        // Interval k's midpoint is (2k + 1) / 2n; visit k in bit-reversed order.
        let bits = m.trailing_zeros();
        for i in 0..m {
            let k = if bits == 0 {
                0
            } else {
                i.reverse_bits() >> (usize::BITS - bits)
            };
            if k >= n {
                continue;
            }
            self.interpolate(a, b, (2 * k + 1) as f64 / (2 * n) as f64, buf);
            if !valid(buf) {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> JointSpace {
        JointSpace {
            lower: vec![-1.0, -PI],
            upper: vec![1.0, PI],
            wrap: vec![false, true],
            resolution: vec![0.1, 0.1],
        }
    }

    #[test]
    fn wrapping_takes_the_short_way() {
        let s = space();
        let d = s.delta(1, 3.0, -3.0);
        assert!((d - (TAU - 6.0)).abs() < 1e-12);
        let mut out = [0.0; 2];
        s.interpolate(&[0.0, 3.0], &[0.0, -3.0], 0.5, &mut out);
        assert!((out[1] - (3.0 + (TAU - 6.0) / 2.0)).abs() < 1e-12);
    }

    #[test]
    fn edge_check_visits_every_interior_point_once_coarse_first() {
        let s = space();
        let mut seen = Vec::new();
        let mut buf = [0.0; 2];
        let r = s.edge_valid(&[0.0, 0.0], &[0.7, 0.0], &mut buf, &mut |q| {
            seen.push((q[0] * 10.0).round() as i32);
            true
        });
        assert!(r);
        assert_eq!(seen[0], 4, "midpoint-ish first: {seen:?}");
        let mut sorted = seen.clone();
        sorted.sort();
        assert_eq!(sorted, vec![1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn midpoints_pass_visits_each_midpoint_once() {
        let s = space();
        let mut seen = Vec::new();
        let mut buf = [0.0; 2];
        let r = s.edge_midpoints_valid(&[0.0, 0.0], &[0.5, 0.0], &mut buf, &mut |q| {
            seen.push((q[0] * 100.0).round() as i32);
            true
        });
        assert!(r);
        seen.sort();
        assert_eq!(seen, vec![5, 15, 25, 35, 45]);
    }

    #[test]
    fn split_levels_visit_the_same_points_as_the_whole_check() {
        let s = space();
        let (a, b) = ([0.0, 0.0], [0.93, -0.4]);
        let mut whole = Vec::new();
        let mut buf = [0.0; 2];
        assert!(s.edge_valid(&a, &b, &mut buf, &mut |q| {
            whole.push(q.to_vec());
            true
        }));
        let levels = s.edge_levels(&a, &b);
        assert!(levels >= 3, "{levels}");
        let mut split = Vec::new();
        for r in [0..1, 1..3, 3..u32::MAX] {
            assert!(s.edge_levels_valid(&a, &b, r, &mut buf, &mut |q| {
                split.push(q.to_vec());
                true
            }));
        }
        assert_eq!(whole, split);
        assert_eq!(whole.len(), s.intervals(&a, &b) - 1);
    }

    #[test]
    fn edge_check_stops_at_the_first_blocked_point() {
        let s = space();
        let mut calls = 0;
        let mut buf = [0.0; 2];
        let r = s.edge_valid(&[0.0, 0.0], &[1.0, 0.0], &mut buf, &mut |q| {
            calls += 1;
            q[0] < 0.45
        });
        assert!(!r);
        assert!(calls <= 2, "{calls}");
    }
}
