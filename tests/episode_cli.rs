//! Whole episodes with the real engine (in process, offline stand-in): one per variant in both
//! modes, with assertions on what the metrics mean, whatever the episode's outcome.

use std::process::Command;

fn episode(variant: &str, mode: &str) -> (serde_json::Value, serde_json::Value) {
    let dir = tempfile::tempdir().expect("tmp");
    let out = Command::new(env!("CARGO_BIN_EXE_vlm-tamp"))
        .args([
            "run",
            "--in-process",
            "--no-images",
            "--json",
            "--variant",
            variant,
        ])
        .args(["--mode", mode, "--out"])
        .arg(dir.path())
        .output()
        .expect("run vlm-tamp");
    assert!(
        out.status.success(),
        "{variant}/{mode}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{variant}/{mode}: stdout is not JSON: {e}"));
    let report = std::fs::read_to_string(dir.path().join("report.json")).expect("report.json");
    let report: serde_json::Value = serde_json::from_str(&report).expect("report.json parses");
    assert!(
        dir.path().join("vlm.jsonl").is_file(),
        "the VLM transcript is written"
    );
    (summary, report)
}

fn check(variant: &str, mode: &str) {
    let (s, r) = episode(variant, mode);
    let what = format!("{variant}/{mode}: {s}");
    let n = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{what}: no `{k}`"));
    let completion = n("completion");
    let (subproblems, solved) = (n("subproblems"), n("solved"));
    assert!((0.0..=1.0).contains(&completion), "{what}");
    // Completion: solved out of solved plus the last query's unfinished items (the paper's rule).
    assert!(subproblems >= solved && subproblems > 0.0, "{what}");
    assert!((completion - solved / subproblems).abs() < 1e-9, "{what}");
    // Success means every item of the last plan was done.
    assert_eq!(s["success"].as_bool(), Some(completion == 1.0), "{what}");
    assert!(
        n("reprompts") <= 2.0,
        "{what}: at most N_reprompt = 2 reprompts"
    );
    assert!(n("inserted") <= n("actions"), "{what}");
    if mode == "actions" {
        // Action mode: TAMP may add base motions only, never a manipulation.
        assert_eq!(n("inserted"), 0.0, "{what}");
    }
    assert_eq!(r["mode"], mode, "{what}");
    assert_eq!(r["vlm_stand_in"], true, "{what}");
    let log = r["subproblem_log"].as_array().expect("subproblem_log");
    let skipped = r["skipped"].as_f64().expect("skipped");
    assert!(
        log.len() as f64 >= solved - skipped,
        "{what}: every solved item is logged"
    );
    if completion < 1.0 {
        assert!(
            r["failure"].is_string(),
            "{what}: a failed episode says why"
        );
    }
}

#[test]
fn action_mode_episodes_on_every_variant() {
    for v in [
        "easy-single",
        "easy-dual",
        "obstacles-single",
        "obstacles-dual",
    ] {
        check(v, "actions");
    }
}

#[test]
fn subgoal_mode_episodes_on_every_variant() {
    for v in [
        "easy-dual",
        "obstacles-dual",
        "obstacles-single",
        "easy-single",
    ] {
        check(v, "subgoals");
    }
}
