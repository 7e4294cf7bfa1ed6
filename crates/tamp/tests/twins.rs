//! Half-turn twin grasps (`motion::grasp::half_turn_twins`): once the stance search for one
//! top grasp of the salt shaker ran dry against the closed cabinet, the search for its twin,
//! which would draw from the very same stances, is skipped (`Settings::twin_calls`). The
//! shaker is still taken out of the cabinet, with fewer samples. Release only: full solves.

mod common;

use common::{setup, solve_scenario};
use tamp::kitchen::scenarios;

#[test]
#[cfg_attr(debug_assertions, ignore)]
fn a_twin_of_a_dry_grasp_is_not_searched_and_the_shaker_solves_with_fewer_samples() {
    for variant in ["easy-dual", "easy-single"] {
        let (scene, start, mut k) = setup(variant);
        let held = scenarios::holding_the_lid(&k, &scene, &start, 0).expect("lid in hand");
        let s = scenarios::shaker_with_full_hand(&held);
        k.settings_mut().twin_calls = None;
        let full = solve_scenario(&scene, &k, &s, 0);
        k.settings_mut().twin_calls = Some(0);
        let skipped = solve_scenario(&scene, &k, &s, 0);
        s.check(&scene, &skipped).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            skipped.stats.refine.samples < full.stats.refine.samples,
            "{variant}: twins skipped {:?} vs searched {:?}",
            skipped.stats.refine,
            full.stats.refine
        );
        // Same seed, same result.
        let again = solve_scenario(&scene, &k, &s, 0);
        assert_eq!(again.stats.refine, skipped.stats.refine);
        assert_eq!(
            scenarios::steps_text(&again),
            scenarios::steps_text(&skipped)
        );
    }
}
