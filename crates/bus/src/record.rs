//! Recording every message into one MCAP file, reading it back in order for replay, and a
//! summary for `vlm-tamp inspect`.
//!
//! Each topic is an MCAP channel with message encoding `flatbuffer`; its schema is the message's
//! binary schema (`.bfbs`, schema encoding `flatbuffer`), so Foxglove can decode every channel.
//! The file must stay readable when the run is killed: the writer is unchunked and flushes each
//! message to the file (one `write` per message, no fsync: a killed process loses nothing, a
//! power cut may lose the page cache), and the reader recovers a file that has no summary or
//! footer by reading records up to the last complete one.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use mcap::records::MessageHeader;
use schema::MessageInfo;

use crate::error::BusError;
use crate::topic::TopicName;

/// The MCAP encoding name of FlatBuffers, for both schemas and messages.
pub const ENCODING: &str = "flatbuffer";

fn mcap_err<'p>(
    path: &'p Path,
    action: &'static str,
) -> impl FnOnce(mcap::McapError) -> BusError + 'p {
    move |e| BusError::Recording {
        path: path.display().to_string(),
        detail: format!("could not {action}: {e}"),
    }
}

/// A clock for log times: wall-clock at start plus a monotonic offset, so times never run
/// backwards within a recording.
#[derive(Debug, Clone, Copy)]
struct Clock {
    start_ns: u64,
    start: Instant,
}

impl Clock {
    fn new() -> Self {
        let start_ns = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
            .unwrap_or_default();
        Self {
            start_ns,
            start: Instant::now(),
        }
    }

    fn now_ns(&self) -> u64 {
        let elapsed = u64::try_from(self.start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.start_ns.saturating_add(elapsed)
    }
}

/// A channel of a [`Recorder`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelId(u16);

/// Writes messages into an MCAP file, one channel per topic.
pub struct Recorder<W: Write + Seek = BufWriter<File>> {
    writer: mcap::Writer<W>,
    path: PathBuf,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, (ChannelId, &'static str)>,
    sequences: HashMap<ChannelId, u32>,
    clock: Clock,
}

impl<W: Write + Seek> std::fmt::Debug for Recorder<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("path", &self.path)
            .field("channels", &self.channels.len())
            .finish()
    }
}

impl Recorder<BufWriter<File>> {
    /// Creates (truncates) `path`.
    pub fn create(path: &Path) -> Result<Self, BusError> {
        let file = File::create(path).map_err(|source| BusError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::new(BufWriter::new(file), path)
    }
}

impl<W: Write + Seek> Recorder<W> {
    /// Records into `w`; `path` names it in errors.
    pub fn new(w: W, path: &Path) -> Result<Self, BusError> {
        let writer = mcap::WriteOptions::new()
            .profile("vlm-tamp")
            .library(concat!("vlm-tamp bus ", env!("CARGO_PKG_VERSION")))
            // Unchunked: every message is a complete record in the file as soon as it is
            // flushed; a chunk would only become readable when it is closed.
            .use_chunks(false)
            .compression(None)
            .create(w)
            .map_err(mcap_err(path, "start the recording"))?;
        Ok(Self {
            writer,
            path: path.to_owned(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            sequences: HashMap::new(),
            clock: Clock::new(),
        })
    }

    /// The channel for `topic` carrying `message`, added on first use.
    pub fn channel(
        &mut self,
        topic: &TopicName,
        message: MessageInfo,
    ) -> Result<ChannelId, BusError> {
        if let Some((id, name)) = self.channels.get(topic.as_str()) {
            if *name != message.name {
                return Err(BusError::Recording {
                    path: self.path.display().to_string(),
                    detail: format!(
                        "topic {topic} carries {name} already, not {}; give each message type \
                         its own topic",
                        message.name
                    ),
                });
            }
            return Ok(*id);
        }
        let schema_id = match self.schemas.get(message.name) {
            Some(id) => *id,
            None => {
                let id = self
                    .writer
                    .add_schema(message.name, ENCODING, message.bfbs)
                    .map_err(mcap_err(&self.path, "add a schema"))?;
                self.schemas.insert(message.name, id);
                id
            }
        };
        let id = self
            .writer
            .add_channel(schema_id, topic.as_str(), ENCODING, &BTreeMap::new())
            .map_err(mcap_err(&self.path, "add a channel"))?;
        let id = ChannelId(id);
        self.channels
            .insert(topic.as_str().to_owned(), (id, message.name));
        Ok(id)
    }

    /// A JSON channel (message encoding `json`, schema encoding `jsonschema`): for the
    /// visualization channels in Foxglove's schemas (`foxglove.SceneUpdate`, ...), which
    /// Foxglove recognises by schema name.
    pub fn json_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
    ) -> Result<ChannelId, BusError> {
        if let Some((id, _)) = self.channels.get(topic) {
            return Ok(*id);
        }
        let schema_id = self
            .writer
            .add_schema(schema_name, "jsonschema", json_schema.as_bytes())
            .map_err(mcap_err(&self.path, "add a JSON schema"))?;
        let id = self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(mcap_err(&self.path, "add a JSON channel"))?;
        let id = ChannelId(id);
        self.channels.insert(topic.to_owned(), (id, "json"));
        Ok(id)
    }

    /// Nanoseconds since the Unix epoch on the recording's clock.
    pub fn now_ns(&self) -> u64 {
        self.clock.now_ns()
    }

