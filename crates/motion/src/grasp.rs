//! Grasps: top and side grasps of movable objects built from their collision primitives, and
//! handle grasps of doors, knobs and the faucet handle.
//!
//! Tool frame convention (the PR2's `*_gripper_tool_frame`): +x points out of the palm (the
//! approach direction), +y is the closing axis between the fingers. A grasp stores
//! `hand_from_object` (the object in the tool frame) and the pre-grasp offset: the pre-grasp
//! tool pose is the grasp pose moved back along the approach.
//!
//! Candidates are made per primitive (a shaker's body, the pot's rim segments and handles, the
//! lid's knob, the chicken leg's bone and meat), kept when the primitive fits between the open
//! fingers, and dropped when the open hand would cut through another part of the same object
//! (world's exact overlap test).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use world::collision::exact::{Placed, overlap};
use world::{JointSemantic, LinkId, Pose, Scene, Shape, Vec3};

use crate::failure::{MotionError, SampleFailure};

/// Widest part the open gripper closes on, metres (PR2 fingers open to 9 cm).
pub const MAX_GRASP_WIDTH: f64 = 0.08;
/// Distance from the grasp back to the pre-grasp along the approach, metres.
pub const PREGRASP_OFFSET: f64 = 0.1;
/// How far below the top of a part a top grasp closes (the palm stays clear above it).
const TOP_DEPTH: f64 = 0.03;
/// How far the fingertips reach past the tool point along the approach (PR2).
const FINGERTIP: f64 = 0.02;
/// Least height of a side grasp above the object's bottom (forearm clearance).
const SIDE_CLEARANCE: f64 = 0.075;
/// Side grasps around round parts.
const SIDE_DIRECTIONS: usize = 8;

/// What kind of grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GraspKind {
    /// From above, approaching downwards.
    Top,
    /// From the side, approaching horizontally.
    Side,
    /// On the handle of an articulated joint.
    Handle,
}

/// One way to hold an object (or a handle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grasp {
    /// The object's (or articulated joint's) planning name.
    pub object: String,
    /// Top, side or handle.
    pub kind: GraspKind,
    /// The object frame in the tool frame (for handles: the handle link's frame).
    pub hand_from_object: Pose,
    /// Pre-grasp distance back along the tool's +x, metres.
    pub pregrasp_offset: f64,
}

impl Grasp {
    /// The tool pose that holds the object at `world_from_object`.
    pub fn world_from_tool(&self, world_from_object: &Pose) -> Pose {
        world_from_object * self.hand_from_object.inverse()
    }

    /// The pre-grasp tool pose: backed off along the approach.
    pub fn world_from_pregrasp(&self, world_from_object: &Pose) -> Pose {
        self.world_from_tool(world_from_object) * Pose::translation(-self.pregrasp_offset, 0.0, 0.0)
    }

    /// The approach direction in the world (the tool's +x).
    pub fn approach(&self, world_from_object: &Pose) -> Vec3 {
        self.world_from_tool(world_from_object).rotation * Vec3::x()
    }
}

/// A tool pose in the object frame from approach and closing directions and a position.
fn object_from_tool(approach: Vec3, closing: Vec3, at: Vec3) -> Pose {
    let x = approach.normalize();
    let y = (closing - x * x.dot(&closing)).normalize();
    let z = x.cross(&y);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Pose::from_parts(at.into(), UnitQuaternion::from_rotation_matrix(&r))
}

/// The collision primitives of a body in its root frame at the state's joint values.
fn local_shapes(scene: &Scene, body: usize, joints: &[f64]) -> Vec<Placed> {
    let m = &scene.bodies[body].model;
    let poses = m.forward_kinematics(joints, &Pose::identity());
    m.links
        .iter()
        .enumerate()
        .flat_map(|(l, link)| {
            let p = poses[l];
            link.collisions
                .iter()
                .map(move |s| (LinkId(l), s.shape, p * s.link_from_shape))
        })
        .collect()
}

