use std::path::PathBuf;

use super::*;
use crate::conversation::{Prompter, Settings};
use crate::objects::kitchen_for_tests;
use crate::prompt::{Failed, Query};

fn recipes_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/kitchen/recipes.toml")
}

fn book() -> RecipeBook {
    RecipeBook::load(&recipes_path()).expect("the shipped recipe file loads")
}

/// The Obstacles variant as the prompt describes it: doors closed, lid on the pot.
fn obstacles_query(mode: Mode) -> Query {
    Query {
        goal: "make chicken soup".into(),
        mode,
        objects: kitchen_for_tests(),
        relations: vec![
            "the chicken-leg is on the fridge-shelf".into(),
            "the salt-shaker is in the cabinet".into(),
            "the pepper-shaker is in the cabinet".into(),
            "the pot-body is on the sink-bottom".into(),
            "the pot-lid is on the pot-body".into(),
            "the fridge-door is fully closed".into(),
            "the cabinet-left-door is fully closed".into(),
            "the cabinet-right-door is fully closed".into(),
            "the left-knob is turned off".into(),
            "the right-knob is turned off".into(),
            "the faucet-handle is turned off".into(),
        ],
        arms: vec!["left".into(), "right".into()],
        image_png: None,
        history: vec![],
        holding: vec![("left".into(), None), ("right".into(), None)],
        failed: None,
        collided: vec![],
    }
}

fn run(seed: u64, q: &Query) -> crate::conversation::PlanAnswer {
    run_with(book(), seed, q)
}

fn run_with(book: RecipeBook, seed: u64, q: &Query) -> crate::conversation::PlanAnswer {
    let mut p = Prompter::new(Box::new(Offline::new(book, seed)), Settings::default());
    p.query(q)
        .expect("the stand-in answers the chicken-soup goal")
}

#[test]
fn answers_are_deterministic_per_seed_and_vary_across_seeds() {
    let q = obstacles_query(Mode::Subgoals);
    let (a, b) = (run(3, &q), run(3, &q));
    assert_eq!(
        (a.items, a.english, a.formal),
        (b.items, b.english, b.formal)
    );
    let plans: std::collections::HashSet<Vec<Item>> = (0..5).map(|s| run(s, &q).items).collect();
    assert!(plans.len() >= 2, "five seeds gave one plan only");
}

#[test]
fn obstacle_plans_open_the_fridge_and_never_uncover_the_pot_correctly() {
    let q = obstacles_query(Mode::Subgoals);
    for seed in 0..30 {
        let a = run(seed, &q);
        assert_eq!(
            a.items[0],
            Item::new("OpenedJoint", &["fridge-door"]),
            "seed {seed}"
        );
        assert!(a.english.starts_with("1. Open the fridge door"));
        let uncovered = a
            .items
            .iter()
            .position(|i| *i == Item::new("On", &["pot-lid", "left-counter"]));
        assert_eq!(
            uncovered, None,
            "seed {seed}: lid removal is never seen done right"
        );
        // The lid mistaken for a joint is rejected by the parser, then dropped on correction.
        assert!(
            a.items
                .iter()
                .all(|i| i.args != vec!["pot-lid".to_string()] || i.name == "On")
        );
    }
}

#[test]
fn a_lid_mistaken_for_a_door_is_corrected_by_feedback() {
    let q = obstacles_query(Mode::Subgoals);
    let corrected = (0..30).filter(|&s| run(s, &q).corrections > 0).count();
    // lid_as_joint = 0.82 on each of two lid steps: nearly every seed needs a correction.
    assert!(
        corrected >= 20,
        "only {corrected}/30 answers needed a correction"
    );
}

#[test]
fn easy_variant_skips_doors_that_are_open() {
    let mut q = obstacles_query(Mode::Subgoals);
    for r in q.relations.iter_mut() {
        if r.contains("door is fully closed") {
            *r = r.replace("fully closed", "fully open");
        }
        if r.contains("pot-lid") {
            *r = "the pot-lid is on the left-counter".into();
        }
    }
    for seed in 0..10 {
        let a = run(seed, &q);
        assert!(
            a.items.iter().all(|i| i.name != "OpenedJoint"),
            "seed {seed}: {:?}",
            a.items
        );
    }
}

