//! Numerical inverse kinematics: Levenberg–Marquardt (adaptively damped least squares) on the
//! tool pose, joint limits by clamping, random restarts, an optional acceptance test (collision).
//!
//! Why not an analytic solver: the PR2 arm has an IKFast solution, but the scene may bring any
//! URDF; a damped Newton step on a compiled chain converges in a handful of iterations from a
//! nearby seed and in a few dozen from a random one, well under the 50 µs budget.

use nalgebra::{Rotation3, Vector6};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use world::kinematics::Rt;
use world::{JointKind, Pose, Robot};

use crate::chain::{Chain, Frames, Jacobian, MAX_VARS, Prefix};
use crate::failure::{Collided, IkFailure, MotionError};

mod bound;
mod linalg;
pub use bound::ReachBound;
use linalg::{Gram, jt_times};

/// Slack on the reach bound, metres: far above the round-off of a chain's FK (~1e-15 m), far
/// below any tolerance worth asking for.
const REACH_MARGIN: f64 = 1e-6;

/// Settings of one IK call.
#[derive(Debug, Clone)]
pub struct IkOptions {
    /// Solve for the torso lift too (else it stays where the state has it).
    pub use_torso: bool,
    /// Attempts after the first (which starts at the given configuration).
    pub restarts: usize,
    /// Damped Newton iterations per attempt.
    pub iterations: usize,
    /// Largest accepted position error, metres.
    pub position_tolerance: f64,
    /// Largest accepted rotation error, radians.
    pub rotation_tolerance: f64,
    /// Reject solutions in collision (the caller's acceptance test does the checking).
    pub check_collisions: bool,
    /// Raised by another thread to stop the call early: looked at before every restart; the
    /// call then fails with [`IkFailure::Cancelled`]. `None`: never cancelled.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl IkOptions {
    /// True when the cancel flag is raised.
    #[inline]
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// Equal settings; cancel flags are equal when they are the same flag (or both absent).
impl PartialEq for IkOptions {
    fn eq(&self, o: &IkOptions) -> bool {
        self.use_torso == o.use_torso
            && self.restarts == o.restarts
            && self.iterations == o.iterations
            && self.position_tolerance == o.position_tolerance
            && self.rotation_tolerance == o.rotation_tolerance
            && self.check_collisions == o.check_collisions
            && match (&self.cancel, &o.cancel) {
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                (None, None) => true,
                _ => false,
            }
    }
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            use_torso: true,
            restarts: 40,
            iterations: 80,
            position_tolerance: 1e-4,
            rotation_tolerance: 1e-3,
            check_collisions: true,
            cancel: None,
        }
    }
}

/// A solver for one arm's tool frame (with or without the torso), reusable across calls.
#[derive(Debug, Clone)]
pub struct IkSolver {
    chain: Chain,
    lower: [f64; MAX_VARS],
    upper: [f64; MAX_VARS],
    continuous: [bool; MAX_VARS],
    n: usize,
}

impl IkSolver {
    /// A solver for arm `arm` (index into `robot.arms`); `use_torso` adds the torso lift.
    pub fn new(robot: &Robot, arm: usize, use_torso: bool) -> Result<IkSolver, MotionError> {
        let extra: &[usize] = if use_torso { &[robot.torso_dof] } else { &[] };
        Self::with_extra(robot, arm, extra)
    }

    /// A solver for arm `arm` that may also move the configuration indices `extra` (torso,
    /// base x, y, yaw: whole-body steps such as following a door's arc).
    pub fn with_extra(robot: &Robot, arm: usize, extra: &[usize]) -> Result<IkSolver, MotionError> {
        let a = robot.arms.get(arm).ok_or_else(|| {
            MotionError::Input(format!(
                "arm index {arm} does not exist (the robot has {})",
                robot.arms.len()
            ))
        })?;
        let mut vars = a.dofs.clone();
        vars.extend_from_slice(extra);
        let chain = Chain::new(&robot.model, a.tool, &vars)?;
        let mut lower = [0.0; MAX_VARS];
        let mut upper = [0.0; MAX_VARS];
        let mut continuous = [false; MAX_VARS];
        for (i, &d) in vars.iter().enumerate() {
            let j = robot.model.joint(robot.model.dofs[d]);
            continuous[i] = j.kind == JointKind::Continuous || !j.lower.is_finite();
            lower[i] = j.lower;
            upper[i] = j.upper;
        }
        Ok(IkSolver {
            chain,
            lower,
            upper,
            continuous,
            n: vars.len(),
        })
    }

