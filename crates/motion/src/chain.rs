//! A kinematic chain compiled from a [`world::Model`] for fast, allocation-free forward
//! kinematics and Jacobians of one tool frame.
//!
//! World has the whole-tree FK (`CompiledFk`), an arm-only FK (`ArmChain`, base and torso fixed)
//! and a general Jacobian that allocates a `DMatrix` and evaluates every link. IK needs the tool
//! pose *and* its Jacobian for the arm plus, optionally, the torso (and base for whole-body
//! steps), in one pass with no allocation: that is this chain, root to tool, fixed joints folded
//! into their neighbours, a fixed-size 6 × 10 Jacobian.

use nalgebra::{Matrix3, Rotation3, SMatrix, Unit};
use world::kinematics::Rt;
use world::{JointKind, LinkId, Model, Vec3};

use crate::failure::MotionError;

/// The most variables a chain may have (7 arm joints + torso, with room to spare).
pub const MAX_VARS: usize = 10;

/// A 6 × [`MAX_VARS`] geometric Jacobian: rows are linear then angular velocity, in world axes.
pub type Jacobian = SMatrix<f64, 6, MAX_VARS>;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Motion {
    /// Rotation about coordinate axis 0, 1 or 2 with a sign.
    RotAxis(usize, f64),
    RotGeneral(Unit<Vec3>),
    /// Translation along coordinate axis 0, 1 or 2 with a sign.
    SlideAxis(usize, f64),
    Slide(Vec3),
}

impl Motion {
    /// The unit axis of a slide.
    pub(crate) fn slide(&self) -> Option<Vec3> {
        match *self {
            Motion::SlideAxis(i, sign) => {
                let mut a = Vec3::zeros();
                a[i] = sign;
                Some(a)
            }
            Motion::Slide(a) => Some(a),
            _ => None,
        }
    }
}

/// A fixed transform by how much of it differs from the identity (URDF joints mostly sit on a
/// parent axis with no rotation). Applying it leaves out products with exact zeros and ones,
/// so the result has the bits of the full product, but for the sign of a zero.
#[derive(Debug, Clone, Copy)]
enum Offset {
    Identity,
    /// A shift along one coordinate axis.
    Axis(usize, f64),
    /// A shift, no rotation.
    Shift(Vec3),
    General(Rt),
}

impl Offset {
    fn of(rt: &Rt) -> Offset {
        if rt.r != Matrix3::identity() {
            return Offset::General(*rt);
        }
        let nonzero: Vec<usize> = (0..3).filter(|&i| rt.t[i] != 0.0).collect();
        match nonzero[..] {
            [] => Offset::Identity,
            [i] => Offset::Axis(i, rt.t[i]),
            _ => Offset::Shift(rt.t),
        }
    }

    /// `t * self`.
    #[inline]
    fn after(&self, t: &Rt) -> Rt {
        match *self {
            Offset::Identity => *t,
            Offset::Axis(i, d) => Rt {
                r: t.r,
                t: t.r.column(i) * d + t.t,
            },
            Offset::Shift(d) => Rt {
                r: t.r,
                t: t.r * d + t.t,
            },
            Offset::General(o) => t.mul(&o),
        }
    }
}

/// One moving joint, preceded by the fixed transform from the previous moving joint's frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    pub(crate) prev_from_joint: Rt,
    /// The same transform, for applying it.
    fixed: Offset,
    pub(crate) motion: Motion,
    /// Where the value comes from: `multiplier * q[dof] + offset`.
    pub(crate) dof: usize,
    pub(crate) multiplier: f64,
    pub(crate) offset: f64,
    /// Index into the chain's variables when this joint is one of them.
    pub(crate) var: Option<usize>,
}

/// The joints from a model's root to one link, ready for FK and Jacobians.
#[derive(Debug, Clone)]
pub struct Chain {
    pub(crate) segments: Vec<Segment>,
    pub(crate) last_from_tip: Rt,
    tip_fixed: Offset,
    pub(crate) vars: Vec<usize>,
    /// Segments before this index read no variable (base joints, the torso when it is not
    /// solved for): an IK call evaluates them once, see [`Chain::fixed_prefix`].
    pub(crate) first_moving: usize,
}

/// What the Jacobian needs from one FK pass: each variable's joint origin and world axis.
#[derive(Debug, Clone, Copy)]
pub struct Frames {
    origins: [Vec3; MAX_VARS],
    axes: [Vec3; MAX_VARS],
    prismatic: [bool; MAX_VARS],
}

