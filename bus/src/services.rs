//! Opening (or creating) the services of a run with the limits of [`crate::Limits`].
//!
//! Every process opens every service it uses with `open_or_create` and the same
//! limits, so start order does not matter. Concurrent creation is retried: while
//! one process creates a service, the others may see it missing, hanging in
//! creation, being created by another instance, not all written yet, or the system
//! in flux — [`Retry::Transient`], retried until [`crate::BusSpec::setup_timeout`].
//! The decision is made on iceoryx2's typed error variants ([`classify`]); a
//! permission error is fatal at once and names the directory it concerns.
//!
//! The `roster` is the one exception: only the world creates it (`create`, exactly
//! one publisher), everyone else only opens it, so no other process can publish on
//! it (see `roster.rs`).

use std::fmt::Debug;
use std::time::{Duration, Instant};

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::{ipc, AllocationStrategy, EventId, ServiceName};
use iceoryx2::service::builder::event::{EventCreateError, EventOpenError, EventOpenOrCreateError};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeCreateError, PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::port_factory::event::PortFactory as EventFactory;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use crate::error::BusError;
use crate::limits::{EventLimits, PubSubLimits, EVENT_DEAD_NOTIFIER};
use crate::names::{control_service_name, control_shard, control_shards, service_name, Topic};
use crate::spec::BusSpec;
use crate::wire::{
    AuctionMsg, Control, FrameHeader, Globals, GoalsHeader, Lifecycle, MessagesHeader, Roster, VehicleState,
};
use cordon_core::frame::MSG_WORDS;

pub(crate) type FramePublisher = Publisher<ipc::Service, [VehicleState], FrameHeader>;
pub(crate) type FrameSubscriber = Subscriber<ipc::Service, [VehicleState], FrameHeader>;
pub(crate) type GlobalsPublisher = Publisher<ipc::Service, Globals, ()>;
pub(crate) type GlobalsSubscriber = Subscriber<ipc::Service, Globals, ()>;
pub(crate) type ControlPublisher = Publisher<ipc::Service, Control, ()>;
pub(crate) type ControlSubscriber = Subscriber<ipc::Service, Control, ()>;
pub(crate) type GoalsPublisher = Publisher<ipc::Service, [[f64; 2]], GoalsHeader>;
pub(crate) type GoalsSubscriber = Subscriber<ipc::Service, [[f64; 2]], GoalsHeader>;
pub(crate) type MessagesPublisher = Publisher<ipc::Service, [[f64; MSG_WORDS]], MessagesHeader>;
pub(crate) type MessagesSubscriber = Subscriber<ipc::Service, [[f64; MSG_WORDS]], MessagesHeader>;
pub(crate) type LifecyclePublisher = Publisher<ipc::Service, Lifecycle, ()>;
pub(crate) type LifecycleSubscriber = Subscriber<ipc::Service, Lifecycle, ()>;
pub(crate) type RosterPublisher = Publisher<ipc::Service, Roster, ()>;
pub(crate) type RosterSubscriber = Subscriber<ipc::Service, Roster, ()>;
pub(crate) type AuctionPublisher = Publisher<ipc::Service, AuctionMsg, ()>;
pub(crate) type AuctionSubscriber = Subscriber<ipc::Service, AuctionMsg, ()>;

/// What to do after a failed open or create.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Retry {
    /// Someone else is creating or removing the service right now: try again.
    Transient,
    /// The files exist but belong to someone we may not read: fatal, name the path.
    Permission,
    /// Anything else (incompatible limits or types, internal failure): fatal.
    Fatal,
}

/// iceoryx2's typed errors of opening or creating a service, classified.
pub(crate) trait Classify: Debug {
    fn classify(&self) -> Retry;
}

impl Classify for PublishSubscribeOpenError {
    fn classify(&self) -> Retry {
        use PublishSubscribeOpenError as O;
        match self {
            O::DoesNotExist | O::HangsInCreation | O::IsMarkedForDestruction | O::ServiceInCorruptedState => {
                Retry::Transient
            }
            O::InsufficientPermissions => Retry::Permission,
            _ => Retry::Fatal,
        }
    }
}

impl Classify for PublishSubscribeCreateError {
    fn classify(&self) -> Retry {
        use PublishSubscribeCreateError as C;
        match self {
            C::AlreadyExists | C::IsBeingCreatedByAnotherInstance | C::HangsInCreation | C::ServiceInCorruptedState => {
                Retry::Transient
            }
            C::InsufficientPermissions => Retry::Permission,
            _ => Retry::Fatal,
        }
    }
}

