//! What the pipeline tests share: running `vlm-tamp`, the two episodes, comparing reports,
//! checking that no shared memory is left.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use bus::record::Recording;

/// The episode a test plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Episode {
    /// "make chicken soup" on obstacles-dual (the defaults of `vlm-tamp run`), seed 0.
    Whole,
    /// "get the chicken" from tests/data/short-recipes.toml on easy-dual: one subgoal.
    Short,
    /// "put the pot in itself" from the same file: a subgoal the symbolic check rejects first.
    Unreachable,
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `vlm-tamp run` of the episode into `out`, with `--json`, without images.
pub fn episode_args(ep: Episode, out: &Path) -> Vec<String> {
    let mut v: Vec<String> = ["run", "--seed", "0", "--no-images", "--json"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let goal = match ep {
        Episode::Whole => None,
        Episode::Short => Some("get the chicken"),
        Episode::Unreachable => Some("put the pot in itself"),
    };
    if let Some(goal) = goal {
        v.extend(
            [
                "--variant",
                "easy-dual",
                "--goal",
                goal,
                "--recipes",
                "tests/data/short-recipes.toml",
            ]
            .map(String::from),
        );
    }
    v.extend(["--out".to_string(), out.display().to_string()]);
    v
}

pub fn vlm_tamp(args: &[String], env: &[(&str, String)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vlm-tamp"));
    c.current_dir(root()).args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run vlm-tamp")
}

/// A run's own iceoryx2 prefix.
pub fn prefix(tag: &str) -> String {
    format!("vt{}{tag}_", std::process::id())
}

/// The report without its timings (which differ run to run).
pub fn untimed(mut v: serde_json::Value) -> serde_json::Value {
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

/// The untimed report.json of a run folder.
pub fn report(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("report.json")).expect("report.json");
    untimed(serde_json::from_str(&text).expect("report.json is JSON"))
}

/// The report without the VLM's name and stand-in label (a replay's are its own).
pub fn without_vlm(mut v: serde_json::Value) -> serde_json::Value {
    if let Some(m) = v.as_object_mut() {
        m.remove("vlm");
        m.remove("vlm_stand_in");
    }
    v
}

/// Runs `vlm-tamp run` with `extra` flags and returns the run folder and the output; panics
/// with the run's stderr if it failed.
pub fn run_ok(dir: &Path, name: &str, ep: Episode, extra: &[String]) -> (PathBuf, Output) {
    run_with_env(dir, name, ep, extra, &[])
}

/// [`run_ok`] with environment variables.
pub fn run_with_env(
    dir: &Path,
    name: &str,
    ep: Episode,
    extra: &[String],
    env: &[(&str, String)],
) -> (PathBuf, Output) {
    let out = dir.join(name);
    let mut args = episode_args(ep, &out);
    args.extend(extra.iter().cloned());
    let o = vlm_tamp(&args, env);
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    (out, o)
}

/// `--workers N --iox-prefix <own>` for a pipeline run named `name`.
pub fn pipeline_flags(name: &str, workers: u32) -> Vec<String> {
    vec![
        "--workers".into(),
        workers.to_string(),
        "--iox-prefix".into(),
        prefix(name),
    ]
}

/// The in-process report of an episode, computed once per test binary (tests share it).
pub fn in_process(ep: Episode) -> &'static serde_json::Value {
    static WHOLE: OnceLock<serde_json::Value> = OnceLock::new();
    static SHORT: OnceLock<serde_json::Value> = OnceLock::new();
    static UNREACHABLE: OnceLock<serde_json::Value> = OnceLock::new();
    let cell = match ep {
        Episode::Whole => &WHOLE,
        Episode::Short => &SHORT,
        Episode::Unreachable => &UNREACHABLE,
    };
    cell.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let (out, _) = run_ok(dir.path(), "in-process", ep, &["--in-process".into()]);
        report(&out)
    })
}