impl Default for Frames {
    fn default() -> Self {
        Frames {
            origins: [Vec3::zeros(); MAX_VARS],
            axes: [Vec3::zeros(); MAX_VARS],
            prismatic: [false; MAX_VARS],
        }
    }
}

/// The pose after a chain's variable-free leading segments at one configuration.
#[derive(Debug, Clone, Copy)]
pub struct Prefix(pub(crate) Rt);

fn aligned(axis: &Vec3) -> Option<(usize, f64)> {
    (0..3).find_map(|i| {
        let others = (0..3).filter(|&k| k != i).all(|k| axis[k].abs() < 1e-12);
        (others && (axis[i].abs() - 1.0).abs() < 1e-12).then(|| (i, axis[i].signum()))
    })
}

impl Chain {
    /// Compiles the chain from `model`'s root to `tip`; `vars` are the configuration indices the
    /// Jacobian differentiates by (each must be a joint on the chain).
    pub fn new(model: &Model, tip: LinkId, vars: &[usize]) -> Result<Chain, MotionError> {
        if vars.len() > MAX_VARS {
            return Err(MotionError::Setup(format!(
                "a chain may have at most {MAX_VARS} variables, {} were asked for",
                vars.len()
            )));
        }
        let mut segments = Vec::new();
        let mut pending = Rt::identity();
        for jid in model.chain_to(tip) {
            let j = model.joint(jid);
            let origin = Rt::from_pose(&j.parent_from_joint);
            let (dof, multiplier, offset) = match (j.kind, j.dof, j.mimic) {
                (JointKind::Fixed, _, _) => {
                    pending = pending.mul(&origin);
                    continue;
                }
                (_, Some(d), _) => (d, 1.0, 0.0),
                (_, None, Some(m)) => match model.joint(m.master).dof {
                    Some(d) => (d, m.multiplier, m.offset),
                    None => continue,
                },
                (_, None, None) => continue,
            };
            let motion = match j.kind {
                JointKind::Prismatic => match aligned(&j.axis) {
                    Some((i, s)) => Motion::SlideAxis(i, s),
                    None => Motion::Slide(j.axis.into_inner()),
                },
                _ => match aligned(&j.axis) {
                    Some((i, s)) => Motion::RotAxis(i, s),
                    None => Motion::RotGeneral(j.axis),
                },
            };
            let var = if j.mimic.is_none() {
                vars.iter().position(|&v| v == dof)
            } else {
                None
            };
            let prev_from_joint = pending.mul(&origin);
            segments.push(Segment {
                prev_from_joint,
                fixed: Offset::of(&prev_from_joint),
                motion,
                dof,
                multiplier,
                offset,
                var,
            });
            pending = Rt::identity();
        }
        for &v in vars {
            if !segments.iter().any(|s| s.var.map(|i| vars[i]) == Some(v)) {
                return Err(MotionError::Setup(format!(
                    "configuration index {v} of `{}` is not a joint on the chain to link `{}`",
                    model.name,
                    model.link(tip).name
                )));
            }
        }
        // Mimic joints read a variable without being one, so the test is on the dof.
        let first_moving = segments
            .iter()
            .position(|s| vars.contains(&s.dof))
            .unwrap_or(segments.len());
        Ok(Chain {
            segments,
            last_from_tip: pending,
            tip_fixed: Offset::of(&pending),
            vars: vars.to_vec(),
            first_moving,
        })
    }

    /// The configuration indices the Jacobian columns stand for.
    pub fn vars(&self) -> &[usize] {
        &self.vars
    }

    /// World pose of the tip at robot configuration `q` (root at the identity).
    pub fn tip_pose(&self, q: &[f64]) -> Rt {
        let mut t = Rt::identity();
        for s in &self.segments {
            t = apply_joint(&s.fixed.after(&t), s, q);
        }
        self.tip_fixed.after(&t)
    }

    /// World pose of the tip and the geometric Jacobian with respect to [`Chain::vars`]
    /// (unused columns are zero).
    pub fn tip_pose_jacobian(&self, q: &[f64], jac: &mut Jacobian) -> Rt {
        let mut frames = Frames::default();
        let tip = self.tip_pose_frames(&self.fixed_prefix(q), q, &mut frames);
        self.jacobian(&frames, &tip, jac);
        tip
    }

    /// The pose after the segments that read no variable; valid for every `q` that agrees
    /// with this one outside [`Chain::vars`].
    pub fn fixed_prefix(&self, q: &[f64]) -> Prefix {
        let mut t = Rt::identity();
        for s in &self.segments[..self.first_moving] {
            t = apply_joint(&s.fixed.after(&t), s, q);
        }
        Prefix(t)
    }

