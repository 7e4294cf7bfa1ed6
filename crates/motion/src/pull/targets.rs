//! Target positions for opening and closing articulated joints (the `sample-joint-open` and
//! `sample-joint-closed` streams), and when a position counts as open or closed.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use world::{JointSemantic, Pose, Scene};

use crate::failure::SampleFailure;

/// Fraction of a joint's range from closed from which it counts as open (turned on): world's
/// threshold, so `IsOpenedPosition` and world's `OpenedJoint` relation agree.
pub const OPEN_FRACTION: f64 = world::relations::OPEN_FRACTION;

/// (closed, open) positions and the kind of an articulated object.
fn joint_range(scene: &Scene, joint: &str) -> Result<(f64, f64, JointSemantic), SampleFailure> {
    let o = scene.object(joint)?;
    let r = o.joint.ok_or_else(|| {
        SampleFailure::NotApplicable(format!("`{joint}` is not an articulated object"))
    })?;
    Ok((r.closed, r.open, r.kind))
}

/// True when `value` counts as open (at least a quarter of the way from closed), as world's
/// `OpenedJoint` / `TurnedOn` relations read it.
pub fn is_open(scene: &Scene, joint: &str, value: f64) -> Result<bool, SampleFailure> {
    let (closed, open, _) = joint_range(scene, joint)?;
    Ok((value - closed) / (open - closed) >= OPEN_FRACTION)
}

/// True when `value` counts as closed (less than a quarter of the way open), as world's
/// `ClosedJoint` / `TurnedOff` relations read it.
pub fn is_closed(scene: &Scene, joint: &str, value: f64) -> Result<bool, SampleFailure> {
    Ok(!is_open(scene, joint, value)?)
}

/// An open position for `joint` reached from `from` (the `sample-joint-open` stream).
///
/// Doors open wide (70–100 % of their range) so the robot can reach past them. Knobs and the
/// faucet handle turn just past the on threshold (26–30 % of the range): a handle turned far
/// cannot be turned back by the same pull (the faucet pitfall of the published system).
pub fn joint_open_target(
    scene: &Scene,
    joint: &str,
    from: f64,
    rng: &mut ChaCha8Rng,
) -> Result<f64, SampleFailure> {
    let (closed, open, kind) = joint_range(scene, joint)?;
    let (lo, hi): (f64, f64) = match kind {
        // A wide door (the fridge's) half open and more: enough to reach in, and the shorter
        // arc keeps the base and the arm out of its way far more often than a full swing does.
        // A narrow one (the cabinet's) opens wide: half open, it is in the way of the reach,
        // and at 70 % it still left no stance for a one-armed reach to the salt shaker behind
        // it (obstacles-single seed 11 of `bench subgoals`).
        JointSemantic::Door if handle_radius(scene, joint) > WIDE_DOOR => (0.5, 0.85),
        JointSemantic::Door => (0.85, 1.0),
        JointSemantic::Knob | JointSemantic::Faucet => (0.26, 0.3),
    };
    let f0 = (from - closed) / (open - closed);
    // Opening moves away from closed: at least a little past where it is.
    let lo = lo.max(f0 + 0.05).min(1.0);
    let hi = hi.max(lo);
    let f = if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    };
    Ok(closed + f * (open - closed))
}

/// Handle-to-hinge distance above which a door counts as wide, metres.
const WIDE_DOOR: f64 = 0.5;

/// Horizontal distance of `joint`'s handle from its axis (0 when unknown).
fn handle_radius(scene: &Scene, joint: &str) -> f64 {
    let Ok(o) = scene.object(joint) else {
        return 0.0;
    };
    let Some(role) = o.joint else {
        return 0.0;
    };
    let m = &scene.bodies[o.body].model;
    let child = m.joint(role.joint).child;
    let Some(p) = m.relative_pose(&m.zero_configuration(), child, role.handle) else {
        return 0.0;
    };
    // The handle link may sit at the door's origin with its shape offset: use the shape.
    let shape = m
        .link(role.handle)
        .collisions
        .first()
        .map_or_else(Pose::identity, |c| c.link_from_shape);
    (p * shape).translation.vector.xy().norm()
}

/// The closed position of `joint` (the `sample-joint-closed` stream).
pub fn joint_closed_target(scene: &Scene, joint: &str) -> Result<f64, SampleFailure> {
    Ok(joint_range(scene, joint)?.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;
    use rand::SeedableRng;

    #[test]
    fn open_targets_follow_the_kind() {
        let scene = kitchen();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..20 {
            let door = joint_open_target(&scene, "fridge-door", 0.0, &mut rng).expect("door");
            assert!(
                (0.5 * 1.75 - 1e-9..=0.85 * 1.75 + 1e-9).contains(&door),
                "{door}"
            );
            assert!(is_open(&scene, "fridge-door", door).expect("open"));
            let faucet = joint_open_target(&scene, "faucet-handle", 0.0, &mut rng).expect("f");
            assert!(
                (0.26 * 1.57..=0.3 * 1.57 + 1e-9).contains(&faucet),
                "{faucet}"
            );
            assert!(is_open(&scene, "faucet-handle", faucet).expect("open"));
        }
        let closed = joint_closed_target(&scene, "left-knob").expect("closed");
        assert!(is_closed(&scene, "left-knob", closed).expect("closed"));
        assert!(joint_open_target(&scene, "pot-lid", 0.0, &mut rng).is_err());
    }
}
