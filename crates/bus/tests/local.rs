//! iceoryx2 transport: delivery, sizes, back-pressure, waiting, request–response, cleanup.
//! Every test uses its own iceoryx2 prefix, so they run in parallel.

use std::io::BufRead;
use std::process::{Command, Stdio};
use std::time::Duration;

use bus::BusError;
use bus::local::{
    LocalBus, LocalConfig, Qos, WaitOutcome, Waiter, cleanup_dead_nodes, remove_domain,
};
use schema::{Heartbeat, Message, SceneImage, StateRequest, WorldState};

const WAIT: Duration = Duration::from_secs(10);

/// A test's own iceoryx2 prefix; removes what is left of it when the test ends (declare it
/// first so it drops after every bus and port).
struct Domain(LocalConfig);

impl Domain {
    fn new() -> Self {
        Domain(LocalConfig::unique("t"))
    }
}

impl Drop for Domain {
    fn drop(&mut self) {
        if let Err(e) = remove_domain(&self.0) {
            eprintln!("left over: {e}");
        }
    }
}

fn heartbeat(seq: u64) -> Heartbeat {
    Heartbeat {
        actor: "test".into(),
        pid: std::process::id(),
        seq,
        ..Heartbeat::default()
    }
}

fn image(len: usize, request_id: u64) -> SceneImage {
    SceneImage {
        request_id,
        png: (0..len).map(|i| (i % 253) as u8).collect(),
        width: 1024,
        height: 1024,
        annotation: "objects".into(),
    }
}

#[test]
fn a_message_arrives_and_is_read_in_place() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let bus = LocalBus::new(&config, "node").expect("bus");
    let sub = bus.subscriber::<WorldState>().expect("subscriber");
    let publisher = bus.publisher::<WorldState>().expect("publisher");
    let msg = WorldState {
        request_id: 5,
        relations: vec!["pot is on stove".into()],
        ..WorldState::default()
    };
    publisher.send(&msg).expect("send");
    let sample = sub.recv_timeout(WAIT).expect("recv").expect("a sample");
    assert_eq!(sample.view().expect("view").request_id(), 5);
    assert_eq!(sample.decode().expect("decode"), msg);
    // The bytes in shared memory are exactly the FlatBuffer a heap builder makes.
    assert_eq!(sample.bytes(), &msg.encode()[..]);
    assert!(sub.try_recv().expect("recv").is_none());
}

#[test]
fn megabyte_messages_fit_and_the_segment_grows_past_its_initial_size() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let bus = LocalBus::new(&config, "node").expect("bus");
    let topic = bus.topic("grow").expect("topic");
    // Start small on purpose: every message below needs the builder to grow.
    let qos = Qos {
        initial_bytes: 4096,
        ..Qos::of::<SceneImage>()
    };
    let sub = bus
        .subscriber_on::<SceneImage>(&topic, qos)
        .expect("subscriber");
    let publisher = bus
        .publisher_on::<SceneImage>(&topic, qos)
        .expect("publisher");
    for (i, len) in [10_000usize, 4 << 20, 100, 3 << 20].into_iter().enumerate() {
        let msg = image(len, i as u64);
        publisher.send(&msg).expect("send");
        let sample = sub.recv_timeout(WAIT).expect("recv").expect("a sample");
        let view = sample.view().expect("view");
        assert_eq!(view.request_id(), i as u64);
        assert_eq!(view.png().map(|p| p.len()), Some(len));
        assert_eq!(sample.decode().expect("decode"), msg);
        // Even after growth the sample holds exactly the FlatBuffer and nothing after it (what
        // MCAP and zenoh get). Only alignment padding may differ from a heap encoding: a reused
        // chunk is not zeroed first.
        assert_eq!(sample.bytes().len(), msg.encode().len(), "message {i}");
    }
}

