//! Collision-free joint-space motions: one arm, the base (with the torso), or base and arm,
//! by RRT-Connect against the [`Env`]'s checker, held objects moving with their hands.
//!
//! Tree edges are checked every 2° of any revolute joint and every 1 cm of base translation or
//! torso lift (see [`crate::space`]), whichever comes first; the returned path again every
//! 1° / 5 mm, as the executor's validator does.

use rand_chacha::ChaCha8Rng;

use crate::config::{BaseConf, arm_space, base_arm_space, base_dofs, base_space};
use crate::env::Env;
use crate::failure::{Collided, MotionError, PlanFailure};
use crate::rrt::{RrtOptions, RrtStats};
use crate::space::JointSpace;
use crate::trajectory::{Attachment, Trajectory, TrajectoryKind};

/// What the hands of the env's state hold, as trajectory attachments.
pub fn attachments(env: &Env) -> Vec<Attachment> {
    let scene = env.scene;
    env.state()
        .held
        .iter()
        .enumerate()
        .filter_map(|(arm, h)| {
            let h = h.as_ref()?;
            Some(Attachment {
                arm: scene.robot.arms[arm].name.clone(),
                object: scene
                    .movable_of_body(h.body)
                    .map_or_else(|| scene.bodies[h.body].name.clone(), |o| o.name.clone()),
                hand_from_object: h.hand_from_object,
            })
        })
        .collect()
}

