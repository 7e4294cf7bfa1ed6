//! Relations read off the geometry are right for each of the four variants, and follow
//! the world as it changes.

use std::path::PathBuf;

use nalgebra::{Translation3, UnitQuaternion};
use world::relations::{describe, relations};
use world::{Pose, Relation, Scene};

fn kitchen() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    Scene::load(p).expect("scene")
}

fn r(pred: &str, args: &[&str]) -> Relation {
    let a = |i: usize| args[i].to_string();
    match pred {
        "On" => Relation::On(a(0), a(1)),
        "In" => Relation::In(a(0), a(1)),
        "OpenedJoint" => Relation::OpenedJoint(a(0)),
        "ClosedJoint" => Relation::ClosedJoint(a(0)),
        "TurnedOn" => Relation::TurnedOn(a(0)),
        "TurnedOff" => Relation::TurnedOff(a(0)),
        "Holding" => Relation::Holding(a(0), a(1)),
        _ => Relation::HandEmpty(a(0)),
    }
}

fn expected(easy: bool, dual: bool) -> Vec<Relation> {
    let mut v = vec![
        r("On", &["chicken-leg", "fridge-shelf"]),
        r("On", &["pot-body", "sink-bottom"]),
        r("In", &["salt-shaker", "cabinet"]),
        r("In", &["pepper-shaker", "cabinet"]),
        r("TurnedOff", &["left-knob"]),
        r("TurnedOff", &["right-knob"]),
        r("TurnedOff", &["faucet-handle"]),
        r("HandEmpty", &["left"]),
    ];
    let door = if easy { "OpenedJoint" } else { "ClosedJoint" };
    for d in ["fridge-door", "cabinet-left-door", "cabinet-right-door"] {
        v.push(r(door, &[d]));
    }
    v.push(if easy {
        r("On", &["pot-lid", "left-counter"])
    } else {
        r("On", &["pot-lid", "pot-body"])
    });
    if dual {
        v.push(r("HandEmpty", &["right"]));
    }
    v.sort();
    v
}

#[test]
fn relations_of_each_variant() {
    let s = kitchen();
    for (variant, easy, dual) in [
        ("easy-single", true, false),
        ("easy-dual", true, true),
        ("obstacles-single", false, false),
        ("obstacles-dual", false, true),
    ] {
        for seed in [None, Some(1), Some(2)] {
            let st = s.state(variant, seed).expect("state");
            let mut got = relations(&s, &st);
            got.sort();
            assert_eq!(got, expected(easy, dual), "{variant} seed {seed:?}");
        }
    }
}

#[test]
fn text_uses_the_papers_words() {
    let s = kitchen();
    let st = s.state("obstacles-dual", None).expect("state");
    let text = describe(&s, &st);
    for line in [
        "the chicken-leg is on the fridge-shelf",
        "the fridge-door is fully closed",
        "the salt-shaker is in the cabinet",
        "the left-knob is turned off",
        "the right hand is empty",
    ] {
        assert!(
            text.iter().any(|t| t == line),
            "missing `{line}` in {text:?}"
        );
    }
    let st = s.state("easy-single", Some(5)).expect("state");
    let text = describe(&s, &st);
    assert!(
        text.iter()
            .any(|t| t == "the cabinet-left-door is fully open"),
        "{text:?}"
    );
    assert!(!text.iter().any(|t| t.contains("right hand")), "{text:?}");
}

#[test]
fn joint_states_cover_the_four_levels() {
    let s = kitchen();
    let mut st = s.state("obstacles-dual", None).expect("state");
    let text_for = |st: &world::WorldState| describe(&s, st);
    for (angle, words, opened) in [
        (0.0, "fully closed", false),
        (0.2, "slightly open", false),
        (0.8, "partially open", true),
        (1.6, "fully open", true),
    ] {
        s.set_joint(&mut st, "fridge-door", angle).expect("set");
        let t = text_for(&st);
        assert!(
            t.contains(&format!("the fridge-door is {words}")),
            "{angle}: {t:?}"
        );
        let rel = relations(&s, &st);
        assert_eq!(rel.contains(&r("OpenedJoint", &["fridge-door"])), opened);
        assert_eq!(rel.contains(&r("ClosedJoint", &["fridge-door"])), !opened);
    }
    s.set_joint(&mut st, "left-knob", 1.0).expect("knob");
    assert!(relations(&s, &st).contains(&r("TurnedOn", &["left-knob"])));
    s.set_joint(&mut st, "faucet-handle", 0.42).expect("faucet");
    assert!(relations(&s, &st).contains(&r("TurnedOn", &["faucet-handle"])));
}

#[test]
fn relations_follow_moves_and_grasps() {
    let s = kitchen();
    let mut st = s.state("easy-dual", None).expect("state");
    // Chicken into the pot (pot bottom top face at 0.70 + 0.01 in the sink).
    let pot = s.body_index("pot-body").expect("pot");
    let bottom = s.object("pot-bottom").expect("bottom");
    let face = s.link_pose(&st, pot, bottom.link).translation.vector.z + 0.01;
    let p = st.poses[pot].translation.vector;
    s.set_pose(
        &mut st,
        "chicken-leg",
        Pose::from_parts(
            Translation3::new(p.x, p.y, face + 1e-4),
            UnitQuaternion::identity(),
        ),
    )
    .expect("move");
    let rel = relations(&s, &st);
    assert!(
        rel.contains(&r("On", &["chicken-leg", "pot-bottom"])),
        "{rel:?}"
    );
    assert!(
        rel.contains(&r("In", &["chicken-leg", "pot-body"])),
        "{rel:?}"
    );
    assert!(!rel.contains(&r("On", &["chicken-leg", "fridge-shelf"])));
    // Grasping the lid: Holding, not On, and the hand is no longer empty.
    s.attach(&mut st, "right", "pot-lid").expect("attach");
    let rel = relations(&s, &st);
    assert!(
        rel.contains(&r("Holding", &["right", "pot-lid"])),
        "{rel:?}"
    );
    assert!(
        !rel.iter()
            .any(|x| matches!(x, Relation::On(a, _) if a == "pot-lid"))
    );
    assert!(!rel.contains(&r("HandEmpty", &["right"])));
    assert!(describe(&s, &st).contains(&"the right hand is holding the pot-lid".to_string()));
}
