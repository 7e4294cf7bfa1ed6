//! `vlm-tamp replay FILE [--rate R]`: republishes a recording onto the local bus (iceoryx2),
//! each message on its topic under the given run id, in log-time order and at the recorded
//! pace scaled by `--rate` (0: as fast as the subscribers take them).
//!
//! To re-run an episode with the recorded VLM answers instead, use
//! `vlm-tamp run --vlm replay:FILE`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use bus::local::{LocalBus, LocalConfig, LocalPublisher, Qos};
use bus::{BusError, TopicName};
use clap::Args;
use schema::Message;

/// Flags of `vlm-tamp replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The recording (`run.mcap`).
    pub file: PathBuf,
    /// Speed factor against the recorded pace; 0 publishes as fast as possible.
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// Run id the messages are published under (`vlm-tamp/<run-id>/<topic>`).
    #[arg(long, default_value = "replay")]
    pub run_id: String,
    /// iceoryx2 prefix.
    #[arg(long, default_value = "vlmtamp_")]
    pub iox_prefix: String,
}

/// A publisher of any message type: bytes in (checked by decoding), message out.
trait Republish {
    fn send(&self, bytes: &[u8]) -> Result<(), BusError>;
}

impl<M: Message> Republish for LocalPublisher<M> {
    fn send(&self, bytes: &[u8]) -> Result<(), BusError> {
        let m = M::decode(bytes).map_err(|source| BusError::Decode {
            topic: self.topic().to_string(),
            source,
        })?;
        LocalPublisher::send(self, &m)
    }
}

fn publisher<M: Message + 'static>(
    bus: &LocalBus,
    topic: &TopicName,
) -> Result<Box<dyn Republish>, BusError> {
    Ok(Box::new(bus.publisher_on::<M>(topic, Qos::of::<M>())?))
}

fn publisher_for(
    bus: &LocalBus,
    topic: &TopicName,
    name: &str,
) -> Result<Option<Box<dyn Republish>>, BusError> {
    use schema::*;
    Ok(Some(match name {
        n if n == Goal::NAME => publisher::<Goal>(bus, topic)?,
        n if n == StateRequest::NAME => publisher::<StateRequest>(bus, topic)?,
        n if n == WorldState::NAME => publisher::<WorldState>(bus, topic)?,
        n if n == SceneImage::NAME => publisher::<SceneImage>(bus, topic)?,
        n if n == VlmQuery::NAME => publisher::<VlmQuery>(bus, topic)?,
        n if n == Plan::NAME => publisher::<Plan>(bus, topic)?,
        n if n == Subproblem::NAME => publisher::<Subproblem>(bus, topic)?,
        n if n == Solution::NAME => publisher::<Solution>(bus, topic)?,
        n if n == Failure::NAME => publisher::<Failure>(bus, topic)?,
        n if n == Cancel::NAME => publisher::<Cancel>(bus, topic)?,
        n if n == Execute::NAME => publisher::<Execute>(bus, topic)?,
        n if n == Executed::NAME => publisher::<Executed>(bus, topic)?,
        n if n == EpisodeReport::NAME => publisher::<EpisodeReport>(bus, topic)?,
        n if n == Heartbeat::NAME => publisher::<Heartbeat>(bus, topic)?,
        _ => return Ok(None),
    }))
}

/// Runs `vlm-tamp replay`.
pub fn run(args: ReplayArgs) -> anyhow::Result<ExitCode> {
    let rec = bus::record::Recording::open(&args.file)?;
    if let Some(why) = &rec.incomplete {
        eprintln!(
            "replay: {} was cut off ({why}); replaying what it holds",
            args.file.display()
        );
    }
    let config = LocalConfig::new(&args.run_id).with_prefix(&args.iox_prefix);
    let bus = LocalBus::new(&config, "replay")?;
    let mut pubs: HashMap<String, Option<Box<dyn Republish>>> = HashMap::new();
    let first = rec.messages.first().map_or(0, |m| m.log_time_ns);
    let started = Instant::now();
    let mut sent = 0usize;
    for m in &rec.messages {
        let parsed = TopicName::parse(&m.topic)
            .with_context(|| format!("{}: recorded topic {}", args.file.display(), m.topic))?;
        let topic = TopicName::new(&args.run_id, parsed.topic())?;
        if !pubs.contains_key(topic.as_str()) {
            let p = publisher_for(&bus, &topic, &m.schema)?;
            if p.is_none() {
                eprintln!(
                    "replay: skipping {} ({} is not a vlm-tamp message)",
                    m.topic, m.schema
                );
            }
            pubs.insert(topic.as_str().to_owned(), p);
        }
        let Some(Some(p)) = pubs.get(topic.as_str()) else {
            continue;
        };
        if args.rate > 0.0 {
            let due = Duration::from_secs_f64(
                m.log_time_ns.saturating_sub(first) as f64 * 1e-9 / args.rate,
            );
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        match p.send(&m.data) {
            Err(e @ BusError::NotDelivered { .. }) => eprintln!("replay: {e}"),
            other => other?,
        }
        sent += 1;
    }
    eprintln!(
        "replay: {sent} messages from {} in {:.2} s onto vlm-tamp/{}/...",
        args.file.display(),
        started.elapsed().as_secs_f64(),
        args.run_id
    );
    // Receivers map a grown segment on their next read; keep the ports a moment longer.
    std::thread::sleep(Duration::from_millis(200));
    drop(pubs);
    drop(bus);
    // Without a supervisor around, the last process of the prefix removes its segment.
    if let Err(e) = bus::local::leave_domain(&config) {
        eprintln!("replay: cleaning the bus's shared memory: {e}");
    }
    Ok(ExitCode::SUCCESS)
}