/// The report of the whole episode through the local pipeline with two workers, computed once.
/// A two-slot portfolio is its own reference: its result equals the one-worker (in-process)
/// episode only while every attempt's slot 0 succeeds (a failed attempt reports the collided
/// objects of both slots, and slot 1 may succeed where slot 0 failed).
pub fn two_workers_local() -> &'static serde_json::Value {
    static TWO: OnceLock<serde_json::Value> = OnceLock::new();
    TWO.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let (out, _) = run_ok(dir.path(), "two", Episode::Whole, &pipeline_flags("two", 2));
        no_shared_memory_left(&prefix("two"));
        report(&out)
    })
}

/// Asserts that no iceoryx2 file of `prefix` is left in shared memory or iceoryx2's folder.
pub fn no_shared_memory_left(prefix: &str) {
    for dir in [
        "/dev/shm",
        "/tmp/iceoryx2",
        "/tmp/iceoryx2/nodes",
        "/tmp/iceoryx2/services",
        "/dev/shm/iceoryx2/nodes",
        "/dev/shm/iceoryx2/services",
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

/// Messages per topic of a recording, by the topic's last segments (`vlm-tamp/<run id>/` cut:
/// run ids differ between runs).
pub fn counts(rec: &Recording) -> BTreeMap<String, usize> {
    rec.summary()
        .topics
        .into_iter()
        .map(|t| {
            let topic = t
                .topic
                .splitn(3, '/')
                .nth(2)
                .unwrap_or_default()
                .to_string();
            (topic, t.count)
        })
        .collect()
}

/// Every message of `topic` in a recording, decoded, in order.
pub fn all<M: schema::Message>(rec: &Recording, topic: &str) -> Vec<M> {
    rec.messages
        .iter()
        .filter(|m| m.topic.ends_with(&format!("/{topic}")))
        .map(|m| M::decode(&m.data).expect("a recorded message decodes"))
        .collect()
}

/// The last message of `topic` in a recording, decoded.
pub fn last<M: schema::Message>(rec: &Recording, topic: &str) -> Option<M> {
    rec.messages
        .iter()
        .rev()
        .find(|m| m.topic.ends_with(&format!("/{topic}")))
        .map(|m| M::decode(&m.data).expect("a recorded message decodes"))
}

/// The slowest TAMP call of a run (from its timed report.json), for failure messages: a call
/// near the solver's 20 s wall-clock limit makes the result depend on the machine's load.
pub fn slowest_call(out: &Path) -> String {
    let Ok(text) = std::fs::read_to_string(out.join("report.json")) else {
        return "no report.json".into();
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return "report.json is not JSON".into();
    };
    let slowest = v["subproblem_log"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|s| Some((s["planning_s"].as_f64()?, s["item"].to_string())))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match slowest {
        Some((t, item)) => format!("slowest TAMP call of this run: {item}, {t:.2} s"),
        None => "no TAMP call".into(),
    }
}

/// What of a whole episode's report does not depend on the machine's load today: the items
/// the VLM gave, each one's outcome, and the counts. Which skeleton solves an item (so its
/// actions, attempts and skeletons) still does: the solver gives optimal top-k a 2 s wall-clock
/// slice per round before a greedy search supplies the skeleton
/// (`tamp::Settings::optimal_skeleton_time`), and under load the slice ends sooner. Seen on
/// 2026-12-16 at load 9: three runs of the same pipeline differed only there (salt and pepper
/// items, 1 against 2 skeletons), every call under 5 s, far from the 20 s time limit. The short
/// episode is still compared whole.
pub fn plan_level(v: &serde_json::Value) -> serde_json::Value {
    let items: Vec<serde_json::Value> = v["subproblem_log"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|s| serde_json::json!([s["item"], s["outcome"]]))
        .collect();
    serde_json::json!({
        "goal": v["goal"], "mode": v["mode"], "success": v["success"],
        "completion": v["completion"], "subproblems": v["subproblems"], "solved": v["solved"],
        "queries": v["queries"], "reprompts": v["reprompts"], "items": items,
    })
}
