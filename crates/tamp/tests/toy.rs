//! The solver on a one-dimensional pick-and-place world, where a blocker must be moved out of
//! the goal region first: nobody asks for that step, the solver must insert it.

mod toy_world;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use tamp::{Fact, Settings};
use toy_world::{check, problem, solver};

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