#[test]
fn a_slow_subscriber_loses_nothing() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let qos = Qos {
        subscriber_buffer: 2,
        ..Qos::of::<Heartbeat>()
    };
    const N: u64 = 300;
    let bus = LocalBus::new(&config, "reader").expect("bus");
    let topic = bus.topic("slow").expect("topic");
    let sub = bus
        .subscriber_on::<Heartbeat>(&topic, qos)
        .expect("subscriber");
    let writer_config = config.clone();
    let writer_topic = topic.clone();
    let (connected_tx, connected_rx) = std::sync::mpsc::channel::<()>();
    // Ports are not Send: the writer thread makes its own node and publisher.
    let writer = std::thread::spawn(move || -> Result<(), BusError> {
        let bus = LocalBus::new(&writer_config, "writer")?;
        let publisher = bus.publisher_on::<Heartbeat>(&writer_topic, qos)?;
        publisher.send(&heartbeat(0))?;
        // Once the reader has received, it is connected and back-pressure applies.
        let _ = connected_rx.recv();
        for seq in 1..N {
            publisher.send(&heartbeat(seq))?;
        }
        Ok(())
    });
    let mut seen = Vec::new();
    while seen.len() < N as usize {
        let sample = sub
            .recv_timeout(WAIT)
            .expect("recv")
            .expect("no gap of 10 s");
        seen.push(sample.decode().expect("decode").seq);
        if seen.len() == 1 {
            connected_tx.send(()).expect("writer waits");
        }
        if seen.len() % 50 == 0 {
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    writer.join().expect("writer thread").expect("writer");
    assert_eq!(seen, (0..N).collect::<Vec<_>>());
}

#[test]
fn a_subscriber_not_yet_connected_never_loses_a_message_silently() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let bus = LocalBus::new(&config, "node").expect("bus");
    let topic = bus.topic("early").expect("topic");
    let qos = Qos {
        subscriber_buffer: 2,
        ..Qos::of::<Heartbeat>()
    };
    // The subscriber exists before the publisher and does not receive in between.
    let sub = bus
        .subscriber_on::<Heartbeat>(&topic, qos)
        .expect("subscriber");
    let publisher = bus
        .publisher_on::<Heartbeat>(&topic, qos)
        .expect("publisher");
    assert_eq!(publisher.subscribers(), 1);
    publisher.send(&heartbeat(0)).expect("queued");
    publisher.send(&heartbeat(1)).expect("queued");
    let err = publisher
        .send(&heartbeat(2))
        .expect_err("buffer full, not connected");
    assert!(
        matches!(
            err,
            BusError::NotDelivered {
                delivered: 0,
                subscribers: 1,
                ..
            }
        ),
        "{err}"
    );
    let got: Vec<u64> = std::iter::from_fn(|| sub.try_recv().expect("recv"))
        .map(|s| s.decode().expect("decode").seq)
        .collect();
    assert_eq!(got, vec![0, 1]);
}

#[test]
fn a_waiter_tells_which_subscriber_is_ready() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let bus = LocalBus::new(&config, "node").expect("bus");
    let beats = bus.subscriber::<Heartbeat>().expect("subscriber");
    let states = bus.subscriber::<WorldState>().expect("subscriber");
    let beat_pub = bus.publisher::<Heartbeat>().expect("publisher");
    let state_pub = bus.publisher::<WorldState>().expect("publisher");

    let waiter = Waiter::new().expect("waiter");
    let a = waiter.attach(&beats).expect("attach");
    let b = waiter.attach(&states).expect("attach");
    // New publishers wake their subscribers once (so they connect); take those wake-ups.
    beats.drain_events().expect("drain");
    states.drain_events().expect("drain");
    assert_eq!(
        waiter
            .wait(Duration::from_millis(20), |_| {})
            .expect("wait"),
        WaitOutcome::TimedOut
    );

    state_pub.send(&WorldState::default()).expect("send");
    let (mut saw_a, mut saw_b) = (false, false);
    let outcome = waiter
        .wait(WAIT, |ready| {
            saw_a |= ready.is(&a);
            saw_b |= ready.is(&b);
        })
        .expect("wait");
    assert_eq!(outcome, WaitOutcome::Events);
    assert!(saw_b && !saw_a);
    states.drain_events().expect("drain");
    assert!(states.try_recv().expect("recv").is_some());

    beat_pub.send(&heartbeat(1)).expect("send");
    let mut saw = (false, false);
    waiter
        .wait(WAIT, |ready| saw = (ready.is(&a), ready.is(&b)))
        .expect("wait");
    assert_eq!(saw, (true, false));
}