impl Classify for PublishSubscribeOpenOrCreateError {
    fn classify(&self) -> Retry {
        match self {
            PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(e) => e.classify(),
            PublishSubscribeOpenOrCreateError::PublishSubscribeCreateError(e) => e.classify(),
            PublishSubscribeOpenOrCreateError::SystemInFlux => Retry::Transient,
        }
    }
}

impl Classify for EventOpenOrCreateError {
    fn classify(&self) -> Retry {
        use EventCreateError as C;
        use EventOpenError as O;
        match self {
            EventOpenOrCreateError::EventOpenError(
                O::DoesNotExist | O::HangsInCreation | O::IsMarkedForDestruction | O::ServiceInCorruptedState,
            )
            | EventOpenOrCreateError::EventCreateError(
                C::AlreadyExists | C::IsBeingCreatedByAnotherInstance | C::ServiceInCorruptedState,
            )
            | EventOpenOrCreateError::SystemInFlux => Retry::Transient,
            EventOpenOrCreateError::EventOpenError(O::InsufficientPermissions)
            | EventOpenOrCreateError::EventCreateError(C::InsufficientPermissions) => Retry::Permission,
            _ => Retry::Fatal,
        }
    }
}

/// Where iceoryx2 keeps a run's service files (for messages).
pub(crate) fn service_dir(spec: &BusSpec) -> String {
    match crate::domain::bus_config(&spec.run) {
        Ok(c) => format!("{}{}", c.global.root_path(), c.global.service.directory),
        Err(_) => format!("{}services", crate::IOX_ROOT),
    }
}

/// Retries `f` while its error is transient and the budget lasts.
fn retry<T, E: Classify>(
    spec: &BusSpec,
    what: &str,
    budget: Duration,
    mut f: impl FnMut() -> Result<T, E>,
) -> Result<T, BusError> {
    let start = Instant::now();
    let jitter = u64::from(std::process::id() % 5);
    let mut attempt = 0u64;
    loop {
        match f() {
            Ok(v) => return Ok(v),
            Err(e) => match e.classify() {
                Retry::Permission => {
                    return Err(BusError::Permission { service: what.to_string(), dir: service_dir(spec) });
                }
                Retry::Transient if start.elapsed() < budget => {
                    attempt += 1;
                    std::thread::sleep(Duration::from_millis(1 + jitter + attempt.min(20)));
                }
                _ => {
                    return Err(BusError::iox(format!("open_or_create {what} (after {attempt} retries)"), e));
                }
            },
        }
    }
}

fn name(spec: &BusSpec, topic: Topic) -> Result<(String, ServiceName), BusError> {
    let s = service_name(&spec.run, topic);
    let n = ServiceName::new(&s).map_err(|e| BusError::iox(format!("service name {s:?}"), e))?;
    Ok((s, n))
}

macro_rules! pubsub_limits {
    ($builder:expr, $l:expr) => {
        $builder
            .max_publishers($l.max_publishers)
            .max_subscribers($l.max_subscribers)
            .max_nodes($l.max_nodes)
            .history_size($l.history_size)
            .subscriber_max_buffer_size($l.subscriber_max_buffer_size)
            .subscriber_max_borrowed_samples($l.subscriber_max_borrowed_samples)
            .enable_safe_overflow(true)
    };
}

macro_rules! open_pubsub {
    ($node:expr, $spec:expr, $topic:expr, $payload:ty, $header:ty, $limits:expr) => {{
        let (s, n) = name($spec, $topic)?;
        let l: &PubSubLimits = $limits;
        retry($spec, &s, $spec.setup_timeout, || {
            pubsub_limits!($node.service_builder(&n).publish_subscribe::<$payload>().user_header::<$header>(), l)
                .open_or_create()
        })
    }};
}

fn open_event(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
    topic: Topic,
    l: &EventLimits,
    dead_event: bool,
) -> Result<EventFactory<ipc::Service>, BusError> {
    let (s, n) = name(spec, topic)?;
    retry(spec, &s, spec.setup_timeout, || {
        let b = node
            .service_builder(&n)
            .event()
            .max_notifiers(l.max_notifiers)
            .max_listeners(l.max_listeners)
            .max_nodes(l.max_nodes)
            .event_id_max_value(l.event_id_max_value);
        let b = if dead_event {
            b.notifier_dead_event(EventId::new(EVENT_DEAD_NOTIFIER))
        } else {
            b.disable_notifier_dead_event()
        };
        b.open_or_create()
    })
}

