//! The recorder actor: every topic of a run into `run.mcap`, each channel with its FlatBuffers
//! schema (`.bfbs`), so Foxglove and `vlm-tamp inspect` decode every message. The bytes written
//! are the very bytes that travelled (read in place from the shared-memory sample).
//!
//! The file is crash-safe (`bus::record`: unchunked, flushed per message): a killed run leaves
//! every message recorded so far readable. [`Taps`] is the logic (which topics, what to do
//! with a received message, when the episode is over); [`run`] the process wrapper.
//!
//! With a scene ([`foxglove::Viz`]) it also writes visualization channels in Foxglove's
//! schemas: the robot and kitchen as `foxglove.SceneUpdate` primitives moving along every
//! executed trajectory, the labelled images as `foxglove.CompressedImage`.

pub mod foxglove;
mod scene_json;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use bus::local::{LocalBus, LocalConfig, LocalSubscriber, Qos, Waiter};
use bus::record::{ChannelId, Recorder};
use bus::{BusError, TopicName};
use schema::{Message, MessageInfo};

/// The solver workers' status beats (a Heartbeat when a slot starts).
pub const SOLVER_STATUS_TOPIC: &str = "solver/status";

/// Every topic of a pipeline with the message it carries: each message's default topic, and
/// the workers' status topic.
pub fn topics(pipeline: &str) -> Result<Vec<(TopicName, MessageInfo)>, BusError> {
    let mut t = Vec::new();
    for m in schema::all_messages() {
        t.push((TopicName::new(pipeline, m.topic)?, m));
    }
    t.push((
        TopicName::new(pipeline, SOLVER_STATUS_TOPIC)?,
        MessageInfo::of::<schema::Heartbeat>(),
    ));
    Ok(t)
}

/// What a recording run saw.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Recorded {
    /// Messages written.
    pub messages: u64,
    /// Bytes written (payloads).
    pub bytes: u64,
    /// Whether an EpisodeReport was recorded (the episode is over).
    pub report: bool,
}

/// The recording logic: one MCAP channel per topic, messages appended as they come.
pub struct Taps<'s, W: std::io::Write + std::io::Seek> {
    recorder: Recorder<W>,
    channels: Vec<(TopicName, ChannelId)>,
    seen: Recorded,
    viz: Option<(foxglove::Viz<'s>, ChannelId, ChannelId)>,
}

impl<'s, W: std::io::Write + std::io::Seek> Taps<'s, W> {
    /// Registers every channel of `topics` in `recorder` up front, so even an empty recording
    /// lists the pipeline's topics with their schemas.
    pub fn new(
        mut recorder: Recorder<W>,
        topics: &[(TopicName, MessageInfo)],
    ) -> Result<Self, BusError> {
        let mut channels = Vec::new();
        for (topic, info) in topics {
            channels.push((topic.clone(), recorder.channel(topic, *info)?));
        }
        Ok(Self {
            recorder,
            channels,
            seen: Recorded::default(),
            viz: None,
        })
    }

    /// Adds the Foxglove visualization channels of `scene` (under `pipeline`'s topics).
    pub fn with_viz(mut self, scene: &'s world::Scene, pipeline: &str) -> Result<Self, BusError> {
        let scene_topic = TopicName::new(pipeline, foxglove::SCENE_TOPIC)?;
        let image_topic = TopicName::new(pipeline, foxglove::IMAGE_TOPIC)?;
        let s = self.recorder.json_channel(
            scene_topic.as_str(),
            foxglove::SCENE_SCHEMA,
            foxglove::SCENE_JSON_SCHEMA,
        )?;
        let i = self.recorder.json_channel(
            image_topic.as_str(),
            foxglove::IMAGE_SCHEMA,
            foxglove::IMAGE_JSON_SCHEMA,
        )?;
        self.viz = Some((foxglove::Viz::new(scene), s, i));
        Ok(self)
    }

    /// Records one message received on topic number `index` of the list given to [`Taps::new`].
    pub fn step(&mut self, index: usize, bytes: &[u8]) -> Result<(), BusError> {
        let Some((topic, channel)) = self.channels.get(index) else {
            return Ok(());
        };
        if topic.topic() == schema::EpisodeReport::TOPIC {
            self.seen.report = true;
        }
        self.recorder.write(*channel, bytes)?;
        self.seen.messages += 1;
        self.seen.bytes += bytes.len() as u64;
        if let Some((viz, scene_ch, image_ch)) = &mut self.viz {
            let now = self.recorder.now_ns();
            for m in viz.step(topic.topic(), bytes, now) {
                let ch = if m.topic == foxglove::SCENE_TOPIC {
                    *scene_ch
                } else {
                    *image_ch
                };
                self.recorder
                    .write_at(ch, m.log_time_ns, m.json.as_bytes())?;
            }
        }
        Ok(())
    }

    /// What was recorded so far.
    pub fn seen(&self) -> &Recorded {
        &self.seen
    }

    /// Writes the summary and footer.
    pub fn finish(self) -> Result<Recorded, BusError> {
        let seen = self.seen.clone();
        self.recorder.finish()?;
        Ok(seen)
    }
}

/// One subscriber of any message type, as the recorder sees it: bytes in.
trait Tap {
    fn drain(&self, on: &mut dyn FnMut(&[u8]) -> Result<(), BusError>) -> Result<(), BusError>;
    fn attach<'w, 'p>(
        &'p self,
        waiter: &'w Waiter,
    ) -> Result<bus::local::Attachment<'w, 'p>, BusError>;
}

