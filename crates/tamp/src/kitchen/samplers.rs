//! The kitchen's samplers: each stream of `scenes/kitchen/stream.pddl` mapped onto crates/motion.

use std::hash::{Hash, Hasher};

use motion::{BaseConf, Env, ManipOptions, PlaceKind, Placement, SampleFailure};
use rand_chacha::ChaCha8Rng;
use world::{Pose, Scene, WorldState};

use super::KValue;
use crate::samplers::{Input, Samplers, StreamFailure, TestOutcome};

/// The samplers over one scene.
pub struct KitchenSamplers<'s> {
    scene: &'s Scene,
    opts: ManipOptions,
    env: Option<Env<'s>>,
    /// Per object and pose, the order its grasps are tried in (see [`motion::reach::grasp_order`]).
    grasp_orders: Vec<(String, Pose, Vec<usize>)>,
}

impl<'s> KitchenSamplers<'s> {
    /// Samplers for `scene` with the manipulation planners' settings.
    pub fn new(scene: &'s Scene, opts: ManipOptions) -> Self {
        KitchenSamplers {
            scene,
            opts,
            env: None,
            grasp_orders: Vec::new(),
        }
    }

    /// The grasp of `object` a stream's `attempt`-th call gives: grasps that the fixed scene
    /// rules out at the object's pose in `state` come last (none when it is carried, whose
    /// grasps are for placing it elsewhere).
    fn grasp_at(
        &mut self,
        state: &WorldState,
        object: &str,
        attempt: usize,
    ) -> Result<Option<motion::Grasp>, StreamFailure> {
        let scene = self.scene;
        let all = motion::grasps(scene, object).map_err(|e| self.failure("grasps", &e))?;
        let body = scene.object(object).map(|o| o.body).ok();
        let Some(body) = body.filter(|b| !scene.carried_bodies(state).contains(b)) else {
            return Ok(all.get(attempt).cloned());
        };
        let w = state.poses[body];
        let known = self
            .grasp_orders
            .iter()
            .position(|(o, p, _)| o == object && *p == w);
        let k = match known {
            Some(k) => k,
            None => {
                let order = motion::reach::grasp_order(self.env(state)?, &all, &w);
                tracing::debug!(object, ?order, "grasp order");
                self.grasp_orders.push((object.to_string(), w, order));
                self.grasp_orders.len() - 1
            }
        };
        Ok(self.grasp_orders[k]
            .2
            .get(attempt)
            .and_then(|&i| all.get(i))
            .cloned())
    }

    /// The collision world, synchronised with `state` (the planners move its state around, so
    /// it is set before every call).
    fn env(&mut self, state: &WorldState) -> Result<&mut Env<'s>, StreamFailure> {
        match &mut self.env {
            Some(env) => env.set_state(state),
            None => {
                let env = Env::new(self.scene, state).map_err(|e| StreamFailure {
                    reason: e.to_string(),
                    exhausted: true,
                    ..Default::default()
                })?;
                self.env = Some(env);
            }
        }
        self.env
            .as_mut()
            .ok_or_else(|| StreamFailure::new("no collision world"))
    }

    /// Only movable and articulated planning objects count as O_c.
    fn failure(&self, what: &str, e: &SampleFailure) -> StreamFailure {
        let mut f = StreamFailure::new(format!("{what}: {e}"));
        for (name, n) in &e.collided().0 {
            let counts = self
                .scene
                .objects
                .iter()
                .any(|o| &o.name == name && (o.roles.movable || o.joint.is_some()));
            if counts {
                f.collided.insert(name.clone(), *n);
            }
        }
        f.exhausted = matches!(
            e,
            SampleFailure::NotApplicable(_) | SampleFailure::Invalid(_)
        );
        f
    }

    fn arm(&self, name: &str) -> Result<usize, StreamFailure> {
        self.scene
            .robot
            .arms
            .iter()
            .position(|a| a.name == name)
            .ok_or_else(|| exhausted(format!("`{name}` is not an arm of the robot")))
    }

    /// Where a pose value puts its object now: placements relative to a movable target follow it.
    fn world_pose(&self, state: &WorldState, p: &Placement) -> Pose {
        match (&p.target_from_object, self.scene.object(&p.target)) {
            (Some(rel), Ok(t)) => state.poses[t.body] * rel,
            _ => p.world_from_object,
        }
    }
}

fn exhausted(reason: impl Into<String>) -> StreamFailure {
    StreamFailure {
        reason: reason.into(),
        exhausted: true,
        ..Default::default()
    }
}

fn obj<'a>(i: &[Input<'a, KValue>], k: usize) -> Result<&'a str, StreamFailure> {
    i.get(k)
        .and_then(|x| x.object())
        .ok_or_else(|| exhausted(format!("argument {} must be an object", k + 1)))
}

