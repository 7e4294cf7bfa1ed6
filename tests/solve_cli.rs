//! `vlm-tamp solve` end to end: a scene a user wrote, conjunctive and existential goals, bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn vlm_tamp(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vlm-tamp"))
        .args(args)
        .output()
        .expect("run vlm-tamp")
}

/// A two-block scene written from scratch in `dir`, from the repository's robot and assets.
fn user_scene(dir: &Path, extra: &str) -> PathBuf {
    let s = repo().join("scenes");
    let text = format!(
        r#"name = "my-desk"
description = "two cubes and a tray on a desk"
robot = "{robot}"
default_variant = "both-arms"

[robot_start]
base = [1.6, 0.0, 3.14159265]
torso = 0.3

[[body]]
name = "desk"
asset = "{table}"
xyz = [0.5, 0.0, 0.0]

[[body]]
name = "bin"
asset = "{tray}"
xyz = [0.45, 1.0, 0.0]

[[body]]
name = "cube-a"
asset = "{block}"
movable = true
on = "desk"
at = [0.12, -0.2]

[[body]]
name = "cube-b"
asset = "{block}"
movable = true
on = "desk"
at = [0.12, 0.05]

[[object]]
name = "desk"
body = "desk"
link = "top"
roles = ["surface"]

[[object]]
name = "bin"
body = "bin"
link = "top"
roles = ["surface"]

[[object]]
name = "cube-a"
body = "cube-a"
roles = ["movable"]

[[object]]
name = "cube-b"
body = "cube-b"
roles = ["movable"]

[variant.both-arms]
arms = ["left", "right"]
{extra}"#,
        robot = s.join("robots/pr2.toml").display(),
        table = s.join("assets/table.urdf").display(),
        tray = s.join("assets/tray_table.urdf").display(),
        block = s.join("assets/block.urdf").display(),
    );
    let path = dir.join("my-desk.toml");
    std::fs::write(&path, text).expect("write scene");
    path
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

#[test]
fn a_user_scene_and_a_conjunction_are_solved_in_one_call() {
    let dir = tempfile::tempdir().expect("tmp");
    let scene = user_scene(dir.path(), "");
    let scene = scene.to_str().expect("utf-8 path");
    let out = vlm_tamp(&[
        "solve",
        "--scene",
        scene,
        "--goal",
        "And(On(cube-a, bin), On(cube-b, bin))",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["solved"], true);
    let actions: Vec<&str> = v["actions"]
        .as_array()
        .expect("actions")
        .iter()
        .filter_map(|a| a.as_str())
        .collect();
    for cube in ["cube-a", "cube-b"] {
        assert!(
            actions
                .iter()
                .any(|a| a.starts_with("(place") && a.contains(cube) && a.ends_with("bin)")),
            "{cube} is never placed in the bin: {actions:?}"
        );
    }
    // The same conjunction as repeated flags.
    let out = vlm_tamp(&[
        "solve",
        "--scene",
        scene,
        "--goal",
        "On(cube-a, bin)",
        "--goal",
        "On(cube-b, bin)",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(json(&out)["solved"], true);
}

#[test]
fn an_existential_goal_moves_one_cube() {
    let dir = tempfile::tempdir().expect("tmp");
    let scene = user_scene(dir.path(), "");
    let out = vlm_tamp(&[
        "solve",
        "--scene",
        scene.to_str().expect("utf-8 path"),
        "--goal",
        "(exists (?c) (On ?c bin))",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["solved"], true);
    let places = v["actions"]
        .as_array()
        .expect("actions")
        .iter()
        .filter(|a| a.as_str().is_some_and(|a| a.starts_with("(place")))
        .count();
    assert_eq!(places, 1, "one cube in the bin is enough: {v}");
}

fn bad(args: &[&str], expect: &[&str]) {
    let out = vlm_tamp(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    for e in expect {
        assert!(err.contains(e), "{args:?}: `{e}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_goals_and_bad_scene_files_exit_2_naming_the_problem() {
    let dir = tempfile::tempdir().expect("tmp");
    let scene = user_scene(dir.path(), "");
    let scene = scene.to_str().expect("utf-8 path");
    bad(
        &[
            "solve",
            "--scene",
            scene,
            "--goal",
            "And(On(cube-a, bin), On(cube-z, bin))",
        ],
        &["cube-z", "not one of the planning objects"],
    );
    bad(
        &[
            "solve",
            "--scene",
            scene,
            "--goal",
            "And(On(cube-a, bin), On(cube-b bin)",
        ],
        &["On(cube-b bin"],
    );
    bad(
        &["solve", "--scene", scene, "--goal", "Stacked(cube-a, bin)"],
        &["Stacked", "not one of the subgoals"],
    );
    // A scene with a body whose asset does not exist, and one missing a required field.
    let broken = dir.path().join("broken");
    std::fs::create_dir(&broken).expect("mkdir");
    let missing_asset = user_scene(&broken, "");
    let text = std::fs::read_to_string(&missing_asset).expect("read");
    std::fs::write(
        &missing_asset,
        text.replace("tray_table.urdf", "no_such_tray.urdf"),
    )
    .expect("write");
    bad(
        &[
            "solve",
            "--scene",
            missing_asset.to_str().expect("utf-8"),
            "--goal",
            "On(cube-a, bin)",
        ],
        &["no_such_tray.urdf"],
    );
    let no_robot = dir.path().join("no-robot.toml");
    let text = std::fs::read_to_string(dir.path().join("my-desk.toml")).expect("read");
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("robot ="))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&no_robot, text).expect("write");
    bad(
        &[
            "solve",
            "--scene",
            no_robot.to_str().expect("utf-8"),
            "--goal",
            "On(cube-a, bin)",
        ],
        &["no-robot.toml", "robot"],
    );
}
