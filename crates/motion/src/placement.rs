//! Placements: stable poses of a movable on a surface or inside a space, and sprinkle poses
//! above a container, each checked against every other body with world's exact overlap test.

use nalgebra::{Translation3, UnitQuaternion};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use world::collision::exact::{body_shapes, overlap};
use world::{Aabb, Pose, Scene, Vec3, WorldState};

use crate::failure::{Collided, SampleFailure};

/// Gap left between a placed object and its support, metres (as the scene loader does).
pub const REST_GAP: f64 = 1e-4;
/// Candidates drawn by one placement call before it gives up.
pub const PLACEMENT_ATTEMPTS: usize = 60;

/// Horizontal room a placement on a surface first keeps from every other movable, metres:
/// about a finger's width, so the hand that comes for either one later has space to close
/// around it. A shaker set down against the lid blocked every grasp of the lid, and the next
/// subgoal had to move the shaker out of the way first.
pub const ROOM: f64 = 0.05;
/// Of the [`PLACEMENT_ATTEMPTS`], the first ones that insist on [`ROOM`]; the rest take any
/// collision-free pose, so a crowded surface still gets one.
pub const ROOMY_ATTEMPTS: usize = 30;

/// On a surface or inside a space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlaceKind {
    /// On a surface (the `sample-pose-on` stream).
    On,
    /// Inside a space (the `sample-pose-in` stream).
    In,
}

/// A sampled pose of an object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// The object placed.
    pub object: String,
    /// The surface or space it is placed on or in.
    pub target: String,
    /// On or in.
    pub kind: PlaceKind,
    /// The object's pose in the world (at the target's current pose).
    pub world_from_object: Pose,
    /// When the target's body is movable (the pot): the object in that body's frame, so the
    /// placement moves with it.
    pub target_from_object: Option<Pose>,
}

/// The object's collision box in its own frame, turned by `yaw` about z.
fn turned_box(local: &Aabb, yaw: f64) -> Aabb {
    let r = Pose::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    );
    local.corners().iter().fold(Aabb::empty(), |a, c| {
        let p = r * c;
        a.merged(&Aabb { min: p, max: p })
    })
}

/// `a` comes within `room` of `b` horizontally where their heights overlap.
fn within_room(a: &Aabb, b: &Aabb, room: f64) -> bool {
    a.min.x - room < b.max.x
        && b.min.x - room < a.max.x
        && a.min.y - room < b.max.y
        && b.min.y - room < a.max.y
        && a.min.z < b.max.z
        && b.min.z < a.max.z
}

/// Planning objects (movable or articulated) touched by `body` at its pose in `st`; `Err` with
/// them (and any furniture, counted under its body name only in the bool) when anything is hit.
pub fn body_contacts(scene: &Scene, st: &WorldState, body: usize) -> (bool, Collided) {
    let mine = body_shapes(scene, st, body);
    let bb = scene.body_aabb(st, body);
    let mut hit = false;
    let mut c = Collided::new();
    for other in 0..scene.bodies.len() {
        if other == body || !bb.intersects(&scene.body_aabb(st, other)) {
            continue;
        }
        let pairs = overlap(&mine, &body_shapes(scene, st, other));
        if pairs.is_empty() {
            continue;
        }
        hit = true;
        let mut names: Vec<&str> = pairs
            .iter()
            .map(|(_, l)| scene.collision_name(other, *l))
            .collect();
        names.sort();
        names.dedup();
        for n in names {
            if scene
                .objects
                .iter()
                .any(|o| o.name == n && (o.roles.movable || o.joint.is_some()))
            {
                c.add(n);
            }
        }
    }
    (hit, c)
}

