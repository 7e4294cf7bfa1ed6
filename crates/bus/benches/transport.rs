//! Latency (p50, p99) and throughput of the two transports for 1 KB and 4 MB messages.
//!
//! `cargo bench -p bus --bench transport` (add `-- --quick` for fewer rounds). A custom
//! harness rather than criterion: the numbers wanted are percentiles of one-way latency, taken
//! as half of a ping-pong round trip between two threads (iceoryx2: each thread owns its node
//! and ports; zenoh: two sessions over TCP loopback in one process).
//!
//! Messages are `SceneImage`s whose PNG field has the given size, built straight into the
//! loaned sample (iceoryx2) or a heap buffer (zenoh), and opened in place on receipt.

use std::time::{Duration, Instant};

use bus::local::{LocalBus, LocalConfig, Qos};
use bus::remote::{RemoteBus, RemoteConfig};
use schema::{Message, SceneImage};

const WAIT: Duration = Duration::from_secs(10);

fn image(len: usize, id: u64) -> SceneImage {
    SceneImage {
        request_id: id,
        png: vec![0xa5; len],
        width: 1,
        height: 1,
        annotation: String::new(),
    }
}

struct Stats {
    p50_us: f64,
    p99_us: f64,
}

fn stats(mut one_way: Vec<Duration>) -> Stats {
    one_way.sort_unstable();
    let at = |q: f64| {
        let i = ((one_way.len() as f64 - 1.0) * q).round() as usize;
        one_way[i].as_secs_f64() * 1e6
    };
    Stats {
        p50_us: at(0.50),
        p99_us: at(0.99),
    }
}

fn qos(len: usize) -> Qos {
    Qos {
        initial_bytes: len + 4096,
        subscriber_buffer: 16,
        block_timeout: WAIT,
    }
}

/// Ping-pong over iceoryx2; `spin` replaces the event wait by `try_recv` in a loop (raw
/// transport latency, as iceoryx2 publishes it) instead of the event-driven path actors use.
fn iceoryx2_latency(len: usize, rounds: usize, spin: bool) -> Stats {
    let config = LocalConfig::unique("bench");
    let echo_config = config.clone();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let echo = std::thread::spawn(move || {
        let bus = LocalBus::new(&echo_config, "echo").expect("bus");
        let ping = bus
            .subscriber_on::<SceneImage>(&bus.topic("ping").expect("topic"), qos(len))
            .expect("sub");
        let pong = bus
            .publisher_on::<SceneImage>(&bus.topic("pong").expect("topic"), qos(len))
            .expect("pub");
        ready_tx.send(()).expect("ready");
        for _ in 0..rounds + 1 {
            let sample = if spin {
                loop {
                    if let Some(s) = ping.try_recv().expect("recv") {
                        break s;
                    }
                }
            } else {
                ping.recv_timeout(WAIT).expect("recv").expect("ping")
            };
            let id = sample.view().expect("view").request_id();
            pong.send(&image(len, id)).expect("pong");
        }
    });
    ready_rx.recv().expect("echo up");
    let bus = LocalBus::new(&config, "pinger").expect("bus");
    let pong = bus
        .subscriber_on::<SceneImage>(&bus.topic("pong").expect("topic"), qos(len))
        .expect("sub");
    let ping = bus
        .publisher_on::<SceneImage>(&bus.topic("ping").expect("topic"), qos(len))
        .expect("pub");
    // Let the echo thread connect to this new publisher before timing starts.
    std::thread::sleep(Duration::from_millis(50));
    let mut one_way = Vec::with_capacity(rounds);
    let msg = image(len, 0);
    for round in 0..=rounds {
        let start = Instant::now();
        ping.send(&msg).expect("ping");
        let sample = if spin {
            loop {
                if let Some(s) = pong.try_recv().expect("recv") {
                    break s;
                }
            }
        } else {
            pong.recv_timeout(WAIT).expect("recv").expect("pong")
        };
        assert!(sample.view().is_ok());
        if round > 0 {
            one_way.push(start.elapsed() / 2);
        }
    }
    echo.join().expect("echo");
    drop((ping, pong, bus));
    let _ = bus::local::remove_domain(&config);
    stats(one_way)
}

/// Messages per second one way, the subscriber reading each in place.
fn iceoryx2_throughput(len: usize, count: usize) -> f64 {
    let config = LocalConfig::unique("bench");
    let reader_config = config.clone();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let bus = LocalBus::new(&reader_config, "reader").expect("bus");
        let sub = bus
            .subscriber_on::<SceneImage>(&bus.topic("tp").expect("topic"), qos(len))
            .expect("sub");
        ready_tx.send(()).expect("ready");
        let mut n = 0;
        while n < count + 1 {
            let s = sub.recv_timeout(WAIT).expect("recv").expect("sample");
            assert!(s.view().is_ok());
            n += 1;
            while let Some(s) = sub.try_recv().expect("recv") {
                assert!(s.view().is_ok());
                n += 1;
            }
        }
    });
    ready_rx.recv().expect("reader up");
    let bus = LocalBus::new(&config, "writer").expect("bus");
    let publisher = bus
        .publisher_on::<SceneImage>(&bus.topic("tp").expect("topic"), qos(len))
        .expect("pub");
    std::thread::sleep(Duration::from_millis(50));
    let msg = image(len, 0);
    publisher.send(&msg).expect("first");
    let start = Instant::now();
    for _ in 0..count {
        publisher.send(&msg).expect("send");
    }
    reader.join().expect("reader");
    let rate = count as f64 / start.elapsed().as_secs_f64();
    drop((publisher, bus));
    let _ = bus::local::remove_domain(&config);
    rate
}