/// The open hand's primitives in the tool frame of arm `arm`.
pub fn hand_shapes(scene: &Scene, arm: usize) -> Vec<Placed> {
    let robot = &scene.robot;
    let Some(a) = robot.arms.get(arm) else {
        return Vec::new();
    };
    let m = &robot.model;
    let mut q = robot.tucked_configuration();
    for (&d, &v) in a.gripper_dofs.iter().zip(&a.gripper_open) {
        q[d] = v;
    }
    let Some(&last) = a.dofs.last() else {
        return Vec::new();
    };
    let wrist = m.joint(m.dofs[last]).child;
    let poses = m.forward_kinematics(&q, &Pose::identity());
    let tool_from_world = poses[a.tool.0].inverse();
    let mut out = Vec::new();
    for (l, link) in m.links.iter().enumerate() {
        let below_wrist = l == wrist.0
            || m.chain_to(LinkId(l))
                .iter()
                .any(|&j| m.joint(j).parent == wrist);
        if !below_wrist {
            continue;
        }
        for s in &link.collisions {
            out.push((
                LinkId(l),
                s.shape,
                tool_from_world * poses[l] * s.link_from_shape,
            ));
        }
    }
    out
}

/// The hand at `object_from_tool` cuts through none of `shapes` (all in the object frame).
fn hand_clear(hand: &[Placed], object_from_tool: &Pose, shapes: &[Placed]) -> bool {
    let placed: Vec<Placed> = hand
        .iter()
        .map(|(l, s, p)| (*l, *s, object_from_tool * p))
        .collect();
    overlap(&placed, shapes).is_empty()
}

/// Top and side grasps of a movable object (deterministic order; streams shuffle them).
pub fn grasps(scene: &Scene, object: &str) -> Result<Vec<Grasp>, SampleFailure> {
    let o = scene.object(object)?;
    if !o.roles.movable {
        return Err(SampleFailure::NotApplicable(format!(
            "`{object}` is not movable: only movable objects have grasps (handles: handle_grasps)"
        )));
    }
    let m = &scene.bodies[o.body].model;
    let shapes = local_shapes(scene, o.body, &m.zero_configuration());
    let hand = hand_shapes(scene, 0);
    let mut out: Vec<Grasp> = Vec::new();
    let mut push = |object_from_tool: Pose, kind: GraspKind| {
        if hand_clear(&hand, &object_from_tool, &shapes) {
            out.push(Grasp {
                object: object.to_string(),
                kind,
                hand_from_object: object_from_tool.inverse(),
                pregrasp_offset: PREGRASP_OFFSET,
            });
        }
    };
    for (_, shape, pose) in &shapes {
        let b = shape.aabb(pose);
        let c = b.center().coords;
        let size = b.max - b.min;
        // Horizontal directions across which the part may be closed on, with their widths.
        let (ax, ay) = horizontal_axes(shape, pose);
        let width = |d: &Vec3| extent_along(shape, pose, d);
        // Top grasps: down onto the part, closing across each narrow horizontal direction.
        // Fingertips (2 cm past the tool point) stay 3 mm above the part's bottom, so a short
        // part (the lid's knob) is held without the fingers touching what it stands on.
        let top_z = (b.max.z - TOP_DEPTH)
            .max(b.min.z + FINGERTIP + 0.003)
            .min(b.max.z);
        let top = Vec3::new(c.x, c.y, top_z);
        for closing in [ax, ay] {
            if width(&closing) <= MAX_GRASP_WIDTH {
                for sign in [1.0, -1.0] {
                    push(
                        object_from_tool(-Vec3::z(), closing * sign, top),
                        GraspKind::Top,
                    );
                }
            }
        }
        // Side grasps: horizontally at mid-height, fingers across the part.
        if size.z < 0.03 {
            continue;
        }
        // High enough on the part that the forearm (6.5 cm radius on the PR2) clears what the
        // object stands on, low enough that the fingers still close on it.
        let object_bottom = shapes
            .iter()
            .map(|(_, s, p)| s.aabb(p).min.z)
            .fold(f64::INFINITY, f64::min);
        let z = c.z.max(object_bottom + SIDE_CLEARANCE).min(b.max.z - 0.015);
        let mid = Vec3::new(c.x, c.y, z);
        let round = matches!(shape, Shape::Cylinder { .. } | Shape::Sphere { .. })
            || matches!(shape, Shape::Capsule { .. } if (pose.rotation * Vec3::z()).z.abs() > 0.9);
        let dirs: Vec<Vec3> = if round {
            (0..SIDE_DIRECTIONS)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::TAU / SIDE_DIRECTIONS as f64;
                    Vec3::new(a.cos(), a.sin(), 0.0)
                })
                .collect()
        } else {
            vec![ax, -ax, ay, -ay]
        };
        for approach in dirs {
            let closing = Vec3::z().cross(&approach);
            if width(&closing) <= MAX_GRASP_WIDTH {
                push(object_from_tool(approach, closing, mid), GraspKind::Side);
            }
        }
    }
    if out.is_empty() {
        return Err(SampleFailure::NotApplicable(format!(
            "`{object}` has no part narrow enough for the gripper ({MAX_GRASP_WIDTH} m)"
        )));
    }
    Ok(out)
}