    /// Appends one message (its FlatBuffer bytes) stamped now, and flushes it to the file.
    pub fn write(&mut self, channel: ChannelId, bytes: &[u8]) -> Result<(), BusError> {
        let now = self.clock.now_ns();
        self.write_at(channel, now, bytes)
    }

    /// Appends one message with an explicit log time (ns since the Unix epoch), and flushes.
    pub fn write_at(
        &mut self,
        channel: ChannelId,
        log_time_ns: u64,
        bytes: &[u8],
    ) -> Result<(), BusError> {
        let sequence = self.sequences.entry(channel).or_insert(0);
        *sequence = sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id: channel.0,
            sequence: *sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.writer
            .write_to_known_channel(&header, bytes)
            .map_err(mcap_err(&self.path, "write a message"))?;
        self.writer
            .flush()
            .map_err(mcap_err(&self.path, "flush a message"))
    }

    /// Shorthand: the channel of `M` on `topic`, then [`Recorder::write`].
    pub fn record<M: schema::Message>(
        &mut self,
        topic: &TopicName,
        bytes: &[u8],
    ) -> Result<(), BusError> {
        let channel = self.channel(topic, MessageInfo::of::<M>())?;
        self.write(channel, bytes)
    }

    /// Writes the summary and footer; a file that never gets here is still readable.
    pub fn finish(mut self) -> Result<(), BusError> {
        self.writer
            .finish()
            .map(drop)
            .map_err(mcap_err(&self.path, "finish the recording"))
    }
}

/// One recorded message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordedMessage {
    /// The topic.
    pub topic: String,
    /// The FlatBuffers type name (`vlm_tamp.Plan`), from the channel's schema.
    pub schema: String,
    /// When it was recorded, ns since the Unix epoch.
    pub log_time_ns: u64,
    /// Per-channel sequence number, from 1.
    pub sequence: u32,
    /// The FlatBuffer bytes.
    pub data: Vec<u8>,
}

/// A recording read from a file: its messages in log-time order, and whether the file ended
/// cleanly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recording {
    /// The messages, in log-time order (file order for equal times).
    pub messages: Vec<RecordedMessage>,
    /// `None` when the file ended with its footer; else why reading stopped early (a run that
    /// was killed leaves a file without summary and footer, maybe with a partial last record).
    pub incomplete: Option<String>,
}

/// Per-topic counts of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicSummary {
    /// The topic.
    pub topic: String,
    /// Its message type.
    pub schema: String,
    /// Messages recorded.
    pub count: usize,
    /// Bytes of message data.
    pub bytes: usize,
}

/// What `inspect` shows of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingSummary {
    /// Topics sorted by name.
    pub topics: Vec<TopicSummary>,
    /// All messages.
    pub messages: usize,
    /// First and last log time, ns since the Unix epoch.
    pub span_ns: Option<(u64, u64)>,
    /// See [`Recording::incomplete`].
    pub incomplete: Option<String>,
}

impl Recording {
    /// Reads the file at `path`, recovering a file that was cut off.
    pub fn open(path: &Path) -> Result<Self, BusError> {
        let bytes = std::fs::read(path).map_err(|source| BusError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Reads a recording held in memory; `path` names it in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, BusError> {
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(BusError::Recording {
                path: path.display().to_string(),
                detail: "not an MCAP file (it does not start with the MCAP magic bytes); \
                         check the file name"
                    .to_owned(),
            });
        }
        // A killed run leaves no end magic: read what is there.
        let options = mcap::read::Options::IgnoreEndMagic.into();
        let stream = mcap::MessageStream::new_with_options(bytes, options).map_err(|e| {
            BusError::Recording {
                path: path.display().to_string(),
                detail: format!("not an MCAP file ({e}); check the file name"),
            }
        })?;
        let mut messages = Vec::new();
        let mut incomplete = None;
        for item in stream {
            match item {
                Ok(m) => messages.push(RecordedMessage {
                    topic: m.channel.topic.clone(),
                    schema: m
                        .channel
                        .schema
                        .as_ref()
                        .map(|s| s.name.clone())
                        .unwrap_or_default(),
                    log_time_ns: m.log_time,
                    sequence: m.sequence,
                    data: m.data.into_owned(),
                }),
                Err(e) => {
                    incomplete = Some(format!(
                        "reading stopped after {} messages: {e}",
                        messages.len()
                    ));
                    break;
                }
            }
        }
        if incomplete.is_none() && mcap::read::footer(bytes).is_err() {
            incomplete = Some(format!(
                "the file has no footer (the recording was not finished); {} complete \
                 messages were read",
                messages.len()
            ));
        }
        messages.sort_by_key(|m| m.log_time_ns);
        Ok(Recording {
            messages,
            incomplete,
        })
    }

    /// Topics, counts and time span.
    pub fn summary(&self) -> RecordingSummary {
        let mut topics: BTreeMap<&str, TopicSummary> = BTreeMap::new();
        for m in &self.messages {
            let t = topics.entry(&m.topic).or_insert_with(|| TopicSummary {
                topic: m.topic.clone(),
                schema: m.schema.clone(),
                count: 0,
                bytes: 0,
            });
            t.count += 1;
            t.bytes += m.data.len();
        }
        let span_ns = match (self.messages.first(), self.messages.last()) {
            (Some(a), Some(b)) => Some((a.log_time_ns, b.log_time_ns)),
            _ => None,
        };
        RecordingSummary {
            topics: topics.into_values().collect(),
            messages: self.messages.len(),
            span_ns,
            incomplete: self.incomplete.clone(),
        }
    }
}
