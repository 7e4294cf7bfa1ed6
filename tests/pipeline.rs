//! `vlm-tamp run` as a pipeline of processes, end to end: a short episode (the test recipe
//! "get the chicken" on the easy dual-arm kitchen) through every actor on iceoryx2, compared
//! with the same episode `--in-process`; a solver worker SIGKILLed mid-solve; a run stopped
//! mid-way. Each run has its own iceoryx2 prefix and zenoh port, so the tests run in parallel.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use bus::record::Recording;
use schema::Message;

const GOAL: &str = "get the chicken";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn episode_args(out: &Path) -> Vec<String> {
    [
        "run",
        "--variant",
        "easy-dual",
        "--goal",
        GOAL,
        "--recipes",
        "tests/data/short-recipes.toml",
        "--no-images",
        "--json",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

fn vlm_tamp(args: &[String], env: &[(&str, String)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vlm-tamp"));
    c.current_dir(root()).args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run vlm-tamp")
}

fn prefix(tag: &str) -> String {
    format!("vt{}{tag}_", std::process::id())
}

/// The report without its timings (which differ run to run).
fn untimed(mut v: serde_json::Value) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !k.ends_with("_s"));
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}

fn report(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("report.json")).expect("report.json");
    untimed(serde_json::from_str(&text).expect("report.json is JSON"))
}

/// No iceoryx2 file of `prefix` is left in shared memory or iceoryx2's folder.
fn no_shared_memory_left(prefix: &str) {
    for dir in [
        "/dev/shm",
        "/tmp/iceoryx2",
        "/tmp/iceoryx2/nodes",
        "/tmp/iceoryx2/services",
    ] {
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        let left: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(prefix))
            .collect();
        assert!(left.is_empty(), "left in {dir}: {left:?}");
    }
}