/// Whether arm `arm` cannot tell grasps `a` and `b` apart when reaching them: `b` is `a` turned
/// half a turn about the arm's last joint, that joint is continuous, and the links it turns
/// (the open hand) fill the same space turned by half a turn (the PR2's gripper: a box palm
/// and two fingers mirrored across the roll axis).
///
/// Whatever stance and arm posture reaches one then reaches the other with only that joint
/// turned by π, touching exactly what it touched, so a stance search that runs dry for one
/// says as much about the other. Top grasps come in such pairs (closing one way or the other).
pub fn half_turn_twins(scene: &Scene, arm: usize, a: &Grasp, b: &Grasp) -> bool {
    if a.object != b.object || a.kind != b.kind || a.pregrasp_offset != b.pregrasp_offset {
        return false;
    }
    let robot = &scene.robot;
    let Some(arm_def) = robot.arms.get(arm) else {
        return false;
    };
    let m = &robot.model;
    let Some(&last) = arm_def.dofs.last() else {
        return false;
    };
    let j = m.joint(m.dofs[last]);
    if j.lower.is_finite() || j.upper.is_finite() {
        return false;
    }
    // The joint's axis as a line in the tool frame, at the hand's open configuration.
    let mut q = robot.tucked_configuration();
    for (&d, &v) in arm_def.gripper_dofs.iter().zip(&arm_def.gripper_open) {
        q[d] = v;
    }
    let poses = m.forward_kinematics(&q, &Pose::identity());
    let tool_from_joint = poses[arm_def.tool.0].inverse() * poses[j.parent.0] * j.parent_from_joint;
    let axis = tool_from_joint.rotation * j.axis.into_inner();
    let at = tool_from_joint.translation.vector;
    // The pre-grasp backs off along the tool's +x: the turn must keep that line.
    if axis.cross(&Vec3::x()).norm() > 1e-9 || Vec3::new(0.0, at.y, at.z).norm() > 1e-9 {
        return false;
    }
    let turn = Pose::translation(at.x, at.y, at.z)
        * Pose::from_parts(
            Vec3::zeros().into(),
            UnitQuaternion::from_axis_angle(
                &nalgebra::Unit::new_normalize(axis),
                std::f64::consts::PI,
            ),
        )
        * Pose::translation(-at.x, -at.y, -at.z);
    let near = |x: &Pose, y: &Pose| {
        (x.translation.vector - y.translation.vector).norm() < 1e-9
            && x.rotation.angle_to(&y.rotation) < 1e-9
    };
    if !near(&(turn * a.hand_from_object), &b.hand_from_object) {
        return false;
    }
    let hand = hand_shapes(scene, arm);
    hand.iter().all(|(_, shape, pose)| {
        let turned = turn * pose;
        hand.iter()
            .any(|(_, s, p)| s == shape && same_space(shape, &turned, p))
    })
}

/// Whether `shape` fills the same space at poses `x` and `y` (the same place, turned by one of
/// its symmetries; conservative: only the symmetries of a box, a cylinder or capsule about its
/// axis and a half turn across it, and a sphere).
fn same_space(shape: &Shape, x: &Pose, y: &Pose) -> bool {
    let rel = x.inverse() * y;
    if rel.translation.vector.norm() > 1e-9 {
        return false;
    }
    let r = rel.rotation.to_rotation_matrix();
    let m = r.matrix();
    let axis_kept = |k: usize| (m[(k, k)].abs() - 1.0).abs() < 1e-9;
    match shape {
        Shape::Sphere { .. } => true,
        Shape::Box { .. } => (0..3).all(axis_kept),
        Shape::Cylinder { .. } | Shape::Capsule { .. } => axis_kept(2),
    }
}

