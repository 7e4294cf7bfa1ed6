//! A one-dimensional pick-and-place world for the solver's tests: blocks of width 1 on a line,
//! a robot that drives to a block to pick or place it (`tests/toy/*.pddl`).
#![allow(dead_code)]

use std::collections::{BTreeMap, hash_map::DefaultHasher};
use std::hash::{Hash, Hasher};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use tamp::{Fact, Input, Problem, Samplers, Settings, Solver, StreamFailure, TestOutcome};

pub const WIDTH: f64 = 1.0;

#[derive(Debug, Clone, PartialEq)]
pub enum V {
    X(f64),
    Traj(f64, f64),
}

#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub poses: BTreeMap<String, Option<f64>>,
    pub robot: f64,
}

pub struct Line {
    pub regions: BTreeMap<String, (f64, f64)>,
    /// Place blocks only where nothing is (the kitchen's samplers work this way); when false,
    /// samples are uniform and the collision test rejects them.
    pub state_aware: bool,
    pub calls: usize,
    /// Raise this flag at this many sampler calls (a worker told to stop from outside).
    pub cancel_at: Option<(usize, Arc<AtomicBool>)>,
}

fn x(i: &Input<'_, V>) -> f64 {
    match i.value() {
        Some(V::X(x)) => *x,
        _ => f64::NAN,
    }
}

impl Samplers for Line {
    type Value = V;
    type State = World;

    fn digest(&self, s: &World) -> u64 {
        let mut h = DefaultHasher::new();
        for (k, v) in &s.poses {
            k.hash(&mut h);
            v.map(f64::to_bits).hash(&mut h);
        }
        s.robot.to_bits().hash(&mut h);
        h.finish()
    }

