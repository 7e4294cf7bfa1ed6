//! Request–response over iceoryx2 (a state request answered by the scene, say), with both
//! directions built in place and event-driven waiting on each side.
//!
//! iceoryx2 0.10 has no wake-up for request–response ports, so two event services go with each
//! one: `<topic>/_requests` (clients notify, servers listen) and `<topic>/_responses` (servers
//! notify, clients listen). A client may wake for another client's response; it then finds
//! nothing for itself and waits again.

use std::marker::PhantomData;
use std::time::{Duration, Instant};

use iceoryx2::active_request::ActiveRequest;
use iceoryx2::port::client::Client;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;
use schema::Message;

use super::pubsub::{DirtyTail, Payload, grew, sizing_error};
use super::{LocalBus, Qos, event_transient, open_retrying, reqres_transient, service_name};
use crate::error::{BusError, local};
use crate::topic::TopicName;

/// Answers requests `Req` with responses `Resp`; owned by the thread that made it.
#[derive(Debug)]
pub struct LocalServer<Req: Message, Resp: Message> {
    server: Server<ipc::Service, Payload<Req>, (), Payload<Resp>, ()>,
    requests: Listener<ipc::Service>,
    responses: Notifier<ipc::Service>,
    topic: TopicName,
    /// What earlier responses may have left in recycled chunks (the pub/sub fix, here too).
    dirty: DirtyTail,
    _message: PhantomData<(Req, Resp)>,
}

/// Sends requests `Req` and awaits responses `Resp`; owned by the thread that made it.
#[derive(Debug)]
pub struct LocalClient<Req: Message, Resp: Message> {
    client: Client<ipc::Service, Payload<Req>, (), Payload<Resp>, ()>,
    requests: Notifier<ipc::Service>,
    responses: Listener<ipc::Service>,
    topic: TopicName,
    /// What earlier requests may have left in recycled chunks.
    dirty: DirtyTail,
    _message: PhantomData<(Req, Resp)>,
}

/// A request received by a server, in shared memory; answer it with [`LocalRequest::respond`].
pub struct LocalRequest<'s, Req: Message, Resp: Message> {
    active: ActiveRequest<ipc::Service, Payload<Req>, (), Payload<Resp>, ()>,
    server: &'s LocalServer<Req, Resp>,
}

impl<Req: Message, Resp: Message> std::fmt::Debug for LocalRequest<'_, Req, Resp> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LocalRequest")
            .field("topic", &self.server.topic)
            .finish()
    }
}

/// The request-response service of `Req` and `Resp`.
type ReqResService<Req, Resp> = iceoryx2::service::port_factory::request_response::PortFactory<
    ipc::Service,
    Payload<Req>,
    (),
    Payload<Resp>,
    (),
>;

type Events = (
    iceoryx2::service::port_factory::event::PortFactory<ipc::Service>,
    iceoryx2::service::port_factory::event::PortFactory<ipc::Service>,
);

fn event_services(bus: &LocalBus, topic: &TopicName) -> Result<Events, BusError> {
    let open = |suffix: &str| {
        let name = topic.companion(suffix);
        let service = service_name(&name)?;
        open_retrying(
            &name,
            || {
                bus.node()
                    .service_builder(&service)
                    .event()
                    .open_or_create()
            },
            event_transient,
        )
        .map_err(local("open event service", topic.as_str()))
    };
    Ok((open("requests")?, open("responses")?))
}

/// The request-response service of `topic` (the same settings for both ends).
fn reqres_service<Req: Message, Resp: Message>(
    bus: &LocalBus,
    topic: &TopicName,
) -> Result<ReqResService<Req, Resp>, BusError> {
    let name = topic.as_str();
    let service = service_name(name)?;
    let (req_schema, resp_schema) = (bus.schema_path::<Req>()?, bus.schema_path::<Resp>()?);
    open_retrying(
        name,
        || {
            bus.node()
                .service_builder(&service)
                .request_response::<Payload<Req>, Payload<Resp>>()
                .request_flatbuffer_schema_path(&req_schema)
                .response_flatbuffer_schema_path(&resp_schema)
                .enable_safe_overflow_for_requests(false)
                .enable_safe_overflow_for_responses(false)
                .open_or_create()
        },
        reqres_transient,
    )
    .map_err(local("open request-response service", name))
}