/// Two horizontal unit directions along the part's own axes (for a part upright or lying).
fn horizontal_axes(_shape: &Shape, pose: &Pose) -> (Vec3, Vec3) {
    let r = pose.rotation;
    // The part axis closest to horizontal gives the first direction.
    let mut best = Vec3::x();
    let mut score = -1.0;
    for a in [Vec3::x(), Vec3::y(), Vec3::z()] {
        let w = r * a;
        let h = Vec3::new(w.x, w.y, 0.0);
        if h.norm() > score {
            score = h.norm();
            best = h;
        }
    }
    let ax = if best.norm() > 1e-9 {
        best.normalize()
    } else {
        Vec3::x()
    };
    (ax, Vec3::z().cross(&ax))
}

/// Width of a primitive along a unit direction `d` (in the frame the pose is given in).
fn extent_along(shape: &Shape, pose: &Pose, d: &Vec3) -> f64 {
    let local = pose.rotation.inverse() * d;
    match *shape {
        Shape::Box { half_extents } => 2.0 * half_extents.abs().dot(&local.abs()),
        Shape::Sphere { radius } => 2.0 * radius,
        Shape::Cylinder {
            radius,
            half_length,
        } => {
            let a = local.z.abs();
            2.0 * (half_length * a + radius * (1.0 - a * a).max(0.0).sqrt())
        }
        Shape::Capsule {
            radius,
            half_length,
        } => 2.0 * (half_length * local.z.abs() + radius),
    }
}

