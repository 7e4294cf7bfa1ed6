//! `vlm-tamp scene ...` end to end: listing, JSON relations, the PNG, and bad input.

use std::process::Command;

fn vlm_tamp(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vlm-tamp"))
        .args(args)
        .output()
        .expect("run vlm-tamp")
}

#[test]
fn list_names_the_four_variants() {
    let out = vlm_tamp(&["scene", "list"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for v in [
        "easy-single",
        "easy-dual",
        "obstacles-single",
        "obstacles-dual",
    ] {
        assert!(text.contains(v), "{text}");
    }
}

#[test]
fn show_json_has_objects_and_relations() {
    let out = vlm_tamp(&[
        "scene",
        "show",
        "chicken-soup",
        "--variant",
        "obstacles-dual",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let objects = v["objects"].as_array().expect("objects");
    assert!(objects.iter().any(|o| o["name"] == "pot-body"));
    let rels = v["relations"].as_array().expect("relations");
    assert!(
        rels.contains(&serde_json::json!(["On", "pot-lid", "pot-body"])),
        "{rels:?}"
    );
    assert!(
        rels.contains(&serde_json::json!(["ClosedJoint", "fridge-door"])),
        "{rels:?}"
    );
}

#[test]
fn show_writes_a_png() {
    let path = std::env::temp_dir().join(format!("vlm-tamp-scene-{}.png", std::process::id()));
    let p = path.to_string_lossy().to_string();
    let out = vlm_tamp(&[
        "scene",
        "show",
        "chicken-soup",
        "--variant",
        "easy-single",
        "--seed",
        "4",
        "--png",
        &p,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&path).expect("png written");
    assert_eq!(&bytes[1..4], b"PNG");
    let _ = std::fs::remove_file(&path);
}

#[test]
fn bad_input_exits_2_with_a_clear_error() {
    for (args, needle) in [
        (
            vec!["scene", "show", "chicken-sup"],
            "no scene `chicken-sup`",
        ),
        (
            vec!["scene", "show", "chicken-soup", "--variant", "hard"],
            "unknown variant `hard`",
        ),
        (vec!["scene", "show", "/nonexistent/x.toml"], "no scene"),
    ] {
        let out = vlm_tamp(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