fn val<'a>(i: &[Input<'a, KValue>], k: usize) -> Result<&'a KValue, StreamFailure> {
    i.get(k)
        .and_then(|x| x.value())
        .ok_or_else(|| exhausted(format!("argument {} must be a value", k + 1)))
}

fn pose<'a>(i: &[Input<'a, KValue>], k: usize) -> Result<&'a Placement, StreamFailure> {
    match val(i, k)? {
        KValue::Pose(p) => Ok(p),
        other => Err(exhausted(format!(
            "argument {} is {}, not a pose",
            k + 1,
            other.kind()
        ))),
    }
}

fn grasp<'a>(i: &[Input<'a, KValue>], k: usize) -> Result<&'a motion::Grasp, StreamFailure> {
    match val(i, k)? {
        KValue::Grasp(g) => Ok(g),
        other => Err(exhausted(format!(
            "argument {} is {}, not a grasp",
            k + 1,
            other.kind()
        ))),
    }
}

fn base<'a>(i: &[Input<'a, KValue>], k: usize) -> Result<&'a BaseConf, StreamFailure> {
    match val(i, k)? {
        KValue::Base(b) => Ok(b),
        other => Err(exhausted(format!(
            "argument {} is {}, not a base configuration",
            k + 1,
            other.kind()
        ))),
    }
}