#[test]
fn a_request_gets_its_answer() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let server_config = config.clone();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
    let server = std::thread::spawn(move || -> Result<u32, BusError> {
        let bus = LocalBus::new(&server_config, "scene")?;
        let topic = bus.topic("state")?;
        let server = bus.server::<StateRequest, WorldState>(&topic)?;
        let _ = ready_tx.send(());
        let mut answered = 0;
        while answered < 3 {
            if let Some(request) = server.recv_timeout(WAIT)? {
                let req = request.decode()?;
                // The last answer is larger than the 1 MiB a WorldState sample starts with.
                let mut relations = vec![req.annotation];
                if req.request_id == 3 {
                    relations.push("x".repeat(3 << 20));
                }
                request.respond(&WorldState {
                    request_id: req.request_id,
                    relations,
                    ..WorldState::default()
                })?;
                answered += 1;
            }
        }
        // Keep the server port until the client has read the last answer: a response in a
        // segment the client has not mapped yet is gone once its server port is dropped.
        let _ = done_rx.recv();
        Ok(answered)
    });
    ready_rx.recv().expect("server up");
    let bus = LocalBus::new(&config, "manager").expect("bus");
    let topic = bus.topic("state").expect("topic");
    let client = bus
        .client::<StateRequest, WorldState>(&topic)
        .expect("client");
    let mut server = Some(server);
    for id in 1..=3u64 {
        let answer = client
            .request(
                &StateRequest {
                    request_id: id,
                    with_image: false,
                    annotation: format!("set-{id}"),
                },
                WAIT,
            )
            .unwrap_or_else(|e| {
                let server = server.take().map(|s| s.join().map_err(|_| "panicked"));
                panic!("request {id}: {e}; server: {server:?}")
            });
        assert_eq!(answer.request_id, id);
        assert_eq!(answer.relations[0], format!("set-{id}"));
        let big = answer.relations.get(1).map(String::len);
        assert_eq!(big, (id == 3).then_some(3 << 20));
    }
    done_tx.send(()).expect("server waits");
    let server = server.take().expect("joined only here");
    assert_eq!(server.join().expect("server thread").expect("server"), 3);
}

#[test]
fn a_request_without_server_times_out_with_a_clear_error() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let bus = LocalBus::new(&config, "manager").expect("bus");
    let topic = bus.topic("state").expect("topic");
    let client = bus
        .client::<StateRequest, WorldState>(&topic)
        .expect("client");
    let err = client
        .request(&StateRequest::default(), Duration::from_millis(30))
        .expect_err("nobody answers");
    assert!(matches!(err, BusError::Timeout { .. }), "{err}");
    assert!(err.to_string().contains("vlm-tamp/t/state"), "{err}");
}

/// Run as a child process by `nodes_of_killed_processes_are_cleaned_up`: holds a node and a
/// publisher until killed. Without the environment variable it does nothing.
#[test]
fn child_holds_a_node_until_killed() {
    let Ok(prefix) = std::env::var("BUS_TEST_CHILD_PREFIX") else {
        return;
    };
    let config = LocalConfig::new("t").with_prefix(&prefix);
    let bus = LocalBus::new(&config, "doomed").expect("bus");
    let publisher = bus.publisher::<Heartbeat>().expect("publisher");
    publisher.send(&heartbeat(0)).expect("send");
    println!("CHILD-READY");
    std::thread::sleep(Duration::from_secs(60));
}

#[test]
fn nodes_of_killed_processes_are_cleaned_up() {
    let domain = Domain::new();
    let config = domain.0.clone();
    let mut child = Command::new(std::env::current_exe().expect("test binary"))
        .args(["--exact", "child_holds_a_node_until_killed", "--nocapture"])
        .env("BUS_TEST_CHILD_PREFIX", &config.prefix)
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn child");
    let stdout = child.stdout.take().expect("piped");
    let ready = std::io::BufReader::new(stdout)
        .lines()
        .map_while(Result::ok)
        .any(|l| l.contains("CHILD-READY"));
    assert!(ready, "child never got ready");
    child.kill().expect("SIGKILL");
    child.wait().expect("reap");

    let report = cleanup_dead_nodes(&config).expect("cleanup");
    assert_eq!(report.removed, 1, "{report:?}");
    assert_eq!(cleanup_dead_nodes(&config).expect("cleanup").removed, 0);

    // The topic works again for a new run under the same prefix.
    let bus = LocalBus::new(&config, "again").expect("bus");
    let sub = bus.subscriber::<Heartbeat>().expect("subscriber");
    let publisher = bus.publisher::<Heartbeat>().expect("publisher");
    publisher.send(&heartbeat(9)).expect("send");
    let got = sub.recv_timeout(WAIT).expect("recv").expect("sample");
    assert_eq!(got.decode().expect("decode").seq, 9);
}