    fn sample(
        &mut self,
        stream: &str,
        inputs: &[Input<'_, V>],
        s: &World,
        _attempt: u32,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<V>, StreamFailure> {
        self.calls += 1;
        if let Some((n, flag)) = &self.cancel_at
            && self.calls >= *n
        {
            flag.store(true, Ordering::Relaxed);
        }
        match stream {
            "sample-pose" => {
                let b = inputs[0].object().unwrap_or_default();
                let r = inputs[1].object().unwrap_or_default();
                let (lo, hi) = self.regions[r];
                let (lo, hi) = (lo + WIDTH / 2.0, hi - WIDTH / 2.0);
                if lo > hi {
                    return Err(StreamFailure {
                        reason: format!("{b} does not fit in {r}"),
                        exhausted: true,
                        ..Default::default()
                    });
                }
                let p = rng.random_range(lo..=hi);
                if self.state_aware {
                    let hits: Vec<&String> = s
                        .poses
                        .iter()
                        .filter(|(o, q)| {
                            o.as_str() != b && q.is_some_and(|q| (q - p).abs() < WIDTH)
                        })
                        .map(|(o, _)| o)
                        .collect();
                    if !hits.is_empty() {
                        let mut f =
                            StreamFailure::new(format!("every pose of {b} in {r} collides"));
                        for h in hits {
                            f.collided.insert(h.clone(), 1);
                        }
                        return Err(f);
                    }
                }
                Ok(vec![V::X(p)])
            }
            "ik" => Ok(vec![V::X(x(&inputs[1]))]),
            "motion" => Ok(vec![V::Traj(x(&inputs[0]), x(&inputs[1]))]),
            other => Err(StreamFailure::new(format!("unknown stream {other}"))),
        }
    }

    fn test(&mut self, stream: &str, inputs: &[Input<'_, V>], _s: &World) -> TestOutcome {
        assert_eq!(stream, "test-cfree");
        let pass = (x(&inputs[1]) - x(&inputs[3])).abs() >= WIDTH;
        TestOutcome {
            pass,
            collided: if pass {
                vec![]
            } else {
                vec![inputs[2].object().unwrap_or_default().to_string()]
            },
        }
    }

    fn apply(&mut self, action: &str, args: &[Input<'_, V>], s: &mut World) -> Result<(), String> {
        match action {
            "move" => s.robot = x(&args[1]),
            "pick" => {
                let b = args[0].object().ok_or("pick needs a block")?;
                s.poses.insert(b.to_string(), None);
            }
            "place" => {
                let b = args[0].object().ok_or("place needs a block")?;
                s.poses.insert(b.to_string(), Some(x(&args[1])));
            }
            other => return Err(format!("unknown action {other}")),
        }
        Ok(())
    }
}

/// The toy domain's solver with `settings` (motions and IK level-free).
pub fn solver(settings: Settings) -> Solver {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/toy");
    let d = std::fs::read_to_string(format!("{dir}/domain.pddl")).expect("domain");
    let s = std::fs::read_to_string(format!("{dir}/stream.pddl")).expect("streams");
    let domain = pddl::parse_domain("domain.pddl", &d).expect("toy domain parses");
    let streams = pddl::parse_stream_file("stream.pddl", &s).expect("toy streams parse");
    Solver::new(
        domain,
        &streams,
        Settings {
            level_free: vec!["ik".into(), "motion".into()],
            motion_actions: vec!["move".into()],
            ..settings
        },
    )
    .expect("streams compile")
}

/// `a` on the table at 2.0, `b` at 8.6 in the goal region: the goal is `a` in the goal.
pub fn problem(goal_region: (f64, f64)) -> (Problem<V>, World, Line) {
    problem_on(goal_region, (0.0, 7.0))
}

/// The same with the table spanning `table`.
pub fn problem_on(goal_region: (f64, f64), table: (f64, f64)) -> (Problem<V>, World, Line) {
    let f = |p: &str, a: &[&str]| Fact::new(p, a);
    let problem = Problem {
        objects: vec!["a".into(), "b".into(), "table".into(), "goal".into()],
        values: vec![
            ("pa0".into(), V::X(2.0)),
            ("pb0".into(), V::X(8.6)),
            ("q0".into(), V::X(0.0)),
        ],
        init: vec![
            f("Block", &["a"]),
            f("Block", &["b"]),
            f("Region", &["table"]),
            f("Region", &["goal"]),
            f("Pose", &["a", "pa0"]),
            f("Pose", &["b", "pb0"]),
            f("AtPose", &["a", "pa0"]),
            f("AtPose", &["b", "pb0"]),
            f("Contained", &["a", "pa0", "table"]),
            f("Contained", &["b", "pb0", "goal"]),
            f("HandEmpty", &[]),
            f("Conf", &["q0"]),
            f("AtConf", &["q0"]),
            f("CanMove", &[]),
        ],
        goal: "(In a goal)".into(),
        only_actions: None,
    };
    let world = World {
        poses: [("a".to_string(), Some(2.0)), ("b".to_string(), Some(8.6))]
            .into_iter()
            .collect(),
        robot: 0.0,
    };
    let line = Line {
        regions: [
            ("table".to_string(), table),
            ("goal".to_string(), goal_region),
        ]
        .into_iter()
        .collect(),
        state_aware: false,
        calls: 0,
        cancel_at: None,
    };
    (problem, world, line)
}

/// Plays a solution on the world and checks the goal and the absence of overlaps.
pub fn check(steps: &[tamp::Step<V>], mut world: World, line: &mut Line) -> World {
    for s in steps {
        let args: Vec<Input<'_, V>> = s
            .args
            .iter()
            .zip(&s.values)
            .map(|(a, v)| match v {
                Some(v) => Input::Value(v),
                None => Input::Object(a),
            })
            .collect();
        line.apply(&s.action, &args, &mut world)
            .expect("steps apply");
    }
    let placed: Vec<f64> = world.poses.values().flatten().copied().collect();
    for (i, p) in placed.iter().enumerate() {
        for q in &placed[i + 1..] {
            assert!((p - q).abs() >= WIDTH, "blocks overlap at {p} and {q}");
        }
    }
    world
}
