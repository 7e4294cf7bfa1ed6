//! Executing ahead (`Engine::execute_ahead`) must not change an episode: the same report and
//! the same progress events as waiting for every execution, whether the executor confirms,
//! rejects or corrects a solution.

mod common;

use common::{Call, Symbolic, engine, episode_with_events};
use manager::EpisodeReport;
use prompter::Mode;

/// Runs the same scripted episode waiting for each execution and executing ahead; returns
/// both engines (to see their solver calls) after checking that reports and events agree.
fn both(script: impl Fn(&mut Symbolic), mode: Mode, reprompts: u32) -> (Symbolic, Symbolic) {
    let mut waiting = engine();
    script(&mut waiting);
    let mut ahead = engine();
    script(&mut ahead);
    ahead.ahead = true;
    let (r1, e1) = episode_with_events(&mut waiting, mode, reprompts, 1);
    let (r2, e2) = episode_with_events(&mut ahead, mode, reprompts, 1);
    assert_eq!(untimed(r1), untimed(r2), "the reports differ");
    assert_eq!(e1, e2, "the progress events differ");
    (waiting, ahead)
}

/// `calls` without the solve that came right after each solve of `item` (the one made ahead
/// and taken back).
fn without_taken_back(calls: &[Call], item: &str) -> Vec<Call> {
    let mut out = Vec::new();
    let mut skip = false;
    for c in calls {
        if !std::mem::take(&mut skip) {
            out.push(c.clone());
        }
        skip = c.0 == item;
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
    let (w, a) = both(|_| {}, Mode::Subgoals, 0);
    assert_eq!(w.calls, a.calls, "no solve was taken back");
    let (w, a) = both(|_| {}, Mode::Actions, 0);
    assert_eq!(w.calls, a.calls);
}

#[test]
fn a_rejected_execution_takes_back_the_next_items_work() {
    let rejected = "In(chicken-leg, pot-body)";
    let (w, a) = both(|e| e.rejected.push(rejected.into()), Mode::Subgoals, 2);
    // Executing ahead, the item after the rejected one was solved before the rejection came
    // back, and that solve was thrown away: one call more per rejection (the first query and
    // two reprompts), and the seeds of the calls after it as without executing ahead.
    let rejections = w.calls.iter().filter(|c| c.0 == rejected).count();
    assert_eq!(rejections, 3);
    assert_eq!(a.calls.len(), w.calls.len() + rejections, "{:?}", a.calls);
    assert_eq!(without_taken_back(&a.calls, rejected), w.calls);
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
    let (w, a) = both(
        |e| e.surprising.push("OpenedJoint(fridge-door)".into()),
        Mode::Subgoals,
        0,
    );
    assert_eq!(a.calls.len(), w.calls.len() + 1, "one solve redone");
    assert_eq!(
        without_taken_back(&a.calls, "OpenedJoint(fridge-door)"),
        w.calls
    );
}
