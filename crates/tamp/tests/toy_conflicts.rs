//! Collision conflicts (`Settings::collision_conflicts`) on the one-dimensional toy world:
//! a block set down where it blocks a later step sends the search straight back to where it
//! was set down, past the choices in between.
//!
//! The table reaches into the goal region, so the blocker `b`, moved off the goal onto the
//! table, often lands where `a` then cannot go. `a`'s pose sampler says it collides with `b`;
//! only `b`'s place can change that, not the motions and configurations chosen since.

mod toy_world;

use tamp::Settings;
use toy_world::{check, problem_on, solver};

#[test]
fn a_blocking_placement_is_resampled_without_retrying_what_came_after() {
    let mut total = [0usize; 2];
    for seed in 0..12 {
        let mut calls = [0usize; 2];
        for (i, on) in [false, true].into_iter().enumerate() {
            let (p, w, mut line) = problem_on((8.0, 9.2), (0.0, 9.2));
            line.state_aware = true;
            let s = solver(Settings {
                seed,
                collision_conflicts: on,
                ..Settings::default()
            });
            let sol = s
                .solve(&p, &mut line, w.clone())
                .expect("valid input")
                .unwrap_or_else(|f| panic!("seed {seed}, conflicts {on}: {}", f.reason));
            let end = check(&sol.steps, w, &mut line);
            let a = end.poses["a"].expect("a placed");
            assert!((8.5..=8.7).contains(&a), "a in the goal region: {a}");
            calls[i] = line.calls;
        }
        assert!(
            calls[1] <= calls[0],
            "seed {seed}: {} sampler calls with collision conflicts, {} without",
            calls[1],
            calls[0]
        );
        total[0] += calls[0];
        total[1] += calls[1];
    }
    // Measured: 240 calls against 1 004 over these seeds; seeds where `b` lands in the way
    // (4, 5, 9) went from 122, 459, 122 to 23, 55, 23.
    assert!(
        total[1] < total[0],
        "sampler calls over 12 seeds: {} with collision conflicts, {} without",
        total[1],
        total[0]
    );
}