/// Grasps of an articulated object's handle (door bar, stove knob, faucet lever), in the
/// handle link's frame.
pub fn handle_grasps(scene: &Scene, joint: &str) -> Result<Vec<Grasp>, SampleFailure> {
    let o = scene.object(joint)?;
    let role = o.joint.ok_or_else(|| {
        SampleFailure::NotApplicable(format!("`{joint}` is not an articulated object"))
    })?;
    let m = &scene.bodies[o.body].model;
    let q0 = m.zero_configuration();
    let handle_from_root = m
        .relative_pose(&q0, m.root, role.handle)
        .ok_or_else(|| MotionError::Setup(format!("`{joint}`: handle is not in the body")))?
        .inverse();
    // Every shape of the body in the handle frame, for the hand-clearance test.
    let shapes: Vec<Placed> = local_shapes(scene, o.body, &q0)
        .into_iter()
        .map(|(l, s, p)| (l, s, handle_from_root * p))
        .collect();
    let handle: Vec<&Placed> = shapes
        .iter()
        .filter(|(l, _, _)| *l == role.handle)
        .collect();
    let mut bb = world::Aabb::empty();
    for (_, s, p) in &handle {
        bb = bb.merged(&s.aabb(p));
    }
    if bb.is_empty() {
        return Err(SampleFailure::NotApplicable(format!(
            "`{joint}`: the handle link has no collision geometry"
        )));
    }
    let joint_model = m.joint(role.joint);
    // The joint axis in the handle frame.
    let world_from_joint = m
        .relative_pose(&q0, m.root, joint_model.parent)
        .map(|p| p * joint_model.parent_from_joint)
        .unwrap_or_else(Pose::identity);
    let axis = (handle_from_root * world_from_joint).rotation * joint_model.axis.into_inner();
    let hand = hand_shapes(scene, 0);
    let c = bb.center().coords;
    let size = bb.max - bb.min;
    let mut candidates: Vec<Pose> = Vec::new();
    match role.kind {
        JointSemantic::Door => {
            // The bar sticks out of the panel along the panel's thinnest axis.
            let panel = shapes
                .iter()
                .filter(|(l, _, _)| *l == o.link)
                .map(|(_, s, p)| s.aabb(p))
                .fold(world::Aabb::empty(), |a, b| a.merged(&b));
            let pc = panel.center().coords;
            let ps = panel.max - panel.min;
            let thin = (0..3).min_by(|&i, &j| ps[i].total_cmp(&ps[j])).unwrap_or(0);
            let mut out_dir = Vec3::zeros();
            out_dir[thin] = (c[thin] - pc[thin]).signum();
            let long = (0..3)
                .max_by(|&i, &j| size[i].total_cmp(&size[j]))
                .unwrap_or(2);
            let mut along = Vec3::zeros();
            along[long] = 1.0;
            let closing = along.cross(&out_dir);
            // Fingertips 1.5 cm short of the panel: room for the chord between pull waypoints.
            let front = c[thin] * out_dir[thin] + size[thin] / 2.0;
            let panel_face = pc[thin] * out_dir[thin] + ps[thin] / 2.0;
            let depth = (front - panel_face - 0.015 - FINGERTIP).max(0.0);
            for t in [0.0, -0.25, 0.25] {
                let mut at = c + along * (t * size[long]);
                at[thin] = (front - depth) * out_dir[thin];
                for flip in [1.0, -1.0] {
                    candidates.push(object_from_tool(-out_dir, closing * flip, at));
                }
            }
        }
        JointSemantic::Knob => {
            // Along the knob's axis toward the panel it sits on, fingers around the knob.
            let outward = if (c.dot(&axis)) >= 0.0 { axis } else { -axis };
            let front = c.dot(&outward) + extent_along_bb(&bb, &outward) / 2.0;
            let at = c + outward * (front - c.dot(&outward) - 0.02);
            let side = if outward.z.abs() < 0.9 {
                Vec3::z().cross(&outward).normalize()
            } else {
                Vec3::x()
            };
            for k in 0..4 {
                let rot = UnitQuaternion::from_axis_angle(
                    &nalgebra::Unit::new_normalize(outward),
                    k as f64 * std::f64::consts::FRAC_PI_2,
                );
                candidates.push(object_from_tool(-outward, rot * side, at));
            }
        }
        JointSemantic::Faucet => {
            // Down onto the lever, the part of the handle farthest from the turning axis.
            let lever = handle
                .iter()
                .max_by(|a, b| {
                    let da = a.2.translation.vector - axis * axis.dot(&a.2.translation.vector);
                    let db = b.2.translation.vector - axis * axis.dot(&b.2.translation.vector);
                    da.norm().total_cmp(&db.norm())
                })
                .map(|(_, s, p)| s.aabb(p))
                .unwrap_or(bb);
            let lc = lever.center().coords;
            let radial = Vec3::new(lc.x, lc.y, 0.0);
            let radial = if radial.norm() > 1e-6 {
                radial.normalize()
            } else {
                Vec3::x()
            };
            let closing = Vec3::z().cross(&radial);
            // From the lever's free end, towards the turning axis, fingers either side of it:
            // the arm stays level, which reaches a lever at head height from farther away.
            let reach = extent_along_bb(&lever, &radial) / 2.0;
            let end =
                Vec3::new(lc.x, lc.y, (lever.min.z + lever.max.z) / 2.0) + radial * (reach - 0.03);
            for flip in [1.0, -1.0] {
                candidates.push(object_from_tool(-radial, closing * flip, end));
            }
            // Down onto the lever (tried second: at head height it is rarely within reach).
            let at = Vec3::new(lc.x, lc.y, lever.max.z - 0.01);
            for flip in [1.0, -1.0] {
                candidates.push(object_from_tool(-Vec3::z(), closing * flip, at));
            }
        }
    }
    let out: Vec<Grasp> = candidates
        .into_iter()
        .filter(|p| hand_clear(&hand, p, &shapes))
        .map(|p| Grasp {
            object: joint.to_string(),
            kind: GraspKind::Handle,
            hand_from_object: p.inverse(),
            pregrasp_offset: PREGRASP_OFFSET,
        })
        .collect();
    if out.is_empty() {
        return Err(SampleFailure::NotApplicable(format!(
            "`{joint}`: no handle grasp keeps the hand clear of the body"
        )));
    }
    Ok(out)
}

fn extent_along_bb(bb: &world::Aabb, d: &Vec3) -> f64 {
    let s = bb.max - bb.min;
    s.abs().dot(&d.abs())
}