    /// The configuration indices the solver changes.
    pub fn vars(&self) -> &[usize] {
        self.chain.vars()
    }

    /// The tool pose at robot configuration `q`.
    pub fn tool_pose(&self, q: &[f64]) -> Pose {
        self.chain.tip_pose(q).to_pose()
    }

    /// Solves for `world_from_tool`, starting from `q` (full robot configuration) and writing
    /// the solution into it. `accept` vets each converged solution (say, a collision check) and
    /// returns what it hit when it rejects one. On failure `q` holds its original values.
    pub fn solve(
        &self,
        q: &mut [f64],
        world_from_tool: &Pose,
        opts: &IkOptions,
        rng: &mut ChaCha8Rng,
        mut accept: impl FnMut(&[f64]) -> Result<(), Collided>,
    ) -> Result<(), IkFailure> {
        let target = Rt::from_pose(world_from_tool);
        let vars = self.chain.vars();
        let mut seed = [0.0; MAX_VARS];
        for (i, &d) in vars.iter().enumerate() {
            seed[i] = q.get(d).copied().ok_or_else(|| {
                MotionError::Input(format!(
                    "configuration has {} values, index {d} was needed",
                    q.len()
                ))
            })?;
        }
        let original = seed;
        // Only the variables change from here on, so the leading segments are evaluated once.
        let prefix = self.chain.fixed_prefix(q);
        // A target no configuration reaches within the tolerances (in a stance search that
        // runs dry, most pre-grasps: beyond the arm's span from where the base stands) skips
        // the descents but not the draws, so the random stream and every later decision stay
        // as they were.
        let least_miss = self
            .chain
            .reach_bound(&prefix, q, |v| (self.lower[v], self.upper[v]))
            .least_miss(&target, opts.rotation_tolerance);
        let out_of_reach = least_miss > opts.position_tolerance + REACH_MARGIN;
        let mut best = (f64::INFINITY, f64::INFINITY);
        let mut collided = Collided::new();
        let mut any_in_collision = false;
        for attempt in 0..=opts.restarts {
            if opts.cancelled() {
                for i in 0..self.n {
                    q[vars[i]] = original[i];
                }
                return Err(IkFailure::Cancelled);
            }
            if attempt > 0 {
                for i in 0..self.n {
                    let v = if self.continuous[i] {
                        original[i] + rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
                    } else {
                        rng.random_range(self.lower[i]..=self.upper[i])
                    };
                    q[vars[i]] = v;
                }
            } else {
                for i in 0..self.n {
                    q[vars[i]] = seed[i].clamp(self.lower[i], self.upper[i]);
                }
            }
            if out_of_reach {
                continue;
            }
            let (pe, re) = self.descend(q, &prefix, &target, opts);
            if pe < best.0 {
                best = (pe, re);
            }
            if pe > opts.position_tolerance || re > opts.rotation_tolerance {
                continue;
            }
            // Continuous joints: the equivalent angle nearest the seed, so paths don't spin.
            for i in 0..self.n {
                if self.continuous[i] {
                    q[vars[i]] = nearest_angle(q[vars[i]], original[i]);
                }
            }
            match accept(q) {
                Ok(()) => return Ok(()),
                Err(hit) => {
                    any_in_collision = true;
                    collided.merge(&hit);
                }
            }
        }
        for i in 0..self.n {
            q[vars[i]] = original[i];
        }
        if any_in_collision {
            Err(IkFailure::InCollision { collided })
        } else if out_of_reach {
            Err(IkFailure::Unreachable {
                position_error: least_miss,
                rotation_error: 0.0,
                restarts: opts.restarts,
            })
        } else {
            Err(IkFailure::Unreachable {
                position_error: best.0,
                rotation_error: best.1,
                restarts: opts.restarts,
            })
        }
    }

