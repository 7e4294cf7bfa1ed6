//! Remote transport: zenoh 1.10 over TCP, for solver workers on other machines.
//!
//! Same topic names and the same FlatBuffer bytes as the local transport. Every publisher uses
//! `CongestionControl::Block` and reliable delivery, so a plan or a solution is never dropped
//! under load (zenoh's default drops); heartbeats use `Drop`, a late one is worthless. TCP links
//! are reliable (zenoh's default reliability; the knob itself is still unstable in 1.10).
//! Liveliness tokens (`vlm-tamp/<pipeline>/alive/<name>`) tell who joined and who left: a
//! token vanishes within milliseconds when its process dies, after the lease (10 s) when it hangs.
//!
//! iceoryx2's own zenoh tunnel (`iox2 link tunnel zenoh`) relays pub/sub and events only (no
//! request–response, no liveliness), so remote actors speak zenoh themselves through this module.
//!
//! zenoh needs tokio's multi-threaded runtime (it panics on the current-thread one).

use std::marker::PhantomData;
use std::time::Duration;

use schema::Message;
use zenoh::qos::CongestionControl;
use zenoh::sample::SampleKind;

use crate::error::{BusError, remote};
use crate::topic::TopicName;

/// How a zenoh session is set up: TCP endpoints only, no multicast scouting (peers are named
/// explicitly, so nothing is sent to the LAN unasked).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemoteConfig {
    /// Pipeline name (second segment of every topic).
    pub pipeline: String,
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7447`.
    pub listen: Vec<String>,
    /// Endpoints to connect to, e.g. `tcp/10.0.0.5:7447`.
    pub connect: Vec<String>,
}

impl RemoteConfig {
    /// A peer that listens on `listen` (may be empty) and connects to `connect`.
    pub fn new(pipeline: &str, listen: &[&str], connect: &[&str]) -> Self {
        Self {
            pipeline: pipeline.to_owned(),
            listen: listen.iter().map(|s| (*s).to_owned()).collect(),
            connect: connect.iter().map(|s| (*s).to_owned()).collect(),
        }
    }

    fn to_zenoh(&self) -> Result<zenoh::Config, BusError> {
        let mut config = zenoh::Config::default();
        let set = |config: &mut zenoh::Config, key: &str, value: String| {
            config
                .insert_json5(key, &value)
                .map_err(remote("configure", &self.pipeline))
        };
        set(&mut config, "mode", "\"peer\"".to_owned())?;
        set(
            &mut config,
            "scouting/multicast/enabled",
            "false".to_owned(),
        )?;
        let list = |v: &[String]| {
            let quoted: Vec<String> = v.iter().map(|e| format!("{e:?}")).collect();
            format!("[{}]", quoted.join(","))
        };
        // A star of named endpoints (workers dial the manager) needs no gossip. With it, a
        // worker learns of the other workers through the manager, tries to reach them (they
        // listen nowhere) and its session waits zenoh's scouting delay (500 ms) for links that
        // never come: the second worker of a local pipeline joined half a second late.
        set(&mut config, "scouting/gossip/enabled", "false".to_owned())?;
        set(&mut config, "listen/endpoints", list(&self.listen))?;
        set(&mut config, "connect/endpoints", list(&self.connect))?;
        // Workers often start before the manager listens: zenoh's default first retry after
        // 1 s made every run wait that second before the first worker joined.
        set(
            &mut config,
            "connect/retry",
            "{period_init_ms: 20, period_max_ms: 1000, period_increase_factor: 1.5}".to_owned(),
        )?;
        if self.connect.is_empty() {
            // Nobody to scout for: a listening peer (the manager) need not wait zenoh's
            // scouting delay for peers that connect to it later.
            set(&mut config, "scouting/delay", "0".to_owned())?;
        }
        Ok(config)
    }
}

/// One zenoh session; cheap to clone, `Send + Sync`.
#[derive(Debug, Clone)]
pub struct RemoteBus {
    session: zenoh::Session,
    pipeline: String,
}

/// Publishes `M` on one topic.
#[derive(Debug)]
pub struct RemotePublisher<M: Message> {
    publisher: zenoh::pubsub::Publisher<'static>,
    topic: TopicName,
    _message: PhantomData<M>,
}

/// Receives `M` on one topic (or a wildcard).
#[derive(Debug)]
pub struct RemoteSubscriber<M: Message> {
    subscriber:
        zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    topic: String,
    _message: PhantomData<M>,
}

/// A received message: its topic and FlatBuffer bytes.
#[derive(Debug, Clone)]
pub struct RemoteSample<M: Message> {
    /// The full topic it arrived on.
    pub topic: String,
    /// The FlatBuffer bytes (contiguous; a fragmented zenoh payload is joined once here).
    pub bytes: Vec<u8>,
    _message: PhantomData<M>,
}

impl<M: Message> RemoteSample<M> {
    /// Opens the message in place.
    pub fn view(&self) -> Result<M::Root<'_>, BusError> {
        M::view(&self.bytes).map_err(|source| BusError::Decode {
            topic: self.topic.clone(),
            source,
        })
    }

    /// Copies the message into its plain struct.
    pub fn decode(&self) -> Result<M, BusError> {
        M::decode(&self.bytes).map_err(|source| BusError::Decode {
            topic: self.topic.clone(),
            source,
        })
    }
}

/// Answers queries `Req` with `Resp`.
#[derive(Debug)]
pub struct RemoteQueryable<Req: Message, Resp: Message> {
    queryable: zenoh::query::Queryable<zenoh::handlers::FifoChannelHandler<zenoh::query::Query>>,
    topic: TopicName,
    _message: PhantomData<(Req, Resp)>,
}

/// A received query; answer with [`RemoteQuery::respond`].
#[derive(Debug)]
pub struct RemoteQuery<Req: Message, Resp: Message> {
    query: zenoh::query::Query,
    bytes: Vec<u8>,
    topic: TopicName,
    _message: PhantomData<(Req, Resp)>,
}

/// A peer joining or leaving, seen through its liveliness token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Presence {
    /// The named actor is alive (announced, or already alive when watching started).
    Joined(String),
    /// The named actor's token vanished: it stopped, died, or its lease ran out.
    Left(String),
}

/// Keeps an actor announced while held; dropping it (or the process dying) withdraws it.
#[derive(Debug)]
pub struct Announcement {
    _token: zenoh::liveliness::LivelinessToken,
}

/// Reports peers joining and leaving.
#[derive(Debug)]
pub struct PresenceWatcher {
    subscriber:
        zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    prefix: String,
}

impl RemoteBus {
    /// Opens a session (must run inside a multi-threaded tokio runtime).
    pub async fn open(config: &RemoteConfig) -> Result<Self, BusError> {
        let zconfig = config.to_zenoh()?;
        let session = zenoh::open(zconfig)
            .await
            .map_err(remote("open session", &config.pipeline))?;
        Ok(Self {
            session,
            pipeline: config.pipeline.clone(),
        })
    }

    /// Closes the session (its liveliness tokens vanish at once for the peers).
    pub async fn close(self) -> Result<(), BusError> {
        self.session
            .close()
            .await
            .map_err(remote("close session", &self.pipeline))
    }

    /// The topic name of `topic` in this session's pipeline.
    pub fn topic(&self, topic: &str) -> Result<TopicName, BusError> {
        Ok(TopicName::new(&self.pipeline, topic)?)
    }

    /// A publisher of `M` on its default topic.
    pub async fn publisher<M: Message>(&self) -> Result<RemotePublisher<M>, BusError> {
        self.publisher_on(&self.topic(M::TOPIC)?).await
    }

    /// A publisher of `M` on any topic.
    pub async fn publisher_on<M: Message>(
        &self,
        topic: &TopicName,
    ) -> Result<RemotePublisher<M>, BusError> {
        let congestion = if M::NAME == "vlm_tamp.Heartbeat" {
            CongestionControl::Drop
        } else {
            CongestionControl::Block
        };
        let publisher = self
            .session
            .declare_publisher(topic.as_str().to_owned())
            .congestion_control(congestion)
            .await
            .map_err(remote("declare publisher", topic.as_str()))?;
        Ok(RemotePublisher {
            publisher,
            topic: topic.clone(),
            _message: PhantomData,
        })
    }

    /// A subscriber of `M` on its default topic.
    pub async fn subscriber<M: Message>(&self) -> Result<RemoteSubscriber<M>, BusError> {
        self.subscriber_on(self.topic(M::TOPIC)?.as_str()).await
    }

    /// A subscriber of `M` on a topic or key expression (`vlm-tamp/p/solver/*/solution`).
    pub async fn subscriber_on<M: Message>(
        &self,
        key: &str,
    ) -> Result<RemoteSubscriber<M>, BusError> {
        let subscriber = self
            .session
            .declare_subscriber(key.to_owned())
            .await
            .map_err(remote("declare subscriber", key))?;
        Ok(RemoteSubscriber {
            subscriber,
            topic: key.to_owned(),
            _message: PhantomData,
        })
    }

    /// A queryable answering `Req` with `Resp` on `topic`.
    pub async fn queryable<Req: Message, Resp: Message>(
        &self,
        topic: &TopicName,
    ) -> Result<RemoteQueryable<Req, Resp>, BusError> {
        let queryable = self
            .session
            .declare_queryable(topic.as_str().to_owned())
            .await
            .map_err(remote("declare queryable", topic.as_str()))?;
        Ok(RemoteQueryable {
            queryable,
            topic: topic.clone(),
            _message: PhantomData,
        })
    }

    /// Sends `request` to `topic`'s queryables and returns the first answer within `timeout`.
    pub async fn query<Req: Message, Resp: Message>(
        &self,
        topic: &TopicName,
        request: &Req,
        timeout: Duration,
    ) -> Result<Resp, BusError> {
        let name = topic.as_str();
        let replies = self
            .session
            .get(name.to_owned())
            .payload(request.encode())
            .timeout(timeout)
            .await
            .map_err(remote("send query", name))?;
        while let Ok(reply) = replies.recv_async().await {
            match reply.result() {
                Ok(sample) => {
                    let bytes = sample.payload().to_bytes();
                    return Resp::decode(&bytes).map_err(|source| BusError::Decode {
                        topic: name.to_owned(),
                        source,
                    });
                }
                Err(e) => {
                    let detail = e.payload().try_to_string().unwrap_or_default().into_owned();
                    tracing::warn!("{name}: a queryable answered with an error: {detail}");
                }
            }
        }
        Err(BusError::Timeout {
            topic: name.to_owned(),
            what: "reply",
            timeout,
        })
    }

    /// Announces actor `name` as alive until the returned token is dropped.
    pub async fn announce(&self, name: &str) -> Result<Announcement, BusError> {
        let key = self.topic(&format!("alive/{name}"))?;
        let token = self
            .session
            .liveliness()
            .declare_token(key.as_str().to_owned())
            .await
            .map_err(remote("declare liveliness token", key.as_str()))?;
        Ok(Announcement { _token: token })
    }

    /// Watches actors joining and leaving; actors alive already are reported as joined first.
    pub async fn watch_presence(&self) -> Result<PresenceWatcher, BusError> {
        let prefix = format!("{}/", self.topic("alive")?.as_str());
        let key = format!("{prefix}*");
        let subscriber = self
            .session
            .liveliness()
            .declare_subscriber(key.clone())
            .history(true)
            .await
            .map_err(remote("watch liveliness", &key))?;
        Ok(PresenceWatcher { subscriber, prefix })
    }
}

impl<M: Message> RemotePublisher<M> {
    /// Serializes and publishes `msg` (blocks under congestion instead of dropping).
    pub async fn send(&self, msg: &M) -> Result<(), BusError> {
        self.send_bytes(msg.encode()).await
    }

    /// Publishes bytes already serialized (e.g. taken from an iceoryx2 sample or a recording).
    pub async fn send_bytes(&self, bytes: Vec<u8>) -> Result<(), BusError> {
        self.publisher
            .put(bytes)
            .await
            .map_err(remote("publish", self.topic.as_str()))
    }

    /// The topic.
    pub fn topic(&self) -> &TopicName {
        &self.topic
    }
}

impl<M: Message> RemoteSubscriber<M> {
    /// The next message; `None` when the session closed.
    pub async fn recv(&self) -> Option<RemoteSample<M>> {
        let sample = self.subscriber.recv_async().await.ok()?;
        Some(RemoteSample {
            topic: sample.key_expr().as_str().to_owned(),
            bytes: sample.payload().to_bytes().into_owned(),
            _message: PhantomData,
        })
    }

    /// The next message within `timeout`.
    pub async fn recv_timeout(&self, timeout: Duration) -> Option<RemoteSample<M>> {
        tokio::time::timeout(timeout, self.recv())
            .await
            .ok()
            .flatten()
    }

    /// The key expression subscribed to.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

impl<Req: Message, Resp: Message> RemoteQueryable<Req, Resp> {
    /// The next query; `None` when the session closed.
    pub async fn recv(&self) -> Option<RemoteQuery<Req, Resp>> {
        let query = self.queryable.recv_async().await.ok()?;
        let bytes = query
            .payload()
            .map(|p| p.to_bytes().into_owned())
            .unwrap_or_default();
        Some(RemoteQuery {
            query,
            bytes,
            topic: self.topic.clone(),
            _message: PhantomData,
        })
    }
}

impl<Req: Message, Resp: Message> RemoteQuery<Req, Resp> {
    /// Copies the request into its plain struct.
    pub fn decode(&self) -> Result<Req, BusError> {
        Req::decode(&self.bytes).map_err(|source| BusError::Decode {
            topic: self.topic.to_string(),
            source,
        })
    }

    /// Answers the query.
    pub async fn respond(self, response: &Resp) -> Result<(), BusError> {
        let name = self.topic.as_str().to_owned();
        self.query
            .reply(name.clone(), response.encode())
            .await
            .map_err(remote("reply", &name))
    }
}

impl PresenceWatcher {
    /// The next join or leave; `None` when the session closed.
    pub async fn recv(&self) -> Option<Presence> {
        loop {
            let sample = self.subscriber.recv_async().await.ok()?;
            let key = sample.key_expr().as_str();
            let Some(name) = key.strip_prefix(&self.prefix) else {
                continue;
            };
            return Some(match sample.kind() {
                SampleKind::Put => Presence::Joined(name.to_owned()),
                SampleKind::Delete => Presence::Left(name.to_owned()),
            });
        }
    }

    /// The next join or leave within `timeout`.
    pub async fn recv_timeout(&self, timeout: Duration) -> Option<Presence> {
        tokio::time::timeout(timeout, self.recv())
            .await
            .ok()
            .flatten()
    }
}