#[test]
fn a_smaller_message_in_a_recycled_chunk_arrives_exactly_as_built() {
    // FlatBuffers' builder assumes a zeroed buffer; recycled chunks hold older messages. Sizes
    // go up and down so that smaller messages land in chunks a bigger one dirtied.
    let domain = Domain::new();
    let bus = LocalBus::new(&domain.0, "recycle").expect("bus");
    let sub = bus.subscriber::<schema::Subproblem>().expect("subscriber");
    let publ = bus.publisher::<schema::Subproblem>().expect("publisher");
    for (i, n) in [10usize, 30, 5, 40, 2, 25, 1].into_iter().enumerate() {
        let job = schema::Subproblem {
            job_id: i as u64,
            objects: (0..n).map(|k| format!("object-{k}")).collect(),
            item: "x".repeat(i * 7 + 1),
            ..Default::default()
        };
        publ.send(&job).expect("send");
        let got = sub.recv_timeout(WAIT).expect("receive").expect("a message");
        assert_eq!(got.bytes(), job.encode().as_slice(), "message {i} differs");
        assert_eq!(got.decode().expect("decodes"), job);
    }
}

#[test]
fn requests_and_responses_in_recycled_chunks_arrive_exactly_as_built() {
    // The request–response twin of the test above: client and server recycle their chunks too.
    let domain = Domain::new();
    let config = domain.0.clone();
    let sizes = [10usize, 30, 5, 40, 2, 25, 1];
    let job = |i: usize, n: usize| schema::Subproblem {
        job_id: i as u64,
        objects: (0..n).map(|k| format!("object-{k}")).collect(),
        item: "x".repeat(i * 7 + 1),
        ..Default::default()
    };
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
    let server_config = config.clone();
    let server = std::thread::spawn(move || -> Result<Vec<usize>, String> {
        let bus = LocalBus::new(&server_config, "solver").map_err(|e| e.to_string())?;
        let topic = bus.topic("jobs").map_err(|e| e.to_string())?;
        let server = bus
            .server::<schema::Subproblem, schema::Subproblem>(&topic)
            .map_err(|e| e.to_string())?;
        let _ = ready_tx.send(());
        let mut corrupt = Vec::new();
        for (i, n) in sizes.into_iter().enumerate() {
            let request = server
                .recv_timeout(WAIT)
                .map_err(|e| e.to_string())?
                .ok_or_else(|| format!("request {i} never came"))?;
            if request.bytes() != job(i, n).encode().as_slice() {
                corrupt.push(i);
            }
            // The answer shrinks where the request grows, so both sides recycle dirty chunks.
            request
                .respond(&job(i, 41 - n))
                .map_err(|e| e.to_string())?;
        }
        let _ = done_rx.recv();
        Ok(corrupt)
    });
    ready_rx.recv().expect("server up");
    let bus = LocalBus::new(&config, "manager").expect("bus");
    let topic = bus.topic("jobs").expect("topic");
    let client = bus
        .client::<schema::Subproblem, schema::Subproblem>(&topic)
        .expect("client");
    for (i, n) in sizes.into_iter().enumerate() {
        let bytes = client
            .request_with(&job(i, n), WAIT, |b| Ok(b.to_vec()))
            .expect("an answer");
        assert_eq!(bytes, job(i, 41 - n).encode(), "response {i} differs");
    }
    done_tx.send(()).expect("server waits");
    let corrupt = server.join().expect("server thread").expect("server");
    assert!(
        corrupt.is_empty(),
        "requests that arrived corrupt: {corrupt:?}"
    );
}

#[test]
fn nodes_opening_the_same_services_at_once_all_succeed() {
    // Actors start together and open the same services; iceoryx2 can see a service another
    // node is still setting up as corrupted. Threads with their own nodes race the same way.
    for round in 0..6 {
        let domain = Domain::new();
        let config = domain.0.clone();
        let start = std::sync::Arc::new(std::sync::Barrier::new(6));
        let threads: Vec<_> = (0..6)
            .map(|i| {
                let (config, start) = (config.clone(), start.clone());
                std::thread::spawn(move || -> Result<(), BusError> {
                    let bus = LocalBus::new(&config, &format!("n{i}"))?;
                    start.wait();
                    let _a = bus.subscriber::<WorldState>()?;
                    let _b = bus.publisher::<Heartbeat>()?;
                    let _c = bus.subscriber::<StateRequest>()?;
                    let _d = bus.publisher::<WorldState>()?;
                    let _e = bus.subscriber::<SceneImage>()?;
                    Ok(())
                })
            })
            .collect();
        for (i, t) in threads.into_iter().enumerate() {
            let r = t.join().expect("thread");
            assert!(r.is_ok(), "round {round}, node {i}: {r:?}");
        }
    }
}
