//! Every iceoryx2 limit of a run, computed in one place from `(n_ugv, n_uav)`.
//!
//! All processes of a run call [`Limits::new`] with the same numbers and open
//! every service with `open_or_create` and these exact limits, so the start order
//! does not matter: whoever comes first creates the service, everyone else opens
//! a service that is exactly as large as they require (iceoryx2 refuses to open a
//! service whose limits are *smaller* than requested).
//!
//! Why the numbers are what they are:
//! * iceoryx2's defaults are tiny (pub/sub: 8 subscribers, 2 publishers, 20
//!   nodes; event: 16 listeners, 16 notifiers, 36 nodes) — a run has `N + 2`
//!   processes, each with one node that opens most services.
//! * [`EXTRA_PORTS`] leaves room for observers (a launcher waiting for ready, a
//!   recorder, a viewer) and for a restarted process whose dead predecessor has not
//!   been cleaned up yet.
//! * A publisher's data segment holds `subscribers * (buffer + borrowed) +
//!   history + loaned` samples (iceoryx2's formula, see
//!   [`PubSubLimits::samples_per_publisher`]), so buffers are kept as small as the
//!   lockstep allows. The frame segment is the big one
//!   ([`Limits::frame_segment_bytes`]: ~0.3 MB for N = 43, ~170 MB for N = 1024,
//!   a sparse tmpfs file of which only the used chunks are touched).
//! * Nothing is ever lost while a receiver keeps up: the world publishes frame
//!   t+1 only after it holds every control of tick t (or the deadline passed),
//!   the coordinator publishes one globals per frame, and every agent publishes
//!   one control per frame. Buffers of 2 (frame, globals) and 4 (control) absorb
//!   one late sample of the previous tick; with iceoryx2's safe overflow a receiver
//!   that fell behind loses the *oldest* sample, which is the right thing in a
//!   lockstep (nobody wants a stale frame).
//! * History is only used where a subscriber may legitimately appear after the
//!   only publication: goals (published once, history 1) and lifecycle (the world's
//!   and the coordinator's ready + exiting, history 2; agents announce on their
//!   control service and repeat `ready` until the roster arrives, `crate::lifecycle`). iceoryx2 delivers history when the *publisher* updates
//!   its connections (on `send` or `update_connections`), which the ports do in
//!   every wait slice.

use crate::error::BusError;

/// Largest supported number of agents (`n_ugv + n_uav`). The futex page counts
/// controls in 16 bits; shared memory grows with N² (frame segment).
pub const MAX_AGENTS: u32 = 8192;

/// Connections a subscriber keeps after their publisher left with samples it has not
/// read yet (iceoryx2's `subscriber_expired_connection_buffer`, default 128). Every
/// subscriber allocates and touches `this + max_publishers` connection slots of ~3.6 KB
/// at creation: 128 made four 476 KB blocks in every agent process (~1.8 MB of its
/// ~2.8 MB PSS). Publishers leave only at the end of a run or when they die, a few at
/// a time; a sample beyond this buffer is dropped with a warning. Must be at least
/// every service's `subscriber_max_borrowed_samples`.
pub const EXPIRED_CONNECTION_BUFFER: usize = 8;
/// The world's subscribers: room for this many publishers leaving at once with samples
/// unread (a killed gateway takes every stand-in of its host's agents; past it iceoryx2
/// discards them and prints a page-long warning each). One process, so it may cost more.
pub const WORLD_EXPIRED_CONNECTION_BUFFER: usize = 64;

/// Spare publishers / subscribers / listeners / notifiers / nodes per service.
pub const EXTRA_PORTS: usize = 4;

/// Event id: a frame was published.
pub const EVENT_FRAME: usize = 1;
/// Event id: globals were published.
pub const EVENT_GLOBALS: usize = 2;
/// Event id: a control was published.
pub const EVENT_CONTROL: usize = 3;
/// Event id emitted by iceoryx2 when a dead notifier is cleaned up (`notifier_dead_event`).
pub const EVENT_DEAD_NOTIFIER: usize = 4;
/// Event id: a round of the auction is complete.
pub const EVENT_AUCTION: usize = 5;
/// Largest event id used.
pub const EVENT_ID_MAX: usize = 7;

/// Limits of one publish/subscribe service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PubSubLimits {
    /// `max_publishers`.
    pub max_publishers: usize,
    /// `max_subscribers`.
    pub max_subscribers: usize,
    /// `max_nodes`.
    pub max_nodes: usize,
    /// `history_size`.
    pub history_size: usize,
    /// `subscriber_max_buffer_size` (per publisher → subscriber connection).
    pub subscriber_max_buffer_size: usize,
    /// `subscriber_max_borrowed_samples`.
    pub subscriber_max_borrowed_samples: usize,
    /// Publisher `max_loaned_samples`.
    pub publisher_max_loaned_samples: usize,
    /// Publisher `initial_max_slice_len` (1 for non-slice payloads).
    pub max_slice_len: usize,
}