/// A stable, collision-free pose of `object` on (`On`) or in (`In`) `target`.
pub fn sample_placement(
    scene: &Scene,
    state: &WorldState,
    object: &str,
    target: &str,
    kind: PlaceKind,
    rng: &mut ChaCha8Rng,
) -> Result<Placement, SampleFailure> {
    let o = scene.object(object)?;
    let t = scene.object(target)?;
    if !o.roles.movable {
        return Err(SampleFailure::NotApplicable(format!(
            "`{object}` is not movable"
        )));
    }
    if o.body == t.body {
        return Err(SampleFailure::NotApplicable(format!(
            "`{object}` cannot be placed on or in itself (`{target}`)"
        )));
    }
    if !scene.may_place(object, target) {
        return Err(SampleFailure::NotApplicable(format!(
            "the scene does not allow `{object}` on or in `{target}`"
        )));
    }
    if state.held.iter().flatten().any(|h| h.body == t.body) {
        return Err(SampleFailure::NotApplicable(format!(
            "`{target}` is held: put it down before placing things on it"
        )));
    }
    // The region in the target link's frame: an x, y rectangle and the height things rest at.
    let (min, max, rest_z, ceiling) = match kind {
        PlaceKind::On => {
            let s = t.surface.ok_or_else(|| {
                SampleFailure::NotApplicable(format!("`{target}` is not a surface"))
            })?;
            (s.min, s.max, s.z, f64::INFINITY)
        }
        PlaceKind::In => {
            let s = t.space.ok_or_else(|| {
                SampleFailure::NotApplicable(format!("`{target}` is not a space"))
            })?;
            ([s.min.x, s.min.y], [s.max.x, s.max.y], s.min.z, s.max.z)
        }
    };
    let local = scene.body_local_aabb(o.body);
    let world_from_link = scene.link_pose(state, t.body, t.link);
    let mut st = state.clone();
    // The object may be in a hand: sample as if released.
    for h in st.held.iter_mut() {
        if h.as_ref().is_some_and(|h| h.body == o.body) {
            *h = None;
        }
    }
    // What a placement on a surface keeps its room from: the other movables where they
    // rest (not the target, not what a hand holds or carries along).
    let carried: Vec<usize> = state
        .held
        .iter()
        .flatten()
        .flat_map(|h| std::iter::once(h.body).chain(h.riders.iter().map(|r| r.body)))
        .collect();
    let neighbours: Vec<Aabb> = match kind {
        PlaceKind::On => scene
            .objects
            .iter()
            .filter(|m| m.roles.movable && m.body != o.body && m.body != t.body)
            .filter(|m| !carried.contains(&m.body))
            .map(|m| scene.body_aabb(&st, m.body))
            .collect(),
        PlaceKind::In => Vec::new(),
    };
    let mut collided = Collided::new();
    for attempt in 0..PLACEMENT_ATTEMPTS {
        let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let b = turned_box(&local, yaw);
        // Fully inside when the footprint fits; an object wider than its support (the pot on
        // a burner) is centred on it instead, within 2 cm.
        let range = |lo: f64, hi: f64, bmin: f64, bmax: f64| {
            if hi - lo >= bmax - bmin {
                (lo - bmin, hi - bmax)
            } else {
                let c = (lo + hi) / 2.0 - (bmin + bmax) / 2.0;
                (c - 0.02, c + 0.02)
            }
        };
        let (lo_x, hi_x) = range(min[0], max[0], b.min.x, b.max.x);
        let (lo_y, hi_y) = range(min[1], max[1], b.min.y, b.max.y);
        let z = rest_z - local.min.z + REST_GAP;
        if z + local.max.z > ceiling {
            return Err(SampleFailure::NotApplicable(format!(
                "`{object}` is too tall for `{target}`"
            )));
        }
        let x = rng.random_range(lo_x..=hi_x);
        let y = rng.random_range(lo_y..=hi_y);
        let link_from_object = Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        let world_from_object = world_from_link * link_from_object;
        st.poses[o.body] = world_from_object;
        let (hit, names) = body_contacts(scene, &st, o.body);
        if hit {
            collided.merge(&names);
            continue;
        }
        if attempt < ROOMY_ATTEMPTS && !neighbours.is_empty() {
            let here = scene.body_aabb(&st, o.body);
            if neighbours.iter().any(|n| within_room(&here, n, ROOM)) {
                continue;
            }
        }
        let target_from_object = scene.bodies[t.body]
            .movable
            .then(|| scene.body_pose(state, t.body).inverse() * world_from_object);
        return Ok(Placement {
            object: object.to_string(),
            target: target.to_string(),
            kind,
            world_from_object,
            target_from_object,
        });
    }
    Err(SampleFailure::Exhausted {
        what: format!("placement of `{object}` {kind:?} `{target}`"),
        attempts: PLACEMENT_ATTEMPTS,
        collided,
    })
}

