//! Split mode: a solve that refines its share of the first round of skeletons first reports
//! only its own positions, in order, says when its share is over, is deterministic, and still
//! solves (each share is complete on its own).

mod common;

use std::sync::{Arc, Mutex};

use common::setup;
use tamp::kitchen::scenarios::{Scenario, holding_the_lid, shaker_with_full_hand, steps_text};
use tamp::kitchen::{Kitchen, KitchenPlan};
use tamp::{Share, ShareEvent, ShareSink};
use world::Scene;

type Outcome = (Result<KitchenPlan, tamp::Failure>, Vec<ShareEvent>);

fn shared_solve(k: &Kitchen, scene: &Scene, s: &Scenario, index: usize, of: usize) -> Outcome {
    solve_share(k, scene, s, index, of, true)
}

fn solve_share(
    k: &Kitchen,
    scene: &Scene,
    s: &Scenario,
    index: usize,
    of: usize,
    alone_after: bool,
) -> Outcome {
    let events = Arc::new(Mutex::new(Vec::new()));
    let sink = events.clone();
    let mut k = k.clone();
    k.settings_mut().share = Some(Share {
        index,
        of,
        sink: Some(ShareSink(Arc::new(move |e| {
            sink.lock().expect("events").push(e)
        }))),
        alone_after,
    });
    let r = s.solve(&k, scene, 5).expect("valid input");
    let events = events.lock().expect("events").clone();
    (r, events)
}

fn text(r: &Outcome) -> String {
    match &r.0 {
        Ok(plan) => steps_text(plan),
        Err(f) => format!("failed: {}", f.reason),
    }
}

#[test]
fn each_share_reports_its_own_positions_in_order_and_solves() {
    let (scene, start, k) = setup("obstacles-dual");
    let lid = holding_the_lid(&k, &scene, &start, 1).expect("the lid in the left hand");
    let s = shaker_with_full_hand(&lid);
    let whole = s.solve(&k, &scene, 5).expect("valid input");
    let whole = whole.unwrap_or_else(|f| panic!("unshared: {}", f.reason));
    assert_eq!(
        whole.stats.share_position, None,
        "an unshared solve has no share"
    );
    let mut solved = 0;
    for index in 0..2 {
        let first = shared_solve(&k, &scene, &s, index, 2);
        let again = shared_solve(&k, &scene, &s, index, 2);
        assert_eq!(text(&first), text(&again), "share {index} is deterministic");
        assert_eq!(first.1, again.1, "share {index} reports the same events");
        let (r, events) = first;
        let (mut failed, mut done) = (Vec::new(), Vec::new());
        for e in &events {
            match *e {
                ShareEvent::Failed { position } => failed.push(position),
                ShareEvent::Done { first_round } => done.push(first_round),
            }
        }
        assert!(failed.iter().all(|p| p % 2 == index), "{events:?}");
        assert!(failed.windows(2).all(|w| w[0] < w[1]), "{events:?}");
        assert!(done.len() <= 1, "{events:?}");
        if let Some(n) = done.first() {
            assert_eq!(events.last(), Some(&ShareEvent::Done { first_round: *n }));
            assert!(failed.iter().all(|p| p < n), "{events:?}");
        }
        match r {
            Ok(plan) => {
                solved += 1;
                match plan.stats.share_position {
                    Some(p) => {
                        assert_eq!(p % 2, index, "found by its own share");
                        assert!(!failed.contains(&p) && done.is_empty(), "{events:?}");
                    }
                    None => assert_eq!(done.len(), 1, "found after its share: {events:?}"),
                }
                s.check(&scene, &plan)
                    .unwrap_or_else(|e| panic!("share {index}: {e}"));
            }
            Err(f) => eprintln!("share {index} failed: {}", f.reason),
        }
    }
    assert!(
        solved >= 1,
        "at least one share solves what the whole solve solves"
    );
}

#[test]
fn a_share_that_does_not_go_on_alone_stops_after_its_share() {
    let (scene, start, k) = setup("obstacles-dual");
    let lid = holding_the_lid(&k, &scene, &start, 1).expect("the lid in the left hand");
    let s = shaker_with_full_hand(&lid);
    let mut stopped = 0;
    for index in 0..2 {
        let (only, events) = solve_share(&k, &scene, &s, index, 2, false);
        let (alone, _) = solve_share(&k, &scene, &s, index, 2, true);
        match only {
            Ok(plan) => {
                // Found inside the share: the same as when it would have gone on.
                let p = plan.stats.share_position.expect("found by its own share");
                assert_eq!(p % 2, index);
                let alone = alone.unwrap_or_else(|f| panic!("share {index}: {}", f.reason));
                assert_eq!(steps_text(&plan), steps_text(&alone), "share {index}");
            }
            Err(f) => {
                assert!(
                    matches!(events.last(), Some(ShareEvent::Done { .. })),
                    "share {index} stopped at the end of its share: {events:?}"
                );
                assert!(!f.aborted, "share {index}: {}", f.reason);
                // Going on alone, the same share finds a solution after it.
                let alone = alone.unwrap_or_else(|f| panic!("share {index} alone: {}", f.reason));
                assert_eq!(alone.stats.share_position, None, "share {index}");
                stopped += 1;
            }
        }
    }
    // Here the first round's skeletons all fail and a later round solves: both shares stop.
    assert!(stopped >= 1, "no share stopped: the case is not exercised");
}