    /// World pose of the tip from a [`Chain::fixed_prefix`] of `q`, recording in `frames`
    /// what [`Chain::jacobian`] needs: the same arithmetic as a pass from the root, so the
    /// same bits, without the Jacobian's cost when the caller may not want it.
    pub fn tip_pose_frames(&self, prefix: &Prefix, q: &[f64], frames: &mut Frames) -> Rt {
        let mut t = prefix.0;
        for s in &self.segments[self.first_moving..] {
            let frame = s.fixed.after(&t);
            if let Some(v) = s.var {
                frames.origins[v] = frame.t;
                let (axis, slide) = match s.motion {
                    Motion::RotAxis(i, sign) => (frame.r.column(i) * sign, false),
                    Motion::RotGeneral(a) => (frame.r * a.into_inner(), false),
                    Motion::SlideAxis(i, sign) => (frame.r.column(i) * sign, true),
                    Motion::Slide(a) => (frame.r * a, true),
                };
                frames.axes[v] = axis;
                frames.prismatic[v] = slide;
            }
            t = apply_joint(&frame, s, q);
        }
        self.tip_fixed.after(&t)
    }

    /// The geometric Jacobian at the pass that recorded `frames` and ended at `tip`.
    pub fn jacobian(&self, frames: &Frames, tip: &Rt, jac: &mut Jacobian) {
        jac.fill(0.0);
        for v in 0..self.vars.len() {
            let a = frames.axes[v];
            if frames.prismatic[v] {
                jac.fixed_view_mut::<3, 1>(0, v).copy_from(&a);
            } else {
                jac.fixed_view_mut::<3, 1>(0, v)
                    .copy_from(&a.cross(&(tip.t - frames.origins[v])));
                jac.fixed_view_mut::<3, 1>(3, v).copy_from(&a);
            }
        }
    }
}

#[inline]
fn apply_joint(frame: &Rt, s: &Segment, q: &[f64]) -> Rt {
    let value = s.multiplier * q.get(s.dof).copied().unwrap_or(0.0) + s.offset;
    match s.motion {
        Motion::RotAxis(i, sign) => {
            let (sn, cs) = world::kinematics::sin_cos(sign * value);
            Rt {
                r: rotate_about(&frame.r, i, sn, cs),
                t: frame.t,
            }
        }
        Motion::RotGeneral(axis) => Rt {
            r: frame.r * Rotation3::from_axis_angle(&axis, value).matrix(),
            t: frame.t,
        },
        Motion::SlideAxis(i, sign) => Rt {
            r: frame.r,
            t: frame.t + frame.r.column(i) * (sign * value),
        },
        Motion::Slide(axis) => Rt {
            r: frame.r,
            t: frame.t + frame.r * (axis * value),
        },
    }
}

