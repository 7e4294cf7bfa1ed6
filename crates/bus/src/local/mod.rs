//! Local transport: iceoryx2 0.10 shared memory, zero copy both ways.
//!
//! Every message type travels as `Flatbuffer<M::Root>`: the publisher's FlatBuffer builder writes
//! straight into the loaned shared-memory chunk, and the subscriber verifies and reads it in place.
//! Each pub/sub service has an event service of the same name; publishers notify it after every
//! send, so subscribers wait on a listener (alone, or several in a [`Waiter`]) instead of polling.
//!
//! Ports are not `Send` under `ipc::Service`: a [`LocalBus`] (one iceoryx2 node) and the ports it
//! makes belong to the thread that created them. An actor with several threads makes one
//! `LocalBus` per thread from the same [`LocalConfig`] (which is `Send + Clone`).

mod cleanup;
mod pubsub;
mod qos;
mod reqres;
mod wait;

use std::path::{Path, PathBuf};

use iceoryx2::config::Config;
use iceoryx2::prelude::*;

use crate::error::{BusError, local};
use crate::topic::TopicName;

pub use cleanup::{CleanupReport, cleanup_dead_nodes, leave_domain, remove_domain};
pub use pubsub::{LocalPublisher, LocalSample, LocalSubscriber};
pub use qos::Qos;
pub use reqres::{LocalClient, LocalRequest, LocalServer};
pub use wait::{Attachment, Ready, WaitOutcome, Waiter};

/// Where a bus lives: the iceoryx2 prefix that separates runs (and tests), the pipeline whose
/// topics it speaks, and where the binary schemas are written for iceoryx2 to read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LocalConfig {
    /// Prefix of every iceoryx2 resource (shared memory, sockets): `iox2_` by default; tests and
    /// parallel runs each use their own.
    pub prefix: String,
    /// The pipeline name, the second segment of every topic.
    pub pipeline: String,
    /// Directory for the `.bfbs` files iceoryx2 stores as each service's type definition.
    pub schema_dir: PathBuf,
}

impl LocalConfig {
    /// A config for `pipeline` under iceoryx2's default prefix.
    pub fn new(pipeline: &str) -> Self {
        Self {
            prefix: "iox2_".to_owned(),
            pipeline: pipeline.to_owned(),
            schema_dir: default_schema_dir(),
        }
    }

    /// The same config under another iceoryx2 prefix (letters, digits, `_`; ends in `_`).
    pub fn with_prefix(mut self, prefix: &str) -> Self {
        self.prefix = prefix.to_owned();
        self
    }

    /// A config with a prefix unique to this process and call, for tests that run in parallel.
    pub fn unique(pipeline: &str) -> Self {
        use std::sync::atomic::{AtomicU32, Ordering};
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        Self::new(pipeline).with_prefix(&format!("vt{}x{n}_", std::process::id()))
    }

    pub(crate) fn iceoryx_config(&self) -> Result<Config, BusError> {
        let mut config = Config::default();
        config.global.prefix =
            FileName::new(self.prefix.as_bytes()).map_err(local("use prefix", &self.prefix))?;
        // iceoryx2 keeps a file per service and node under its root folder (/tmp/iceoryx2 by
        // default) and fsyncs each as it writes it: about a hundred fsyncs to start a pipeline,
        // which took 0.8-1.9 s on this machine's disk. On tmpfs an fsync costs nothing, and
        // the files are as volatile as the shared memory they describe anyway. (iceoryx2's own
        // `iox2` tool then needs this root in its config to list the services.)
        if Path::new(TMPFS_ROOT_PARENT).is_dir() {
            let root = iceoryx2_bb_system_types::path::Path::new(TMPFS_ROOT.as_bytes())
                .map_err(local("use root folder", TMPFS_ROOT))?;
            config.global.set_root_path(&root);
        }
        Ok(config)
    }
}

/// Where iceoryx2's files go when tmpfs is there (Linux): see [`LocalConfig::iceoryx_config`].
pub const TMPFS_ROOT: &str = "/dev/shm/iceoryx2/";
const TMPFS_ROOT_PARENT: &str = "/dev/shm";