/// A pose of `shaker` above `region`'s opening, tilted to pour (the `sample-pose-sprinkle`
/// stream): 12–18 cm above the rim, within 4 cm of its centre, tipped 110–140° about a random
/// horizontal axis, clear of every body.
pub fn sample_sprinkle_pose(
    scene: &Scene,
    state: &WorldState,
    shaker: &str,
    region: &str,
    rng: &mut ChaCha8Rng,
) -> Result<Pose, SampleFailure> {
    let o = scene.object(shaker)?;
    let r = scene.object(region)?;
    if !o.roles.movable {
        return Err(SampleFailure::NotApplicable(format!(
            "`{shaker}` is not movable"
        )));
    }
    if !r.roles.region {
        return Err(SampleFailure::NotApplicable(format!(
            "`{region}` is not a region to sprinkle into"
        )));
    }
    let top = scene.body_aabb(state, r.body);
    let c = top.center();
    let local = scene.body_local_aabb(o.body);
    let mid = local.center().coords;
    let mut st = state.clone();
    for h in st.held.iter_mut() {
        if h.as_ref().is_some_and(|h| h.body == o.body) {
            *h = None;
        }
    }
    let mut collided = Collided::new();
    for _ in 0..PLACEMENT_ATTEMPTS {
        let a = rng.random_range(0.0..std::f64::consts::TAU);
        let d = rng.random_range(0.0..0.04);
        let h = rng.random_range(0.12..0.18);
        let tilt = rng.random_range(110.0_f64..140.0).to_radians();
        let axis_yaw = rng.random_range(0.0..std::f64::consts::TAU);
        let axis = nalgebra::Unit::new_normalize(Vec3::new(axis_yaw.cos(), axis_yaw.sin(), 0.0));
        let rot = UnitQuaternion::from_axis_angle(&axis, tilt);
        // The shaker's middle over the opening.
        let at = Vec3::new(c.x + d * a.cos(), c.y + d * a.sin(), top.max.z + h);
        let world_from_object = Pose::from_parts((at - rot * mid).into(), rot);
        st.poses[o.body] = world_from_object;
        let (hit, names) = body_contacts(scene, &st, o.body);
        if hit {
            collided.merge(&names);
            continue;
        }
        return Ok(world_from_object);
    }
    Err(SampleFailure::Exhausted {
        what: format!("sprinkle pose of `{shaker}` over `{region}`"),
        attempts: PLACEMENT_ATTEMPTS,
        collided,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;
    use rand::SeedableRng;

    #[test]
    fn placements_rest_on_the_surface_clear_of_everything() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for (obj, target) in [
            ("salt-shaker", "left-counter"),
            ("pot-body", "left-stove"),
            ("chicken-leg", "fridge-shelf"),
        ] {
            let p = sample_placement(&scene, &st, obj, target, PlaceKind::On, &mut rng).expect(obj);
            let mut s2 = st.clone();
            scene
                .set_pose(&mut s2, obj, p.world_from_object)
                .expect("set");
            let b = scene.body_index(obj).expect("body");
            assert!(!body_contacts(&scene, &s2, b).0);
            let t = scene.object(target).expect("t");
            let surf = t.surface.expect("surface");
            let link = scene.link_pose(&s2, t.body, t.link);
            let bb = scene.body_aabb(&s2, b);
            let bottom = (link.inverse() * bb.min).z;
            assert!(
                (bottom - surf.z).abs() < 1e-3,
                "{obj}: {bottom} vs {}",
                surf.z
            );
        }
    }

    #[test]
    fn placements_on_a_surface_keep_room_from_the_movables_there() {
        let scene = kitchen();
        let mut st = scene.state("obstacles-dual", None).expect("state");
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let lid = sample_placement(
            &scene,
            &st,
            "pot-lid",
            "left-counter",
            PlaceKind::On,
            &mut rng,
        )
        .expect("lid on the counter");
        scene
            .set_pose(&mut st, "pot-lid", lid.world_from_object)
            .expect("set");
        let lid_box = scene.body_aabb(&st, scene.body_index("pot-lid").expect("lid"));
        let shaker = scene.body_index("salt-shaker").expect("shaker");
        for seed in 0..20 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let p = sample_placement(
                &scene,
                &st,
                "salt-shaker",
                "left-counter",
                PlaceKind::On,
                &mut rng,
            )
            .expect("shaker on the counter");
            let mut s2 = st.clone();
            scene
                .set_pose(&mut s2, "salt-shaker", p.world_from_object)
                .expect("set");
            let b = scene.body_aabb(&s2, shaker);
            assert!(
                !within_room(&b, &lid_box, ROOM),
                "seed {seed}: the shaker at {:?} leaves less than {ROOM} m to the lid at {:?}",
                b,
                lid_box
            );
        }
    }

    #[test]
    fn restrictions_and_roles_are_respected() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let forbidden = sample_placement(
            &scene,
            &st,
            "salt-shaker",
            "right-stove",
            PlaceKind::On,
            &mut rng,
        );
        assert!(matches!(forbidden, Err(SampleFailure::NotApplicable(_))));
        let not_space = sample_placement(
            &scene,
            &st,
            "salt-shaker",
            "left-counter",
            PlaceKind::In,
            &mut rng,
        );
        assert!(matches!(not_space, Err(SampleFailure::NotApplicable(_))));
    }

    #[test]
    fn chicken_in_the_pot_is_relative_to_the_pot() {
        let scene = kitchen();
        let st = scene.state("easy-dual", Some(1)).expect("state");
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let p = sample_placement(
            &scene,
            &st,
            "chicken-leg",
            "pot-body",
            PlaceKind::In,
            &mut rng,
        )
        .expect("in pot");
        let rel = p.target_from_object.expect("relative");
        let pot = scene.body_index("pot-body").expect("pot");
        let back = st.poses[pot] * rel;
        assert!((back.translation.vector - p.world_from_object.translation.vector).norm() < 1e-9);
    }

    #[test]
    fn same_seed_same_placement() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let run = |s| {
            let mut rng = ChaCha8Rng::seed_from_u64(s);
            sample_placement(
                &scene,
                &st,
                "salt-shaker",
                "left-counter",
                PlaceKind::On,
                &mut rng,
            )
            .expect("placement")
            .world_from_object
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn sprinkle_pose_is_above_the_pot_and_tipped() {
        let scene = kitchen();
        let st = scene.state("easy-dual", Some(1)).expect("state");
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let p = sample_sprinkle_pose(&scene, &st, "salt-shaker", "pot-body", &mut rng)
            .expect("sprinkle");
        let pot = scene.body_index("pot-body").expect("pot");
        let top = scene.body_aabb(&st, pot).max.z;
        assert!(p.translation.vector.z > top);
        assert!((p.rotation * Vec3::z()).z < -0.3, "tipped over");
    }
}
