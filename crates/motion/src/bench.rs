//! The fixed motion benchmark behind `vlm-tamp motion bench`: kitchen problems by kind, each
//! run for a number of seeded trials, reporting success rate and time percentiles.
//!
//! Kinds: `ik` (7-DoF arm IK to reachable targets from the carry configuration), `fridge`,
//! `cabinet`, `stove` (RRT-Connect of one arm from carry to a goal configuration reaching into
//! the open fridge, into the open cabinet, over the burners), `base` (base moves around the
//! kitchen), `base-arm` (base and arm together to a reach into the cabinet), `door-pull`
//! (sampling a stance and pulling a cabinet door open, or turning a knob on). Problem setup
//! (goal configurations by collision-aware IK) is not timed; every call that is timed plans
//! from scratch with its own seed.

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use world::{Pose, Scene, Vec3};

use crate::config::BaseConf;
use crate::env::Env;
use crate::failure::MotionError;
use crate::grasp::handle_grasps;
use crate::ik::{IkOptions, IkSolver};
use crate::plan::{plan_arm, plan_base, plan_base_arm};
use crate::pull::{joint_open_target, plan_pull};
use crate::reach::ik_from;
use crate::rrt::RrtOptions;

/// The kinds of problem of the suite, in the order they run.
pub const KINDS: [&str; 9] = [
    "ik",
    "check",
    "fridge",
    "cabinet",
    "stove",
    "base",
    "base-arm",
    "door-pull",
    "fridge-pull",
];

/// Results of one kind of problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KindReport {
    /// Timed calls.
    pub trials: usize,
    /// Fraction of calls that succeeded (0..1).
    pub success_rate: f64,
    /// Median time of all calls, milliseconds.
    pub p50_ms: f64,
    /// 90th percentile, milliseconds.
    pub p90_ms: f64,
    /// 99th percentile, milliseconds.
    pub p99_ms: f64,
    /// Mean time, milliseconds.
    pub mean_ms: f64,
}

/// The whole suite's results, by kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchReport {
    /// Scene benchmarked.
    pub scene: String,
    /// Trials per kind asked for.
    pub trials: usize,
    /// Results by kind.
    pub kinds: BTreeMap<String, KindReport>,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn report(times: &mut [f64], ok: usize) -> KindReport {
    times.sort_by(f64::total_cmp);
    let n = times.len();
    KindReport {
        trials: n,
        success_rate: if n == 0 { 0.0 } else { ok as f64 / n as f64 },
        p50_ms: percentile(times, 0.5),
        p90_ms: percentile(times, 0.9),
        p99_ms: percentile(times, 0.99),
        mean_ms: if n == 0 {
            0.0
        } else {
            times.iter().sum::<f64>() / n as f64
        },
    }
}

/// Times `f` once, in milliseconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed().as_secs_f64() * 1e3)
}

/// A tool orientation whose +x (approach) is `approach`, fingers closing horizontally.
fn tool_rotation(approach: Vec3) -> UnitQuaternion<f64> {
    let x = approach.normalize();
    let helper = if x.z.abs() > 0.9 {
        Vec3::y()
    } else {
        Vec3::z()
    };
    let y = helper.cross(&x).normalize();
    let z = x.cross(&y);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(
        &[x, y, z],
    )))
}

/// A goal of an arm reach: the arm and its joint values.
pub type ArmGoal = (usize, Vec<f64>);

/// A reach problem: a stance and a box of tool positions with one approach direction.
struct ReachSpec {
    name: &'static str,
    base: BaseConf,
    min: Vec3,
    max: Vec3,
    approach: Vec3,
}