    /// Damped least squares from the values in `q`; returns the final (position, rotation) error.
    ///
    /// A rejected step (most of them once the damping climbs on a target that cannot be
    /// reached) costs only the tool pose: the Jacobian is assembled, and J Jᵀ formed, when a
    /// step is taken, and a retry with more damping reuses J Jᵀ. Same arithmetic, same bits.
    fn descend(&self, q: &mut [f64], prefix: &Prefix, target: &Rt, opts: &IkOptions) -> (f64, f64) {
        let vars = self.chain.vars();
        let n = self.n;
        let mut jac = Jacobian::zeros();
        let mut frames = Frames::default();
        let tip = self.chain.tip_pose_frames(prefix, q, &mut frames);
        self.chain.jacobian(&frames, &tip, &mut jac);
        let mut gram = Gram::of(&jac, n);
        let mut e = error(&tip, target);
        let mut cost = e.norm_squared();
        let mut lambda = 1e-3;
        let mut x = [0.0; MAX_VARS];
        for i in 0..n {
            x[i] = q[vars[i]];
        }
        let mut trial_frames = Frames::default();
        for _ in 0..opts.iterations {
            if e.fixed_rows::<3>(0).norm() <= opts.position_tolerance
                && e.fixed_rows::<3>(3).norm() <= opts.rotation_tolerance
            {
                break;
            }
            let Some(y) = gram.solve_damped(lambda * lambda, &e) else {
                lambda *= 10.0;
                continue;
            };
            let mut dq = jt_times(&jac, &y, n);
            // Keep a single step from flinging the arm across its range. (The columns from n
            // on are zero and cannot raise the largest.)
            let largest = dq[..n].iter().fold(dq[0].abs(), |m, x| m.max(x.abs()));
            if largest > 0.5 {
                let scale = 0.5 / largest;
                for d in &mut dq[..n] {
                    *d *= scale;
                }
            }
            let mut trial = x;
            for i in 0..n {
                let v = x[i] + dq[i];
                trial[i] = if self.continuous[i] {
                    v
                } else {
                    v.clamp(self.lower[i], self.upper[i])
                };
                q[vars[i]] = trial[i];
            }
            let trial_tip = self.chain.tip_pose_frames(prefix, q, &mut trial_frames);
            let e_trial = error(&trial_tip, target);
            let c = e_trial.norm_squared();
            if c < cost {
                x = trial;
                e = e_trial;
                cost = c;
                self.chain.jacobian(&trial_frames, &trial_tip, &mut jac);
                gram = Gram::of(&jac, n);
                lambda = (lambda * 0.2).max(1e-6);
            } else {
                lambda *= 8.0;
                if lambda > 1e2 {
                    break;
                }
            }
        }
        for i in 0..n {
            q[vars[i]] = x[i];
        }
        (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
    }
}

/// Target minus current: position difference, then the rotation vector taking current to target.
fn error(current: &Rt, target: &Rt) -> Vector6<f64> {
    let dp = target.t - current.t;
    let dr = rotation_log(&(target.r * current.r.transpose()));
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The rotation vector of a rotation matrix, robust to round-off: the angle from atan2 of the
/// skew part and the trace, so a matrix a hair off orthogonal near the identity (trace just
/// above 3) does not give acos(>1) = NaN.
pub fn rotation_log(r: &nalgebra::Matrix3<f64>) -> nalgebra::Vector3<f64> {
    let v = nalgebra::Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = v.norm();
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let angle = s.atan2(c);
    if s > 1e-9 {
        v * (angle / s)
    } else if c > 0.0 {
        // Near the identity: the skew part is the rotation vector to first order.
        v
    } else {
        // Near a half turn the skew part vanishes: fall back on the matrix's own axis.
        Rotation3::from_matrix_unchecked(*r).scaled_axis()
    }
}

/// `a` shifted by whole turns to lie within π of `reference`.
pub fn nearest_angle(a: f64, reference: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let d = (a - reference + PI).rem_euclid(TAU) - PI;
    reference + d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;
    use rand::SeedableRng;

    #[test]
    fn solves_a_reachable_pose_to_a_tenth_of_a_millimetre() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let solver = IkSolver::new(&scene.robot, 0, true).expect("solver");
        // A target produced by FK at a random in-limit configuration is reachable by construction.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut solved = 0;
        for _ in 0..20 {
            let mut q = st.robot.clone();
            for (i, &d) in solver.vars().iter().enumerate() {
                q[d] = if solver.continuous[i] {
                    rng.random_range(-3.0..3.0)
                } else {
                    rng.random_range(solver.lower[i]..=solver.upper[i])
                };
            }
            let target = solver.tool_pose(&q);
            let mut sol = st.robot.clone();
            let opts = IkOptions::default();
            if solver
                .solve(&mut sol, &target, &opts, &mut rng, |_| Ok(()))
                .is_ok()
            {
                let got = solver.tool_pose(&sol);
                assert!((got.translation.vector - target.translation.vector).norm() < 1e-4);
                assert!(got.rotation.angle_to(&target.rotation) < 1e-3);
                scene.robot.model.check_configuration(&sol).expect("limits");
                solved += 1;
            }
        }
        assert!(solved >= 19, "solved {solved} of 20");
    }

    #[test]
    fn a_raised_flag_stops_the_restarts_and_leaves_q_as_it_was() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let solver = IkSolver::new(&scene.robot, 0, false).expect("solver");
        let target = solver.tool_pose(&st.robot);
        let flag = Arc::new(AtomicBool::new(false));
        let opts = IkOptions {
            restarts: 40,
            cancel: Some(flag.clone()),
            ..IkOptions::default()
        };
        // Raised by the first solution's vetting, which rejects it: without the flag the
        // solver would go on through its restarts.
        let mut vetted = 0;
        let mut q = st.robot.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let r = solver.solve(&mut q, &target, &opts, &mut rng, |_| {
            vetted += 1;
            flag.store(true, Ordering::Relaxed);
            Err(Collided::new())
        });
        assert!(matches!(r, Err(IkFailure::Cancelled)), "{r:?}");
        assert_eq!(vetted, 1);
        assert_eq!(q, st.robot);
        assert_eq!(IkFailure::Cancelled.to_string(), "IK: cancelled");
        // Lowered again, the same call solves.
        flag.store(false, Ordering::Relaxed);
        assert!(
            solver
                .solve(&mut q, &target, &opts, &mut rng, |_| Ok(()))
                .is_ok()
        );
    }

