//! Publish–subscribe over iceoryx2 with FlatBuffers built in the loaned sample.

use std::marker::PhantomData;
use std::time::{Duration, Instant};

use flatbuffers::{FlatBufferBuilder, WIPOffset};
use iceoryx2::port::BackpressureAction;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::sample_mut_uninit::FlatbufferMemory;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;
use schema::Message;

use super::{LocalBus, Qos, event_transient, open_retrying, pubsub_transient, service_name};
use crate::error::{BusError, local};
use crate::topic::TopicName;

/// The iceoryx2 payload type of message `M`.
pub(crate) type Payload<M> = Flatbuffer<<M as Message>::Root<'static>>;

/// The pub/sub service of `M`.
type PubSubService<M> = PubSubFactory<ipc::Service, Payload<M>, ()>;

/// The event service paired with a pub/sub service.
type EventFactory = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;

/// How many ports one service admits; a pipeline has a handful of actors and workers.
const MAX_PORTS: usize = 32;

/// Opens (or creates) the pub/sub service of topic `name` for `M` and its paired event service.
fn open_services<M: Message>(
    bus: &LocalBus,
    name: &TopicName,
    qos: Qos,
) -> Result<(PubSubService<M>, EventFactory), BusError> {
    let topic = name.as_str();
    let service_name = service_name(topic)?;
    let schema_path = bus.schema_path::<M>()?;
    let pubsub = open_retrying(
        topic,
        || {
            bus.node()
                .service_builder(&service_name)
                .publish_subscribe::<Payload<M>>()
                .flatbuffer_schema_path(&schema_path)
                .history_size(0)
                // A full subscriber makes the publisher wait; nothing is ever overwritten.
                .enable_safe_overflow(false)
                .subscriber_max_buffer_size(qos.subscriber_buffer)
                .subscriber_max_borrowed_samples(4)
                .max_publishers(MAX_PORTS)
                .max_subscribers(MAX_PORTS)
                .max_nodes(MAX_PORTS)
                .open_or_create()
        },
        pubsub_transient,
    )
    .map_err(local("open pub/sub service", topic))?;
    let event = open_retrying(
        topic,
        || {
            bus.node()
                .service_builder(&service_name)
                .event()
                .max_notifiers(MAX_PORTS)
                .max_listeners(MAX_PORTS)
                .max_nodes(MAX_PORTS)
                .open_or_create()
        },
        event_transient,
    )
    .map_err(local("open event service", topic))?;
    Ok((pubsub, event))
}

/// Whether iceoryx2 grew the sample while the message was built. iceoryx2 0.10 then reports a
/// payload longer than the FlatBuffer by the length of its headers (the grown layout's size is
/// stored as the payload size), so the bytes read back would carry garbage at the end and
/// reach past the chunk. A sample that did not grow holds the finished buffer exactly: the
/// `unfinished` bytes, at most 7 bytes of alignment and the 4-byte root offset. After a growth
/// the publisher's segment has the bigger size, so a fresh loan fits the message as it is.
pub(crate) fn grew(unfinished: usize, reported: usize) -> bool {
    reported > unfinished + 4 + 7
}

/// The error when re-loaning did not give a sample big enough.
pub(crate) fn sizing_error(topic: &str, unfinished: usize) -> BusError {
    BusError::Local {
        action: "size a sample",
        topic: topic.to_owned(),
        detail: format!(
            "a {unfinished}-byte message still overflowed its sample after two re-loans; \
             raise Qos::initial_bytes for this topic"
        ),
    }
}

/// The back-pressure policy of every sending port: wait for a full receiver, sleeping between
/// retries rather than spinning, and give up with an error after `block_timeout`, so a message
/// is never dropped silently and a stuck receiver cannot hang the sender forever.
pub(crate) fn wait_then_fail(
    block_timeout: Duration,
) -> impl Fn(&iceoryx2::port::BackpressureInfo) -> BackpressureAction + Send + 'static {
    move |info| {
        if info.elapsed_time < block_timeout {
            std::thread::sleep(Duration::from_micros(50));
            BackpressureAction::Retry
        } else {
            BackpressureAction::DiscardDataAndFail
        }
    }
}

/// Publishes `M` on one topic; owned by the thread that made it.
#[derive(Debug)]
pub struct LocalPublisher<M: Message> {
    publisher: Publisher<ipc::Service, Payload<M>, ()>,
    service: PubSubService<M>,
    notifier: Notifier<ipc::Service>,
    topic: TopicName,
    /// What earlier messages of this port may have left in its chunks.
    dirty: DirtyTail,
    _message: PhantomData<M>,
}