#[test]
fn action_mode_places_the_pot_without_picking_it() {
    let q = obstacles_query(Mode::Actions);
    for seed in 0..20 {
        let a = run(seed, &q);
        let place = a
            .items
            .iter()
            .position(|i| i.name == "place" && i.args[0] == "pot-body");
        let pick = a
            .items
            .iter()
            .position(|i| *i == Item::new("pick", &["pot-body"]));
        if place.is_some() {
            assert_eq!(pick, None, "seed {seed}: the pot is placed without a pick");
        }
    }
}

#[test]
fn reprompts_drop_done_steps_and_never_put_the_failed_item_first() {
    let mut q = obstacles_query(Mode::Subgoals);
    q.history = vec![
        Item::new("OpenedJoint", &["fridge-door"]),
        Item::new("Holding", &["chicken-leg"]),
    ];
    q.holding = vec![
        ("left".into(), Some("chicken-leg".into())),
        ("right".into(), None),
    ];
    q.relations[5] = "the fridge-door is fully open".into();
    let failed = Item::new("In", &["chicken-leg", "pot-body"]);
    q.failed = Some(Failed {
        item: failed.clone(),
        reason: "every placement collided".into(),
    });
    q.collided = vec!["pot-lid".into()];
    // With the lid step written correctly, nothing is dropped by corrections, so the order of
    // the accepted items is the order the stand-in chose.
    let mut b = book();
    b.stand_in.rates.insert("lid_as_joint".into(), 0.0);
    let mut shorter = 0;
    for seed in 0..30 {
        let a = run_with(b.clone(), seed, &q);
        assert_ne!(a.items.first(), Some(&failed), "seed {seed}");
        if a.items.len() < run(seed, &obstacles_query(Mode::Subgoals)).items.len() {
            shorter += 1;
        }
    }
    assert!(
        shorter >= 20,
        "reprompted plans are usually shorter ({shorter}/30)"
    );
}

#[test]
fn zero_rates_never_misspell_or_miscount() {
    for mode in [Mode::Subgoals, Mode::Actions] {
        let q = obstacles_query(mode);
        for seed in 0..30 {
            let a = run(seed, &q);
            for e in &a.rejected {
                assert!(!e.reason.contains("did you mean"), "seed {seed}: {e}");
                assert!(!e.reason.contains("argument"), "seed {seed}: {e}");
            }
        }
    }
}

#[test]
fn misspelling_rate_is_honoured_and_caught_by_the_parser() {
    let mut b = book();
    b.stand_in.rates.insert("misspell".into(), 1.0);
    b.stand_in.rates.insert("fix_by_dropping".into(), 0.0);
    let mut p = Prompter::new(Box::new(Offline::new(b, 1)), Settings::default());
    match p.query(&obstacles_query(Mode::Subgoals)) {
        Err(crate::conversation::PromptError::NoPlan { rejected, .. }) => {
            assert!(rejected.iter().any(|e| e.reason.contains("did you mean")));
        }
        other => panic!("every name misspelt must leave no valid item: {other:?}"),
    }
}

#[test]
fn unknown_goals_and_bad_files_are_clear_errors() {
    let mut q = obstacles_query(Mode::Subgoals);
    q.goal = "bake a cake".into();
    let mut p = Prompter::new(Box::new(Offline::new(book(), 0)), Settings::default());
    let err = p.query(&q).expect_err("no recipe").to_string();
    assert!(
        err.contains("bake a cake") && err.contains("make chicken soup"),
        "{err}"
    );

    let bad = "[stand-in]\nput_down_surface = 3\n";
    let err = RecipeBook::parse(bad, std::path::Path::new("r.toml")).expect_err("bad type");
    assert!(err.to_string().contains("r.toml:2:"), "{err}");
    let text = std::fs::read_to_string(recipes_path()).expect("readable");
    let broken = text.replace("lid_as_joint = 0.82", "lid_as_joint = 1.5");
    let err = RecipeBook::parse(&broken, std::path::Path::new("r.toml")).expect_err("rate > 1");
    assert!(err.to_string().contains("lid_as_joint"), "{err}");
}

#[test]
fn the_stand_in_says_it_is_one() {
    let o = Offline::new(book(), 0);
    assert!(o.is_stand_in());
    assert!(o.describe().contains("not a real VLM"));
}