impl PubSubLimits {
    /// Samples in one publisher's data segment (iceoryx2's formula).
    pub fn samples_per_publisher(&self) -> usize {
        self.max_subscribers * (self.subscriber_max_buffer_size + self.subscriber_max_borrowed_samples)
            + self.history_size
            + self.publisher_max_loaned_samples
    }
}

/// Limits of one event service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventLimits {
    /// `max_notifiers`.
    pub max_notifiers: usize,
    /// `max_listeners`.
    pub max_listeners: usize,
    /// `max_nodes`.
    pub max_nodes: usize,
    /// `event_id_max_value`.
    pub event_id_max_value: usize,
}

/// Every limit of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Number of UGVs (agent ids `0..n_ugv`).
    pub n_ugv: u32,
    /// Number of UAVs (agent ids `n_ugv..n_ugv+n_uav`).
    pub n_uav: u32,
    /// `frame`: 1 world → coordinator + N agents.
    pub frame: PubSubLimits,
    /// `globals`: 1 coordinator → N agents + world.
    pub globals: PubSubLimits,
    /// `control`: N agents → world.
    pub control: PubSubLimits,
    /// `goals`: 1 coordinator → N agents + world.
    pub goals: PubSubLimits,
    /// `lifecycle`: world + coordinator → world / launcher (agents announce on `control`).
    pub lifecycle: PubSubLimits,
    /// `roster`: the world → coordinator + N agents, once (exactly one publisher).
    pub roster: PubSubLimits,
    /// `auction`: N_ugv UGV agents → N_ugv UGV agents + coordinator.
    pub auction: PubSubLimits,
    /// `messages`: 1 world → N agents (a run with `comm.messages`).
    pub messages: PubSubLimits,
    /// `frame.ev`: world → coordinator + N agents.
    pub frame_event: EventLimits,
    /// `globals.ev`: coordinator → N agents.
    pub globals_event: EventLimits,
    /// `world.ev`: N agents + coordinator → world.
    pub world_event: EventLimits,
    /// `auction.ev`: N_ugv UGV agents → N_ugv UGV agents.
    pub auction_event: EventLimits,
}

impl Limits {
    /// Computes every limit for `n_ugv + n_uav` agents (1..=[`MAX_AGENTS`]).
    pub fn new(n_ugv: u32, n_uav: u32) -> Result<Self, BusError> {
        let n = n_ugv as u64 + n_uav as u64;
        if n == 0 || n > MAX_AGENTS as u64 {
            return Err(BusError::InvalidSize {
                what: "vehicle count",
                detail: format!("n_ugv + n_uav = {n_ugv} + {n_uav} = {n}, supported: 1..={MAX_AGENTS}"),
            });
        }
        let n = n as usize;
        let extra = EXTRA_PORTS;
        // world + coordinator + N agents + observers.
        let nodes = n + 2 + extra;
        let one_to_all = |buffer, borrowed, slice| PubSubLimits {
            max_publishers: 1 + extra,
            max_subscribers: n + 1 + extra,
            max_nodes: nodes,
            history_size: 0,
            subscriber_max_buffer_size: buffer,
            subscriber_max_borrowed_samples: borrowed,
            publisher_max_loaned_samples: 2,
            max_slice_len: slice,
        };
        let event = |notifiers, listeners| EventLimits {
            max_notifiers: notifiers,
            max_listeners: listeners,
            max_nodes: nodes,
            event_id_max_value: EVENT_ID_MAX,
        };
        Ok(Limits {
            n_ugv,
            n_uav,
            // Receivers hold one frame view (an agent, while it steps) plus the stash
            // and the sample being received (`crate::frame`).
            frame: one_to_all(2, 3, n),
            globals: one_to_all(2, 2, 1),
            // an agent holds the tick's sample while it steps, plus the one received
            messages: one_to_all(2, 2, n),
            control: PubSubLimits {
                // each shard's agents (`crate::names::CONTROL_SHARD`)
                max_publishers: n.min(crate::names::CONTROL_SHARD) + extra,
                max_subscribers: 1 + extra,
                max_nodes: nodes,
                history_size: 0,
                // control(t) plus up to 3 late ones of earlier ticks.
                subscriber_max_buffer_size: 4,
                subscriber_max_borrowed_samples: 2,
                publisher_max_loaned_samples: 2,
                max_slice_len: 1,
            },
            // Published once at start: late subscribers get it from the history.
            goals: PubSubLimits { history_size: 1, ..one_to_all(2, 1, n_ugv.max(1) as usize) },
            lifecycle: PubSubLimits {
                max_publishers: 2 + extra,
                max_subscribers: 1 + extra,
                max_nodes: nodes,
                // ready + exiting of each publisher survive until someone subscribes.
                history_size: 2,
                subscriber_max_buffer_size: 4,
                subscriber_max_borrowed_samples: 1,
                publisher_max_loaned_samples: 1,
                max_slice_len: 1,
            },
            // Published once before frame 0 by the world alone; late subscribers get it
            // from the history.
            roster: PubSubLimits {
                max_publishers: 1,
                max_subscribers: n + 1 + extra,
                max_nodes: nodes,
                history_size: 1,
                subscriber_max_buffer_size: 1,
                subscriber_max_borrowed_samples: 1,
                publisher_max_loaned_samples: 1,
                max_slice_len: 1,
            },
            // Each UGV agent sends one message per round and waits for everyone's
            // before the next, so a connection holds at most its publisher's messages
            // of rounds r and r + 1 and its result: 4 per publisher, i.e. room for two
            // whole rounds of bids per subscriber. The coordinator only reads the
            // results (the newest sample of each publisher, never lost to overflow).
            auction: PubSubLimits {
                max_publishers: n_ugv as usize + extra,
                max_subscribers: n_ugv as usize + 1 + extra,
                max_nodes: nodes,
                history_size: 0,
                subscriber_max_buffer_size: 4,
                subscriber_max_borrowed_samples: 1,
                publisher_max_loaned_samples: 1,
                max_slice_len: 1,
            },
            frame_event: event(1 + extra, n + 1 + extra),
            globals_event: event(1 + extra, n + 1 + extra),
            world_event: event(n + 1 + extra, 1 + extra),
            auction_event: event(n_ugv as usize + extra, n_ugv as usize + extra),
        })
    }

