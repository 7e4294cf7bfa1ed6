//! Issue 5: on each variant, every subgoal kind solved from a state where it needs steps nobody
//! asked for, in one solve call each, every solution played through the executor's dense check
//! (see `tamp::kitchen::scenarios` for the states). Debug builds run one seed per kind; the
//! seed sweeps are release-only, and `vlm-tamp bench subgoals --kinds` gives 20-seed statistics.

mod common;

use common::{setup, solve_scenario, solve_scenario_attempts};
use tamp::kitchen::scenarios::{self, DOORS};
use world::relations::{Relation, relations};

macro_rules! variant_tests {
    ($m:ident, $variant:literal) => {
        mod $m {
            use super::*;

            /// Open the fridge door and take the lid off the pot, both unasked.
            #[test]
            fn chicken_into_the_covered_pot_from_the_closed_fridge() {
                let (scene, start, k) = setup($variant);
                let s = scenarios::chicken_into_covered_pot(&scene, &start, 0).expect("scenario");
                solve_scenario(&scene, &k, &s, 1);
            }

            /// Put the lid down and open a cabinet door, both unasked.
            #[test]
            fn a_shaker_out_of_the_closed_cabinet_with_the_hand_full() {
                let (scene, start, k) = setup($variant);
                let held = scenarios::holding_the_lid(&k, &scene, &start, 0).expect("lid held");
                assert!(
                    relations(&scene, &held)
                        .contains(&Relation::Holding("left".into(), "pot-lid".into()))
                );
                solve_scenario(&scene, &k, &scenarios::shaker_with_full_hand(&held), 1);
            }

            #[test]
            fn the_left_knob_turned_on() {
                let (scene, start, k) = setup($variant);
                solve_scenario(&scene, &k, &scenarios::knob_on(&start), 1);
            }

            /// Each door opened from closed and closed from open, both posed from the start,
            /// within the manager's three attempts (one arm opening the fridge fails on some
            /// seeds: see `vlm-tamp bench subgoals --kinds`).
            #[test]
            fn every_door_opened_and_closed() {
                let (scene, start, k) = setup($variant);
                for d in DOORS {
                    for open in [true, false] {
                        let s = scenarios::door(&scene, &start, d, open, 0).expect("scenario");
                        solve_scenario_attempts(&scene, &k, &s, 1);
                    }
                }
            }

            /// Release only: the compound subgoal over seeds 0..5.
            #[test]
            #[cfg_attr(debug_assertions, ignore)]
            fn chicken_into_the_covered_pot_over_seeds() {
                let (scene, start, k) = setup($variant);
                for seed in 0..5 {
                    let s = scenarios::chicken_into_covered_pot(&scene, &start, seed)
                        .expect("scenario");
                    solve_scenario(&scene, &k, &s, seed);
                }
            }
        }
    };
}

variant_tests!(easy_dual, "easy-dual");
variant_tests!(easy_single, "easy-single");
variant_tests!(obstacles_dual, "obstacles-dual");
variant_tests!(obstacles_single, "obstacles-single");
