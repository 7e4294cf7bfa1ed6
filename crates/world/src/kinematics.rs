//! Fast forward kinematics and Jacobians.
//!
//! [`Model::forward_kinematics`] composes unit quaternions and is the reference. The hot paths
//! (collision checking, IK) use [`CompiledFk`]: joints flattened into a parent-before-child
//! program of 3x3-matrix transforms, with the common case (identity origin rotation,
//! axis-aligned joint axis) composed in a dozen multiplications. [`ArmChain`] is the one-arm
//! fast path: base and torso are taken as fixed, fixed joints are folded into the next moving
//! joint, and only the arm's joints are evaluated.

use nalgebra::{DMatrix, Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::geometry::{Point, Pose, Vec3};
use crate::model::{JointId, JointKind, LinkId, Model};

/// A rigid transform as rotation matrix + translation (cheaper to compose than quaternions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rt {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation.
    pub t: Vector3<f64>,
}

impl Rt {
    /// The identity.
    pub fn identity() -> Rt {
        Rt {
            r: Matrix3::identity(),
            t: Vector3::zeros(),
        }
    }

    /// From a [`Pose`].
    pub fn from_pose(p: &Pose) -> Rt {
        Rt {
            r: *p.rotation.to_rotation_matrix().matrix(),
            t: p.translation.vector,
        }
    }

    /// To a [`Pose`].
    pub fn to_pose(&self) -> Pose {
        Pose::from_parts(
            self.t.into(),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r)),
        )
    }

    /// `self * other`.
    #[inline]
    pub fn mul(&self, o: &Rt) -> Rt {
        Rt {
            r: self.r * o.r,
            t: self.r * o.t + self.t,
        }
    }

    /// Maps a point.
    #[inline]
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.r * p + self.t
    }

    /// Maps a point given as a [`Point`].
    #[inline]
    pub fn apply_point(&self, p: &Point) -> Point {
        Point::from(self.apply(&p.coords))
    }
}

#[derive(Debug, Clone, Copy)]
enum Motion {
    Fixed,
    /// Rotation about a coordinate axis (0, 1, 2) with a sign.
    RotAxis(usize, f64),
    RotGeneral(Unit<Vec3>),
    Slide(Vec3),
}

#[derive(Debug, Clone, Copy)]
enum Source {
    Const,
    Dof(usize),
    Mimic(usize, f64, f64),
}

#[derive(Debug, Clone, Copy)]
struct Step {
    parent: usize,
    child: usize,
    origin: Rt,
    origin_rot_identity: bool,
    /// The origin does not translate (most PR2 roll joints and the fixed joints between an arm's
    /// links): the child's position is the parent's, with no product.
    origin_at_zero: bool,
    motion: Motion,
    source: Source,
}

/// `y.round()` (half away from zero, the sign of zero kept) for |y| < 2^52, inline: without
/// SSE4.1 `f64::round` is a library call, ≈ 25 instructions on every joint of every check.
#[inline(always)]
fn round(y: f64) -> f64 {
    let t = y as i64 as f64;
    // Exact: `y - trunc(y)` is y's fractional bits.
    let d = y - t;
    let k = if d >= 0.5 {
        t + 1.0
    } else if d <= -0.5 {
        t - 1.0
    } else {
        t
    };
    k.copysign(y)
}

/// sin and cos together, to ~1e-15 for |x| < 1e6 (libm computes the two separately, and the
/// pair is most of the cost of a joint in the FK loop).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // One compare for NaN, the infinities and the large: NaN fails `<=`.
    let reducible = x.abs() <= 1.0e6;
    if !reducible {
        return x.sin_cos();
    }
    // x = k * pi/2 + r with |r| <= pi/4; pi/2 split in two parts for an exact-ish reduction.
    const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
    const PIO2_LO: f64 = 6.123_233_995_736_766e-17;
    let k = round(x * std::f64::consts::FRAC_2_PI);
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    // Taylor series to r^17 / r^18: error below 1e-17 on |r| <= pi/4.
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0
                        + r2 * (1.0 / 362_880.0
                            + r2 * (-1.0 / 39_916_800.0
                                + r2 * (1.0 / 6_227_020_800.0
                                    + r2 * (-1.0 / 1_307_674_368_000.0
                                        + r2 * (1.0 / 355_687_428_096_000.0)))))))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0
                                    + r2 * (1.0 / 20_922_789_888_000.0
                                        + r2 * (-1.0 / 6_402_373_705_728_000.0)))))))));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Axis-aligned unit vector → (axis index, sign).
fn aligned(axis: &Vec3) -> Option<(usize, f64)> {
    for i in 0..3 {
        let others = (0..3).filter(|&k| k != i).all(|k| axis[k].abs() < 1e-12);
        if others && (axis[i].abs() - 1.0).abs() < 1e-12 {
            return Some((i, axis[i].signum()));
        }
    }
    None
}

