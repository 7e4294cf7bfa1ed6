//! The chicken-soup scene loads with the paper's planning names, all four variants build,
//! and bad scene files get located errors.

use std::path::PathBuf;

use world::{Error, Scene};

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

fn kitchen() -> Scene {
    Scene::load(scenes_dir().join("chicken-soup.toml")).expect("chicken-soup loads")
}

#[test]
fn planning_names_and_roles_match_the_paper() {
    let s = kitchen();
    let names = |f: &dyn Fn(&world::Object) -> bool| -> Vec<String> {
        let mut v: Vec<String> = s
            .objects
            .iter()
            .filter(|o| f(o))
            .map(|o| o.name.clone())
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        names(&|o| o.roles.movable),
        [
            "chicken-leg",
            "pepper-shaker",
            "pot-body",
            "pot-lid",
            "salt-shaker"
        ]
    );
    assert_eq!(
        names(&|o| o.roles.surface),
        [
            "fridge-shelf",
            "left-counter",
            "left-stove",
            "pot-body",
            "pot-bottom",
            "right-counter",
            "right-stove",
            "sink-bottom"
        ]
    );
    assert_eq!(names(&|o| o.roles.space), ["cabinet", "pot-body"]);
    assert_eq!(names(&|o| o.roles.region), ["pot-body"]);
    assert_eq!(
        names(&|o| o.joint.is_some()),
        [
            "cabinet-left-door",
            "cabinet-right-door",
            "faucet-handle",
            "fridge-door",
            "left-knob",
            "right-knob"
        ]
    );
    assert_eq!(
        s.variants,
        [
            "easy-dual",
            "easy-single",
            "obstacles-dual",
            "obstacles-single"
        ]
    );
}

#[test]
fn seed_jitters_easy_doors_deterministically() {
    let s = kitchen();
    let a = s.state("easy-dual", Some(7)).expect("state");
    let b = s.state("easy-dual", Some(7)).expect("state");
    let c = s.state("easy-dual", Some(8)).expect("state");
    let nominal = s.state("easy-dual", None).expect("state");
    let door = |st| s.joint_value(st, "fridge-door").expect("door");
    assert_eq!(door(&a), door(&b));
    assert_ne!(door(&a), door(&c));
    assert!((door(&a) - door(&nominal)).abs() <= 0.1 + 1e-12);
    assert!((door(&nominal) - 1.45).abs() < 1e-12);
    let closed = s.state("obstacles-dual", Some(7)).expect("state");
    assert_eq!(door(&closed), 0.0);
}

#[test]
fn state_round_trips_through_json_and_rejects_bad_values() {
    let s = kitchen();
    let mut st = s.state("obstacles-single", None).expect("state");
    assert_eq!(st.usable_arms, ["left"]);
    let json = serde_json::to_string(&st).expect("serialize");
    let back: world::WorldState = serde_json::from_str(&json).expect("deserialize");
    // serde_json's default float parsing may be off by one unit in the last place.
    for (a, b) in back.poses.iter().zip(&st.poses) {
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
        assert!(a.rotation.angle_to(&b.rotation) < 1e-12);
    }
    let mut same = back.clone();
    same.poses.clone_from(&st.poses);
    assert_eq!(same, st);
    s.check_state(&back).expect("a state of this scene");
    let mut short = back.clone();
    short.joints.pop();
    assert!(s.check_state(&short).is_err());
    let mut other = back.clone();
    other.scene = "other".into();
    assert!(s.check_state(&other).is_err());
    assert!(matches!(
        s.set_joint(&mut st, "fridge-door", 5.0),
        Err(Error::OutOfLimits { .. })
    ));
    assert!(matches!(
        s.set_joint(&mut st, "fridge-dor", 0.5),
        Err(Error::UnknownName { .. })
    ));
    assert!(matches!(
        s.set_robot_joint(&mut st, "torso_lift_joint", 0.5),
        Err(Error::OutOfLimits { .. })
    ));
    s.set_robot_joint(&mut st, "torso_lift_joint", 0.33)
        .expect("torso at its real limit");
}

fn write_variant(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("world-scene-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let text = std::fs::read_to_string(scenes_dir().join("chicken-soup.toml")).expect("read");
    let root = scenes_dir();
    let text = edit(text)
        .replace(
            "robot = \"robots/",
            &format!("robot = \"{}/robots/", root.display()),
        )
        .replace(
            "asset = \"assets/",
            &format!("asset = \"{}/assets/", root.display()),
        );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn bad_scene_files_are_located() {
    let p = write_variant("toml", |t| {
        t.replace("name = \"chicken-soup\"", "name = chicken-soup")
    });
    let msg = Scene::load(&p).expect_err("bad toml").to_string();
    assert!(msg.contains("scene.toml:6:"), "{msg}");

    let p = write_variant("asset", |t| {
        t.replace("assets/stove.urdf", "assets/stoove.urdf")
    });
    let msg = Scene::load(&p).expect_err("missing asset").to_string();
    assert!(
        msg.contains("stoove.urdf") && msg.contains("does not exist"),
        "{msg}"
    );

    let p = write_variant("limit", |t| {
        t.replace(
            "\"fridge-door\" = 1.45, \"cabinet-left",
            "\"fridge-door\" = 9.0, \"cabinet-left",
        )
    });
    let msg = Scene::load(&p).expect_err("limit").to_string();
    assert!(
        msg.contains("outside its limits") && msg.contains("scene.toml:"),
        "{msg}"
    );

    let p = write_variant("name", |t| {
        t.replace("on = \"fridge-shelf\"", "on = \"fridge-shelve\"")
    });
    let msg = Scene::load(&p).expect_err("unknown").to_string();
    assert!(msg.contains("fridge-shelve"), "{msg}");
}