impl<M: Message> Tap for LocalSubscriber<M> {
    fn drain(&self, on: &mut dyn FnMut(&[u8]) -> Result<(), BusError>) -> Result<(), BusError> {
        self.drain_events()?;
        while let Some(sample) = self.try_recv()? {
            on(sample.bytes())?;
        }
        Ok(())
    }
    fn attach<'w, 'p>(
        &'p self,
        waiter: &'w Waiter,
    ) -> Result<bus::local::Attachment<'w, 'p>, BusError> {
        waiter.attach(self)
    }
}

fn tap<M: Message + 'static>(bus: &LocalBus, topic: &TopicName) -> Result<Box<dyn Tap>, BusError> {
    Ok(Box::new(bus.subscriber_on::<M>(topic, Qos::of::<M>())?))
}

/// A subscriber for the message named `info` on `topic`.
fn tap_for(
    bus: &LocalBus,
    topic: &TopicName,
    info: &MessageInfo,
) -> Result<Box<dyn Tap>, BusError> {
    use schema::*;
    match info.name {
        n if n == Goal::NAME => tap::<Goal>(bus, topic),
        n if n == StateRequest::NAME => tap::<StateRequest>(bus, topic),
        n if n == WorldState::NAME => tap::<WorldState>(bus, topic),
        n if n == SceneImage::NAME => tap::<SceneImage>(bus, topic),
        n if n == VlmQuery::NAME => tap::<VlmQuery>(bus, topic),
        n if n == Plan::NAME => tap::<Plan>(bus, topic),
        n if n == Subproblem::NAME => tap::<Subproblem>(bus, topic),
        n if n == Solution::NAME => tap::<Solution>(bus, topic),
        n if n == Failure::NAME => tap::<Failure>(bus, topic),
        n if n == Cancel::NAME => tap::<Cancel>(bus, topic),
        n if n == Execute::NAME => tap::<Execute>(bus, topic),
        n if n == Executed::NAME => tap::<Executed>(bus, topic),
        n if n == EpisodeReport::NAME => tap::<EpisodeReport>(bus, topic),
        _ => tap::<Heartbeat>(bus, topic),
    }
}

/// Subscribers of every topic of `config`'s pipeline; made before anything else starts.
pub struct Subscriptions {
    bus: LocalBus,
    taps: Vec<Box<dyn Tap>>,
    topics: Vec<(TopicName, MessageInfo)>,
}

impl Subscriptions {
    /// Subscribes to every topic ([`topics`]).
    pub fn new(config: &LocalConfig) -> Result<Self, BusError> {
        let bus = LocalBus::new(config, "recorder")?;
        let topics = topics(&config.pipeline)?;
        let taps = topics
            .iter()
            .map(|(t, info)| tap_for(&bus, t, info))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { bus, taps, topics })
    }

    /// The topics subscribed to.
    pub fn topics(&self) -> &[(TopicName, MessageInfo)] {
        &self.topics
    }

    /// The bus the subscribers live on.
    pub fn bus(&self) -> &LocalBus {
        &self.bus
    }
}

/// Records into `path` until `stop` is set or, with `until_report`, an EpisodeReport was
/// recorded (then everything still queued is drained first, so nothing published before the
/// report is missing). With `scene`, the Foxglove visualization channels are written too.
pub fn run(
    subs: Subscriptions,
    path: &Path,
    stop: &AtomicBool,
    until_report: bool,
    scene: Option<&world::Scene>,
) -> Result<Recorded, BusError> {
    let mut taps = Taps::new(Recorder::create(path)?, &subs.topics)?;
    if let Some(scene) = scene {
        taps = taps.with_viz(scene, &subs.bus.config().pipeline)?;
    }
    let waiter = Waiter::new()?;
    let _attached = subs
        .taps
        .iter()
        .map(|t| t.attach(&waiter))
        .collect::<Result<Vec<_>, _>>()?;
    let drain_all = |taps: &mut Taps<_>| -> Result<(), BusError> {
        for (i, t) in subs.taps.iter().enumerate() {
            t.drain(&mut |bytes| taps.step(i, bytes))?;
        }
        Ok(())
    };
    loop {
        drain_all(&mut taps)?;
        if stop.load(Ordering::Relaxed) || (until_report && taps.seen().report) {
            // A last pass: what was queued behind the report or the stop.
            drain_all(&mut taps)?;
            break;
        }
        waiter.wait(Duration::from_millis(100), |_| {})?;
    }
    taps.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bus::record::Recording;

    #[test]
    fn every_topic_has_a_channel_and_messages_come_back_in_order() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("run.mcap");
        let topics = topics("t").expect("topics");
        assert_eq!(topics.len(), schema::all_messages().len() + 1);
        let mut taps = Taps::new(Recorder::create(&path).expect("create"), &topics).expect("taps");
        let beat = schema::Heartbeat {
            actor: "solver-0".into(),
            state: "started".into(),
            ..Default::default()
        };
        let status = topics.len() - 1;
        taps.step(status, &beat.encode()).expect("write");
        let report_index = topics
            .iter()
            .position(|(t, _)| t.topic() == "episode_report")
            .expect("report topic");
        assert!(!taps.seen().report);
        taps.step(report_index, &schema::EpisodeReport::default().encode())
            .expect("write");
        assert!(taps.seen().report);
        let seen = taps.finish().expect("finish");
        assert_eq!(seen.messages, 2);
        let rec = Recording::open(&path).expect("reads");
        assert!(rec.incomplete.is_none());
        assert_eq!(rec.messages.len(), 2);
        assert_eq!(rec.messages[0].topic, "vlm-tamp/t/solver/status");
        let back: schema::Heartbeat =
            schema::Message::decode(&rec.messages[0].data).expect("decodes");
        assert_eq!(back, beat);
        assert_eq!(rec.summary().topics.len(), 2);
    }
}
