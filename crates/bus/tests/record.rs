//! MCAP recording: round trip, recovery of cut-off files, a writer killed mid-run.

use std::io::BufRead;
use std::path::Path;
use std::process::{Command, Stdio};

use bus::TopicName;
use bus::record::{Recorder, Recording};
use schema::{Heartbeat, Message, MessageInfo, Plan, PlanItem, WorldState};

fn beat(seq: u64) -> Vec<u8> {
    Heartbeat {
        actor: "recorder-test".into(),
        pid: 1,
        seq,
        ..Heartbeat::default()
    }
    .encode()
}

fn topic(t: &str) -> TopicName {
    TopicName::new("rec", t).expect("topic")
}

/// Writes `n` heartbeats and `n / 10` plans, finishing the file only if `finish`.
fn write_recording(path: &Path, n: u64, finish: bool) {
    let mut rec = Recorder::create(path).expect("create");
    let beats = rec
        .channel(&topic("heartbeat"), MessageInfo::of::<Heartbeat>())
        .expect("channel");
    for seq in 0..n {
        rec.write(beats, &beat(seq)).expect("write");
        if seq % 10 == 0 {
            let plan = Plan {
                query_id: seq,
                mode: schema::Mode::Subgoals,
                items: vec![PlanItem {
                    name: "On".into(),
                    args: vec!["a".into(), "b".into()],
                    negated: false,
                }],
                answers: vec![],
                exchanges: vec![],
                rejected: vec![],
                status: "ok".into(),
                detail: String::new(),
                vlm_s: 0.0,
            };
            rec.record::<Plan>(&topic("plan"), &plan.encode())
                .expect("record");
        }
    }
    if finish {
        rec.finish().expect("finish");
    } else {
        // A crash: no summary, no footer. Every message was flushed when written.
        std::mem::forget(rec);
    }
}

#[test]
fn a_finished_recording_reads_back_in_order_with_schemas() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    write_recording(&path, 50, true);
    let rec = Recording::open(&path).expect("open");
    assert_eq!(rec.incomplete, None);
    assert_eq!(rec.messages.len(), 55);
    let beats: Vec<u64> = rec
        .messages
        .iter()
        .filter(|m| m.topic == "vlm-tamp/rec/heartbeat")
        .map(|m| {
            assert_eq!(m.schema, "vlm_tamp.Heartbeat");
            Heartbeat::decode(&m.data).expect("decode").seq
        })
        .collect();
    assert_eq!(beats, (0..50).collect::<Vec<_>>());
    assert!(
        rec.messages
            .windows(2)
            .all(|w| w[0].log_time_ns <= w[1].log_time_ns)
    );
    let summary = rec.summary();
    assert_eq!(summary.messages, 55);
    let counts: Vec<(&str, &str, usize)> = summary
        .topics
        .iter()
        .map(|t| (t.topic.as_str(), t.schema.as_str(), t.count))
        .collect();
    assert_eq!(
        counts,
        vec![
            ("vlm-tamp/rec/heartbeat", "vlm_tamp.Heartbeat", 50),
            ("vlm-tamp/rec/plan", "vlm_tamp.Plan", 5)
        ]
    );

    // The schema stored is the message's binary schema, encoding "flatbuffer" (for Foxglove).
    let bytes = std::fs::read(&path).expect("read");
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("present");
    let schema = summary
        .schemas
        .values()
        .find(|s| s.name == "vlm_tamp.Plan")
        .expect("plan schema");
    assert_eq!(schema.encoding, "flatbuffer");
    assert_eq!(&schema.data[..], Plan::BFBS);
}

#[test]
fn a_recording_cut_anywhere_yields_its_complete_prefix() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    write_recording(&path, 30, false);
    let whole = std::fs::read(&path).expect("read");
    let full = Recording::from_bytes(&whole, &path).expect("read unfinished file");
    assert_eq!(full.messages.len(), 33);
    assert!(full.incomplete.is_some());
    let mut last = 0;
    // Every cut from just past the header to the end: never an error, never a panic, and the
    // messages read are a prefix of the whole that only grows with the cut.
    for cut in (40..whole.len()).step_by(7) {
        let part = Recording::from_bytes(&whole[..cut], &path).expect("recovers");
        assert!(part.incomplete.is_some());
        assert!(part.messages.len() >= last, "cut {cut}");
        assert_eq!(part.messages[..], full.messages[..part.messages.len()]);
        last = part.messages.len();
    }
    assert!(last >= 32);
}

#[test]
fn a_file_that_is_not_mcap_is_refused_with_its_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("notes.txt");
    std::fs::write(&path, b"hello, this is no recording").expect("write");
    let err = Recording::open(&path).expect_err("not mcap");
    assert!(err.to_string().contains("notes.txt"), "{err}");
}

#[test]
fn one_topic_cannot_carry_two_message_types() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut rec = Recorder::create(&dir.path().join("x.mcap")).expect("create");
    rec.channel(&topic("state"), MessageInfo::of::<WorldState>())
        .expect("first");
    let err = rec
        .channel(&topic("state"), MessageInfo::of::<Plan>())
        .expect_err("second type");
    assert!(err.to_string().contains("vlm_tamp.WorldState"), "{err}");
}

/// Run as a child by `a_writer_killed_mid_run_leaves_a_readable_file`: records until killed.
#[test]
fn child_records_until_killed() {
    let Ok(path) = std::env::var("BUS_TEST_RECORD_PATH") else {
        return;
    };
    let mut rec = Recorder::create(Path::new(&path)).expect("create");
    let beats = rec
        .channel(&topic("heartbeat"), MessageInfo::of::<Heartbeat>())
        .expect("channel");
    for seq in 0.. {
        rec.write(beats, &beat(seq)).expect("write");
        if seq == 200 {
            println!("CHILD-WROTE-200");
        }
    }
}

#[test]
fn a_writer_killed_mid_run_leaves_a_readable_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("killed.mcap");
    let mut child = Command::new(std::env::current_exe().expect("test binary"))
        .args(["--exact", "child_records_until_killed", "--nocapture"])
        .env("BUS_TEST_RECORD_PATH", &path)
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn");
    let stdout = child.stdout.take().expect("piped");
    let wrote = std::io::BufReader::new(stdout)
        .lines()
        .map_while(Result::ok)
        .any(|l| l.contains("CHILD-WROTE-200"));
    assert!(wrote, "child did not get going");
    child.kill().expect("SIGKILL");
    child.wait().expect("reap");

    let rec = Recording::open(&path).expect("readable after kill");
    assert!(rec.incomplete.is_some());
    assert!(rec.messages.len() > 200, "{}", rec.messages.len());
    for (i, m) in rec.messages.iter().enumerate() {
        assert_eq!(Heartbeat::decode(&m.data).expect("decode").seq, i as u64);
    }
}
