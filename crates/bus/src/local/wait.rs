//! Waiting on several subscribers (and servers) at once: a thin layer over iceoryx2's WaitSet.

use std::time::Duration;

use iceoryx2::prelude::*;
use schema::Message;

use super::{LocalServer, LocalSubscriber};
use crate::error::{BusError, local};

/// Waits for events on the listeners of attached ports; no polling.
#[derive(Debug)]
pub struct Waiter {
    waitset: WaitSet<ipc::Service>,
}

/// A port attached to a [`Waiter`]; ask a [`Ready`] whether it was this one.
pub struct Attachment<'w, 'p> {
    guard: WaitSetGuard<'w, 'p, ipc::Service>,
}

impl std::fmt::Debug for Attachment<'_, '_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Attachment")
    }
}

/// One attachment that has events.
#[derive(Debug)]
pub struct Ready {
    id: WaitSetAttachmentId<ipc::Service>,
}

impl Ready {
    /// Whether the event came from `attachment`.
    pub fn is(&self, attachment: &Attachment<'_, '_>) -> bool {
        self.id.has_event_from(&attachment.guard)
    }
}

/// How a wait ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitOutcome {
    /// At least one attachment had events (the callback saw them).
    Events,
    /// The timeout passed without events.
    TimedOut,
}

impl Waiter {
    /// An empty waiter.
    pub fn new() -> Result<Self, BusError> {
        let waitset = WaitSetBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(local("create wait set", "-"))?;
        Ok(Self { waitset })
    }

    /// Wakes the waiter when `subscriber` receives a message.
    pub fn attach<'w, 'p, M: Message>(
        &'w self,
        subscriber: &'p LocalSubscriber<M>,
    ) -> Result<Attachment<'w, 'p>, BusError> {
        let guard = self
            .waitset
            .attach_notification(subscriber.listener())
            .map_err(local("attach to wait set", subscriber.topic().as_str()))?;
        Ok(Attachment { guard })
    }

    /// Wakes the waiter when `server` receives a request.
    pub fn attach_server<'w, 'p, Req: Message, Resp: Message>(
        &'w self,
        server: &'p LocalServer<Req, Resp>,
    ) -> Result<Attachment<'w, 'p>, BusError> {
        let guard = self
            .waitset
            .attach_notification(server.listener())
            .map_err(local("attach to wait set", server.topic().as_str()))?;
        Ok(Attachment { guard })
    }

    /// Blocks until an attachment has events or `timeout` passes; calls `on_ready` once per
    /// attachment with events. The callback should drain that port (`drain_events`, then
    /// `try_recv` until `None`).
    pub fn wait(
        &self,
        timeout: Duration,
        mut on_ready: impl FnMut(Ready),
    ) -> Result<WaitOutcome, BusError> {
        let mut any = false;
        self.waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    any = true;
                    on_ready(Ready { id });
                    CallbackProgression::Continue
                },
                timeout,
            )
            .map_err(local("wait", "-"))?;
        Ok(if any {
            WaitOutcome::Events
        } else {
            WaitOutcome::TimedOut
        })
    }
}
