//! zenoh transport on loopback: pub/sub without loss, queries, liveliness.

use std::time::Duration;

use bus::remote::{Presence, RemoteBus, RemoteConfig};
use schema::{Heartbeat, SceneImage, StateRequest, WorldState};

const WAIT: Duration = Duration::from_secs(10);

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free loopback port")
}

/// Two peers on loopback: one listens, the other connects to it.
async fn pair(pipeline: &str) -> (RemoteBus, RemoteBus) {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let a = RemoteBus::open(&RemoteConfig::new(pipeline, &[&endpoint], &[]))
        .await
        .expect("open listening peer");
    let b = RemoteBus::open(&RemoteConfig::new(pipeline, &[], &[&endpoint]))
        .await
        .expect("open connecting peer");
    (a, b)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_message_arrives_in_order_even_megabyte_ones() {
    let (a, b) = pair("zt1").await;
    let sub = b.subscriber::<SceneImage>().await.expect("subscriber");
    let publisher = a.publisher::<SceneImage>().await.expect("publisher");
    // Declarations travel asynchronously: probe until the subscriber is reachable.
    let probe = SceneImage {
        request_id: u64::MAX,
        ..SceneImage::default()
    };
    let mut reached = false;
    for _ in 0..100 {
        publisher.send(&probe).await.expect("send probe");
        if sub.recv_timeout(Duration::from_millis(100)).await.is_some() {
            reached = true;
            break;
        }
    }
    assert!(reached, "subscriber never reachable");
    while sub.recv_timeout(Duration::from_millis(200)).await.is_some() {}

    const N: u64 = 40;
    let sender = tokio::spawn(async move {
        for i in 0..N {
            let len = if i % 10 == 0 { 4 << 20 } else { 1000 };
            let msg = SceneImage {
                request_id: i,
                png: vec![(i % 256) as u8; len],
                width: 1,
                height: 1,
                annotation: String::new(),
            };
            publisher.send(&msg).await.expect("send");
        }
        publisher
    });
    let mut got = Vec::new();
    while got.len() < N as usize {
        let sample = sub.recv_timeout(WAIT).await.expect("no gap of 10 s");
        let view = sample.view().expect("view");
        let len = view.png().map(|p| p.len()).unwrap_or_default();
        got.push((view.request_id(), len));
    }
    let _publisher = sender.await.expect("sender");
    let want: Vec<(u64, usize)> = (0..N)
        .map(|i| (i, if i % 10 == 0 { 4 << 20 } else { 1000 }))
        .collect();
    assert_eq!(got, want);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_query_gets_its_reply() {
    let (a, b) = pair("zt2").await;
    let topic = a.topic("state").expect("topic");
    let queryable = a
        .queryable::<StateRequest, WorldState>(&topic)
        .await
        .expect("queryable");
    let server = tokio::spawn(async move {
        let query = queryable.recv().await.expect("a query");
        let req = query.decode().expect("decode");
        query
            .respond(&WorldState {
                request_id: req.request_id,
                ..WorldState::default()
            })
            .await
            .expect("respond");
    });
    let mut answer = None;
    for _ in 0..50 {
        match b
            .query::<StateRequest, WorldState>(
                &topic,
                &StateRequest {
                    request_id: 77,
                    ..StateRequest::default()
                },
                Duration::from_millis(500),
            )
            .await
        {
            Ok(a) => {
                answer = Some(a);
                break;
            }
            // The queryable's declaration may not have reached b yet.
            Err(bus::BusError::Timeout { .. }) => {
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert_eq!(answer.map(|a| a.request_id), Some(77));
    server.await.expect("server");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn workers_are_seen_joining_and_leaving() {
    let (a, b) = pair("zt3").await;
    let watcher = b.watch_presence().await.expect("watch");
    let token = a.announce("solver-1").await.expect("announce");
    assert_eq!(
        watcher.recv_timeout(WAIT).await,
        Some(Presence::Joined("solver-1".into()))
    );
    drop(token);
    assert_eq!(
        watcher.recv_timeout(WAIT).await,
        Some(Presence::Left("solver-1".into()))
    );
    // A peer whose session closes (as when its process dies) leaves too.
    let _token = a.announce("solver-2").await.expect("announce");
    assert_eq!(
        watcher.recv_timeout(WAIT).await,
        Some(Presence::Joined("solver-2".into()))
    );
    a.close().await.expect("close");
    assert_eq!(
        watcher.recv_timeout(WAIT).await,
        Some(Presence::Left("solver-2".into()))
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn heartbeats_use_the_same_topic_names_as_iceoryx2() {
    let (a, _b) = pair("zt4").await;
    let publisher = a.publisher::<Heartbeat>().await.expect("publisher");
    assert_eq!(publisher.topic().as_str(), "vlm-tamp/zt4/heartbeat");
    assert_eq!(
        publisher.topic(),
        &bus::TopicName::of::<Heartbeat>("zt4").expect("topic")
    );
}