/// World pose of an articulated object's handle link at joint value `value`.
pub fn world_from_handle(
    scene: &Scene,
    state: &world::WorldState,
    joint: &str,
    value: f64,
) -> Result<Pose, MotionError> {
    let o = scene.object(joint)?;
    let role = o
        .joint
        .ok_or_else(|| MotionError::Input(format!("`{joint}` is not an articulated object")))?;
    let mut st = state.clone();
    st.joints[role.dof] = value;
    Ok(scene.link_pose(&st, o.body, role.handle))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;

    #[test]
    fn every_movable_has_top_or_side_grasps() {
        let scene = kitchen();
        for name in [
            "chicken-leg",
            "salt-shaker",
            "pepper-shaker",
            "pot-body",
            "pot-lid",
        ] {
            let g = grasps(&scene, name).expect(name);
            assert!(!g.is_empty(), "{name}");
            assert!(g.iter().all(|g| g.object == name));
        }
        let shaker = grasps(&scene, "salt-shaker").expect("shaker");
        assert!(shaker.iter().any(|g| g.kind == GraspKind::Top));
        assert!(shaker.iter().any(|g| g.kind == GraspKind::Side));
        // A top grasp approaches downwards; the pre-grasp sits above the grasp.
        let top = shaker
            .iter()
            .find(|g| g.kind == GraspKind::Top)
            .expect("top");
        let w = Pose::translation(1.0, 2.0, 0.9);
        assert!((top.approach(&w) + Vec3::z()).norm() < 1e-9);
        let d = top.world_from_pregrasp(&w).translation.vector
            - top.world_from_tool(&w).translation.vector;
        assert!((d - Vec3::z() * PREGRASP_OFFSET).norm() < 1e-9);
        assert!(matches!(
            grasps(&scene, "fridge-shelf"),
            Err(SampleFailure::NotApplicable(_))
        ));
    }

    #[test]
    fn pot_is_held_by_rim_or_handles_not_across_its_body() {
        let scene = kitchen();
        for g in grasps(&scene, "pot-body").expect("pot") {
            let tool = g.hand_from_object.inverse().translation.vector;
            // Nowhere near the pot's centre: the gripper cannot span 25 cm.
            assert!(tool.xy().norm() > 0.08, "{tool:?}");
        }
    }

    #[test]
    fn every_joint_has_handle_grasps() {
        let scene = kitchen();
        for o in scene.objects.iter().filter(|o| o.joint.is_some()) {
            let g = handle_grasps(&scene, &o.name).expect(&o.name);
            assert!(g.iter().all(|g| g.kind == GraspKind::Handle));
        }
        assert!(handle_grasps(&scene, "pot-lid").is_err());
    }

    #[test]
    fn top_grasps_closing_either_way_are_half_turn_twins_and_nothing_else_is() {
        let scene = kitchen();
        for name in ["salt-shaker", "pot-lid", "chicken-leg"] {
            let all = grasps(&scene, name).expect("grasps");
            let mut pairs = 0;
            for (i, a) in all.iter().enumerate() {
                for (k, b) in all.iter().enumerate() {
                    let twins = half_turn_twins(&scene, 0, a, b);
                    assert_eq!(twins, half_turn_twins(&scene, 1, a, b), "{name} {i} {k}");
                    if i == k {
                        assert!(!twins, "{name} {i}: a grasp turned by π is not itself");
                        continue;
                    }
                    if twins {
                        pairs += 1;
                        assert_eq!(a.kind, GraspKind::Top, "{name} {i} {k}");
                        assert!(half_turn_twins(&scene, 0, b, a), "{name} {k} {i}");
                        // The tool's closing axis is reversed, its approach kept.
                        let (ra, rb) = (a.hand_from_object.rotation, b.hand_from_object.rotation);
                        let (ya, yb) = (ra.inverse() * Vec3::y(), rb.inverse() * Vec3::y());
                        let (xa, xb) = (ra.inverse() * Vec3::x(), rb.inverse() * Vec3::x());
                        assert!((ya + yb).norm() < 1e-9 && (xa - xb).norm() < 1e-9);
                    }
                }
            }
            let tops = all.iter().filter(|g| g.kind == GraspKind::Top).count();
            // Each top grasp has exactly its twin (ordered pairs counted twice).
            assert_eq!(pairs, tops, "{name}");
        }
    }
}
