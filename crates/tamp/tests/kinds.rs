//! Issue 5: on each variant, every subgoal kind solved from a state where it needs steps nobody
//! asked for, in one solve call each, every solution played through the executor's dense check
//! (see `tamp::kitchen::scenarios` for the states). Debug builds run one seed per kind; the
//! seed sweeps are release-only, and `vlm-tamp bench subgoals --kinds` gives 20-seed statistics.

mod common;

use common::{setup, solve_scenario};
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

            /// Each door the other way from how the variant has it, then back.
            #[test]
            fn every_door_opened_and_closed() {
                let (scene, start, k) = setup($variant);
                let mut st = start.clone();
                for d in DOORS {
                    let closed = relations(&scene, &st).contains(&Relation::ClosedJoint(d.into()));
                    for open in [closed, !closed] {
                        let s = scenarios::door(&scene, &st, d, open, 0).expect("scenario");
                        assert_eq!(s.state, st, "{}: starts where the last one ended", s.name);
                        let plan = solve_scenario(&scene, &k, &s, 1);
                        st = s.check(&scene, &plan).expect("checked");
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
