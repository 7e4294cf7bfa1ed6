//! Algorithm 1 with the offline VLM stand-in and a symbolic engine that stands in for TAMP:
//! what is tested here is the manager's bookkeeping (skips, attempts with growing object sets,
//! reprompts, metrics), not geometry.

mod common;

use common::{engine, episode};
use prompter::Mode;

#[test]
fn everything_solvable_means_success_and_full_completion() {
    let mut e = engine();
    let r = episode(&mut e, Mode::Subgoals, 0, 1);
    assert!(r.success, "{:?}", r.failure);
    assert_eq!(r.completion, 1.0);
    assert_eq!(r.queries, 1);
    assert_eq!(r.solved, r.subproblems);
    assert!(r.vlm_stand_in && r.vlm.contains("stand-in"));
    assert_eq!(
        r.inserted,
        r.subproblem_log.iter().map(|s| s.inserted).sum::<usize>()
    );
}

#[test]
fn a_blocker_reported_as_collided_joins_the_next_attempt() {
    let mut e = engine();
    e.needs
        .insert("In(chicken-leg, pot-body)".into(), "pot-lid".into());
    let r = episode(&mut e, Mode::Subgoals, 0, 1);
    assert!(r.success, "{:?}", r.failure);
    let tries: Vec<&common::Call> = e
        .calls
        .iter()
        .filter(|c| c.0 == "In(chicken-leg, pot-body)")
        .collect();
    assert_eq!(tries.len(), 2, "{tries:?}");
    assert!(!tries[0].2.contains(&"pot-lid".to_string()));
    assert!(
        tries[1].2.contains(&"pot-lid".to_string()),
        "attempt 2 includes the collided lid"
    );
    let rec = r
        .subproblem_log
        .iter()
        .find(|s| s.item == "In(chicken-leg, pot-body)")
        .expect("recorded");
    assert_eq!(rec.attempts, 2);
}

#[test]
fn completion_counts_the_unfinished_items_of_the_last_query() {
    let mut e = engine();
    e.impossible.push("TurnedOn(faucet-handle)".into());
    let r = episode(&mut e, Mode::Subgoals, 0, 1);
    assert!(!r.success);
    assert_eq!(r.queries, 1);
    let faucet = r
        .subproblem_log
        .iter()
        .position(|s| s.item == "TurnedOn(faucet-handle)")
        .expect("tried");
    let tried_faucet = &e
        .calls
        .iter()
        .filter(|c| c.0 == "TurnedOn(faucet-handle)")
        .count();
    assert_eq!(*tried_faucet, 3, "N_TAMP = 3 attempts");
    // Items before the faucet were solved (or skipped); the faucet and everything after is unfinished.
    assert_eq!(r.solved, faucet);
    assert!(r.subproblems > r.solved);
    let expected = r.solved as f64 / r.subproblems as f64;
    assert!((r.completion - expected).abs() < 1e-12 && r.completion < 1.0);
    assert!(
        r.failure
            .as_deref()
            .unwrap_or_default()
            .contains("TurnedOn(faucet-handle)")
    );
}

#[test]
fn reprompting_after_a_failure_continues_from_the_current_state() {
    let mut e = engine();
    e.impossible.push("TurnedOn(faucet-handle)".into());
    let r = episode(&mut e, Mode::Subgoals, 2, 1);
    assert_eq!(r.queries, 3, "the first query and two reprompts");
    assert_eq!(r.reprompts, 2);
    // Achieved items are not solved again after a reprompt (the stand-in drops done steps).
    let fridge = e
        .calls
        .iter()
        .filter(|c| c.0 == "OpenedJoint(fridge-door)")
        .count();
    assert_eq!(fridge, 1);
}
