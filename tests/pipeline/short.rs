//! Pipeline behaviour that a short episode shows as well as a whole one (see main.rs).

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use bus::record::Recording;

use crate::common::*;

#[test]
fn a_run_killed_mid_way_leaves_a_readable_recording_and_the_next_run_cleans_up() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("killed");
    let mut args = episode_args(Episode::Short, &out);
    args.extend(pipeline_flags("kill9", 1));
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
    let n = counts(&r);
    assert!(n.get("subproblem").is_some_and(|&c| c > 0), "{n:?}");
    assert_eq!(n.get("goal"), Some(&1), "{n:?}");
    // The next run under the same prefix removes what the killed one left, and leaves nothing.
    let (next, o) = run_ok(
        dir.path(),
        "next",
        Episode::Short,
        &pipeline_flags("kill9", 1),
    );
    assert_eq!(
        &report(&next),
        in_process(Episode::Short),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    no_shared_memory_left(&prefix("kill9"));
}

#[test]
fn the_pure_tamp_baseline_runs_through_the_pipeline_as_in_process() {
    let dir = tempfile::tempdir().expect("temp dir");
    let tamp = ["--mode".to_string(), "tamp".to_string()];
    let (local, _) = run_ok(dir.path(), "in-process", Episode::Short, &{
        let mut v = tamp.to_vec();
        v.push("--in-process".into());
        v
    });
    let expected = report(&local);
    assert_eq!(expected["mode"], "tamp", "{expected}");
    assert_eq!(expected["success"], true, "{expected}");
    let (out, o) = run_ok(dir.path(), "pipeline", Episode::Short, &{
        let mut v = tamp.to_vec();
        v.extend(pipeline_flags("tamp", 1));
        v
    });
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(report(&out), expected, "{stderr}");
    // One subproblem with the whole goal went to the worker; no VLM was asked.
    let rec = Recording::open(&out.join("run.mcap")).expect("reads");
    let n = counts(&rec);
    assert_eq!(n.get("subproblem"), Some(&1), "{n:?}");
    assert_eq!(n.get("vlm_query"), None, "{n:?}");
    let job: schema::Subproblem = last(&rec, "subproblem").expect("a job");
    assert!(job.goals[0].starts_with("(and "), "{:?}", job.goals);
    assert_eq!(
        job.budget.timeout_s, 120.0,
        "the baseline's time limit goes with the job"
    );
    let goal: schema::Goal = last(&rec, "goal").expect("a goal");
    assert_eq!(goal.mode, schema::Mode::Tamp);
    no_shared_memory_left(&prefix("tamp"));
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
    let (bus, all) = (v["bus_span_s"].as_f64(), v["span_s"].as_f64());
    assert!(
        matches!((bus, all), (Some(b), Some(a)) if b > 0.0 && b <= a),
        "the bus's span is within the recording's: {v}"
    );
    let topics = v["topics"].as_array().expect("topics");
    assert!(
        topics.iter().any(|t| t["schema"] == "vlm_tamp.Solution"),
        "{v}"
    );
}

#[test]
fn a_recorded_job_is_solved_again_with_the_recorded_answer() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (out, _) = run_ok(
        dir.path(),
        "resolve",
        Episode::Short,
        &pipeline_flags("resolve", 1),
    );
    no_shared_memory_left(&prefix("resolve"));
    let rec = out.join("run.mcap").display().to_string();
    let solve = |job: &str| {
        vlm_tamp(
            &["solve", "--recording", &rec, "--job", job, "--json"].map(String::from),
            &[],
        )
    };
    let o = solve("1");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("the same answer as the recorded run's worker"),
        "{stderr}"
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["solved"], true, "{v}");
    let job: schema::Subproblem = last(
        &Recording::open(&out.join("run.mcap")).expect("reads"),
        "subproblem",
    )
    .expect("a job");
    assert!(stderr.contains(&job.item), "{stderr}");
    // A job the run did not have: exit 2, and the jobs it had are listed.
    let o = solve("99");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("no job 99 slot 0") && stderr.contains("job 1 (attempt 1)"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_job_whose_target_the_symbolic_check_rejects_is_withdrawn_as_if_never_sent() {
    // The manager sends an item's first job before it checks the target symbolically (the check
    // runs while the worker solves); a rejected target's job is cancelled. The episode must be
    // the in-process one: same report, and the withdrawn jobs take no job index, so the seeds
    // of the later jobs are the ones the in-process episode used.
    let dir = tempfile::tempdir().expect("temp dir");
    let expected = in_process(Episode::Unreachable);
    let (out, o) = run_ok(
        dir.path(),
        "withdrawn",
        Episode::Unreachable,
        &pipeline_flags("withdrawn", 1),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(&report(&out), expected, "{stderr}");
    assert!(
        stderr.contains("not reachable in the symbolic domain"),
        "{stderr}"
    );
    let rec = Recording::open(&out.join("run.mcap")).expect("reads");
    let jobs: Vec<(String, u64)> = all::<schema::Subproblem>(&rec, "subproblem")
        .into_iter()
        .map(|j| (j.item, j.seed))
        .collect();
    // Seed 0: a job's seed is its index among the solved jobs.
    let expected_jobs = [
        ("TurnedOn(left-knob)", 1),
        ("In(pot-body, pot-body)", 2),
        ("TurnedOff(left-knob)", 2),
        ("In(pot-body, pot-body)", 3),
    ]
    .map(|(i, s)| (i.to_string(), s));
    assert_eq!(jobs, expected_jobs, "{stderr}");
    let withdrawn: Vec<u64> = all::<schema::Cancel>(&rec, "cancel")
        .into_iter()
        .filter(|c| c.reason.starts_with("withdrawn: "))
        .map(|c| c.job_id)
        .collect();
    assert_eq!(withdrawn, [2, 4], "{stderr}");
    no_shared_memory_left(&prefix("withdrawn"));
}