fn position(i: &[Input<'_, KValue>], k: usize) -> Result<f64, StreamFailure> {
    match val(i, k)? {
        KValue::Position(x) => Ok(*x),
        other => Err(exhausted(format!(
            "argument {} is {}, not a joint position",
            k + 1,
            other.kind()
        ))),
    }
}

fn hash_f64<H: Hasher>(h: &mut H, x: f64) {
    // Quantised to 0.1 mm / 0.1 mrad so states that differ by rounding share samples.
    ((x * 1e4).round() as i64).hash(h);
}

impl Samplers for KitchenSamplers<'_> {
    type Value = KValue;
    type State = WorldState;

    fn digest(&self, s: &WorldState) -> u64 {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for p in &s.poses {
            for x in p.translation.vector.iter().chain(p.rotation.coords.iter()) {
                hash_f64(&mut h, *x);
            }
        }
        // The robot's configuration is left out: every kitchen motion starts from the arms'
        // carry configuration at a base configuration given as an input, so samples taken with
        // the robot elsewhere stay valid (and are reused across skeletons).
        for x in &s.joints {
            hash_f64(&mut h, *x);
        }
        for held in &s.held {
            match held {
                Some(hd) => {
                    hd.body.hash(&mut h);
                    // Rotation too: grasps of a block a quarter turn apart share a translation.
                    let t = &hd.hand_from_object;
                    for x in t.translation.vector.iter().chain(t.rotation.coords.iter()) {
                        hash_f64(&mut h, *x);
                    }
                }
                None => usize::MAX.hash(&mut h),
            }
        }
        h.finish()
    }

    fn sample(
        &mut self,
        stream: &str,
        i: &[Input<'_, KValue>],
        state: &WorldState,
        attempt: u32,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<KValue>, StreamFailure> {
        let scene = self.scene;
        match stream {
            "sample-grasp" => {
                let o = obj(i, 0)?;
                self.grasp_at(state, o, attempt as usize)?
                    .map(|g| vec![KValue::Grasp(g)])
                    .ok_or_else(|| exhausted(format!("no more grasps of {o}")))
            }
            "sample-handle-grasp" => {
                let j = obj(i, 0)?;
                let all = motion::handle_grasps(scene, j)
                    .map_err(|e| self.failure("handle grasps", &e))?;
                all.get(attempt as usize)
                    .cloned()
                    .map(|g| vec![KValue::Grasp(g)])
                    .ok_or_else(|| exhausted(format!("no more handle grasps of {j}")))
            }
            "sample-pose-on" | "sample-pose-in" => {
                let (o, r) = (obj(i, 0)?, obj(i, 1)?);
                let kind = if stream == "sample-pose-on" {
                    PlaceKind::On
                } else {
                    PlaceKind::In
                };
                motion::sample_placement(scene, state, o, r, kind, rng)
                    .map(|p| vec![KValue::Pose(p)])
                    .map_err(|e| {
                        self.failure(
                            &format!(
                                "placing {o} {} {r}",
                                if kind == PlaceKind::On { "on" } else { "in" }
                            ),
                            &e,
                        )
                    })
            }
            "sample-pose-sprinkle" => {
                let (o, r) = (obj(i, 0)?, obj(i, 1)?);
                motion::sample_sprinkle_pose(scene, state, o, r, rng)
                    .map(|p| {
                        vec![KValue::Pose(Placement {
                            object: o.to_string(),
                            target: r.to_string(),
                            kind: PlaceKind::On,
                            world_from_object: p,
                            target_from_object: None,
                        })]
                    })
                    .map_err(|e| self.failure(&format!("sprinkling {o} over {r}"), &e))
            }
            "inverse-reachability" => {
                let arm = self.arm(obj(i, 0)?)?;
                let o = obj(i, 1)?;
                let w = self.world_pose(state, pose(i, 2)?);
                let g = grasp(i, 3)?;
                let body = scene.object(o).map(|x| x.body).ok();
                // Picking, the hand closes around the object; placing, the object comes to
                // rest on its support (the pot's bottom under the chicken leg).
                let holding = scene.held_by(state, arm) == Some(o);
                let support = if holding {
                    body.and_then(|b| motion::support_at(scene, state, b, &w))
                } else {
                    None
                };
                let ignore = if holding { support } else { body };
                let at = g.world_from_tool(&w);
                // A held object that nothing supports at `w` (a shaker tilted over the pot) is
                // not set down: the hand goes straight there (`motion::sprinkle`), so there is
                // no pre-pose. Backed off along the grasp's approach, which the tilt turns
                // downwards, the shaker would sink into the pot and fail every stance.
                let pre = if holding && support.is_none() {
                    at
                } else {
                    g.world_from_pregrasp(&w)
                };
                let env = self.env(state)?;
                let r = motion::sample_base_for(env, arm, &pre, &at, ignore, rng);
                r.map(|r| vec![KValue::Base(r.base)])
                    .map_err(|e| self.failure(&format!("standing to reach {o}"), &e))
            }
            "inverse-kinematics" => {
                let arm = self.arm(obj(i, 0)?)?;
                let o = obj(i, 1)?;
                let w = self.world_pose(state, pose(i, 2)?);
                let g = grasp(i, 3)?.clone();
                let b = *base(i, 4)?;
                let holding = scene.held_by(state, arm) == Some(o);
                let opts = self.opts.clone();
                let env = self.env(state)?;
                let r = if holding {
                    motion::place(env, arm, &w, &b, &opts, rng)
                } else {
                    motion::pick(env, arm, &g, &b, &opts, rng)
                };
                let what = if holding {
                    format!("placing {o}")
                } else {
                    format!("picking {o}")
                };
                r.map(|m| vec![KValue::Manipulation(Box::new(m))])
                    .map_err(|e| self.failure(&what, &e))
            }
            "plan-sprinkle" => {
                let arm = self.arm(obj(i, 0)?)?;
                let o = obj(i, 1)?;
                let w = self.world_pose(state, pose(i, 3)?);
                let b = *base(i, 5)?;
                let opts = self.opts.clone();
                let env = self.env(state)?;
                motion::sprinkle(env, arm, &w, &b, &opts, rng)
                    .map(|m| vec![KValue::Manipulation(Box::new(m))])
                    .map_err(|e| self.failure(&format!("sprinkling {o}"), &e))
            }
            "plan-base-motion" => {
                let to = *base(i, 1)?;
                let rrt = self.opts.rrt.clone();
                let env = self.env(state)?;
                motion::plan_base(env, &to, &rrt, rng)
                    .map_err(motion::SampleFailure::from)
                    .and_then(|t| {
                        // What the executor will check, densely, from this state.
                        motion::validate_trajectory_in(env, &t).map_err(|v| {
                            let mut collided = motion::Collided::new();
                            if let motion::Violation::Collision { names, .. } = &v {
                                for n in names {
                                    collided.add(n);
                                }
                            }
                            motion::SampleFailure::Plan(motion::PlanFailure::NoPath {
                                iterations: 0,
                                restarts: 0,
                                collided,
                            })
                        })?;
                        Ok(t)
                    })
                    .map(|t| vec![KValue::BaseMotion(Box::new(t))])
                    .map_err(|e| self.failure("moving the base", &e))
            }
            "sample-joint-open" => {
                let j = obj(i, 0)?;
                let from = position(i, 1)?;
                motion::joint_open_target(scene, j, from, rng)
                    .map(|x| vec![KValue::Position(x)])
                    .map_err(|e| self.failure(&format!("opening {j}"), &e))
            }
            "sample-joint-closed" => {
                let j = obj(i, 0)?;
                if attempt > 0 {
                    return Err(exhausted(format!("{j} has one closed position")));
                }
                motion::joint_closed_target(scene, j)
                    .map(|x| vec![KValue::Position(x)])
                    .map_err(|e| self.failure(&format!("closing {j}"), &e))
            }
            "inverse-kinematics-pull" => {
                let arm = self.arm(obj(i, 0)?)?;
                let j = obj(i, 1)?;
                let (from, to) = (position(i, 2)?, position(i, 3)?);
                let g = grasp(i, 4)?.clone();
                let env = self.env(state)?;
                motion::plan_pull(env, arm, j, from, to, &g, rng)
                    .map(|p| {
                        vec![
                            KValue::Base(p.base_start),
                            KValue::Base(p.base_end),
                            KValue::Pull(Box::new(p)),
                        ]
                    })
                    .map_err(|e| self.failure(&format!("moving {j}"), &e))
            }
            other => Err(exhausted(format!("no sampler for stream `{other}`"))),
        }
    }

    fn test(&mut self, stream: &str, i: &[Input<'_, KValue>], state: &WorldState) -> TestOutcome {
        let fail = |who: &str| TestOutcome {
            pass: false,
            collided: vec![who.to_string()],
        };
        match stream {
            "test-cfree-pose-pose" => {
                let (Ok(o), Ok(p), Ok(o2), Ok(p2)) = (obj(i, 0), pose(i, 1), obj(i, 2), pose(i, 3))
                else {
                    return TestOutcome::default();
                };
                let (w, w2) = (self.world_pose(state, p), self.world_pose(state, p2));
                match motion::test_pose_pose(self.scene, state, o, &w, o2, &w2) {
                    Ok(true) => TestOutcome {
                        pass: true,
                        collided: vec![],
                    },
                    _ => fail(o2),
                }
            }
            "test-cfree-traj-pose" => {
                let (Ok(t), Ok(o2), Ok(p2)) = (val(i, 0), obj(i, 1), pose(i, 2)) else {
                    return TestOutcome::default();
                };
                let Some(seq) = t.sequence() else {
                    return TestOutcome::default();
                };
                let seq = seq.clone();
                let w2 = self.world_pose(state, p2);
                let Ok(env) = self.env(state) else {
                    return TestOutcome::default();
                };
                match motion::test_traj_pose(env, &seq, o2, &w2) {
                    Ok(()) => TestOutcome {
                        pass: true,
                        collided: vec![],
                    },
                    Err(_) => fail(o2),
                }
            }
            _ => TestOutcome::default(),
        }
    }

    fn interchangeable(
        &self,
        stream: &str,
        a: &[Input<'_, KValue>],
        b: &[Input<'_, KValue>],
        state: &WorldState,
    ) -> bool {
        // A stance that reaches a grasp reaches its half-turn twin with the wrist turned, and
        // touches the same things; not so for a held object, which turns with the hand.
        if stream != "inverse-reachability" || a.len() != 4 || b.len() != 4 {
            return false;
        }
        let (Ok(arm), Ok(o)) = (obj(a, 0), obj(a, 1)) else {
            return false;
        };
        if obj(b, 0).ok() != Some(arm) || obj(b, 1).ok() != Some(o) {
            return false;
        }
        let (Ok(pa), Ok(pb), Ok(ga), Ok(gb)) = (pose(a, 2), pose(b, 2), grasp(a, 3), grasp(b, 3))
        else {
            return false;
        };
        let Ok(k) = self.arm(arm) else {
            return false;
        };
        pa == pb
            && self.scene.held_by(state, k) != Some(o)
            && motion::grasp::half_turn_twins(self.scene, k, ga, gb)
    }

    fn without(&self, state: &WorldState, object: &str) -> Option<WorldState> {
        let o = self.scene.object(object).ok()?;
        let mut st = state.clone();
        if let Some(j) = &o.joint {
            // The other end of its range: a closed door fully open, an open one closed.
            let x = st.joints[j.dof];
            st.joints[j.dof] = if (x - j.closed).abs() <= (x - j.open).abs() {
                j.open
            } else {
                j.closed
            };
            return Some(st);
        }
        if !o.roles.movable || self.scene.carried_bodies(&st).contains(&o.body) {
            // What the robot carries cannot be taken out of its hand here.
            return None;
        }
        // Far below the floor, out of every check (what rests on it stays where it is).
        st.poses[o.body].translation.vector.z -= 1_000.0;
        Some(st)
    }

    fn apply(
        &mut self,
        action: &str,
        args: &[Input<'_, KValue>],
        state: &mut WorldState,
    ) -> Result<(), String> {
        // The trajectory is the last value argument of every kitchen action.
        let traj = args
            .iter()
            .rev()
            .find_map(|a| {
                a.value()
                    .filter(|v| v.sequence().is_some() || matches!(v, KValue::BaseMotion(_)))
            })
            .ok_or_else(|| format!("{action} has no trajectory argument"))?;
        match traj {
            KValue::BaseMotion(t) => t.apply(self.scene, state).map_err(|e| e.to_string()),
            KValue::Manipulation(m) => {
                *state = m.end.clone();
                Ok(())
            }
            KValue::Pull(p) => {
                *state = p.end.clone();
                Ok(())
            }
            other => Err(format!("{action}: {} is not a trajectory", other.kind())),
        }
    }
}