fn in_process_report(dir: &Path) -> serde_json::Value {
    let out = dir.join("in-process");
    let mut args = episode_args(&out);
    args.push("--in-process".into());
    let o = vlm_tamp(&args, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    report(&out)
}

fn pipeline(dir: &Path, name: &str, workers: u32, env: &[(&str, String)]) -> (PathBuf, Output) {
    let out = dir.join(name);
    let mut args = episode_args(&out);
    args.extend([
        "--workers".into(),
        workers.to_string(),
        "--iox-prefix".into(),
        prefix(name),
    ]);
    let o = vlm_tamp(&args, env);
    (out, o)
}

#[test]
fn a_pipeline_episode_gives_the_in_process_report_and_a_readable_recording() {
    let dir = tempfile::tempdir().expect("temp dir");
    let expected = in_process_report(dir.path());
    let (out, o) = pipeline(dir.path(), "one", 1, &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("--json prints one object");
    assert_eq!(summary["success"], expected["success"], "{stderr}");
    assert_eq!(report(&out), expected, "{stderr}");
    assert!(out.join("vlm.jsonl").is_file());

    let rec = Recording::open(&out.join("run.mcap")).expect("the recording reads");
    assert!(rec.incomplete.is_none(), "{:?}", rec.incomplete);
    let summary = rec.summary();
    let count = |t: &str| {
        summary
            .topics
            .iter()
            .find(|s| s.topic.ends_with(&format!("/{t}")))
            .map_or(0, |s| s.count)
    };
    for t in [
        "state_request",
        "world_state",
        "vlm_query",
        "plan",
        "subproblem",
        "execute",
        "executed",
        "episode_report",
    ] {
        assert!(count(t) > 0, "no {t} recorded: {summary:?}");
    }
    assert_eq!(
        count("solution") + count("failure"),
        count("subproblem"),
        "every slot sent got an answer"
    );
    assert!(
        count("viz/scene") > 2,
        "the robot is drawn along its trajectories: {summary:?}"
    );
    let last = rec
        .messages
        .iter()
        .rev()
        .find(|m| m.topic.ends_with("/episode_report"))
        .expect("a report");
    let r = schema::EpisodeReport::decode(&last.data).expect("decodes");
    let recorded: serde_json::Value = serde_json::from_str(&r.report_json).expect("JSON");
    assert_eq!(untimed(recorded), expected);
    no_shared_memory_left(&prefix("one"));

    // The recorded VLM answers re-run the episode to the same report (only the VLM's name and
    // stand-in label, now the replay's, differ).
    let again = dir.path().join("again");
    let mut args = episode_args(&again);
    args.extend([
        "--in-process".into(),
        "--vlm".into(),
        format!("replay:{}", out.join("run.mcap").display()),
    ]);
    let o = vlm_tamp(&args, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let without_vlm = |mut v: serde_json::Value| {
        if let Some(m) = v.as_object_mut() {
            m.remove("vlm");
            m.remove("vlm_stand_in");
        }
        v
    };
    assert_eq!(without_vlm(report(&again)), without_vlm(expected));

    // `vlm-tamp replay` republishes the recording: a recorder listening gets every message.
    let p = prefix("replay");
    let copy = dir.path().join("copy.mcap");
    let mut recorder = Command::new(env!("CARGO_BIN_EXE_vlm-tamp"))
        .current_dir(root())
        .args([
            "actor",
            "recorder",
            "--run-id",
            "rp",
            "--bus-prefix",
            &p,
            "--record",
        ])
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
    let counts = |path: &Path| {
        let s = Recording::open(path).expect("reads").summary();
        let mut c: Vec<(String, usize)> = s
            .topics
            .into_iter()
            // vlm-tamp/<run id>/<topic>: the run ids differ.
            .map(|t| {
                let topic = t
                    .topic
                    .splitn(3, '/')
                    .nth(2)
                    .unwrap_or_default()
                    .to_string();
                (topic, t.count)
            })
            // The copy's recorder writes no visualization channels.
            .filter(|(t, _)| !t.starts_with("viz/"))
            .collect();
        c.sort();
        c
    };
    assert_eq!(counts(&copy), counts(&out.join("run.mcap")));
}

#[test]
fn a_worker_killed_mid_solve_is_replaced_and_the_episode_ends_the_same() {
    let dir = tempfile::tempdir().expect("temp dir");
    let expected = in_process_report(dir.path());
    let marker = dir.path().join("killed");
    let env = [(
        "VLM_TAMP_FAULT_KILL",
        format!("solver-0:{}", marker.display()),
    )];
    let (out, o) = pipeline(dir.path(), "kill", 2, &env);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(marker.is_file(), "the worker was not killed: {stderr}");
    assert!(stderr.contains("solver-0 exited"), "{stderr}");
    assert_eq!(report(&out), expected, "{stderr}");
    no_shared_memory_left(&prefix("kill"));
}

#[test]
fn a_run_killed_mid_way_leaves_a_readable_recording_and_the_next_run_cleans_up() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("killed");
    let mut args = episode_args(&out);
    args.extend([
        "--workers".into(),
        "1".into(),
        "--iox-prefix".into(),
        prefix("kill9"),
    ]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_vlm-tamp"))
        .current_dir(root())
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start");
    // SIGKILL the supervisor once the manager has sent its first subproblem.
    let rec = out.join("run.mcap");
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let sent = Recording::open(&rec)
            .map(|r| r.messages.iter().any(|m| m.topic.ends_with("/subproblem")))
            .unwrap_or(false);
        if sent || Instant::now() > deadline || child.try_wait().expect("poll").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().expect("SIGKILL");
    child.wait().expect("reap");
    // The orphaned actors notice and stop (the manager leaves its node behind).
    std::thread::sleep(Duration::from_secs(2));
    let r = Recording::open(&rec).expect("the recording of a killed run reads");
    assert!(
        r.messages.iter().any(|m| m.topic.ends_with("/subproblem")),
        "{:?}",
        r.summary()
    );
    // The next run under the same prefix removes what the killed one left, and leaves nothing.
    let next = dir.path().join("next");
    let mut args = episode_args(&next);
    args.extend([
        "--workers".into(),
        "1".into(),
        "--iox-prefix".into(),
        prefix("kill9"),
    ]);
    let o = vlm_tamp(&args, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    no_shared_memory_left(&prefix("kill9"));
}

#[test]
fn the_shipped_recording_is_inspected_with_its_report() {
    let o = vlm_tamp(
        &[
            "inspect".into(),
            "recordings/chicken-soup.mcap".into(),
            "--json".into(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["report"]["goal"], "make chicken soup");
    assert!(v["incomplete"].is_null());
    let topics = v["topics"].as_array().expect("topics");
    assert!(
        topics.iter().any(|t| t["schema"] == "vlm_tamp.Solution"),
        "{v}"
    );
}

#[test]
fn two_workers_over_zenoh_give_the_in_process_report() {
    let dir = tempfile::tempdir().expect("temp dir");
    let expected = in_process_report(dir.path());
    let file = dir.path().join("zenoh.toml");
    // The distributed pipeline on loopback, with a free port of its own.
    std::fs::write(
        &file,
        "[transport]\nzenoh_listen = \"tcp/127.0.0.1:0\"\n[solver]\ntransport = \"zenoh\"\nworkers = 2\n",
    )
    .expect("write the pipeline file");
    let out = dir.path().join("zenoh");
    let mut args = episode_args(&out);
    args.extend([
        "--pipeline".into(),
        file.display().to_string(),
        "--iox-prefix".into(),
        prefix("zenoh"),
    ]);
    let o = vlm_tamp(&args, &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("over zenoh"), "{stderr}");
    assert_eq!(report(&out), expected, "{stderr}");
    let rec = Recording::open(&out.join("run.mcap")).expect("reads");
    assert!(
        rec.messages.iter().any(|m| m.topic.ends_with("/solution")),
        "results from zenoh workers are recorded too"
    );
    no_shared_memory_left(&prefix("zenoh"));
}