/// The FlatBuffers builder assumes its buffer is zeroed: it writes only the vtable entries of
/// present fields and leaves padding as it finds it. iceoryx2 hands out recycled chunks that
/// still hold an earlier message, so a message built in one came out corrupt whenever it was
/// smaller than a predecessor (a real bug seen with subproblems). Every sending port
/// (publisher, client, server) keeps one of these: a builder fills from the end of its buffer,
/// so the dirty part is the last `len` bytes of the longest message sent so far, and writing a
/// zero vector over them and resetting the builder (which zeroes what it used) leaves them clean.
#[derive(Debug, Default)]
pub(crate) struct DirtyTail(std::cell::RefCell<Vec<u8>>);

impl DirtyTail {
    /// Zeroes the part of the loaned chunk behind `fbb` that earlier messages may have written.
    pub(crate) fn scrub<A: flatbuffers::Allocator>(&self, fbb: &mut FlatBufferBuilder<'_, A>) {
        let zeros = self.0.borrow();
        if zeros.is_empty() {
            return;
        }
        fbb.create_vector(zeros.as_slice());
        fbb.reset();
    }

    /// Notes that a message of `written` bytes went out through this port.
    pub(crate) fn wrote(&self, written: usize) {
        let mut dirty = self.0.borrow_mut();
        if written > dirty.len() {
            // Rounded up: the builder's alignment padding may reach a little further.
            dirty.resize(written.next_multiple_of(64), 0);
        }
    }
}

impl LocalBus {
    /// A publisher of `M` on its default topic.
    pub fn publisher<M: Message>(&self) -> Result<LocalPublisher<M>, BusError> {
        self.publisher_on(&self.topic(M::TOPIC)?, Qos::of::<M>())
    }

    /// A publisher of `M` on any topic, with explicit sizing.
    pub fn publisher_on<M: Message>(
        &self,
        topic: &TopicName,
        qos: Qos,
    ) -> Result<LocalPublisher<M>, BusError> {
        let (pubsub, event) = open_services::<M>(self, topic, qos)?;
        let name = topic.as_str();
        let block_timeout = qos.block_timeout;
        let publisher = pubsub
            .publisher_builder()
            .initial_reserved_memory(qos.initial_bytes)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .max_loaned_samples(2)
            .set_backpressure_handler(wait_then_fail(block_timeout))
            .create()
            .map_err(local("create publisher", name))?;
        let notifier = event
            .notifier_builder()
            .create()
            .map_err(local("create notifier", name))?;
        // iceoryx2 connects a subscriber to a new publisher only when the subscriber next
        // receives; wake the waiting subscribers now so they connect before the first burst.
        notifier.notify().map_err(local("notify", name))?;
        Ok(LocalPublisher {
            publisher,
            service: pubsub,
            notifier,
            topic: topic.clone(),
            dirty: DirtyTail::default(),
            _message: PhantomData,
        })
    }

    /// A subscriber of `M` on its default topic.
    pub fn subscriber<M: Message>(&self) -> Result<LocalSubscriber<M>, BusError> {
        self.subscriber_on(&self.topic(M::TOPIC)?, Qos::of::<M>())
    }

    /// A subscriber of `M` on any topic, with explicit sizing (must match the publisher's).
    pub fn subscriber_on<M: Message>(
        &self,
        topic: &TopicName,
        qos: Qos,
    ) -> Result<LocalSubscriber<M>, BusError> {
        let (pubsub, event) = open_services::<M>(self, topic, qos)?;
        let name = topic.as_str();
        let subscriber = pubsub
            .subscriber_builder()
            .buffer_size(qos.subscriber_buffer)
            .create()
            .map_err(local("create subscriber", name))?;
        subscriber
            .update_connections()
            .map_err(local("connect subscriber", name))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(local("create listener", name))?;
        Ok(LocalSubscriber {
            subscriber,
            listener,
            topic: topic.clone(),
            _message: PhantomData,
        })
    }
}

impl<M: Message> LocalPublisher<M> {
    /// Serializes `msg` straight into a loaned shared-memory sample and sends it.
    pub fn send(&self, msg: &M) -> Result<(), BusError> {
        self.send_with(|fbb| msg.build(fbb))
    }