    /// `n_ugv + n_uav`.
    pub fn n_agents(&self) -> u32 {
        self.n_ugv + self.n_uav
    }

    /// `max_nodes` of every service.
    pub fn max_nodes(&self) -> usize {
        self.frame.max_nodes
    }

    /// Approximate size of the world's frame data segment in bytes (payload only;
    /// iceoryx2 adds a small header per chunk).
    pub fn frame_segment_bytes(&self) -> usize {
        let chunk = core::mem::size_of::<crate::wire::FrameHeader>()
            + self.frame.max_slice_len * core::mem::size_of::<crate::wire::VehicleState>();
        self.frame.samples_per_publisher() * chunk
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_empty_and_too_large() {
        assert!(Limits::new(0, 0).is_err());
        assert!(Limits::new(MAX_AGENTS, 1).is_err());
        assert!(Limits::new(u32::MAX, u32::MAX).is_err());
        assert!(Limits::new(MAX_AGENTS, 0).is_ok());
    }

    #[test]
    fn every_process_fits() {
        for (u, a) in [(1, 0), (0, 1), (20, 21), (11, 32), (512, 512)] {
            let l = Limits::new(u, a).unwrap();
            let n = (u + a) as usize;
            let procs = n + 2;
            // defaults would be 8 / 2 / 20 and 16 / 16 / 36
            assert!(l.frame.max_subscribers > n, "coordinator + N agents");
            assert!(l.globals.max_subscribers > n, "N agents + world");
            assert!(l.control.max_publishers >= n.min(crate::names::CONTROL_SHARD));
            assert!(l.lifecycle.max_publishers >= 2, "world + coordinator");
            assert!(l.goals.max_subscribers > n);
            assert!(l.frame_event.max_listeners > n);
            assert!(l.globals_event.max_listeners >= n);
            assert!(l.world_event.max_notifiers > n);
            assert!(l.auction.max_publishers >= u as usize && l.auction.max_subscribers > u as usize);
            assert!(l.auction.subscriber_max_buffer_size >= 3, "rounds r, r + 1 and the result");
            assert!(l.auction_event.max_notifiers >= u as usize && l.auction_event.max_listeners >= u as usize);
            for p in [l.frame, l.globals, l.control, l.goals, l.lifecycle, l.roster, l.auction] {
                assert!(p.max_nodes >= procs);
                assert!(p.subscriber_max_buffer_size >= 1);
                assert!(p.subscriber_max_borrowed_samples >= 1);
                assert!(p.subscriber_max_buffer_size >= p.history_size);
            }
            for e in [l.frame_event, l.globals_event, l.world_event, l.auction_event] {
                assert!(e.max_nodes >= procs);
                assert!(e.event_id_max_value >= EVENT_DEAD_NOTIFIER);
            }
            assert_eq!(l.frame.max_slice_len, n);
            assert_eq!(l.goals.max_slice_len, (u as usize).max(1));
        }
    }

    #[test]
    fn supports_1024_agents_with_bounded_memory() {
        let l = Limits::new(512, 512).unwrap();
        assert!(l.frame.max_subscribers >= 1025);
        assert!(l.frame_segment_bytes() < 256 << 20, "{}", l.frame_segment_bytes());
        let small = Limits::new(20, 21).unwrap();
        assert!(small.frame_segment_bytes() < 1 << 20);
    }
}
