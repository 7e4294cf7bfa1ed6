//! What the Foxglove channels cost the recorder: replays the bus messages of a recording
//! (`run.mcap` of a pipeline run) through [`recorder::foxglove::Viz`] and prints the time and
//! the bytes of the visualization messages it makes.
//!
//! `cargo run --release -p recorder --example viz_cost -- RUN.mcap [SCENE.toml] [ROUNDS]`

use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let file = PathBuf::from(
        args.next()
            .ok_or("usage: viz_cost RUN.mcap [SCENE] [ROUNDS]")?,
    );
    let scene_path = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml")
    });
    let rounds: usize = args.next().map(|r| r.parse()).transpose()?.unwrap_or(5);
    let scene = world::Scene::load(&scene_path)?;
    let rec = bus::record::Recording::open(&file)?;
    // Only the bus topics: the recording's own viz channels are what is being re-made.
    let msgs: Vec<_> = rec
        .messages
        .iter()
        .filter(|m| !m.topic.contains("/viz/"))
        .map(|m| {
            let topic = m
                .topic
                .splitn(3, '/')
                .nth(2)
                .unwrap_or_default()
                .to_string();
            (topic, m)
        })
        .collect();
    let mut times = Vec::new();
    let (mut frames, mut bytes) = (0usize, 0usize);
    for _ in 0..rounds {
        let mut viz = recorder::foxglove::Viz::new(&scene);
        let t = Instant::now();
        (frames, bytes) = (0, 0);
        for (topic, m) in &msgs {
            for v in viz.step(topic, &m.data, m.log_time_ns) {
                frames += 1;
                bytes += v.json.len();
            }
        }
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{} bus messages -> {frames} viz messages, {:.2} MB JSON; min {:.1} ms, median {:.1} ms over {rounds} rounds",
        msgs.len(),
        bytes as f64 / 1e6,
        1e3 * times[0],
        1e3 * times[times.len() / 2]
    );
    Ok(())
}