    #[test]
    fn unreachable_target_reports_the_miss() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let solver = IkSolver::new(&scene.robot, 0, true).expect("solver");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let far = Pose::translation(st.robot[0] + 5.0, st.robot[1], 1.0);
        let mut q = st.robot.clone();
        let opts = IkOptions {
            restarts: 3,
            ..IkOptions::default()
        };
        match solver.solve(&mut q, &far, &opts, &mut rng, |_| Ok(())) {
            Err(IkFailure::Unreachable { position_error, .. }) => assert!(position_error > 3.0),
            other => panic!("expected Unreachable, got {other:?}"),
        }
        assert_eq!(q, st.robot, "a failed solve leaves the configuration alone");
    }

    #[test]
    fn rejected_solutions_report_what_they_hit() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let solver = IkSolver::new(&scene.robot, 0, false).expect("solver");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let target = solver.tool_pose(&st.robot);
        let mut q = st.robot.clone();
        let opts = IkOptions {
            restarts: 2,
            ..IkOptions::default()
        };
        let err = solver
            .solve(&mut q, &target, &opts, &mut rng, |_| {
                let mut c = Collided::new();
                c.add("fridge-door");
                Err(c)
            })
            .expect_err("every solution rejected");
        assert!(err.collided().contains("fridge-door"));
    }

    #[test]
    fn rotation_log_is_finite_near_the_identity_and_exact_elsewhere() {
        let mut m = nalgebra::Matrix3::identity();
        m[(0, 0)] += 1e-15;
        m[(1, 1)] += 1e-15;
        assert!(rotation_log(&m).iter().all(|x| x.is_finite()));
        let axis = nalgebra::Vector3::new(0.3, -0.5, 0.8).normalize() * 2.0;
        let r = Rotation3::new(axis);
        assert!((rotation_log(r.matrix()) - axis).norm() < 1e-12);
        let half = Rotation3::new(nalgebra::Vector3::x() * std::f64::consts::PI);
        assert!((rotation_log(half.matrix()).norm() - std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn nearest_angle_wraps() {
        let a = nearest_angle(7.0, 0.5);
        assert!((a - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
        assert!((nearest_angle(-3.0, 3.0) - (-3.0 + std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn a_target_beyond_reach_skips_the_descents_but_draws_the_same_numbers() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let solver = IkSolver::new(&scene.robot, 1, true).expect("solver");
        let here = solver.tool_pose(&st.robot);
        let far = Pose::from_parts(
            (here.translation.vector + nalgebra::Vector3::new(0.0, -1.6, 0.2)).into(),
            here.rotation,
        );
        let opts = IkOptions {
            restarts: 6,
            ..IkOptions::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut drawn = rng.clone();
        let mut q = st.robot.clone();
        let r = solver.solve(&mut q, &far, &opts, &mut rng, |_| Ok(()));
        match r {
            Err(IkFailure::Unreachable { position_error, .. }) => {
                assert!(position_error > 0.1, "{position_error}")
            }
            other => panic!("expected Unreachable, got {other:?}"),
        }
        assert_eq!(q, st.robot);
        // The draws of every restart, as a full search makes them.
        for _ in 0..opts.restarts {
            for i in 0..solver.n {
                if solver.continuous[i] {
                    drawn.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                } else {
                    drawn.random_range(solver.lower[i]..=solver.upper[i]);
                }
            }
        }
        assert_eq!(rng.random::<u64>(), drawn.random::<u64>());
    }

    #[test]
    fn targets_the_reach_bound_rules_out_are_missed_by_every_descent() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let opts = IkOptions::default();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut ruled_out = 0;
        for torso in [false, true] {
            let solver = IkSolver::new(&scene.robot, 0, torso).expect("solver");
            let prefix = solver.chain.fixed_prefix(&st.robot);
            let bound = solver
                .chain
                .reach_bound(&prefix, &st.robot, |v| (solver.lower[v], solver.upper[v]));
            for k in 0..40 {
                // Reached poses pushed out by 0 to 20 cm: some within reach, some not.
                let mut q = st.robot.clone();
                for (i, &d) in solver.vars().iter().enumerate() {
                    q[d] = if solver.continuous[i] {
                        rng.random_range(-3.0..3.0)
                    } else {
                        rng.random_range(solver.lower[i]..=solver.upper[i])
                    };
                }
                let tip = solver.chain.tip_pose(&q);
                let shoulder = solver.chain.tip_pose(&st.robot).t;
                let out = (tip.t - shoulder).normalize() * (0.2 * k as f64 / 40.0);
                let target = Rt {
                    r: tip.r,
                    t: tip.t + out,
                };
                if bound.least_miss(&target, opts.rotation_tolerance)
                    <= opts.position_tolerance + REACH_MARGIN
                {
                    continue;
                }
                ruled_out += 1;
                for _ in 0..10 {
                    let mut x = st.robot.clone();
                    for (i, &d) in solver.vars().iter().enumerate() {
                        x[d] =
                            rng.random_range(solver.lower[i].max(-3.0)..=solver.upper[i].min(3.0));
                    }
                    let (pe, re) = solver.descend(&mut x, &prefix, &target, &opts);
                    assert!(
                        pe > opts.position_tolerance || re > opts.rotation_tolerance,
                        "a ruled-out target was reached"
                    );
                }
            }
        }
        assert!(ruled_out >= 5, "only {ruled_out} targets ruled out");
    }
}