/// The stance used (backed off until free) and goal arm configurations for a reach spec, by
/// collision-aware IK from carry: (arm, goal).
fn reach_goals(
    env: &mut Env,
    spec: &ReachSpec,
    count: usize,
    rng: &mut ChaCha8Rng,
) -> (BaseConf, Vec<(usize, Vec<f64>)>) {
    let scene = env.scene;
    let mut st = env.state().clone();
    // Back off from the furniture until the stance (arms at carry) is free.
    let mut base = spec.base;
    for _ in 0..20 {
        base.write(scene, &mut st.robot);
        st.robot = env.canonical(&st.robot);
        if env.robot_valid(&st.robot) {
            break;
        }
        base.x += 0.05;
    }
    env.set_state(&st);
    let usable: Vec<usize> = (0..scene.robot.arms.len())
        .filter(|&a| st.usable_arms.contains(&scene.robot.arms[a].name))
        .collect();
    let opts = IkOptions {
        use_torso: false,
        restarts: 10,
        ..IkOptions::default()
    };
    tracing::debug!(
        "{}: stance {:?} free: {}",
        spec.name,
        base,
        env.robot_valid(&st.robot)
    );
    let rot = tool_rotation(spec.approach);
    let mut out = Vec::new();
    for _ in 0..count * 30 {
        if out.len() >= count {
            break;
        }
        let p = Vec3::new(
            rng.random_range(spec.min.x..=spec.max.x),
            rng.random_range(spec.min.y..=spec.max.y),
            rng.random_range(spec.min.z..=spec.max.z),
        );
        let target = Pose::from_parts(p.into(), rot);
        for &arm in &usable {
            let Ok(solver) = IkSolver::new(&scene.robot, arm, false) else {
                continue;
            };
            let mut q = st.robot.clone();
            let r = ik_from(env, &solver, &mut q, &target, &opts, rng);
            if let Err(e) = &r {
                tracing::debug!("{} goal at {:?} by arm {arm}: {e}", spec.name, p);
            }
            if r.is_ok() {
                let goal: Vec<f64> = scene.robot.arms[arm].dofs.iter().map(|&d| q[d]).collect();
                out.push((arm, goal));
                break;
            }
        }
    }
    (base, out)
}

/// The arm reach problems of the suite: stance, goal box, approach.
fn reach_specs() -> [ReachSpec; 3] {
    [
        ReachSpec {
            name: "fridge",
            base: BaseConf {
                x: 1.18,
                y: 4.85,
                yaw: std::f64::consts::PI,
                torso: 0.3,
            },
            min: Vec3::new(0.5, 4.55, 1.12),
            max: Vec3::new(0.68, 5.0, 1.4),
            approach: -Vec3::x(),
        },
        ReachSpec {
            name: "cabinet",
            base: BaseConf {
                x: 1.05,
                y: 7.15,
                yaw: std::f64::consts::PI,
                torso: 0.25,
            },
            // The cabinet stands at x = 0.3: its inside spans x 0.12..0.5.
            min: Vec3::new(0.35, 6.9, 1.0),
            max: Vec3::new(0.48, 7.4, 1.25),
            approach: -Vec3::x(),
        },
        ReachSpec {
            name: "stove",
            base: BaseConf {
                // Clear of the open right cabinet door (it swings out to y ≈ 7.5).
                x: 1.05,
                y: 8.15,
                yaw: std::f64::consts::PI,
                torso: 0.2,
            },
            min: Vec3::new(0.45, 7.7, 1.05),
            max: Vec3::new(0.6, 8.3, 1.25),
            approach: -Vec3::z(),
        },
    ]
}

/// A reach problem of the suite (`fridge`, `cabinet`, `stove`) in the easy variant: an env
/// with the robot at its stance, arms at carry, and up to `count` goal configurations (arm,
/// values) found by collision-aware IK. For the criterion benches.
pub fn reach_problem<'s>(
    scene: &'s Scene,
    name: &str,
    count: usize,
) -> Result<(Env<'s>, Vec<ArmGoal>), MotionError> {
    let spec = reach_specs()
        .into_iter()
        .find(|s| s.name == name)
        .ok_or_else(|| MotionError::Input(format!("no reach problem `{name}`")))?;
    let easy = scene.state("easy-dual", Some(7))?;
    let mut env = Env::new(scene, &easy)?;
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let (_, goals) = reach_goals(&mut env, &spec, count, &mut rng);
    Ok((env, goals))
}