/// `$TMPDIR/vlm-tamp-schema-<hash>`: content-addressed, so builds with different schemas never
/// share (and fight over) one file.
fn default_schema_dir() -> PathBuf {
    // FNV-1a over every binary schema: stable across builds with the same schemas.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for m in schema::all_messages() {
        for &b in m.bfbs {
            hash = (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    std::env::temp_dir().join(format!("vlm-tamp-schema-{hash:016x}"))
}

/// One iceoryx2 node: makes the ports of one thread.
#[derive(Debug)]
pub struct LocalBus {
    node: Node<ipc::Service>,
    config: LocalConfig,
}

impl LocalBus {
    /// Creates a node named `name` (the actor's name, shown by `iox2 node list`).
    pub fn new(config: &LocalConfig, name: &str) -> Result<Self, BusError> {
        let iox = config.iceoryx_config()?;
        let node_name = NodeName::new(name).map_err(local("name node", name))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&iox)
            // The supervisor decides about Ctrl-C; iceoryx2 must not swallow it.
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(local("create node", name))?;
        std::fs::create_dir_all(&config.schema_dir).map_err(|source| BusError::Io {
            path: config.schema_dir.display().to_string(),
            source,
        })?;
        Ok(Self {
            node,
            config: config.clone(),
        })
    }

    /// The config this bus was made from.
    pub fn config(&self) -> &LocalConfig {
        &self.config
    }

    /// The topic name of `topic` in this bus's pipeline.
    pub fn topic(&self, topic: &str) -> Result<TopicName, BusError> {
        Ok(TopicName::new(&self.config.pipeline, topic)?)
    }

    pub(crate) fn node(&self) -> &Node<ipc::Service> {
        &self.node
    }

    /// Writes `M`'s binary schema where iceoryx2 will read it and returns that path.
    pub(crate) fn schema_path<M: schema::Message>(&self) -> Result<FilePath, BusError> {
        let path = self.config.schema_dir.join(M::BFBS_FILE);
        write_if_changed(&path, M::BFBS)?;
        let text = path.to_str().ok_or_else(|| BusError::Io {
            path: path.display().to_string(),
            source: std::io::Error::other("schema path is not UTF-8; set TMPDIR to a plain path"),
        })?;
        FilePath::new(text.as_bytes()).map_err(local("use schema path", M::NAME))
    }
}

/// Writes `bytes` to `path` unless it already holds them; atomic (temp file + rename) so
/// processes starting at once never read a half-written schema.
fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<(), BusError> {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(());
    }
    let io = |source| BusError::Io {
        path: path.display().to_string(),
        source,
    };
    // Unique per process and call: threads of one process open services at once too.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = path.with_extension(format!("tmp{}-{n}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// The service name of a topic.
pub(crate) fn service_name(topic: &str) -> Result<ServiceName, BusError> {
    ServiceName::new(topic).map_err(local("name service", topic))
}

/// Retries an iceoryx2 `open_or_create` while another process is still setting the service
/// up. Actors start at once and open the same services; iceoryx2 0.10 reports a service whose
/// configuration another process has not finished writing as corrupted (or hanging in
/// creation, or in flux), and its own retry loop gives up on those at once. A truly broken
/// service still fails, after `OPEN_RETRY_FOR`.
pub(crate) fn open_retrying<T, E: std::fmt::Debug>(
    what: &str,
    mut open: impl FnMut() -> Result<T, E>,
    transient: impl Fn(&E) -> bool,
) -> Result<T, E> {
    let deadline = std::time::Instant::now() + OPEN_RETRY_FOR;
    let mut pause = std::time::Duration::from_millis(1);
    loop {
        match open() {
            Err(e) if transient(&e) && std::time::Instant::now() < deadline => {
                tracing::debug!("{what}: {e:?} (another process is setting it up?); retrying");
                std::thread::sleep(pause);
                pause = (pause * 2).min(std::time::Duration::from_millis(50));
            }
            r => return r,
        }
    }
}

/// How long [`open_retrying`] keeps trying.
const OPEN_RETRY_FOR: std::time::Duration = std::time::Duration::from_secs(2);

/// The pub/sub open-or-create failures that another process's concurrent creation causes.
pub(crate) fn pubsub_transient(
    e: &iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError,
) -> bool {
    use iceoryx2::service::builder::publish_subscribe::{
        PublishSubscribeCreateError as C, PublishSubscribeOpenError as O,
        PublishSubscribeOpenOrCreateError as E,
    };
    matches!(
        e,
        E::SystemInFlux
            | E::PublishSubscribeOpenError(
                O::ServiceInCorruptedState | O::HangsInCreation | O::IsMarkedForDestruction
            )
            | E::PublishSubscribeCreateError(
                C::ServiceInCorruptedState
                    | C::HangsInCreation
                    | C::IsBeingCreatedByAnotherInstance
            )
    )
}

/// The event open-or-create failures that another process's concurrent creation causes.
pub(crate) fn event_transient(
    e: &iceoryx2::service::builder::event::EventOpenOrCreateError,
) -> bool {
    use iceoryx2::service::builder::event::{
        EventCreateError as C, EventOpenError as O, EventOpenOrCreateError as E,
    };
    matches!(
        e,
        E::SystemInFlux
            | E::EventOpenError(
                O::ServiceInCorruptedState | O::HangsInCreation | O::IsMarkedForDestruction
            )
            | E::EventCreateError(C::ServiceInCorruptedState | C::IsBeingCreatedByAnotherInstance)
    )
}

/// The request-response open-or-create failures that another process's concurrent creation
/// causes.
pub(crate) fn reqres_transient(
    e: &iceoryx2::service::builder::request_response::RequestResponseOpenOrCreateError,
) -> bool {
    use iceoryx2::service::builder::request_response::{
        RequestResponseCreateError as C, RequestResponseOpenError as O,
        RequestResponseOpenOrCreateError as E,
    };
    matches!(
        e,
        E::SystemInFlux
            | E::RequestResponseOpenError(
                O::ServiceInCorruptedState | O::HangsInCreation | O::IsMarkedForDestruction
            )
            | E::RequestResponseCreateError(
                C::ServiceInCorruptedState
                    | C::HangsInCreation
                    | C::IsBeingCreatedByAnotherInstance
            )
    )
}