async fn zenoh_pair(tag: &str) -> (RemoteBus, RemoteBus) {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("port");
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let a = RemoteBus::open(&RemoteConfig::new(tag, &[&endpoint], &[]))
        .await
        .expect("open");
    let b = RemoteBus::open(&RemoteConfig::new(tag, &[], &[&endpoint]))
        .await
        .expect("open");
    (a, b)
}

async fn zenoh_latency(len: usize, rounds: usize) -> Stats {
    let (a, b) = zenoh_pair("zbench").await;
    let ping_pub = a
        .publisher_on::<SceneImage>(&a.topic("ping").expect("t"))
        .await
        .expect("pub");
    let pong_sub = a
        .subscriber_on::<SceneImage>("vlm-tamp/zbench/pong")
        .await
        .expect("sub");
    let ping_sub = b
        .subscriber_on::<SceneImage>("vlm-tamp/zbench/ping")
        .await
        .expect("sub");
    let pong_pub = b
        .publisher_on::<SceneImage>(&b.topic("pong").expect("t"))
        .await
        .expect("pub");
    let echo = tokio::spawn(async move {
        while let Some(s) = ping_sub.recv().await {
            let id = s.view().expect("view").request_id();
            pong_pub.send(&image(len, id)).await.expect("pong");
            if id == u64::MAX {
                break;
            }
        }
    });
    // Wait until the path works both ways.
    loop {
        ping_pub.send(&image(1, 0)).await.expect("probe");
        if pong_sub
            .recv_timeout(Duration::from_millis(100))
            .await
            .is_some()
        {
            break;
        }
    }
    while pong_sub
        .recv_timeout(Duration::from_millis(100))
        .await
        .is_some()
    {}
    let msg = image(len, 1);
    let mut one_way = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let start = Instant::now();
        ping_pub.send(&msg).await.expect("ping");
        let s = pong_sub.recv_timeout(WAIT).await.expect("pong");
        assert!(s.view().is_ok());
        one_way.push(start.elapsed() / 2);
    }
    ping_pub.send(&image(1, u64::MAX)).await.expect("stop");
    echo.await.expect("echo");
    stats(one_way)
}

async fn zenoh_throughput(len: usize, count: usize) -> f64 {
    let (a, b) = zenoh_pair("ztp").await;
    let publisher = a
        .publisher_on::<SceneImage>(&a.topic("tp").expect("t"))
        .await
        .expect("pub");
    let sub = b
        .subscriber_on::<SceneImage>("vlm-tamp/ztp/tp")
        .await
        .expect("sub");
    loop {
        publisher.send(&image(1, 0)).await.expect("probe");
        if sub.recv_timeout(Duration::from_millis(100)).await.is_some() {
            break;
        }
    }
    while sub.recv_timeout(Duration::from_millis(100)).await.is_some() {}
    let reader = tokio::spawn(async move {
        for _ in 0..count {
            let s = sub.recv_timeout(WAIT).await.expect("sample");
            assert!(s.view().is_ok());
        }
    });
    let msg = image(len, 1);
    let start = Instant::now();
    for _ in 0..count {
        publisher.send(&msg).await.expect("send");
    }
    reader.await.expect("reader");
    count as f64 / start.elapsed().as_secs_f64()
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let scale = if quick { 10 } else { 1 };
    let sizes = [
        (1000usize, "1 KB", 20_000 / scale),
        (4 << 20, "4 MB", 300 / scale),
    ];
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("tokio runtime");
    println!(
        "| transport | size | p50 one-way (µs) | p99 one-way (µs) | throughput (msg/s) | throughput (MB/s) |"
    );
    println!("|---|---|---|---|---|---|");
    for (len, label, rounds) in sizes {
        let wire = image(len, 0).encode().len();
        let mb = |rate: f64| rate * wire as f64 / 1e6;
        let ev = iceoryx2_latency(len, rounds, false);
        let tp = iceoryx2_throughput(len, rounds);
        println!(
            "| iceoryx2 (event wait) | {label} | {:.2} | {:.2} | {tp:.0} | {:.0} |",
            ev.p50_us,
            ev.p99_us,
            mb(tp)
        );
        let spin = iceoryx2_latency(len, rounds, true);
        println!(
            "| iceoryx2 (spin, raw) | {label} | {:.2} | {:.2} | - | - |",
            spin.p50_us, spin.p99_us
        );
        let zl = runtime.block_on(zenoh_latency(len, rounds));
        let zt = runtime.block_on(zenoh_throughput(len, rounds));
        println!(
            "| zenoh tcp loopback | {label} | {:.2} | {:.2} | {zt:.0} | {:.0} |",
            zl.p50_us,
            zl.p99_us,
            mb(zt)
        );
    }
}