/// The base + arm problem of the criterion bench and the tests: `state` with the base 1.5 m
/// back in the room from its stance (x + 1.0, y − 0.8), everything else unchanged.
pub fn back_in_the_room(scene: &Scene, state: &world::WorldState) -> world::WorldState {
    let stance = BaseConf::of(scene, state);
    let mut back = state.clone();
    BaseConf {
        x: stance.x + 1.0,
        y: stance.y - 0.8,
        ..stance
    }
    .write(scene, &mut back.robot);
    back
}

/// Runs the suite on `scene` with `trials` timed calls per kind.
pub fn run(scene: &Scene, trials: usize) -> Result<BenchReport, MotionError> {
    run_kinds(scene, trials, &[])
}

/// [`run`] restricted to the kinds named in `only` (every kind when it is empty); an unknown
/// name is an input error.
pub fn run_kinds(scene: &Scene, trials: usize, only: &[&str]) -> Result<BenchReport, MotionError> {
    if let Some(k) = only.iter().find(|k| !KINDS.contains(k)) {
        return Err(MotionError::Input(format!(
            "no bench kind `{k}` (kinds: {})",
            KINDS.join(", ")
        )));
    }
    let wanted = |k: &str| only.is_empty() || only.contains(&k);
    // Each kind draws its problems from its own seed, so a filtered run poses the same
    // problems as the full one.
    let setup = |kind: &str| {
        let k = KINDS.iter().position(|&x| x == kind).unwrap_or(0);
        ChaCha8Rng::seed_from_u64(2024 + k as u64)
    };
    let mut kinds = BTreeMap::new();
    let easy = scene.state("easy-dual", Some(7))?;
    let obstacles = scene.state("obstacles-dual", None)?;

    if wanted("ik") {
        kinds.insert(
            "ik".to_string(),
            bench_ik(scene, &obstacles, trials, &mut setup("ik"))?,
        );
    }
    if wanted("check") {
        let r = bench_check(scene, &obstacles, trials, &mut setup("check"))?;
        kinds.insert("check".to_string(), r);
    }

    // Arm reaches from carry into the fridge, the cabinet, over the stove.
    let rrt = RrtOptions::default();
    let mut cabinet = None;
    for spec in &reach_specs() {
        let needed = wanted(spec.name) || (spec.name == "cabinet" && wanted("base-arm"));
        if !needed {
            continue;
        }
        let mut env = Env::new(scene, &easy)?;
        let (stance, goals) =
            reach_goals(&mut env, spec, trials.clamp(1, 40), &mut setup(spec.name));
        if wanted(spec.name) {
            let mut times = Vec::new();
            let mut ok = 0;
            if !goals.is_empty() {
                for t in 0..trials {
                    let (arm, goal) = &goals[t % goals.len()];
                    let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
                    let (r, ms) = timed(|| plan_arm(&mut env, *arm, goal, &rrt, &mut rng));
                    ok += usize::from(r.is_ok());
                    times.push(ms);
                }
            }
            kinds.insert(spec.name.to_string(), report(&mut times, ok));
        }
        if spec.name == "cabinet" {
            cabinet = Some((stance, goals));
        }
    }

    if wanted("base") || wanted("base-arm") {
        let stances = room_stances(scene, &obstacles, trials, &mut setup("base"))?;
        if wanted("base") {
            let mut env = Env::new(scene, &obstacles)?;
            let mut st = obstacles.clone();
            st.robot = env.canonical(&obstacles.robot);
            let mut times = Vec::new();
            let mut ok = 0;
            for t in 0..trials {
                let mut s = st.clone();
                stances[2 * t].write(scene, &mut s.robot);
                env.set_state(&s);
                let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
                let (r, ms) = timed(|| plan_base(&mut env, &stances[2 * t + 1], &rrt, &mut rng));
                ok += usize::from(r.is_ok());
                times.push(ms);
            }
            kinds.insert("base".to_string(), report(&mut times, ok));
        }
        if wanted("base-arm") {
            // Base and arm: from a stance in the room to a reach into the open cabinet.
            let mut env = Env::new(scene, &easy)?;
            let mut times = Vec::new();
            let mut ok = 0;
            if let Some((cabinet, goals)) = cabinet.as_ref().filter(|c| !c.1.is_empty()) {
                let canonical = env.canonical(&easy.robot);
                // Free in this variant (its fridge door stands open into the room).
                let starts = room_stances(scene, &easy, trials, &mut setup("base-arm"))?;
                for t in 0..trials {
                    let mut s = easy.clone();
                    s.robot.clone_from(&canonical);
                    starts[2 * t].write(scene, &mut s.robot);
                    env.set_state(&s);
                    let (arm, goal) = &goals[t % goals.len()];
                    let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
                    let (r, ms) =
                        timed(|| plan_base_arm(&mut env, *arm, cabinet, goal, &rrt, &mut rng));
                    ok += usize::from(r.is_ok());
                    times.push(ms);
                }
            }
            kinds.insert("base-arm".to_string(), report(&mut times, ok));
        }
    }

    if wanted("door-pull") {
        // Door pulls and knob turns from closed, stance sampled inside the timed call.
        let joints = [
            "cabinet-left-door",
            "cabinet-right-door",
            "left-knob",
            "right-knob",
        ];
        let r = bench_pulls(scene, &obstacles, &joints, trials)?;
        kinds.insert("door-pull".to_string(), r);
    }
    if wanted("fridge-pull") {
        // The one-armed robot (left arm only) opening the closed fridge.
        let single = scene.state("obstacles-single", None)?;
        let r = bench_pulls(scene, &single, &["fridge-door"], trials)?;
        kinds.insert("fridge-pull".to_string(), r);
    }
    Ok(BenchReport {
        scene: scene.name.clone(),
        trials,
        kinds,
    })
}