impl LocalBus {
    /// A server for `topic` answering `Req` with `Resp`.
    pub fn server<Req: Message, Resp: Message>(
        &self,
        topic: &TopicName,
    ) -> Result<LocalServer<Req, Resp>, BusError> {
        let name = topic.as_str();
        let service = reqres_service::<Req, Resp>(self, topic)?;
        let server = service
            .server_builder()
            .initial_reserved_memory(Qos::of::<Resp>().initial_bytes)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .set_backpressure_handler(super::pubsub::wait_then_fail(
                Qos::of::<Resp>().block_timeout,
            ))
            .create()
            .map_err(local("create server", name))?;
        let (req_events, resp_events) = event_services(self, topic)?;
        Ok(LocalServer {
            server,
            requests: req_events
                .listener_builder()
                .create()
                .map_err(local("create listener", name))?,
            responses: resp_events
                .notifier_builder()
                .create()
                .map_err(local("create notifier", name))?,
            topic: topic.clone(),
            dirty: DirtyTail::default(),
            _message: PhantomData,
        })
    }

    /// A client for `topic` sending `Req` and awaiting `Resp`.
    pub fn client<Req: Message, Resp: Message>(
        &self,
        topic: &TopicName,
    ) -> Result<LocalClient<Req, Resp>, BusError> {
        let name = topic.as_str();
        let service = reqres_service::<Req, Resp>(self, topic)?;
        let client = service
            .client_builder()
            .initial_reserved_memory(Qos::of::<Req>().initial_bytes)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .set_backpressure_handler(super::pubsub::wait_then_fail(
                Qos::of::<Req>().block_timeout,
            ))
            .create()
            .map_err(local("create client", name))?;
        let (req_events, resp_events) = event_services(self, topic)?;
        Ok(LocalClient {
            client,
            requests: req_events
                .notifier_builder()
                .create()
                .map_err(local("create notifier", name))?,
            responses: resp_events
                .listener_builder()
                .create()
                .map_err(local("create listener", name))?,
            topic: topic.clone(),
            dirty: DirtyTail::default(),
            _message: PhantomData,
        })
    }
}

impl<Req: Message, Resp: Message> LocalServer<Req, Resp> {
    /// The next request, if one is queued; never blocks.
    pub fn try_recv(&self) -> Result<Option<LocalRequest<'_, Req, Resp>>, BusError> {
        let active = self
            .server
            .receive()
            .map_err(local("receive request", self.topic.as_str()))?;
        Ok(active.map(|active| LocalRequest {
            active,
            server: self,
        }))
    }

    /// The next request, waiting on the request event up to `timeout`.
    pub fn recv_timeout(
        &self,
        timeout: Duration,
    ) -> Result<Option<LocalRequest<'_, Req, Resp>>, BusError> {
        let deadline = Instant::now() + timeout;
        loop {
            self.drain_events()?;
            if let Some(request) = self.try_recv()? {
                return Ok(Some(request));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.requests
                .timed_wait(|_| {}, left)
                .map_err(local("wait for a request", self.topic.as_str()))?;
        }
    }

    /// Consumes pending request wake-ups (before draining with [`Self::try_recv`]).
    pub fn drain_events(&self) -> Result<(), BusError> {
        self.requests
            .try_wait(|_| {})
            .map(drop)
            .map_err(local("take events", self.topic.as_str()))
    }

    pub(crate) fn listener(&self) -> &Listener<ipc::Service> {
        &self.requests
    }

    /// The topic.
    pub fn topic(&self) -> &TopicName {
        &self.topic
    }
}

