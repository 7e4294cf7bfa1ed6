//! Executing ahead (`Engine::execute_ahead`) must not change an episode: the same report and
//! the same progress events as waiting for every execution, whether the executor confirms,
//! rejects or corrects a solution.

mod common;

use common::{Call, Symbolic, engine, episode_with_events};
use manager::EpisodeReport;
use prompter::Mode;

/// Runs the same scripted episode waiting for each execution and executing ahead (answers in
/// at once, so one execution at a time is unsettled), and again with late answers (as many
/// unsettled as may be); returns the three engines (to see their solver calls) after checking
/// that reports and events agree.
fn both(
    script: impl Fn(&mut Symbolic),
    mode: Mode,
    reprompts: u32,
) -> (Symbolic, Symbolic, Symbolic) {
    let mut waiting = engine();
    script(&mut waiting);
    let mut ahead = engine();
    script(&mut ahead);
    ahead.ahead = true;
    let mut late = engine();
    script(&mut late);
    late.ahead = true;
    late.late = true;
    let (r1, e1) = episode_with_events(&mut waiting, mode, reprompts, 1);
    let (r2, e2) = episode_with_events(&mut ahead, mode, reprompts, 1);
    let (r3, e3) = episode_with_events(&mut late, mode, reprompts, 1);
    let r1 = untimed(r1);
    assert_eq!(r1, untimed(r2), "the reports differ");
    assert_eq!(e1, e2, "the progress events differ");
    assert_eq!(r1, untimed(r3), "the reports differ with late answers");
    assert_eq!(e1, e3, "the progress events differ with late answers");
    (waiting, ahead, late)
}

/// `calls` without the `n` solves that came right after each solve of `item` (the ones made
/// ahead and taken back).
fn without_taken_back(calls: &[Call], item: &str, n: usize) -> Vec<Call> {
    let mut out = Vec::new();
    let mut skip = 0;
    for c in calls {
        if skip > 0 {
            skip -= 1;
        } else {
            out.push(c.clone());
        }
        if c.0 == item {
            skip = n;
        }
    }
    out
}

fn untimed(mut r: EpisodeReport) -> EpisodeReport {
    r.wall_s = 0.0;
    r.vlm_s = 0.0;
    r
}

#[test]
fn confirmed_executions_change_nothing() {
    let (w, a, l) = both(|_| {}, Mode::Subgoals, 0);
    assert_eq!(w.calls, a.calls, "no solve was taken back");
    assert_eq!(w.calls, l.calls);
    let (w, a, l) = both(|_| {}, Mode::Actions, 0);
    assert_eq!(w.calls, a.calls);
    assert_eq!(w.calls, l.calls);
}

#[test]
fn a_rejected_execution_takes_back_the_next_items_work() {
    let rejected = "In(chicken-leg, pot-body)";
    let (w, a, l) = both(|e| e.rejected.push(rejected.into()), Mode::Subgoals, 2);
    // Executing ahead, the item after the rejected one was solved before the rejection came
    // back, and that solve was thrown away: one call more per rejection (the first query and
    // two reprompts), and the seeds of the calls after it as without executing ahead. With
    // late answers the two items after it were solved and thrown away.
    let rejections = w.calls.iter().filter(|c| c.0 == rejected).count();
    assert_eq!(rejections, 3);
    assert_eq!(a.calls.len(), w.calls.len() + rejections, "{:?}", a.calls);
    assert_eq!(without_taken_back(&a.calls, rejected, 1), w.calls);
    let depth = manager::AHEAD_DEPTH;
    assert_eq!(
        l.calls.len(),
        w.calls.len() + depth * rejections,
        "{:?}",
        l.calls
    );
    assert_eq!(without_taken_back(&l.calls, rejected, depth), w.calls);
}

#[test]
fn a_failing_item_after_an_execution_ahead_reports_as_without() {
    both(
        |e| {
            e.impossible.push("TurnedOn(faucet-handle)".into());
            e.needs
                .insert("In(chicken-leg, pot-body)".into(), "pot-lid".into());
        },
        Mode::Subgoals,
        2,
    );
}

#[test]
fn an_executor_world_unlike_the_prediction_is_followed() {
    let surprising = "OpenedJoint(fridge-door)";
    let (w, a, l) = both(|e| e.surprising.push(surprising.into()), Mode::Subgoals, 0);
    assert_eq!(a.calls.len(), w.calls.len() + 1, "one solve redone");
    assert_eq!(without_taken_back(&a.calls, surprising, 1), w.calls);
    let depth = manager::AHEAD_DEPTH;
    assert_eq!(
        l.calls.len(),
        w.calls.len() + depth,
        "{depth} solves redone"
    );
    assert_eq!(without_taken_back(&l.calls, surprising, depth), w.calls);
}