/// `r * Rot(axis, angle)` written into `out`, specialised for coordinate axes.
#[inline]
fn rotate_about_into(r: &Matrix3<f64>, axis: usize, s: f64, c: f64, out: &mut Matrix3<f64>) {
    // Post-multiplying by a rotation about axis i mixes the other two columns.
    let (a, b) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let ca = r.column(a).into_owned();
    let cb = r.column(b).into_owned();
    out.set_column(axis, &r.column(axis));
    out.set_column(a, &(ca * c + cb * s));
    out.set_column(b, &(cb * c - ca * s));
}

/// `r * Rot(axis, angle)`, specialised for coordinate axes.
#[inline]
fn rotate_about(r: &Matrix3<f64>, axis: usize, s: f64, c: f64) -> Matrix3<f64> {
    let mut out = *r;
    rotate_about_into(r, axis, s, c, &mut out);
    out
}

/// The transform of link `parent` to read and that of `child` to write (`None` when they are
/// the same link or out of range).
#[inline]
fn parent_and_child(out: &mut [Rt], parent: usize, child: usize) -> Option<(&Rt, &mut Rt)> {
    if parent < child {
        let (head, tail) = out.split_at_mut(child);
        Some((head.get(parent)?, tail.first_mut()?))
    } else if child < parent {
        let (head, tail) = out.split_at_mut(parent);
        Some((tail.first()?, head.get_mut(child)?))
    } else {
        None
    }
}

/// A model's forward kinematics compiled into a flat program of matrix transforms.
#[derive(Debug, Clone)]
pub struct CompiledFk {
    steps: Vec<Step>,
    links: usize,
    root: usize,
}

impl CompiledFk {
    /// Compiles `model`.
    pub fn new(model: &Model) -> CompiledFk {
        let steps = model
            .topological
            .iter()
            .map(|&jid| {
                let j = model.joint(jid);
                let origin = Rt::from_pose(&j.parent_from_joint);
                let origin_rot_identity = (origin.r - Matrix3::identity()).abs().max() < 1e-12;
                let motion = match j.kind {
                    JointKind::Fixed => Motion::Fixed,
                    JointKind::Revolute | JointKind::Continuous => match aligned(&j.axis) {
                        Some((i, s)) => Motion::RotAxis(i, s),
                        None => Motion::RotGeneral(j.axis),
                    },
                    JointKind::Prismatic => Motion::Slide(j.axis.into_inner()),
                };
                let source = match (j.dof, j.mimic) {
                    (Some(d), _) => Source::Dof(d),
                    (None, Some(m)) => match model.joint(m.master).dof {
                        Some(d) => Source::Mimic(d, m.multiplier, m.offset),
                        None => Source::Const,
                    },
                    _ => Source::Const,
                };
                Step {
                    parent: j.parent.0,
                    child: j.child.0,
                    origin_at_zero: origin.t == Vector3::zeros(),
                    origin,
                    origin_rot_identity,
                    motion,
                    source,
                }
            })
            .collect();
        CompiledFk {
            steps,
            links: model.links.len(),
            root: model.root.0,
        }
    }

    /// Number of links (length of the output slice).
    pub fn link_count(&self) -> usize {
        self.links
    }

    /// World transform of every link into `out` (length ≥ link count; shorter does nothing).
    #[inline]
    pub fn compute(&self, q: &[f64], world_from_root: &Rt, out: &mut [Rt]) {
        if out.len() < self.links {
            return;
        }
        out[self.root] = *world_from_root;
        for s in &self.steps {
            let value = match s.source {
                Source::Const => 0.0,
                Source::Dof(d) => q.get(d).copied().unwrap_or(0.0),
                Source::Mimic(d, m, o) => m * q.get(d).copied().unwrap_or(0.0) + o,
            };
            // The parent by reference and the child written in place: copying the two
            // transforms through the stack was over half of a step.
            let Some((p, child)) = parent_and_child(out, s.parent, s.child) else {
                continue;
            };
            let t = if s.origin_at_zero {
                p.t
            } else {
                p.r * s.origin.t + p.t
            };
            // By reference too when the origin does not rotate (most steps).
            let turned;
            let r = if s.origin_rot_identity {
                &p.r
            } else {
                turned = p.r * s.origin.r;
                &turned
            };
            match s.motion {
                Motion::Fixed => {
                    child.r = *r;
                    child.t = t;
                }
                Motion::RotAxis(i, sign) => {
                    let (sn, cs) = sin_cos(sign * value);
                    rotate_about_into(r, i, sn, cs, &mut child.r);
                    child.t = t;
                }
                Motion::RotGeneral(axis) => {
                    child.r = r * Rotation3::from_axis_angle(&axis, value).matrix();
                    child.t = t;
                }
                Motion::Slide(axis) => {
                    child.r = *r;
                    child.t = t + r * (axis * value);
                }
            }
        }
    }
}

