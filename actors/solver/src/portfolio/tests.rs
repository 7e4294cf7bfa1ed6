use super::*;

fn workers(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

fn sends(a: &[Action]) -> Vec<(u32, String)> {
    a.iter()
        .filter_map(|a| match a {
            Action::Send { slot, worker } => Some((*slot, worker.clone())),
            _ => None,
        })
        .collect()
}

#[test]
fn slot_zero_keeps_the_seed_and_others_differ() {
    assert_eq!(slot_seed(42, 0), 42);
    let s: BTreeSet<u64> = (0..16).map(|i| slot_seed(42, i)).collect();
    assert_eq!(s.len(), 16);
}

#[test]
fn a_higher_success_waits_for_lower_slots() {
    let (mut p, a) = Portfolio::<&str, &str>::start(3, &workers(&["a", "b", "c"]));
    assert_eq!(sends(&a).len(), 3);
    assert_eq!(p.solved(2, "two"), vec![]);
    assert_eq!(p.decision(), None, "slots 0 and 1 still run");
    p.failed(0, "f0");
    assert_eq!(p.decision(), None);
    // Nothing above slot 1 runs any more: no cancel to send.
    assert_eq!(p.solved(1, "one"), vec![]);
    assert_eq!(p.decision(), Some(Decision::Solved(1, "one")));
}

#[test]
fn a_lower_success_cancels_the_rest_and_decides() {
    let (mut p, _) = Portfolio::<&str, &str>::start(4, &workers(&["a", "b"]));
    assert_eq!(p.solved(0, "zero"), vec![Action::Cancel { from_slot: 1 }]);
    assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
    // Late results of cancelled slots change nothing.
    p.failed(1, "late");
    assert_eq!(p.solved(3, "late"), vec![]);
    assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
}

#[test]
fn all_failures_come_back_in_slot_order() {
    let (mut p, _) = Portfolio::<&str, &str>::start(2, &workers(&["a"]));
    p.failed(1, "f1");
    p.failed(0, "f0");
    assert_eq!(p.decision(), Some(Decision::Failed(vec!["f0", "f1"])));
}

#[test]
fn a_dead_workers_slots_go_to_another_and_the_result_is_the_same() {
    let (mut p, a) = Portfolio::<&str, &str>::start(2, &workers(&["a", "b"]));
    assert_eq!(sends(&a), vec![(0, "a".into()), (1, "b".into())]);
    let again = p.worker_left("a");
    assert_eq!(sends(&again), vec![(0, "b".into())]);
    p.failed(1, "f1");
    p.solved(0, "zero");
    assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
}

#[test]
fn split_a_share_success_waits_only_for_lower_first_round_positions() {
    let (mut p, a) = Portfolio::<&str, &str>::start_split(2, &workers(&["a", "b"]));
    assert_eq!(sends(&a), vec![(0, "a".into()), (1, "b".into())]);
    assert!(p.is_split());
    // Slot 1 refined position 1 while slot 0 still works on position 0.
    assert_eq!(p.solved_at(1, Some(1), "one"), vec![]);
    assert_eq!(p.decision(), None);
    // Position 0 failed: slot 0 can only do worse now, so it is cancelled and 1 wins,
    // without waiting for slot 0 to try position 2 and what comes after.
    assert_eq!(p.share_failed(0, 0), vec![Action::Cancel { from_slot: 0 }]);
    assert_eq!(p.decision(), Some(Decision::Solved(1, "one")));
}

#[test]
fn split_position_zero_decides_at_once() {
    let (mut p, _) = Portfolio::<&str, &str>::start_split(3, &workers(&["a", "b", "c"]));
    assert_eq!(
        p.solved_at(0, Some(0), "zero"),
        vec![Action::Cancel { from_slot: 1 }]
    );
    assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
}

#[test]
fn split_a_later_solution_waits_for_lower_slots_as_in_the_portfolio() {
    let (mut p, _) = Portfolio::<&str, &str>::start_split(2, &workers(&["a", "b"]));
    p.share_done(1);
    assert_eq!(p.solved_at(1, None, "late one"), vec![]);
    assert_eq!(p.decision(), None, "slot 0 may still refine position 0");
    p.share_done(0);
    assert_eq!(
        p.decision(),
        None,
        "slot 0 may still succeed after its share"
    );
    p.failed(0, "f0");
    assert_eq!(p.decision(), Some(Decision::Solved(1, "late one")));
}

#[test]
fn split_a_share_solution_beats_a_lower_slots_later_one() {
    let (mut p, _) = Portfolio::<&str, &str>::start_split(3, &workers(&["a", "b", "c"]));
    p.share_done(1);
    p.failed(1, "f1");
    p.share_done(0);
    p.solved_at(0, None, "zero, after its share");
    assert_eq!(p.decision(), None, "slot 2 may still refine position 2");
    p.solved_at(2, Some(2), "two, in its share");
    assert_eq!(p.decision(), Some(Decision::Solved(2, "two, in its share")));
}

#[test]
fn split_all_failures_come_back_in_slot_order() {
    let (mut p, _) = Portfolio::<&str, &str>::start_split(2, &workers(&["a", "b"]));
    p.share_failed(1, 1);
    p.failed(1, "f1");
    assert_eq!(p.decision(), None);
    p.failed(0, "f0");
    assert_eq!(p.decision(), Some(Decision::Failed(vec!["f0", "f1"])));
}

#[test]
fn slots_wait_for_a_worker_when_none_is_alive() {
    let (mut p, a) = Portfolio::<&str, &str>::start(2, &workers(&[]));
    assert!(a.is_empty() && p.starved());
    let a = p.worker_joined("x");
    assert_eq!(sends(&a), vec![(0, "x".into()), (1, "x".into())]);
    assert!(!p.starved());
}

#[test]
fn hedged_sends_slot_zero_alone_and_its_success_decides() {
    let (mut p, a) = Portfolio::<&str, &str>::start_hedged(2, &workers(&["a", "b"]), false);
    assert_eq!(sends(&a), vec![(0, "a".into())]);
    assert!(p.has_held() && !p.release_due());
    // Slot 1 never ran: no Cancel goes out.
    assert_eq!(p.solved(0, "zero"), vec![]);
    assert_eq!(p.decision(), Some(Decision::Solved(0, "zero")));
    assert!(!p.has_held());
}

#[test]
fn hedged_a_failure_of_slot_zero_releases_the_others_and_they_decide() {
    let (mut p, _) = Portfolio::<&str, &str>::start_hedged(3, &workers(&["a", "b"]), false);
    p.failed(0, "f0");
    assert_eq!(p.decision(), None, "held slots may still succeed");
    assert!(p.release_due());
    let a = p.release();
    assert_eq!(sends(&a), vec![(1, "b".into()), (2, "a".into())]);
    assert!(!p.has_held() && !p.release_due());
    p.failed(2, "f2");
    assert_eq!(p.decision(), None);
    p.solved(1, "one");
    assert_eq!(p.decision(), Some(Decision::Solved(1, "one")));
}

#[test]
fn hedged_the_answer_is_the_unhedged_one() {
    // The same results, arriving with the higher slots released late, decide the same.
    let events: [(u32, Result<&str, &str>); 3] = [(2, Ok("two")), (0, Err("f0")), (1, Ok("one"))];
    let (mut plain, _) = Portfolio::<&str, &str>::start(3, &workers(&["a", "b", "c"]));
    let (mut hedged, _) =
        Portfolio::<&str, &str>::start_hedged(3, &workers(&["a", "b", "c"]), false);
    hedged.release();
    for (slot, r) in events {
        for p in [&mut plain, &mut hedged] {
            match r {
                Ok(s) => p.solved(slot, s),
                Err(f) => p.failed(slot, f),
            };
        }
    }
    assert_eq!(plain.decision(), Some(Decision::Solved(1, "one")));
    assert_eq!(hedged.decision(), plain.decision());
}

#[test]
fn hedged_split_a_failed_first_skeleton_releases_the_next_share() {
    let (mut p, _) = Portfolio::<&str, &str>::start_hedged(2, &workers(&["a", "b"]), true);
    assert!(p.is_split() && !p.release_due());
    p.share_failed(0, 0);
    assert!(p.release_due(), "position 1 belongs to slot 1");
    assert_eq!(sends(&p.release()), vec![(1, "b".into())]);
    assert_eq!(
        p.solved_at(1, Some(1), "one"),
        vec![Action::Cancel { from_slot: 0 }]
    );
    assert_eq!(p.decision(), Some(Decision::Solved(1, "one")));
}

#[test]
fn hedged_split_a_later_solution_of_slot_zero_waits_for_the_held_share() {
    let (mut p, _) = Portfolio::<&str, &str>::start_hedged(2, &workers(&["a", "b"]), true);
    p.share_done(0);
    p.solved_at(0, None, "zero, after its share");
    assert_eq!(p.decision(), None, "slot 1 may still refine position 1");
    assert!(p.release_due());
    p.release();
    p.share_failed(1, 1);
    p.failed(1, "f1");
    assert_eq!(
        p.decision(),
        Some(Decision::Solved(0, "zero, after its share"))
    );
}
