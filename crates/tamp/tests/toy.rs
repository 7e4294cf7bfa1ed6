//! The solver on a one-dimensional pick-and-place world, where a blocker must be moved out of
//! the goal region first: nobody asks for that step, the solver must insert it.

use std::collections::{BTreeMap, hash_map::DefaultHasher};
use std::hash::{Hash, Hasher};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use tamp::{Fact, Input, Problem, Samplers, Settings, Solver, StreamFailure, TestOutcome};

const WIDTH: f64 = 1.0;

#[derive(Debug, Clone, PartialEq)]
enum V {
    X(f64),
    Traj(f64, f64),
}

#[derive(Debug, Clone, PartialEq)]
struct World {
    poses: BTreeMap<String, Option<f64>>,
    robot: f64,
}

struct Line {
    regions: BTreeMap<String, (f64, f64)>,
    /// Place blocks only where nothing is (the kitchen's samplers work this way); when false,
    /// samples are uniform and the collision test rejects them.
    state_aware: bool,
    calls: usize,
    /// Raise this flag at this many sampler calls (a worker told to stop from outside).
    cancel_at: Option<(usize, Arc<AtomicBool>)>,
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

fn solver(settings: Settings) -> Solver {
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

fn problem(goal_region: (f64, f64)) -> (Problem<V>, World, Line) {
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
            ("table".to_string(), (0.0, 7.0)),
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
fn check(steps: &[tamp::Step<V>], mut world: World, line: &mut Line) -> World {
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

#[test]
fn moves_the_blocker_out_of_the_goal_first() {
    for state_aware in [false, true] {
        let (p, w, mut line) = problem((8.0, 9.2));
        line.state_aware = state_aware;
        let s = solver(Settings::default());
        let sol = s
            .solve(&p, &mut line, w.clone())
            .expect("valid input")
            .expect("solvable");
        let names: Vec<String> = sol.steps.iter().map(|s| s.discrete()).collect();
        assert_eq!(
            names.len(),
            8,
            "move, pick b, move, place b, move, pick a, move, place a: {names:?}"
        );
        assert_eq!(sol.steps[1].action, "pick");
        assert_eq!(
            sol.steps[1].args[0], "b",
            "the blocker is picked first: {names:?}"
        );
        assert!(
            sol.stats.learned > 0,
            "the blocker was learned from the failed short skeleton"
        );
        assert!(sol.stats.skeletons >= 2);
        assert!(sol.collided.contains_key("b"));
        let end = check(&sol.steps, w, &mut line);
        let a = end.poses["a"].expect("a placed");
        assert!((8.5..=8.7).contains(&a), "a in the goal region: {a}");
    }
}

#[test]
fn same_seed_same_solution_other_seed_other_samples() {
    let run = |seed| {
        let (p, w, mut line) = problem((8.0, 9.2));
        let s = solver(Settings {
            seed,
            ..Settings::default()
        });
        let sol = s.solve(&p, &mut line, w).expect("valid").expect("solvable");
        sol.steps
            .iter()
            .map(|s| format!("{:?}", s.values))
            .collect::<Vec<_>>()
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7), run(8));
}

#[test]
fn an_impossible_goal_fails_within_budget_with_a_reason() {
    let (p, w, mut line) = problem((8.0, 8.5));
    let s = solver(Settings::default());
    let f = s
        .solve(&p, &mut line, w)
        .expect("valid input")
        .expect_err("a does not fit");
    assert!(
        f.reason.contains("does not fit") || f.reason.contains("skeleton"),
        "{}",
        f.reason
    );
    assert!(f.stats.skeletons <= 12);
    assert!(!f.aborted);
}

#[test]
fn a_cancelled_solve_stops_and_says_so() {
    let (p, w, mut line) = problem((8.0, 8.5));
    let full = solver(Settings::default())
        .solve(&p, &mut line, w.clone())
        .expect("valid input")
        .expect_err("a does not fit");
    let full_calls = line.calls;
    let flag = Arc::new(AtomicBool::new(false));
    let (p, w, mut line) = problem((8.0, 8.5));
    line.cancel_at = Some((2, flag.clone()));
    let f = solver(Settings {
        cancel: Some(flag),
        ..Settings::default()
    })
    .solve(&p, &mut line, w)
    .expect("valid input")
    .expect_err("cancelled");
    assert!(
        f.aborted,
        "a cancelled solve is marked aborted: {}",
        f.reason
    );
    assert!(!full.aborted);
    assert!(
        line.calls < full_calls,
        "cancelled after {} sampler calls, the full run made {full_calls}",
        line.calls
    );
}

#[test]
fn bad_input_is_an_error_not_a_failure() {
    let (mut p, w, mut line) = problem((8.0, 9.2));
    p.init.push(Fact::new("AtPose", &["c", "pa0"]));
    let err = solver(Settings::default())
        .solve(&p, &mut line, w.clone())
        .expect_err("unknown object");
    assert!(err.to_string().contains("`c`"), "{err}");
    let (mut p, _, _) = problem((8.0, 9.2));
    p.goal = "(In a".into();
    assert!(solver(Settings::default()).solve(&p, &mut line, w).is_err());
}

#[test]
fn action_mode_allows_only_the_given_action_and_motions() {
    let (mut p, w, mut line) = problem((8.0, 9.2));
    p.goal = "(Holding a)".into();
    p.only_actions = Some(vec![tamp::ActionPattern {
        schema: "pick".into(),
        args: vec![Some("a".into())],
    }]);
    let sol = solver(Settings::default())
        .solve(&p, &mut line, w.clone())
        .expect("valid")
        .expect("solvable");
    assert_eq!(sol.steps.len(), 2);
    // Placing a in the goal needs the blocker moved: forbidden in action mode.
    let (mut p, w, mut line) = problem((8.0, 9.2));
    p.init.retain(|f| f.pred != "atpose" || f.args[0] != "a");
    p.init.push(Fact::new("Holding", &["a"]));
    p.init.retain(|f| f.pred != "handempty");
    p.only_actions = Some(vec![tamp::ActionPattern {
        schema: "place".into(),
        args: vec![Some("a".into()), None, Some("goal".into())],
    }]);
    let mut w2 = w;
    w2.poses.insert("a".into(), None);
    let f = solver(Settings::default())
        .solve(&p, &mut line, w2)
        .expect("valid")
        .expect_err("blocked");
    assert!(f.collided.contains_key("b"), "{f:?}");
}