/// IK: reachable targets (FK of random in-limit arm values) from the carry configuration.
fn bench_ik(
    scene: &Scene,
    state: &world::WorldState,
    trials: usize,
    setup_rng: &mut ChaCha8Rng,
) -> Result<KindReport, MotionError> {
    let env = Env::new(scene, state)?;
    let solver = IkSolver::new(&scene.robot, 0, false)?;
    let arm = &scene.robot.arms[0];
    let start = env.canonical(&state.robot);
    let opts = IkOptions {
        use_torso: false,
        check_collisions: false,
        ..IkOptions::default()
    };
    let mut times = Vec::new();
    let mut ok = 0;
    for t in 0..trials.max(1) * 4 {
        let mut q = start.clone();
        for &d in &arm.dofs {
            let j = scene.robot.model.joint(scene.robot.model.dofs[d]);
            q[d] = if j.lower.is_finite() {
                setup_rng.random_range(j.lower..=j.upper)
            } else {
                setup_rng.random_range(-3.0..3.0)
            };
        }
        let target = solver.tool_pose(&q);
        let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
        let mut sol = start.clone();
        let (r, ms) = timed(|| solver.solve(&mut sol, &target, &opts, &mut rng, |_| Ok(())));
        ok += usize::from(r.is_ok());
        times.push(ms);
    }
    Ok(report(&mut times, ok))
}