/// `r * Rot(axis i, angle)` for a coordinate axis: only two columns change.
#[inline]
fn rotate_about(r: &Matrix3<f64>, axis: usize, s: f64, c: f64) -> Matrix3<f64> {
    let (a, b) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let ca = r.column(a).into_owned();
    let cb = r.column(b).into_owned();
    let mut out = *r;
    out.set_column(a, &(ca * c + cb * s));
    out.set_column(b, &(cb * c - ca * s));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;

    #[test]
    fn chain_fk_matches_world_fk() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        for arm in &scene.robot.arms {
            let chain = Chain::new(&scene.robot.model, arm.tool, &arm.dofs).expect("chain");
            let ours = chain.tip_pose(&st.robot).to_pose();
            let theirs = scene.robot_link_poses(&st)[arm.tool.0];
            assert!((ours.translation.vector - theirs.translation.vector).norm() < 1e-12);
            assert!(ours.rotation.angle_to(&theirs.rotation) < 1e-12);
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let arm = &scene.robot.arms[0];
        let mut vars = arm.dofs.clone();
        vars.push(scene.robot.torso_dof);
        let chain = Chain::new(&scene.robot.model, arm.tool, &vars).expect("chain");
        let mut jac = Jacobian::zeros();
        let q = st.robot.clone();
        let p0 = chain.tip_pose_jacobian(&q, &mut jac);
        let h = 1e-6;
        for (c, &d) in vars.iter().enumerate() {
            let mut q1 = q.clone();
            q1[d] += h;
            let p1 = chain.tip_pose(&q1).to_pose();
            let p0 = p0.to_pose();
            let dp = (p1.translation.vector - p0.translation.vector) / h;
            let dr = (p1.rotation * p0.rotation.inverse()).scaled_axis() / h;
            for r in 0..3 {
                assert!((jac[(r, c)] - dp[r]).abs() < 1e-4, "linear {r},{c}");
                assert!((jac[(r + 3, c)] - dr[r]).abs() < 1e-4, "angular {r},{c}");
            }
        }
    }

    #[test]
    fn a_pass_from_the_fixed_prefix_gives_the_same_bits_as_one_from_the_root() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let arm = &scene.robot.arms[1];
        // Arm joints only: base and torso form the prefix, evaluated at the original q.
        let chain = Chain::new(&scene.robot.model, arm.tool, &arm.dofs).expect("chain");
        assert!(chain.first_moving > 0, "base and torso read no variable");
        let prefix = chain.fixed_prefix(&st.robot);
        let mut q = st.robot.clone();
        for (k, &d) in arm.dofs.iter().enumerate() {
            q[d] += 0.1 * (k as f64 + 1.0);
        }
        let mut frames = Frames::default();
        let tip = chain.tip_pose_frames(&prefix, &q, &mut frames);
        let mut jac = Jacobian::zeros();
        chain.jacobian(&frames, &tip, &mut jac);
        let mut reference = Jacobian::zeros();
        let from_root = chain.tip_pose_jacobian(&q, &mut reference);
        assert_eq!(tip, from_root);
        assert_eq!(tip, chain.tip_pose(&q));
        assert_eq!(jac, reference);
        assert!(jac.column(0).norm() > 0.0);
    }

    /// The chain's pass as a plain product of every transform (the arithmetic the shortcuts
    /// must reproduce).
    fn full_products(chain: &Chain, q: &[f64]) -> (Rt, Frames) {
        let mut frames = Frames::default();
        let mut t = Rt::identity();
        for s in &chain.segments {
            let frame = t.mul(&s.prev_from_joint);
            let value = s.multiplier * q[s.dof] + s.offset;
            let (axis, slide) = match s.motion {
                Motion::RotAxis(i, sign) => (frame.r.column(i) * sign, false),
                Motion::RotGeneral(a) => (frame.r * a.into_inner(), false),
                Motion::SlideAxis(..) | Motion::Slide(_) => {
                    (frame.r * s.motion.slide().expect("slide"), true)
                }
            };
            if let Some(v) = s.var {
                frames.origins[v] = frame.t;
                frames.axes[v] = axis;
                frames.prismatic[v] = slide;
            }
            t = match s.motion {
                Motion::RotAxis(i, sign) => {
                    let (sn, cs) = world::kinematics::sin_cos(sign * value);
                    Rt {
                        r: rotate_about(&frame.r, i, sn, cs),
                        t: frame.t,
                    }
                }
                Motion::RotGeneral(_) => apply_joint(&frame, s, q),
                Motion::SlideAxis(..) | Motion::Slide(_) => Rt {
                    r: frame.r,
                    t: frame.t + frame.r * (s.motion.slide().expect("slide") * value),
                },
            };
        }
        (t.mul(&chain.last_from_tip), frames)
    }

    #[test]
    fn the_shortcut_pass_equals_the_full_products() {
        use rand::{RngExt, SeedableRng};
        let scene = kitchen();
        let st = scene.state("easy-dual", None).expect("state");
        let robot = &scene.robot;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        for arm in &robot.arms {
            let mut with_torso = arm.dofs.clone();
            with_torso.push(robot.torso_dof);
            let mut whole_body = arm.dofs.clone();
            whole_body.extend_from_slice(&robot.base_dofs);
            for vars in [arm.dofs.clone(), with_torso, whole_body] {
                let chain = Chain::new(&robot.model, arm.tool, &vars).expect("chain");
                assert!(
                    chain
                        .segments
                        .iter()
                        .any(|s| matches!(s.fixed, Offset::Axis(..))),
                    "the PR2 has shifts along one axis"
                );
                for _ in 0..500 {
                    let mut q = st.robot.clone();
                    for &d in &vars {
                        q[d] += rng.random_range(-2.0..2.0);
                    }
                    let (tip, frames) = full_products(&chain, &q);
                    let mut got = Frames::default();
                    let fast = chain.tip_pose_frames(&chain.fixed_prefix(&q), &q, &mut got);
                    assert_eq!(fast, tip);
                    assert_eq!(chain.tip_pose(&q), tip);
                    let (mut a, mut b) = (Jacobian::zeros(), Jacobian::zeros());
                    chain.jacobian(&got, &fast, &mut a);
                    chain.jacobian(&frames, &tip, &mut b);
                    assert_eq!(a, b);
                }
            }
        }
    }
}