/// Plans `dofs` from their values in the env's state to `goal` within `space`.
pub fn plan_dofs(
    env: &mut Env,
    kind: TrajectoryKind,
    dofs: &[usize],
    space: &JointSpace,
    goal: &[f64],
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<(Trajectory, RrtStats), PlanFailure> {
    if goal.len() != dofs.len() || space.dim() != dofs.len() {
        return Err(MotionError::Input(format!(
            "goal has {} values for {} joints",
            goal.len(),
            dofs.len()
        ))
        .into());
    }
    let full = env.state().robot.clone();
    let start: Vec<f64> = dofs.iter().map(|&d| full[d]).collect();
    env.set_buffer(&full);
    if !space.within_limits(goal) {
        return Err(PlanFailure::InvalidGoal {
            collided: Collided::new(),
        });
    }
    if !env.sub_valid(dofs, &start) {
        let q = with(&full, dofs, &start);
        return Err(PlanFailure::InvalidStart {
            collided: env.collided(&q),
        });
    }
    if !env.sub_valid(dofs, goal) {
        let q = with(&full, dofs, goal);
        tracing::debug!("motion goal hits {:?}", env.obstacles(&q));
        return Err(PlanFailure::InvalidGoal {
            collided: env.collided(&q),
        });
    }
    let mut rrt = std::mem::take(&mut env.rrt);
    let mut blocked = Collided::new();
    let mut result = None;
    // The executor's validator checks every edge at j / 2n (n = the edge's coarse intervals).
    // Tree edges were checked at k / n, but shortcutting splits edges, and a piece of an old
    // edge was checked on the old edge's lattice, not its own: so the returned path gets the
    // validator's own check (its points include k / n), and a path that fails is planned
    // again.
    // A path that grazed something between its tree-resolution points is planned again: at
    // the tree resolution first (a fresh search rarely grazes the same spot, and costs half a
    // search at the dense check's resolution), the last time at the dense check's
    // resolution, where the same graze cannot hide.
    let fine = space.refined(crate::space::FINAL_REFINEMENT);
    for attempt in 0..FINE_RETRIES {
        let plan_space = if attempt + 1 < FINE_RETRIES {
            space
        } else {
            &fine
        };
        // The start was checked in full: the tree tests only the parts that move.
        match rrt.plan(plan_space, &start, goal, opts, rng, &mut |x| {
            env.sub_moving_valid(dofs, x)
        }) {
            Ok((path, stats)) => {
                let lattice = lattices(plan_space, &path, rrt.own_lattice());
                let mut ctx = Repair {
                    env,
                    full: &full,
                    dofs,
                    kind,
                    rrt: &mut rrt,
                    opts,
                    rng,
                    blocked: &mut blocked,
                    stats,
                };
                if let Some(path) = ctx.checked(path, lattice) {
                    result = Some(Ok((path, ctx.stats)));
                    break;
                }
            }
            Err(f) => {
                result = Some(Err(f));
                break;
            }
        }
    }
    env.rrt = rrt;
    match result {
        Some(Ok((path, stats))) => {
            tracing::trace!("planned {stats:?}, {} waypoints", path.len());
            let attached = attachments(env);
            Ok((
                Trajectory::new(env.scene, kind, dofs, path, attached),
                stats,
            ))
        }
        Some(Err(f)) if f.cancelled => Err(PlanFailure::Cancelled),
        Some(Err(f)) => {
            let mut collided = blocked;
            for x in &f.invalid {
                collided.merge(&env.collided(&with(&full, dofs, x)));
            }
            Err(PlanFailure::NoPath {
                iterations: f.stats.iterations,
                restarts: f.stats.restarts,
                collided,
            })
        }
        None => Err(PlanFailure::NoPath {
            iterations: 0,
            restarts: FINE_RETRIES,
            collided: blocked,
        }),
    }
}

/// Per edge of `path` (planned in `space`): the intervals of the lattice it was tested on from
/// its first vertex to its second (`own`, see [`crate::rrt::Rrt::own_lattice`]), 0 when none.
fn lattices(space: &JointSpace, path: &[Vec<f64>], own: &[bool]) -> Vec<usize> {
    path.windows(2)
        .zip(own)
        .map(|(w, &o)| if o { space.intervals(&w[0], &w[1]) } else { 0 })
        .collect()
}

/// A planned path on its way through the dense check, with what repairing an edge needs.
struct Repair<'a, 'e> {
    env: &'a mut Env<'e>,
    full: &'a [f64],
    dofs: &'a [usize],
    kind: TrajectoryKind,
    rrt: &'a mut crate::rrt::Rrt,
    opts: &'a RrtOptions,
    rng: &'a mut ChaCha8Rng,
    blocked: &'a mut Collided,
    /// The plan's counters, the repairs' added.
    stats: RrtStats,
}

impl Repair<'_, '_> {
    /// `path` once it passes the dense check: an edge that grazes something between its
    /// tested points is planned again on its own, between its two vertices, in a space whose
    /// straight line tests the dense check's very points (so it cannot pass the same graze),
    /// and spliced in; the edges before it passed already. `None` when the path leaves the
    /// joint limits or [`REPAIRS`] repairs did not make it pass (the caller plans it again).
    fn checked(
        &mut self,
        mut path: Vec<Vec<f64>>,
        mut lattice: Vec<usize>,
    ) -> Option<Vec<Vec<f64>>> {
        let scene = self.env.scene;
        let space = crate::config::space_of(scene, self.dofs);
        let mut first = 0;
        for repair in 0..=REPAIRS {
            let t = Trajectory::new(
                scene,
                self.kind,
                self.dofs,
                path.clone(),
                attachments(self.env),
            );
            let (q, k) = match dense_check(self.env, self.full, self.dofs, &t, &lattice, first) {
                Ok(()) => return Some(path),
                Err(None) => {
                    tracing::debug!("planned path leaves the joint limits");
                    return None;
                }
                Err(Some(bad)) => bad,
            };
            self.blocked.merge(&self.env.collided(&q));
            if repair == REPAIRS || k == 0 {
                return None;
            }
            // Edge k of the trajectory is edge k - 1 of the path.
            let (a, b) = (path[k - 1].clone(), path[k].clone());
            let dense = space.refined(dense_factor(&space, &a, &b));
            let dofs = self.dofs;
            let env = &mut *self.env;
            env.set_buffer(self.full);
            let (sub, st) = self
                .rrt
                .plan(&dense, &a, &b, self.opts, self.rng, &mut |x| {
                    env.sub_moving_valid(dofs, x)
                })
                .inspect_err(|f| self.stats.checks += f.stats.checks)
                .ok()?;
            self.stats.checks += st.checks;
            self.stats.repaired += 1;
            let sub_lattice = lattices(&dense, &sub, self.rrt.own_lattice());
            tracing::trace!("edge {} repaired with {} edges", k - 1, sub.len() - 1);
            path.splice(k - 1..=k, sub);
            lattice.splice(k - 1..k, sub_lattice);
            first = k;
        }
        None
    }
}

/// The refinement of `space` whose lattice on the edge `a → b` is the dense check's
/// ([`crate::space::FINAL_REFINEMENT`] times the edge's intervals in `space`), with half an
/// interval to spare against rounding.
fn dense_factor(space: &JointSpace, a: &[f64], b: &[f64]) -> f64 {
    let steps = (0..a.len())
        .map(|i| (space.delta(i, a[i], b[i]) / space.resolution[i]).abs())
        .fold(0.0, f64::max);
    let n = crate::space::FINAL_REFINEMENT * space.intervals(a, b) as f64;
    if steps > 0.0 {
        ((n - 0.5) / steps).max(crate::space::FINAL_REFINEMENT)
    } else {
        crate::space::FINAL_REFINEMENT
    }
}

/// The executor's dense check ([`crate::validate`]) of a path planned from `full` (valid in
/// full), at the validator's own points, testing only the parts that `dofs` move: the other
/// parts have not moved and nothing in the world moves, so the answer is the validator's.
/// The points of an edge tested on its own lattice (`lattice`: its intervals, 0 for none, see
/// [`lattices`]) that are points of that lattice are skipped: s / n and m / n_t are the same
/// fraction, so they round to the same value, bit for bit; so are the edges before
/// trajectory edge `first` (passed before). `Err` holds the whole configuration found in
/// collision and its trajectory edge (`None`: a limit is broken).
fn dense_check(
    env: &mut Env,
    full: &[f64],
    dofs: &[usize],
    t: &Trajectory,
    lattice: &[usize],
    first: usize,
) -> Result<(), Option<(Vec<f64>, usize)>> {
    let scene = env.scene;
    if let Err(v) = crate::validate::check_limits(scene, env.state(), t, 0) {
        tracing::debug!("planned path fails the dense check: {v}");
        return Err(None);
    }
    let space = crate::config::space_of(scene, dofs);
    let mut buf = vec![0.0; dofs.len()];
    let mut bad = None;
    env.set_buffer(full);
    // Edge k of the trajectory is edge k - 1 of the path (k = 0 is the start).
    let tested = |k: usize, s: usize, n: usize| {
        k < first
            || (k > 0 && s < n && {
                let l = lattice.get(k - 1).copied().unwrap_or(0);
                l > 0 && (s * l).is_multiple_of(n)
            })
    };
    crate::validate::dense_points(&space, &t.waypoints, &mut buf, tested, |k, _, _, x| {
        let free = env.sub_moving_valid(dofs, x);
        if !free {
            bad = Some((with(full, dofs, x), k));
        }
        free
    });
    env.set_buffer(full);
    bad.map_or(Ok(()), |q| Err(Some(q)))
}

/// Plans tried when returned paths keep failing the fine check.
const FINE_RETRIES: usize = 3;

/// Edges of one planned path repaired before it is planned again.
const REPAIRS: usize = 2;

/// `q` with `dofs` set to `values`.
pub(crate) fn with(q: &[f64], dofs: &[usize], values: &[f64]) -> Vec<f64> {
    let mut out = q.to_vec();
    for (&d, &v) in dofs.iter().zip(values) {
        out[d] = v;
    }
    out
}

/// The configuration indices of arm `arm`'s joints.
fn arm_dofs(env: &Env, arm: usize) -> Result<Vec<usize>, PlanFailure> {
    let a = env.scene.robot.arms.get(arm);
    let a = a.ok_or_else(|| MotionError::Input(format!("arm index {arm} does not exist")))?;
    Ok(a.dofs.clone())
}

/// Moves arm `arm` to `goal` (its joint values), the rest of the robot still.
pub fn plan_arm(
    env: &mut Env,
    arm: usize,
    goal: &[f64],
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Trajectory, PlanFailure> {
    let dofs = arm_dofs(env, arm)?;
    let space = arm_space(env.scene, arm);
    plan_dofs(env, TrajectoryKind::Arm, &dofs, &space, goal, opts, rng).map(|r| r.0)
}

/// Moves the base (and torso) to `goal`, the arms still.
pub fn plan_base(
    env: &mut Env,
    goal: &BaseConf,
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Trajectory, PlanFailure> {
    let dofs = base_dofs(env.scene);
    let space = base_space(env.scene, env.base_limits());
    let mut g = goal.values();
    // Yaw: the equivalent angle nearest the start, so the base turns the short way.
    let yaw0 = env.state().robot[dofs[2]];
    g[2] = crate::ik::nearest_angle(g[2], yaw0);
    plan_dofs(env, TrajectoryKind::Base, &dofs, &space, &g, opts, rng).map(|r| r.0)
}

/// Moves base, torso and arm `arm` together to (`goal_base`, `goal_arm`).
pub fn plan_base_arm(
    env: &mut Env,
    arm: usize,
    goal_base: &BaseConf,
    goal_arm: &[f64],
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Trajectory, PlanFailure> {
    let mut dofs = base_dofs(env.scene).to_vec();
    dofs.extend(arm_dofs(env, arm)?);
    let space = base_arm_space(env.scene, arm, env.base_limits());
    let mut goal = goal_base.values().to_vec();
    goal[2] = crate::ik::nearest_angle(goal[2], env.state().robot[dofs[2]]);
    goal.extend_from_slice(goal_arm);
    if let Some(t) = base_then_arm(env, arm, &dofs, &goal, opts, rng) {
        return Ok(t);
    }
    let r = plan_dofs(
        env,
        TrajectoryKind::BaseArm,
        &dofs,
        &space,
        &goal,
        opts,
        rng,
    )
    .map(|r| r.0);
    if let Err(e) = &r {
        tracing::debug!("base and arm together: {e}");
    }
    r
}

/// Base and arm in turn: the base to the goal stance with the arm as it is, then the arm
/// there. Far cheaper than a search of the joint space when it works (two low-dimensional
/// searches, each mostly a straight line or the arm's reach); `None` when either fails (the
/// caller then searches base and arm together). Both parts pass the dense check, and the
/// joined path tests the same points: along each part the other joints stay bit for bit
/// where they are.
fn base_then_arm(
    env: &mut Env,
    arm: usize,
    dofs: &[usize],
    goal: &[f64],
    opts: &RrtOptions,
    rng: &mut ChaCha8Rng,
) -> Option<Trajectory> {
    let scene = env.scene;
    let saved = env.state().clone();
    let nb = base_dofs(scene).len();
    let (bdofs, adofs) = dofs.split_at(nb);
    let (bgoal, agoal) = goal.split_at(nb);
    let arm0: Vec<f64> = adofs.iter().map(|&d| saved.robot[d]).collect();
    let bspace = base_space(scene, env.base_limits());
    let (tb, _) = plan_dofs(env, TrajectoryKind::Base, bdofs, &bspace, bgoal, opts, rng)
        .inspect_err(|e| tracing::debug!("base then arm: the base: {e}"))
        .ok()?;
    let mut mid = saved.clone();
    for (&d, &v) in bdofs.iter().zip(bgoal) {
        mid.robot[d] = v;
    }
    env.set_state(&mid);
    let aspace = arm_space(scene, arm);
    let ta = plan_dofs(env, TrajectoryKind::Arm, adofs, &aspace, agoal, opts, rng);
    env.set_state(&saved);
    let (ta, _) = ta
        .inspect_err(|e| tracing::debug!("base then arm: the arm: {e}"))
        .ok()?;
    let mut waypoints: Vec<Vec<f64>> = tb
        .waypoints
        .into_iter()
        .map(|mut w| {
            w.extend_from_slice(&arm0);
            w
        })
        .collect();
    waypoints.extend(ta.waypoints.into_iter().skip(1).map(|w| {
        let mut q = bgoal.to_vec();
        q.extend(w);
        q
    }));
    let attached = attachments(env);
    Some(Trajectory::new(
        scene,
        TrajectoryKind::BaseArm,
        dofs,
        waypoints,
        attached,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;
    use rand::SeedableRng;

    #[test]
    fn base_moves_from_the_sink_to_the_stove_and_back() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let start = BaseConf::of(&scene, &st);
        let goal = BaseConf {
            x: 1.3,
            y: 8.2,
            yaw: std::f64::consts::PI,
            torso: 0.25,
        };
        let t = plan_base(&mut env, &goal, &RrtOptions::default(), &mut rng).expect("plan");
        assert_eq!(t.start(), start.values().as_slice());
        assert!((t.end()[1] - 8.2).abs() < 1e-12);
        let mut st2 = st.clone();
        t.apply(&scene, &mut st2).expect("apply");
        assert!((BaseConf::of(&scene, &st2).y - 8.2).abs() < 1e-12);
    }

    #[test]
    fn base_into_the_counter_is_an_invalid_goal_naming_nothing_movable() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let goal = BaseConf {
            x: 0.4,
            y: 6.4,
            yaw: 0.0,
            torso: 0.2,
        };
        match plan_base(&mut env, &goal, &RrtOptions::default(), &mut rng) {
            Err(PlanFailure::InvalidGoal { collided }) => assert!(collided.is_empty()),
            other => panic!("expected InvalidGoal, got {other:?}"),
        }
    }

    #[test]
    fn cabinet_reaches_and_base_arm_motions_pass_the_full_dense_check() {
        // The planner's own dense check tests only the moving parts and skips points it
        // tested already: the executor's validator (every part, every point) must agree.
        let scene = kitchen();
        let (mut env, goals) = crate::bench::reach_problem(&scene, "cabinet", 4).expect("problem");
        assert!(!goals.is_empty());
        let start = env.state().clone();
        let stance = BaseConf::of(&scene, &start);
        let back = crate::bench::back_in_the_room(&scene, &start);
        let opts = RrtOptions::default();
        for seed in 0..6 {
            let (arm, goal) = &goals[seed as usize % goals.len()];
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            env.set_state(&start);
            let t = plan_arm(&mut env, *arm, goal, &opts, &mut rng).expect("reach");
            assert_eq!(t.end(), goal.as_slice());
            crate::validate::validate_trajectory(&scene, &start, &t).expect("dense check");
            env.set_state(&back);
            let t =
                plan_base_arm(&mut env, *arm, &stance, goal, &opts, &mut rng).expect("base+arm");
            assert_eq!(&t.end()[4..], goal.as_slice());
            assert_eq!(env.state(), &back, "the env is left in its state");
            crate::validate::validate_trajectory(&scene, &back, &t).expect("dense check");
        }
    }

    #[test]
    fn grazing_edges_are_repaired_and_the_paths_pass_the_full_dense_check() {
        // Narrow cabinet reaches: a few of the paths the planner returns graze the cabinet
        // between their tested points; those edges are planned again on their own.
        let scene = kitchen();
        let (mut env, goals) = crate::bench::reach_problem(&scene, "cabinet", 40).expect("problem");
        let start = env.state().clone();
        let opts = RrtOptions::default();
        let mut repaired = 0;
        for seed in 0..40u64 {
            let (arm, goal) = &goals[seed as usize % goals.len()];
            let dofs = scene.robot.arms[*arm].dofs.clone();
            let space = arm_space(&scene, *arm);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            env.set_state(&start);
            let (t, stats) = plan_dofs(
                &mut env,
                TrajectoryKind::Arm,
                &dofs,
                &space,
                goal,
                &opts,
                &mut rng,
            )
            .expect("reach");
            repaired += stats.repaired;
            assert_eq!(t.end(), goal.as_slice());
            crate::validate::validate_trajectory(&scene, &start, &t).expect("dense check");
        }
        assert!(repaired > 0, "no edge was ever repaired");
    }

    #[test]
    fn arm_reaches_carry_from_tucked() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let carry = env.carry(0).to_vec();
        let t = plan_arm(&mut env, 0, &carry, &RrtOptions::default(), &mut rng).expect("plan");
        assert_eq!(t.end(), carry.as_slice());
        assert_eq!(t.kind, TrajectoryKind::Arm);
    }
}