/// One collision check (robot against the kitchen and itself) at random arm values.
fn bench_check(
    scene: &Scene,
    state: &world::WorldState,
    trials: usize,
    setup_rng: &mut ChaCha8Rng,
) -> Result<KindReport, MotionError> {
    let mut env = Env::new(scene, state)?;
    let start = env.canonical(&state.robot);
    let space = crate::config::arm_space(scene, 0);
    let dofs = scene.robot.arms[0].dofs.clone();
    let mut x = vec![0.0; dofs.len()];
    let mut times = Vec::new();
    let mut ok = 0;
    env.set_buffer(&start);
    for _ in 0..trials.max(1) * 10 {
        space.sample(setup_rng, &mut x);
        let (free, ms) = timed(|| env.sub_valid(&dofs, &x));
        ok += usize::from(free);
        times.push(ms);
    }
    Ok(report(&mut times, ok))
}

/// Collision-free stances in front of the counters, arms canonical: `2 * trials` of them.
fn room_stances(
    scene: &Scene,
    state: &world::WorldState,
    trials: usize,
    setup_rng: &mut ChaCha8Rng,
) -> Result<Vec<BaseConf>, MotionError> {
    let mut env = Env::new(scene, state)?;
    let canonical = env.canonical(&state.robot);
    let mut stances = Vec::new();
    let mut draws = 0;
    while stances.len() < 2 * trials.max(1) {
        draws += 1;
        if draws > 10_000 * trials.max(1) {
            return Err(MotionError::Setup(
                "no collision-free stance found in front of the counters".into(),
            ));
        }
        let b = BaseConf {
            x: setup_rng.random_range(1.1..2.2),
            y: setup_rng.random_range(4.4..9.2),
            yaw: setup_rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            torso: setup_rng.random_range(0.0..0.33),
        };
        let mut q = canonical.clone();
        b.write(scene, &mut q);
        if env.robot_valid(&q) {
            stances.push(b);
        }
    }
    Ok(stances)
}

/// Opens each of `joints` in turn from its value in `state` (trial t opens joint t mod n), with
/// any usable arm and any handle grasp, the stance sampled inside the timed call.
fn bench_pulls(
    scene: &Scene,
    state: &world::WorldState,
    joints: &[&str],
    trials: usize,
) -> Result<KindReport, MotionError> {
    let mut env = Env::new(scene, state)?;
    let arms: Vec<usize> = (0..scene.robot.arms.len())
        .filter(|&a| state.usable_arms.contains(&scene.robot.arms[a].name))
        .collect();
    let mut times = Vec::new();
    let mut ok = 0;
    for t in 0..trials {
        let joint = joints[t % joints.len()];
        let from = scene.joint_value(state, joint)?;
        let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
        let grasps = handle_grasps(scene, joint).map_err(|e| MotionError::Setup(e.to_string()))?;
        let (r, ms) = timed(|| {
            let to = joint_open_target(scene, joint, from, &mut rng)?;
            let mut last = None;
            for &arm in &arms {
                for g in &grasps {
                    match plan_pull(&mut env, arm, joint, from, to, g, &mut rng) {
                        Ok(p) => return Ok(p),
                        Err(e) => last = Some(e),
                    }
                }
            }
            Err(last
                .unwrap_or_else(|| crate::failure::SampleFailure::NotApplicable("no grasp".into())))
        });
        if let Err(e) = &r {
            tracing::debug!("bench pull of {joint} (trial {t}): {e}");
        }
        ok += usize::from(r.is_ok());
        times.push(ms);
    }
    Ok(report(&mut times, ok))
}

/// The suite's report as a table, one kind per line.
pub fn table(r: &BenchReport) -> String {
    let mut s = format!(
        "motion bench on `{}` ({} trials per kind)\n{:<12} {:>7} {:>9} {:>10} {:>10} {:>10}\n",
        r.scene, r.trials, "kind", "trials", "success", "p50 ms", "p90 ms", "p99 ms"
    );
    for (k, v) in &r.kinds {
        s.push_str(&format!(
            "{:<12} {:>7} {:>9.3} {:>10.4} {:>10.4} {:>10.4}\n",
            k, v.trials, v.success_rate, v.p50_ms, v.p90_ms, v.p99_ms
        ));
    }
    s
}
