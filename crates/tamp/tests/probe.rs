//! Arm variants probed briefly: on the dual-arm kitchen the skeleton whose right arm opens the
//! fridge and then reaches for the leg runs dry at that reach, and its probe stops there
//! (`Settings::probe_pause_dry`) instead of re-sampling the door pull for the marginal arm, so
//! the left-arm variant is tried sooner. Release only: three full solves.

mod common;

use common::{setup, solve_scenario};
use tamp::kitchen::scenarios;

#[test]
#[cfg_attr(debug_assertions, ignore)]
fn a_probe_stops_at_a_dry_reach_and_the_other_arm_solves_with_fewer_samples() {
    let (scene, start, mut k) = setup("easy-dual");
    let s = scenarios::chicken_into_covered_pot(&scene, &start, 0).expect("scenario");
    k.settings_mut().probe_pause_dry = false;
    let backtracked = solve_scenario(&scene, &k, &s, 0);
    k.settings_mut().probe_pause_dry = true;
    let paused = solve_scenario(&scene, &k, &s, 0);
    assert!(
        paused.stats.refine.samples < backtracked.stats.refine.samples,
        "paused {:?} vs backtracked {:?}",
        paused.stats.refine,
        backtracked.stats.refine
    );
    assert!(paused.stats.skeletons <= backtracked.stats.skeletons);
    // Same seed, same result.
    let again = solve_scenario(&scene, &k, &s, 0);
    assert_eq!(again.stats.refine, paused.stats.refine);
    assert_eq!(
        scenarios::steps_text(&again),
        scenarios::steps_text(&paused)
    );
}
