//! Whole chicken-soup episodes through the pipeline (see the module docs in main.rs for why
//! these and not the others).
//!
//! "The same result" is [`plan_level`] of the report (see there why not the whole of it yet);
//! it was meant to be the untimed report: every subgoal, attempt, action list and count. It
//! is deterministic given the VLM answers and the seeds (the portfolio's lowest successful slot
//! wins, whichever worker is faster) as long as no TAMP call ends on its wall-clock time limit
//! (20 s, `tamp::kitchen::default_settings`); this episode's calls take well under a second
//! each in a debug build. A report that differs names the run's slowest TAMP call, so a machine
//! too loaded for that margin shows up as that, not as a mysterious difference.

use std::process::Stdio;

use bus::record::Recording;
use schema::Message;

use crate::common::*;

/// Subgoals the episode solves at least: it is the whole recipe, not a short goal.
const WHOLE: u64 = 10;

fn is_whole(report: &serde_json::Value) {
    let solved = report["solved"].as_u64().expect("solved");
    assert!(solved >= WHOLE, "not a whole episode: {report}");
}

#[test]
fn a_whole_episode_through_the_local_pipeline_is_the_in_process_episode_and_replays() {
    let expected = in_process(Episode::Whole);
    is_whole(expected);
    let dir = tempfile::tempdir().expect("temp dir");
    let (out, o) = run_ok(dir.path(), "one", Episode::Whole, &pipeline_flags("one", 1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let summary: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("--json prints one object");
    assert_eq!(summary["success"], expected["success"], "{stderr}");
    assert_eq!(
        plan_level(&report(&out)),
        plan_level(expected),
        "{}\n{stderr}",
        slowest_call(&out)
    );
    assert!(out.join("vlm.jsonl").is_file());
    no_shared_memory_left(&prefix("one"));

    let rec = Recording::open(&out.join("run.mcap")).expect("the recording reads");
    assert!(rec.incomplete.is_none(), "{:?}", rec.incomplete);
    let n = counts(&rec);
    let count = |t: &str| n.get(t).copied().unwrap_or(0);
    for t in [
        "state_request",
        "world_state",
        "vlm_query",
        "plan",
        "subproblem",
        "execute",
        "executed",
    ] {
        assert!(count(t) > 0, "no {t} recorded: {n:?}");
    }
    assert_eq!(
        count("solution") + count("failure"),
        count("subproblem"),
        "every slot sent got an answer: {n:?}"
    );
    assert_eq!(count("goal"), 1, "{n:?}");
    assert_eq!(count("episode_report"), 1, "{n:?}");
    assert!(count("viz/scene") > 2, "the robot is drawn: {n:?}");
    // The episode started from the supervisor's Goal message.
    let goal: schema::Goal = last(&rec, "goal").expect("a goal");
    assert_eq!(goal.text, "make chicken soup");
    assert_eq!(goal.mode, schema::Mode::Subgoals);
    assert_eq!(
        (goal.seed, goal.max_reprompts, goal.max_tamp_attempts),
        (0, 2, 3)
    );
    let r: schema::EpisodeReport = last(&rec, "episode_report").expect("a report");
    assert_eq!(
        r.episode, goal.episode,
        "the report names the goal's episode"
    );
    let recorded: serde_json::Value = serde_json::from_str(&r.report_json).expect("JSON");
    assert_eq!(plan_level(&untimed(recorded)), plan_level(&report(&out)));

    // The recorded VLM answers re-run the episode to the same report.
    let replay = format!("replay:{}", out.join("run.mcap").display());
    let (again, _) = run_ok(
        dir.path(),
        "again",
        Episode::Whole,
        &["--in-process".into(), "--vlm".into(), replay],
    );
    assert_eq!(
        plan_level(&without_vlm(report(&again))),
        plan_level(&without_vlm(expected.clone())),
        "{}",
        slowest_call(&again)
    );

    // `vlm-tamp replay` republishes the recording: a recorder listening gets every message.
    let p = prefix("replay");
    let copy = dir.path().join("copy.mcap");
    let mut recorder = std::process::Command::new(env!("CARGO_BIN_EXE_vlm-tamp"))
        .current_dir(root())
        .args(["actor", "recorder", "--run-id", "rp", "--bus-prefix", &p])
        .arg("--record")
        .arg(&copy)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start a recorder");
    let mut line = String::new();
    let stdout = recorder.stdout.take().expect("stdout");
    std::io::BufRead::read_line(&mut std::io::BufReader::new(stdout), &mut line).expect("ready");
    assert_eq!(line.trim(), "ready");
    let o = vlm_tamp(
        &[
            "replay".into(),
            out.join("run.mcap").display().to_string(),
            "--rate".into(),
            "0".into(),
            "--run-id".into(),
            "rp".into(),
            "--iox-prefix".into(),
            p.clone(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(recorder.wait().expect("recorder ends").success());
    // Replay and a standalone recorder, no supervisor: the last one out cleans up.
    no_shared_memory_left(&p);
    let mut original = counts(&rec);
    // The copy's recorder writes no visualization channels.
    original.retain(|t, _| !t.starts_with("viz/"));
    assert_eq!(counts(&Recording::open(&copy).expect("reads")), original);
}

#[test]
fn two_workers_over_zenoh_play_the_episode_two_local_workers_play() {
    let expected = two_workers_local();
    is_whole(expected);
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("zenoh.toml");
    // The distributed pipeline on loopback, with a free port of its own.
    std::fs::write(
        &file,
        "[transport]\nzenoh_listen = \"tcp/127.0.0.1:0\"\n[solver]\ntransport = \"zenoh\"\nworkers = 2\n",
    )
    .expect("write the pipeline file");
    let flags = [
        "--pipeline".into(),
        file.display().to_string(),
        "--iox-prefix".into(),
        prefix("zenoh"),
    ];
    let (out, o) = run_ok(dir.path(), "zenoh", Episode::Whole, &flags);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("over zenoh"), "{stderr}");
    assert_eq!(
        plan_level(&report(&out)),
        plan_level(expected),
        "{}\n{stderr}",
        slowest_call(&out)
    );
    let rec = Recording::open(&out.join("run.mcap")).expect("reads");
    let n = counts(&rec);
    assert!(
        n.get("solution").copied().unwrap_or(0) > 0,
        "results from zenoh workers are recorded too: {n:?}"
    );
    no_shared_memory_left(&prefix("zenoh"));
}

#[test]
fn a_worker_killed_mid_solve_mid_episode_is_replaced_and_the_episode_ends_the_same() {
    // The same two-worker pipeline without the fault.
    let expected = two_workers_local();
    let dir = tempfile::tempdir().expect("temp dir");
    let marker = dir.path().join("killed");
    // solver-0 dies 20 ms into its fifth slot: some subgoals are done, the worker is solving.
    let env = [(
        "VLM_TAMP_FAULT_KILL",
        format!("solver-0:{}:5", marker.display()),
    )];
    let (out, o) = run_with_env(
        dir.path(),
        "kill",
        Episode::Whole,
        &pipeline_flags("kill", 2),
        &env,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    let killed = std::fs::read_to_string(&marker)
        .unwrap_or_else(|_| panic!("the worker was not killed: {stderr}"));
    assert_eq!(killed, "solver-0 slot 5");
    assert!(stderr.contains("solver-0 exited"), "{stderr}");
    assert!(stderr.contains("restart(s)"), "{stderr}");
    assert_eq!(
        plan_level(&report(&out)),
        plan_level(expected),
        "{}\n{stderr}",
        slowest_call(&out)
    );
    no_shared_memory_left(&prefix("kill"));
}

#[test]
fn two_workers_splitting_the_first_skeletons_play_a_whole_episode_and_replay_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut flags = pipeline_flags("split", 2);
    flags.push("--split".into());
    let (out, o) = run_ok(dir.path(), "split", Episode::Whole, &flags);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let first = report(&out);
    is_whole(&first);
    assert_eq!(first["success"], true, "{stderr}");
    let rec = Recording::open(&out.join("run.mcap")).expect("the recording reads");
    let jobs: Vec<schema::Subproblem> = rec
        .messages
        .iter()
        .filter(|m| m.topic.ends_with("/subproblem"))
        .map(|m| schema::Subproblem::decode(&m.data).expect("a subproblem"))
        .collect();
    assert!(!jobs.is_empty());
    assert!(
        jobs.iter().all(|j| j.split_slots == 2),
        "every job is split"
    );
    no_shared_memory_left(&prefix("split"));
    // The split decision depends on the seeds only: the recorded VLM answers give the same
    // episode again.
    let mut again = pipeline_flags("split2", 2);
    again.extend([
        "--split".into(),
        "--vlm".into(),
        format!("replay:{}", out.join("run.mcap").display()),
    ]);
    let (out2, o2) = run_ok(dir.path(), "split-again", Episode::Whole, &again);
    assert_eq!(
        without_vlm(report(&out2)),
        without_vlm(first),
        "{}",
        String::from_utf8_lossy(&o2.stderr)
    );
    no_shared_memory_left(&prefix("split2"));
}