    /// Sends a message the caller builds itself in the loaned sample (no plain struct needed):
    /// `build` gets the builder that writes into shared memory and returns the root. It may be
    /// called twice: see [`grew`].
    pub fn send_with(
        &self,
        mut build: impl FnMut(
            &mut FlatBufferBuilder<'static, FlatbufferMemory<ipc::Service>>,
        ) -> WIPOffset<M::Root<'static>>,
    ) -> Result<(), BusError> {
        let name = self.topic.as_str();
        let mut attempt = 0;
        let sample = loop {
            let mut sample = self
                .publisher
                .loan_flatbuffer()
                .map_err(local("loan a sample", name))?;
            self.dirty.scrub(sample.flatbuffer_builder());
            let root = build(sample.flatbuffer_builder());
            let unfinished = sample.flatbuffer_builder().unfinished_data().len();
            let sample = sample.assume_init(root);
            if !grew(unfinished, sample.payload_bytes().len()) {
                self.dirty.wrote(sample.payload_bytes().len());
                break sample;
            }
            attempt += 1;
            if attempt == 3 {
                return Err(sizing_error(name, unfinished));
            }
            // Dropping the unsent sample returns it; the next loan comes from the grown segment.
        };
        let subscribers = self.service.dynamic_config().number_of_subscribers();
        let started = Instant::now();
        let delivered = sample.send().map_err(|e| match e {
            iceoryx2::port::SendError::UnableToDeliver => BusError::Undeliverable {
                topic: name.to_owned(),
                waited: started.elapsed(),
            },
            other => local::<_>("send", name)(other),
        })?;
        self.notifier.notify().map_err(local("notify", name))?;
        if delivered < subscribers {
            // A subscriber that has not connected yet (it connects on its first receive after
            // this publisher appeared) and whose buffer is full gets nothing and iceoryx2 does
            // not wait for it: report it rather than lose the message silently.
            return Err(BusError::NotDelivered {
                topic: name.to_owned(),
                delivered,
                subscribers,
            });
        }
        Ok(())
    }

    /// The number of subscribers on the topic now.
    pub fn subscribers(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    /// The topic.
    pub fn topic(&self) -> &TopicName {
        &self.topic
    }
}

/// Receives `M` on one topic; owned by the thread that made it.
#[derive(Debug)]
pub struct LocalSubscriber<M: Message> {
    subscriber: Subscriber<ipc::Service, Payload<M>, ()>,
    listener: Listener<ipc::Service>,
    topic: TopicName,
    _message: PhantomData<M>,
}

/// A received message, still in shared memory: read it in place with [`LocalSample::view`].
pub struct LocalSample<M: Message> {
    sample: Sample<ipc::Service, Payload<M>, ()>,
    topic: TopicName,
}

impl<M: Message> std::fmt::Debug for LocalSample<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LocalSample")
            .field("topic", &self.topic)
            .field("bytes", &self.bytes().len())
            .finish()
    }
}

impl<M: Message> LocalSample<M> {
    /// The FlatBuffer bytes (the same bytes zenoh sends and MCAP records).
    pub fn bytes(&self) -> &[u8] {
        self.sample.payload_bytes()
    }

    /// Verifies the buffer and opens it in place: no copy.
    pub fn view(&self) -> Result<M::Root<'_>, BusError> {
        M::view(self.bytes()).map_err(|source| BusError::Decode {
            topic: self.topic.to_string(),
            source,
        })
    }

    /// Verifies the buffer and copies it into the plain struct.
    pub fn decode(&self) -> Result<M, BusError> {
        M::decode(self.bytes()).map_err(|source| BusError::Decode {
            topic: self.topic.to_string(),
            source,
        })
    }
}

impl<M: Message> LocalSubscriber<M> {
    /// The next queued message, if any; never blocks.
    pub fn try_recv(&self) -> Result<Option<LocalSample<M>>, BusError> {
        let sample = self
            .subscriber
            .receive()
            .map_err(local("receive", self.topic.as_str()))?;
        Ok(sample.map(|sample| LocalSample {
            sample,
            topic: self.topic.clone(),
        }))
    }

    /// The next message, waiting on the paired event (not polling) up to `timeout`.
    pub fn recv_timeout(&self, timeout: Duration) -> Result<Option<LocalSample<M>>, BusError> {
        let deadline = Instant::now() + timeout;
        loop {
            self.drain_events()?;
            if let Some(sample) = self.try_recv()? {
                return Ok(Some(sample));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            match self.listener.timed_wait(|_| {}, left) {
                Ok(_) => {}
                // A signal woke the wait (the actor's own handler decides what it means):
                // report "nothing yet", the caller checks its stop flag.
                Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => {
                    return Ok(None);
                }
                Err(e) => return Err(local("wait for an event", self.topic.as_str())(e)),
            }
        }
    }

    /// Consumes pending wake-ups (call before draining with [`Self::try_recv`] after a
    /// [`Waiter`](super::Waiter) reported this subscriber ready).
    pub fn drain_events(&self) -> Result<(), BusError> {
        self.listener
            .try_wait(|_| {})
            .map(drop)
            .map_err(local("take events", self.topic.as_str()))
    }

    /// The listener a [`Waiter`](super::Waiter) attaches to.
    pub(crate) fn listener(&self) -> &Listener<ipc::Service> {
        &self.listener
    }

    /// The topic.
    pub fn topic(&self) -> &TopicName {
        &self.topic
    }
}