impl<Req: Message, Resp: Message> LocalRequest<'_, Req, Resp> {
    /// The request's FlatBuffer bytes.
    pub fn bytes(&self) -> &[u8] {
        self.active.payload_bytes()
    }

    /// Opens the request in place.
    pub fn view(&self) -> Result<Req::Root<'_>, BusError> {
        Req::view(self.bytes()).map_err(|source| BusError::Decode {
            topic: self.server.topic.to_string(),
            source,
        })
    }

    /// Copies the request into its plain struct.
    pub fn decode(&self) -> Result<Req, BusError> {
        Req::decode(self.bytes()).map_err(|source| BusError::Decode {
            topic: self.server.topic.to_string(),
            source,
        })
    }

    /// Builds the response in shared memory, sends it and wakes the client.
    pub fn respond(&self, response: &Resp) -> Result<(), BusError> {
        let name = self.server.topic.as_str();
        let dirty = &self.server.dirty;
        let mut attempt = 0;
        let sample = loop {
            let mut sample = self
                .active
                .loan_flatbuffer()
                .map_err(local("loan a response", name))?;
            self.server.dirty.scrub(sample.flatbuffer_builder());
            let root = response.build(sample.flatbuffer_builder());
            let unfinished = sample.flatbuffer_builder().unfinished_data().len();
            let sample = sample.assume_init(root);
            if !grew(unfinished, sample.payload_bytes().len()) {
                dirty.wrote(sample.payload_bytes().len());
                break sample;
            }
            attempt += 1;
            if attempt == 3 {
                return Err(sizing_error(name, unfinished));
            }
        };
        sample.send().map_err(local("send response", name))?;
        self.server
            .responses
            .notify()
            .map_err(local("notify", name))?;
        Ok(())
    }
}

impl<Req: Message, Resp: Message> LocalClient<Req, Resp> {
    /// Sends `request` and waits up to `timeout` for the first response, copied into `Resp`.
    pub fn request(&self, request: &Req, timeout: Duration) -> Result<Resp, BusError> {
        self.request_with(request, timeout, |bytes| Resp::decode(bytes))
    }

    /// Sends `request` and hands the first response's bytes, still in shared memory, to `read`
    /// (use `Resp::view` there to read without copying).
    pub fn request_with<T>(
        &self,
        request: &Req,
        timeout: Duration,
        read: impl FnOnce(&[u8]) -> Result<T, schema::DecodeError>,
    ) -> Result<T, BusError> {
        let name = self.topic.as_str();
        let dirty = &self.dirty;
        let mut attempt = 0;
        let sample = loop {
            let mut sample = self
                .client
                .loan_flatbuffer()
                .map_err(local("loan a request", name))?;
            self.dirty.scrub(sample.flatbuffer_builder());
            let root = request.build(sample.flatbuffer_builder());
            let unfinished = sample.flatbuffer_builder().unfinished_data().len();
            let sample = sample.assume_init(root);
            if !grew(unfinished, sample.payload_bytes().len()) {
                dirty.wrote(sample.payload_bytes().len());
                break sample;
            }
            attempt += 1;
            if attempt == 3 {
                return Err(sizing_error(name, unfinished));
            }
        };
        let pending = sample.send().map_err(local("send request", name))?;
        self.requests.notify().map_err(local("notify", name))?;
        let deadline = Instant::now() + timeout;
        loop {
            self.responses
                .try_wait(|_| {})
                .map_err(local("take events", name))?;
            if let Some(response) = pending.receive().map_err(local("receive response", name))? {
                return read(response.payload_bytes()).map_err(|source| BusError::Decode {
                    topic: name.to_owned(),
                    source,
                });
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(BusError::Timeout {
                    topic: name.to_owned(),
                    what: "response",
                    timeout,
                });
            }
            self.responses
                .timed_wait(|_| {}, left)
                .map_err(local("wait for a response", name))?;
        }
    }

    /// The topic.
    pub fn topic(&self) -> &TopicName {
        &self.topic
    }
}