/// One arm's chain from the link above its first joint to its tool frame.
#[derive(Debug, Clone)]
pub struct ArmChain {
    /// The link the chain hangs from (torso for a PR2 arm).
    pub parent: LinkId,
    /// Configuration indices of the chain's joints, in order.
    pub dofs: Vec<usize>,
    origins: Vec<Rt>,
    /// Origins without rotation skip a matrix product.
    plain: Vec<bool>,
    axes: Vec<(usize, f64)>,
    tool: Rt,
}

impl ArmChain {
    /// The chain of `dofs` (revolute joints about coordinate axes, in order) ending at `tool`.
    pub fn new(model: &Model, dofs: &[usize], tool: LinkId) -> Result<ArmChain> {
        let chain = model.chain_to(tool);
        let joint_ids: Vec<JointId> = dofs.iter().map(|&d| model.dofs[d]).collect();
        let first = joint_ids
            .first()
            .and_then(|j| chain.iter().position(|c| c == j))
            .ok_or_else(|| {
                Error::State("arm chain: the first joint is not above the tool".into())
            })?;
        let parent = model.joint(chain[first]).parent;
        let mut origins = Vec::new();
        let mut axes = Vec::new();
        let mut pending = Rt::identity();
        let mut next = 0;
        for &jid in &chain[first..] {
            let j = model.joint(jid);
            pending = pending.mul(&Rt::from_pose(&j.parent_from_joint));
            if j.kind == JointKind::Fixed {
                continue;
            }
            if joint_ids.get(next) != Some(&jid) {
                return Err(Error::State(format!(
                    "arm chain: moving joint `{}` is on the way to the tool but not in the arm",
                    j.name
                )));
            }
            let axis = match (j.kind, aligned(&j.axis)) {
                (JointKind::Revolute | JointKind::Continuous, Some(a)) => a,
                _ => {
                    return Err(Error::State(format!(
                        "arm chain: joint `{}` must be revolute about a coordinate axis for the fast path",
                        j.name
                    )));
                }
            };
            origins.push(pending);
            axes.push(axis);
            pending = Rt::identity();
            next += 1;
        }
        if next != joint_ids.len() {
            return Err(Error::State(
                "arm chain: some arm joints are not above the tool".into(),
            ));
        }
        let plain = origins
            .iter()
            .map(|o| (o.r - Matrix3::identity()).abs().max() < 1e-12)
            .collect();
        Ok(ArmChain {
            parent,
            dofs: dofs.to_vec(),
            plain,
            origins,
            axes,
            tool: pending,
        })
    }

    /// Tool frame in the world given the parent link's world transform and the arm's values.
    #[inline]
    pub fn tool_pose(&self, world_from_parent: &Rt, q_arm: &[f64]) -> Rt {
        let mut x = *world_from_parent;
        for (((o, &(axis, sign)), &v), &plain) in self
            .origins
            .iter()
            .zip(&self.axes)
            .zip(q_arm)
            .zip(&self.plain)
        {
            let t = x.r * o.t + x.t;
            let r = if plain { x.r } else { x.r * o.r };
            let (s, c) = sin_cos(sign * v);
            x = Rt {
                r: rotate_about(&r, axis, s, c),
                t,
            };
        }
        x.mul(&self.tool)
    }
}