fn port<T, E: Debug>(what: &str, r: Result<T, E>) -> Result<T, BusError> {
    r.map_err(|e| BusError::iox(what.to_owned(), e))
}

fn frame(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
) -> Result<PubSubFactory<ipc::Service, [VehicleState], FrameHeader>, BusError> {
    open_pubsub!(node, spec, Topic::Frame, [VehicleState], FrameHeader, &spec.limits.frame)
}

/// The world's frame publisher: static segment for exactly `n_agents` vehicles.
pub(crate) fn frame_publisher(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<FramePublisher, BusError> {
    let l = &spec.limits.frame;
    port(
        "create frame publisher",
        frame(node, spec)?
            .publisher_builder()
            .initial_max_slice_len(l.max_slice_len)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(l.publisher_max_loaned_samples)
            .create(),
    )
}

pub(crate) fn frame_subscriber(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<FrameSubscriber, BusError> {
    port("create frame subscriber", frame(node, spec)?.subscriber_builder().create())
}

fn globals(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<PubSubFactory<ipc::Service, Globals, ()>, BusError> {
    open_pubsub!(node, spec, Topic::Globals, Globals, (), &spec.limits.globals)
}

pub(crate) fn globals_publisher(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<GlobalsPublisher, BusError> {
    port(
        "create globals publisher",
        globals(node, spec)?
            .publisher_builder()
            .max_loaned_samples(spec.limits.globals.publisher_max_loaned_samples)
            .create(),
    )
}

pub(crate) fn globals_subscriber(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<GlobalsSubscriber, BusError> {
    port("create globals subscriber", globals(node, spec)?.subscriber_builder().create())
}

/// Control shard `shard` (`crate::names::CONTROL_SHARD` agents each).
fn control(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
    shard: usize,
) -> Result<PubSubFactory<ipc::Service, Control, ()>, BusError> {
    let s = control_service_name(&spec.run, shard);
    let n = ServiceName::new(&s).map_err(|e| BusError::iox(format!("service name {s:?}"), e))?;
    let l = &spec.limits.control;
    retry(spec, &s, spec.setup_timeout, || {
        pubsub_limits!(node.service_builder(&n).publish_subscribe::<Control>().user_header::<()>(), l).open_or_create()
    })
}

/// The control publisher of agent number `id` (on its shard).
pub(crate) fn control_publisher(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
    id: usize,
) -> Result<ControlPublisher, BusError> {
    port(
        "create control publisher",
        control(node, spec, control_shard(id))?
            .publisher_builder()
            .max_loaned_samples(spec.limits.control.publisher_max_loaned_samples)
            .create(),
    )
}

/// One subscriber per control shard (the world's).
pub(crate) fn control_subscribers(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
) -> Result<Vec<ControlSubscriber>, BusError> {
    (0..control_shards(spec.shape.fleet.len()))
        .map(|k| port("create control subscriber", control(node, spec, k)?.subscriber_builder().create()))
        .collect()
}

fn goals(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
) -> Result<PubSubFactory<ipc::Service, [[f64; 2]], GoalsHeader>, BusError> {
    open_pubsub!(node, spec, Topic::Goals, [[f64; 2]], GoalsHeader, &spec.limits.goals)
}

pub(crate) fn goals_publisher(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<GoalsPublisher, BusError> {
    let l = &spec.limits.goals;
    port(
        "create goals publisher",
        goals(node, spec)?
            .publisher_builder()
            .initial_max_slice_len(l.max_slice_len)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(l.publisher_max_loaned_samples)
            .create(),
    )
}

pub(crate) fn goals_subscriber(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<GoalsSubscriber, BusError> {
    port("create goals subscriber", goals(node, spec)?.subscriber_builder().create())
}

fn messages(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
) -> Result<PubSubFactory<ipc::Service, [[f64; MSG_WORDS]], MessagesHeader>, BusError> {
    open_pubsub!(node, spec, Topic::Messages, [[f64; MSG_WORDS]], MessagesHeader, &spec.limits.messages)
}

/// The world's messages publisher: static segment for one message per vehicle.
pub(crate) fn messages_publisher(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<MessagesPublisher, BusError> {
    let l = &spec.limits.messages;
    port(
        "create messages publisher",
        messages(node, spec)?
            .publisher_builder()
            .initial_max_slice_len(l.max_slice_len)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(l.publisher_max_loaned_samples)
            .create(),
    )
}

pub(crate) fn messages_subscriber(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<MessagesSubscriber, BusError> {
    port("create messages subscriber", messages(node, spec)?.subscriber_builder().create())
}

fn lifecycle(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
) -> Result<PubSubFactory<ipc::Service, Lifecycle, ()>, BusError> {
    open_pubsub!(node, spec, Topic::Lifecycle, Lifecycle, (), &spec.limits.lifecycle)
}

pub(crate) fn lifecycle_publisher(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<LifecyclePublisher, BusError> {
    port(
        "create lifecycle publisher",
        lifecycle(node, spec)?
            .publisher_builder()
            .max_loaned_samples(spec.limits.lifecycle.publisher_max_loaned_samples)
            .create(),
    )
}

pub(crate) fn lifecycle_subscriber(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<LifecycleSubscriber, BusError> {
    port("create lifecycle subscriber", lifecycle(node, spec)?.subscriber_builder().create())
}

/// The world's roster publisher: the world alone creates the service, with exactly one
/// publisher; a second creator (or an earlier rogue) is an error, never a peer.
pub(crate) fn roster_publisher(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<RosterPublisher, BusError> {
    let (s, n) = name(spec, Topic::Roster)?;
    let l = &spec.limits.roster;
    let service = pubsub_limits!(node.service_builder(&n).publish_subscribe::<Roster>().user_header::<()>(), l)
        .create()
        .map_err(|e| match e.classify() {
            Retry::Permission => BusError::Permission { service: s.clone(), dir: service_dir(spec) },
            _ => BusError::iox(format!("create {s} (the world creates it, once per run)"), e),
        })?;
    port("create roster publisher", service.publisher_builder().max_loaned_samples(1).create())
}

/// Everyone else's roster subscriber, or None while the world has not created the
/// service yet (call again later).
pub(crate) fn roster_subscriber(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
) -> Result<Option<RosterSubscriber>, BusError> {
    let (s, n) = name(spec, Topic::Roster)?;
    let l = &spec.limits.roster;
    let opened = pubsub_limits!(node.service_builder(&n).publish_subscribe::<Roster>().user_header::<()>(), l).open();
    match opened {
        Ok(service) => Ok(Some(port("create roster subscriber", service.subscriber_builder().create())?)),
        Err(e) => match e.classify() {
            Retry::Transient => Ok(None),
            Retry::Permission => Err(BusError::Permission { service: s, dir: service_dir(spec) }),
            Retry::Fatal => Err(BusError::iox(format!("open {s}"), e)),
        },
    }
}

fn auction(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<PubSubFactory<ipc::Service, AuctionMsg, ()>, BusError> {
    open_pubsub!(node, spec, Topic::Auction, AuctionMsg, (), &spec.limits.auction)
}

pub(crate) fn auction_publisher(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<AuctionPublisher, BusError> {
    port(
        "create auction publisher",
        auction(node, spec)?
            .publisher_builder()
            .max_loaned_samples(spec.limits.auction.publisher_max_loaned_samples)
            .create(),
    )
}

pub(crate) fn auction_subscriber(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<AuctionSubscriber, BusError> {
    port("create auction subscriber", auction(node, spec)?.subscriber_builder().create())
}

/// Notifier on an event topic (Events strategy).
pub(crate) fn notifier(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
    topic: Topic,
    event_id: usize,
) -> Result<Notifier<ipc::Service>, BusError> {
    let (l, dead) = event_limits(spec, topic);
    port(
        "create notifier",
        open_event(node, spec, topic, l, dead)?.notifier_builder().default_event_id(EventId::new(event_id)).create(),
    )
}

/// Listener on an event topic (Events strategy).
pub(crate) fn listener(
    node: &Node<ipc::Service>,
    spec: &BusSpec,
    topic: Topic,
) -> Result<Listener<ipc::Service>, BusError> {
    let (l, dead) = event_limits(spec, topic);
    port("create listener", open_event(node, spec, topic, l, dead)?.listener_builder().create())
}

fn event_limits(spec: &BusSpec, topic: Topic) -> (&EventLimits, bool) {
    match topic {
        Topic::FrameEvent => (&spec.limits.frame_event, false),
        Topic::GlobalsEvent => (&spec.limits.globals_event, false),
        Topic::AuctionEvent => (&spec.limits.auction_event, false),
        // The world learns about dead agents (once someone cleans them up).
        _ => (&spec.limits.world_event, true),
    }
}