/// Geometric Jacobian (6 x n: linear velocity rows then angular) of `tool` in the world frame,
/// for the listed degrees of freedom (any mix of arm, torso, base joints).
pub fn jacobian(
    model: &Model,
    fk: &CompiledFk,
    q: &[f64],
    world_from_root: &Rt,
    tool: LinkId,
    dofs: &[usize],
    scratch: &mut Vec<Rt>,
) -> DMatrix<f64> {
    scratch.resize(fk.link_count(), Rt::identity());
    fk.compute(q, world_from_root, scratch);
    let p_tool = scratch[tool.0].t;
    let mut jac = DMatrix::zeros(6, dofs.len());
    for (col, &d) in dofs.iter().enumerate() {
        let Some(&jid) = model.dofs.get(d) else {
            continue;
        };
        let j = model.joint(jid);
        let parent = scratch[j.parent.0];
        let frame = parent.mul(&Rt::from_pose(&j.parent_from_joint));
        let axis = frame.r * j.axis.into_inner();
        match j.kind {
            JointKind::Revolute | JointKind::Continuous => {
                let v = axis.cross(&(p_tool - frame.t));
                jac.fixed_view_mut::<3, 1>(0, col).copy_from(&v);
                jac.fixed_view_mut::<3, 1>(3, col).copy_from(&axis);
            }
            JointKind::Prismatic => {
                jac.fixed_view_mut::<3, 1>(0, col).copy_from(&axis);
            }
            JointKind::Fixed => {}
        }
    }
    jac
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn pr2() -> crate::Robot {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/robots/pr2.toml");
        crate::Robot::load(p).expect("pr2")
    }

    fn sample_q(robot: &crate::Robot, k: f64) -> Vec<f64> {
        let m = &robot.model;
        m.dofs
            .iter()
            .enumerate()
            .map(|(i, &j)| {
                let j = m.joint(j);
                let (lo, hi) = if j.lower.is_finite() {
                    (j.lower, j.upper)
                } else {
                    (-3.0, 3.0)
                };
                let u = ((i as f64 * 0.618 + k) * 7.31).sin() * 0.5 + 0.5;
                lo + (hi - lo) * u
            })
            .collect()
    }

    #[test]
    fn sin_cos_matches_libm() {
        let mut x = -40.0;
        while x < 40.0 {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() < 1e-14 && (c - x.cos()).abs() < 1e-14,
                "{x}"
            );
            x += 0.0137;
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    /// The inline rounding must be `f64::round` bit for bit where `sin_cos` uses it (halves,
    /// their neighbours, signed zeros, the guard's edge).
    #[test]
    fn round_is_f64_round() {
        let mut ys = vec![0.0, -0.0, 0.3, -0.3, 6.4e5, -6.4e5, 6.366_197_723_675_814e5];
        for n in -2000..=2000 {
            let h = n as f64 + 0.5;
            ys.extend([
                h,
                h.next_up(),
                h.next_down(),
                n as f64,
                (n as f64).next_down(),
            ]);
            ys.push(n as f64 * 317.123_456_789);
        }
        for y in ys {
            assert_eq!(round(y).to_bits(), y.round().to_bits(), "{y}");
        }
        let mut x = -1.0e6;
        while x <= 1.0e6 {
            let y = x * std::f64::consts::FRAC_2_PI;
            assert_eq!(round(y).to_bits(), y.round().to_bits(), "{x}");
            x += 97.3;
        }
    }

    #[test]
    fn compiled_fk_matches_reference() {
        let r = pr2();
        let fk = CompiledFk::new(&r.model);
        let mut out = vec![Rt::identity(); fk.link_count()];
        for k in 0..5 {
            let q = sample_q(&r, k as f64);
            let reference = r.model.forward_kinematics(&q, &Pose::identity());
            fk.compute(&q, &Rt::identity(), &mut out);
            for (a, b) in reference.iter().zip(&out) {
                let b = b.to_pose();
                assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
                assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
            }
        }
    }

    #[test]
    fn arm_chain_matches_full_fk() {
        let r = pr2();
        let fk = CompiledFk::new(&r.model);
        let mut out = vec![Rt::identity(); fk.link_count()];
        for arm in &r.arms {
            let chain = ArmChain::new(&r.model, &arm.dofs, arm.tool).expect("chain");
            let q = sample_q(&r, 0.3);
            fk.compute(&q, &Rt::identity(), &mut out);
            let q_arm: Vec<f64> = arm.dofs.iter().map(|&d| q[d]).collect();
            let tool = chain.tool_pose(&out[chain.parent.0], &q_arm);
            assert!((tool.t - out[arm.tool.0].t).norm() < 1e-9);
            assert!((tool.r - out[arm.tool.0].r).abs().max() < 1e-9);
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let r = pr2();
        let fk = CompiledFk::new(&r.model);
        let arm = &r.arms[0];
        let mut dofs = arm.dofs.clone();
        dofs.push(r.torso_dof);
        dofs.extend(r.base_dofs);
        let q = sample_q(&r, 1.7);
        let mut scratch = Vec::new();
        let jac = jacobian(
            &r.model,
            &fk,
            &q,
            &Rt::identity(),
            arm.tool,
            &dofs,
            &mut scratch,
        );
        let tool_at = |q: &[f64]| {
            let mut out = vec![Rt::identity(); fk.link_count()];
            fk.compute(q, &Rt::identity(), &mut out);
            out[arm.tool.0]
        };
        let h = 1e-6;
        let x0 = tool_at(&q);
        for (col, &d) in dofs.iter().enumerate() {
            let mut q1 = q.clone();
            q1[d] += h;
            let x1 = tool_at(&q1);
            let v = (x1.t - x0.t) / h;
            let dr = x1.r * x0.r.transpose();
            let w = Vector3::new(
                dr[(2, 1)] - dr[(1, 2)],
                dr[(0, 2)] - dr[(2, 0)],
                dr[(1, 0)] - dr[(0, 1)],
            ) / (2.0 * h);
            for i in 0..3 {
                assert!((jac[(i, col)] - v[i]).abs() < 1e-4, "v col {col}");
                assert!((jac[(3 + i, col)] - w[i]).abs() < 1e-4, "w col {col}");
            }
        }
    }
}
