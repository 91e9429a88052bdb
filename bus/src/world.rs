//! The world's side of the lockstep.

use std::time::{Duration, Instant};

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::ipc;

use cordon_core::frame::{Frame, Globals, Goals};

use crate::domain::create_node_for_publishers;
use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::futex::{TickPage, Woke, NO_LEADER};
use crate::goals::GoalsReader;
use crate::lifecycle::{Announcer, LifecycleWatch, ReadyReport};
use crate::limits::EVENT_FRAME;
use crate::names::{Role, Topic};
use crate::roster::RosterWriter;
use crate::services::{self, ControlSubscriber, FramePublisher, GlobalsSubscriber};
use crate::spec::{BusSpec, WakeStrategy};
use crate::wire::{frame_vehicles, join_id, FrameHeader, Roster, VehicleState, KIND_WORLD, STATE_READY};
use cordon_core::index::Grid;

/// Core slot of the world when pinning.
const WORLD_CORE: u32 = 0;

/// What the world gathered for one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Collected {
    /// The tick.
    pub tick: u64,
    /// `controls[id]`: the control of agent `id` for this tick, if it arrived
    /// (always `None` for agents that were not expected).
    pub controls: Vec<Option<crate::wire::Control>>,
    /// The coordinator's globals for this tick, if they arrived (also when not needed).
    pub globals: Option<Globals>,
    /// Expected agents whose control did not arrive before the deadline, ascending.
    pub missing: Vec<u32>,
    /// Globals were needed and did not arrive before the deadline.
    pub globals_missing: bool,
    /// Time spent inside `collect`.
    pub waited: Duration,
    /// Controls rejected because they did not come from the publisher the agent
    /// registered in its ready announcement: (claimed id, actual publisher id).
    pub rogue: Vec<(u32, u128)>,
}

/// The coordinator's registered publishers (from its ready announcement).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct CoordinatorPublishers {
    globals: u128,
    goals: u128,
}

impl Collected {
    /// Everything expected arrived.
    pub fn complete(&self) -> bool {
        self.missing.is_empty() && !self.globals_missing
    }
}

/// One per port, created once and never moved in a hot path: its size does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Wake {
    Events { frame: Notifier<ipc::Service>, inbox: Listener<ipc::Service> },
    Futex(TickPage),
}

/// The world's port: publishes frames, collects controls and globals.
///
/// Created once per run; the futex page (Futex strategy) is unlinked when it drops.
#[derive(Debug)]
pub struct WorldPort {
    spec: BusSpec,
    frame: FramePublisher,
    /// The neighbour messages' relay (a run with `comm.messages`).
    messages: Option<crate::services::MessagesPublisher>,
    /// One per control shard.
    controls: Vec<ControlSubscriber>,
    globals: GlobalsSubscriber,
    goals: GoalsReader,
    wake: Wake,
    watch: LifecycleWatch,
    announcer: Announcer,
    roster: RosterWriter,
    expected: Vec<bool>,
    /// The control publisher each agent registered when it announced ready.
    registered: Vec<Option<u128>>,
    coordinator: Option<CoordinatorPublishers>,
    need_globals: bool,
    /// Core leaders of the last published frame (Futex with pinning).
    leaders: Vec<u32>,
    /// Real clock: every frame wakes every core's followers (a slow leader must not
    /// hold its core's agents back; [`WorldPort::set_real_time`]).
    wake_all: bool,
    /// What the world dropped (globals, goals, controls, lifecycle).
    dropped: Dropped,
    /// What each agent and the coordinator report they dropped (their latest count).
    peer_dropped: Vec<u32>,
    coordinator_dropped: u32,
    _node: Node<ipc::Service>,
}

impl WorldPort {
    /// Creates the world's node and ports. Until the first `collect`, every agent and
    /// the globals are expected (the futex target of frame 0).
    pub fn new(spec: &BusSpec) -> Result<Self, BusError> {
        // a killed gateway takes all its stand-in publishers at once (docs/hosts.md)
        let leaving = (spec.n_agents() as usize + 2).min(crate::limits::WORLD_EXPIRED_CONNECTION_BUFFER);
        let node = create_node_for_publishers(&spec.run, Role::World, leaving)?;
        let wake = match spec.strategy {
            WakeStrategy::Events => Wake::Events {
                frame: services::notifier(&node, spec, Topic::FrameEvent, EVENT_FRAME)?,
                inbox: services::listener(&node, spec, Topic::WorldEvent)?,
            },
            WakeStrategy::Futex => {
                let mut page = spec.open_tick_page()?;
                page.unlink_on_drop();
                if page.n_cores() > 1 {
                    crate::pinning::pin_to(page.cpu_of(WORLD_CORE));
                }
                Wake::Futex(page)
            }
        };
        let frame = services::frame_publisher(&node, spec)?;
        let mut announcer = Announcer::new(&node, spec, 0, KIND_WORLD)?;
        announcer.register([frame.id().value(), 0]);
        let n = spec.n_agents() as usize;
        let messages = if spec.messages { Some(services::messages_publisher(&node, spec)?) } else { None };
        Ok(WorldPort {
            frame,
            messages,
            controls: services::control_subscribers(&node, spec)?,
            globals: services::globals_subscriber(&node, spec)?,
            goals: GoalsReader::new(services::goals_subscriber(&node, spec)?),
            wake,
            watch: LifecycleWatch::with_node(&node, spec)?,
            announcer,
            roster: RosterWriter::new(&node, spec)?,
            expected: vec![true; n],
            registered: vec![None; n],
            coordinator: None,
            need_globals: true,
            leaders: Vec::new(),
            wake_all: false,
            dropped: Dropped::default(),
            peer_dropped: vec![0; n],
            coordinator_dropped: 0,
            spec: spec.clone(),
            _node: node,
        })
    }

    /// The spec this port was created with.
    pub fn spec(&self) -> &BusSpec {
        &self.spec
    }

    /// Announces the world as ready (for a launcher watching the lifecycle).
    pub fn announce_ready(&mut self) -> Result<(), BusError> {
        self.announcer.announce(STATE_READY)
    }

    /// Waits until every agent (and the coordinator if `expect_coordinator`) announced
    /// ready, the deadline passed or SIGINT / SIGTERM asks this process to stop
    /// ([`crate::process::stop_requested`]). Returns the report either way (check
    /// [`ReadyReport::all_ready`]). An agent's registration is the publisher of its ready
    /// sample on its control service (`crate::lifecycle`); after this returns, the
    /// registrations are fixed (`collect` only counts announcements) and, if everyone is ready, the roster is published
    /// (once), so that every receiver knows whom to listen to before frame 0.
    pub fn wait_ready(&mut self, expect_coordinator: bool, deadline: Instant) -> Result<ReadyReport, BusError> {
        let report = loop {
            self.watch.poll()?;
            self.drain_announcements()?;
            let r = self.watch.report(expect_coordinator);
            if r.all_ready() || Instant::now() >= deadline || crate::process::stop_requested() {
                break r;
            }
            self.announcer.housekeep();
            std::thread::sleep(Duration::from_millis(2));
        };
        self.coordinator = report
            .coordinator
            .map(|l| CoordinatorPublishers { globals: join_id(l.publishers[0]), goals: join_id(l.publishers[1]) });
        if report.all_ready() {
            self.publish_roster()?;
        }
        Ok(report)
    }

    /// Before frame 0: takes the agents' announcements from the control services (the
    /// publisher of an accepted `ready` becomes the agent's registration); a control
    /// cannot come yet and is dropped.
    fn drain_announcements(&mut self) -> Result<(), BusError> {
        for sub in &self.controls {
            while let Some(s) = sub.receive().map_err(|e| BusError::iox("receive control", e))? {
                let c = *s.payload();
                let from = s.header().publisher_id().value();
                drop(s);
                if !c.is_announcement() {
                    self.dropped.note(
                        Topic::Control,
                        Why::Malformed,
                        &format_args!("control of tick {} before frame 0", c.tick),
                    );
                    continue;
                }
                if let Some(l) = self.watch.table().agent(&c, from) {
                    let id = l.id as usize;
                    self.registered[id] = (l.state == STATE_READY).then_some(from).or(self.registered[id]);
                    self.peer_dropped[id] = self.peer_dropped[id].max(c.dropped);
                }
            }
        }
        Ok(())
    }

    /// Publishes the roster (once): who may publish frames, globals and goals.
    fn publish_roster(&mut self) -> Result<(), BusError> {
        if self.roster.sent() {
            return Ok(());
        }
        let id = |v: u128| crate::wire::split_id(v);
        let c = self.coordinator.unwrap_or(CoordinatorPublishers { globals: 0, goals: 0 });
        let messages = self.messages.as_ref().map_or([0, 0], |m| id(m.id().value()));
        self.roster.publish(&Roster {
            frame: id(self.frame.id().value()),
            globals: id(c.globals),
            goals: id(c.goals),
            messages,
        })
    }

    fn drain_goals(&mut self) -> Result<(), BusError> {
        let from = self.coordinator.map(|c| c.goals);
        self.goals.drain(from, &self.spec.shape, &mut self.dropped)
    }

    /// The newest goal set received so far (non-blocking).
    pub fn latest_goals(&mut self) -> Result<Option<&Goals>, BusError> {
        self.drain_goals()?;
        Ok(self.goals.latest())
    }

    /// Waits until a goal set of generation >= `min_generation` arrived.
    pub fn wait_goals(&mut self, min_generation: u32, deadline: Instant) -> Result<&Goals, BusError> {
        let (announcer, roster, shape, dropped) = (&self.announcer, &self.roster, &self.spec.shape, &mut self.dropped);
        let from = self.coordinator.map(|c| c.goals);
        self.goals.wait(min_generation, deadline, |g| {
            announcer.housekeep();
            roster.housekeep();
            g.drain(from, shape, dropped)
        })
    }

    /// The coordinator's latest lifecycle state (`STATE_ASSIGNING` while it computes the
    /// assignment), after reading pending announcements.
    pub fn coordinator_state(&mut self) -> Result<Option<u32>, BusError> {
        self.watch.poll()?;
        Ok(self.watch.coordinator().map(|l| l.state))
    }

    /// What the world itself dropped so far (its lifecycle watch included).
    pub fn dropped(&self) -> Dropped {
        let mut d = self.dropped;
        d.merge(self.watch.dropped());
        d
    }

    /// What the agents (by fleet number) and the coordinator last reported they dropped.
    pub fn peer_dropped(&self) -> (&[u32], u32) {
        (&self.peer_dropped, self.coordinator_dropped)
    }

    /// The lifecycle watch (to poll for `exiting` announcements during the run).
    pub fn lifecycle(&mut self) -> &mut LifecycleWatch {
        &mut self.watch
    }

    fn target(&self) -> u32 {
        self.expected.iter().filter(|&&e| e).count() as u32 + u32::from(self.need_globals)
    }

    /// Per core slot: number of expected agents and the leader (lowest expected
    /// id); empty without pinning.
    fn core_plan(&self, page: &TickPage) -> (Vec<u32>, Vec<u32>) {
        let n = page.n_cores() as usize;
        if n <= 1 {
            return (Vec::new(), Vec::new());
        }
        let mut targets = vec![0; n];
        let mut leaders = vec![NO_LEADER; n];
        for (id, _) in self.expected.iter().enumerate().filter(|(_, &e)| e) {
            targets[id % n] += 1;
            leaders[id % n] = leaders[id % n].min(id as u32);
        }
        (targets, leaders)
    }

    /// Publishes frame(t), its UGVs in the order of `grid` (`cordon_core::index::
    /// ugv_index` of `f`), written straight into the loaned sample, and wakes the
    /// receivers.
    pub fn publish_frame(&mut self, f: &Frame, grid: &Grid) -> Result<(), BusError> {
        let Some(mut slots) = frame_vehicles(f, grid) else {
            return Err(BusError::InvalidSize {
                what: "frame",
                detail: format!(
                    "the index holds {} of {} UGVs (a non-finite position?)",
                    grid.entries().len(),
                    f.ugvs.len()
                ),
            });
        };
        let n = f.ugvs.len() + f.uavs.len();
        self.publish(&FrameHeader::of(f, grid), n, |_| slots.next().unwrap_or_default())
    }

    /// Publishes the messages that go with frame(`tick`) (`msgs`: every vehicle's, in
    /// fleet order, from its control of the previous tick). Call before
    /// [`WorldPort::publish_frame`]: an agent that sees the frame finds them. Nothing
    /// in a run without messages.
    pub fn publish_messages(&mut self, tick: u64, msgs: &[Option<cordon_core::frame::Msg>]) -> Result<(), BusError> {
        let Some(p) = self.messages.as_mut() else { return Ok(()) };
        let max = self.spec.limits.messages.max_slice_len;
        if msgs.len() > max {
            return Err(BusError::InvalidSize {
                what: "messages",
                detail: format!("{} messages, the run was set up for {max}", msgs.len()),
            });
        }
        let mut sample = p.loan_slice_uninit(msgs.len()).map_err(|e| BusError::iox("loan messages", e))?;
        *sample.user_header_mut() = crate::wire::MessagesHeader { tick, n: msgs.len() as u32, _pad: 0 };
        sample
            .write_from_fn(|i| crate::wire::msg_to_wire(msgs.get(i).and_then(|m| m.as_ref())))
            .send()
            .map_err(|e| BusError::iox("send messages", e))?;
        Ok(())
    }

    /// Publishes a frame as it is on the wire, slot `i` of `len` being `slot(i)` (the
    /// stop frame carries no vehicles).
    fn publish(
        &mut self,
        header: &FrameHeader,
        len: usize,
        slot: impl FnMut(usize) -> VehicleState,
    ) -> Result<(), BusError> {
        let max = self.spec.limits.frame.max_slice_len;
        if len > max {
            return Err(BusError::InvalidSize {
                what: "frame",
                detail: format!("{len} vehicles, the run was set up for {max}"),
            });
        }
        let mut new_leaders = Vec::new();
        if let Wake::Futex(page) = &self.wake {
            // Before the frame is visible: agents may answer at once.
            let (targets, leaders) = self.core_plan(page);
            page.set_needs_globals(self.need_globals);
            page.begin_tick(header.tick, self.target(), &targets, &leaders);
            new_leaders = leaders;
        }
        let mut sample = self.frame.loan_slice_uninit(len).map_err(|e| BusError::iox("loan frame", e))?;
        *sample.user_header_mut() = *header;
        sample.write_from_fn(slot).send().map_err(|e| BusError::iox("send frame", e))?;
        match &self.wake {
            Wake::Futex(page) => {
                page.bump_frame();
                if header.is_stop() {
                    page.bump_globals();
                }
                // A core whose leader changed (first frame, or the old leader is
                // no longer expected): its agents sleep on the core word, wake
                // them directly; from now on the new leader sleeps on frame_seq.
                // The stop frame wakes every core: no follower may miss it.
                for (c, l) in new_leaders.iter().enumerate() {
                    if header.is_stop() || self.wake_all || self.leaders.get(c) != Some(l) {
                        page.bump_core(c as u32);
                    }
                }
                self.leaders = new_leaders;
            }
            Wake::Events { frame, .. } => {
                frame.notify().map_err(|e| BusError::iox("notify frame", e))?;
            }
        }
        Ok(())
    }

    /// Publishes the stop frame (no vehicles): every receiver exits.
    pub fn publish_stop(&mut self, tick: u64, t: f64) -> Result<(), BusError> {
        // Receivers accept the stop only from the registered world: a world that gives
        // up before everyone was ready publishes the roster (what it knows) first.
        self.publish_roster()?;
        self.roster.housekeep();
        let header = FrameHeader {
            tick,
            t,
            n_ugv: self.spec.limits.n_ugv,
            n_uav: self.spec.limits.n_uav,
            stop: 1,
            ..Default::default()
        };
        self.publish(&header, 0, |_| VehicleState::default())
    }

    /// Waits until every agent with `expected_ids_alive[id]` sent its control for
    /// `tick` (and the coordinator its globals if `need_globals`), or the deadline
    /// passed. Never blocks past `deadline` (plus one syscall); a timeout is not an
    /// error: see [`Collected::missing`]. The expectation is remembered for the next
    /// `publish_frame`.
    pub fn collect(
        &mut self,
        tick: u64,
        expected_ids_alive: &[bool],
        need_globals: bool,
        deadline: Instant,
    ) -> Result<Collected, BusError> {
        let start = Instant::now();
        let n = self.spec.n_agents() as usize;
        if expected_ids_alive.len() != n {
            return Err(BusError::InvalidSize {
                what: "expected_ids_alive",
                detail: format!("{} entries, the run has {n} agents", expected_ids_alive.len()),
            });
        }
        self.expect(expected_ids_alive, need_globals);
        // goals are read every tick (a rogue's are dropped as they come, not at the
        // next reassignment); the newest generation is kept for wait_goals
        self.drain_goals()?;
        let mut controls = vec![None; n];
        let mut globals = None;
        let mut rogue = Vec::new();
        let mut outstanding = self.target();
        let mut may_spin = !self.spec.world_spin.is_zero();
        loop {
            let seen = match &self.wake {
                Wake::Futex(page) => page.done_word(),
                Wake::Events { .. } => 0,
            };
            self.drain_controls(&mut rogue, |id, c| {
                if c.tick == tick && controls[id].is_none() {
                    controls[id] = Some(c);
                    outstanding -= 1;
                }
            })?;
            self.drain_globals(|g| {
                if g.tick == tick && globals.is_none() {
                    globals = Some(g);
                    if need_globals {
                        outstanding -= 1;
                    }
                }
            })?;
            let now = Instant::now();
            if outstanding == 0 || now >= deadline {
                break;
            }
            let slice = self.spec.slice.min(deadline - now);
            match &self.wake {
                Wake::Futex(page) if may_spin && page.n_cores() > 1 && page.core_complete(WORLD_CORE, tick) => {
                    // Our core has nothing left to run: spin for the other cores
                    // rather than idle until a cross-core wake-up.
                    may_spin = false;
                    let end = now + self.spec.world_spin.min(deadline - now);
                    let mut i = 0u32;
                    while !page.all_complete(tick) {
                        core::hint::spin_loop();
                        i = i.wrapping_add(1);
                        if i.is_multiple_of(64) && Instant::now() >= end {
                            break;
                        }
                    }
                }
                Wake::Futex(page) => {
                    // Even if the count reached the target while data is still
                    // incomplete (a process we no longer expect answered), sleep:
                    // every further increment wakes us.
                    if page.wait_done(seen, slice) == Woke::TimedOut {
                        // No progress for a whole slice: maybe a core leader is
                        // gone; wake every core's followers.
                        for c in 0..self.leaders.len() as u32 {
                            page.bump_core(c);
                        }
                    }
                }
                Wake::Events { inbox, .. } => {
                    inbox.timed_wait(|_| {}, slice).map_err(|e| BusError::iox("wait on world.ev", e))?;
                }
            }
            self.announcer.housekeep();
            self.roster.housekeep();
            // Announcements during the run are only counted (a rogue one is dropped).
            self.watch.poll()?;
        }
        let missing = (0..n as u32).filter(|&i| self.expected[i as usize] && controls[i as usize].is_none()).collect();
        Ok(Collected {
            tick,
            controls,
            globals_missing: need_globals && globals.is_none(),
            globals,
            missing,
            waited: start.elapsed(),
            rogue,
        })
    }

    /// Remembers which agents (and whether the globals) the next frames expect: the
    /// futex page's targets and core plan follow.
    fn expect(&mut self, expected_ids_alive: &[bool], need_globals: bool) {
        if self.expected != expected_ids_alive || self.need_globals != need_globals {
            self.expected.copy_from_slice(expected_ids_alive);
            self.need_globals = need_globals;
            if let Wake::Futex(page) = &self.wake {
                page.set_core_targets(&self.core_plan(page).0);
                page.set_needs_globals(need_globals);
                page.set_target(self.target());
            }
        }
    }

    /// Takes every control sample that has come: a malformed one is dropped and
    /// counted, one from a publisher that is not the claimed agent's registered one goes
    /// to `rogue`, and each one of an expected agent is handed to `take(fleet number, c)`.
    fn drain_controls(
        &mut self,
        rogue: &mut Vec<(u32, u128)>,
        mut take: impl FnMut(usize, crate::wire::Control),
    ) -> Result<(), BusError> {
        for sub in &self.controls {
            while let Some(s) = sub.receive().map_err(|e| BusError::iox("receive control", e))? {
                let c = *s.payload();
                let from = s.header().publisher_id().value();
                drop(s);
                let id = match c.agent(&self.spec.shape.fleet) {
                    Ok(a) => self.spec.shape.fleet.number(a),
                    Err(e) => {
                        self.dropped.note(Topic::Control, Why::Malformed, &e);
                        continue;
                    }
                };
                if self.registered[id].is_some_and(|p| p != from) {
                    rogue.push((c.id, from));
                    continue;
                }
                self.peer_dropped[id] = self.peer_dropped[id].max(c.dropped);
                if c.is_announcement() {
                    // during the run only counted (a repeated `ready`, an `exiting`)
                    self.watch.table().agent(&c, from);
                    continue;
                }
                if self.expected[id] {
                    take(id, c);
                }
            }
        }
        Ok(())
    }

    /// Takes every globals sample that has come from the registered coordinator (a
    /// malformed or foreign one is dropped and counted) and hands it to `take`.
    fn drain_globals(&mut self, mut take: impl FnMut(Globals)) -> Result<(), BusError> {
        while let Some(s) = self.globals.receive().map_err(|e| BusError::iox("receive globals", e))? {
            let w = *s.payload();
            let from = s.header().publisher_id().value();
            drop(s);
            let g = match w.to_model(&self.spec.shape) {
                Ok(g) => g,
                Err(e) => {
                    self.dropped.note(Topic::Globals, Why::Malformed, &e);
                    continue;
                }
            };
            if self.coordinator.is_some_and(|c| c.globals != from) {
                self.dropped.note(Topic::Globals, Why::Unregistered, &format_args!("publisher {from:#x}"));
                continue;
            }
            self.coordinator_dropped = self.coordinator_dropped.max(w.dropped);
            take(g);
        }
        Ok(())
    }

    /// Real clock (docs/realtime.md): from now on every frame wakes every core's
    /// followers, whatever their leader is doing.
    pub fn set_real_time(&mut self) {
        self.wake_all = true;
    }

    /// Real clock: sleeps until `deadline` (never waiting for anyone; the world's own
    /// announcements kept alive every slice), then takes every control and globals
    /// sample that came. `newest[id]` keeps agent `id`'s control of the highest tick
    /// (<= `tick`) seen so far, `globals` the newest globals (tick <= `tick`). Returns
    /// the rejected controls of unregistered publishers.
    pub fn collect_newest(
        &mut self,
        tick: u64,
        expected_ids_alive: &[bool],
        deadline: Instant,
        newest: &mut [Option<crate::wire::Control>],
        globals: &mut Option<Globals>,
    ) -> Result<Vec<(u32, u128)>, BusError> {
        let n = self.spec.n_agents() as usize;
        if expected_ids_alive.len() != n || newest.len() != n {
            return Err(BusError::InvalidSize {
                what: "expected_ids_alive",
                detail: format!("{} entries, the run has {n} agents", expected_ids_alive.len()),
            });
        }
        self.expect(expected_ids_alive, false);
        loop {
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            std::thread::sleep(self.spec.slice.min(deadline - now));
            if let Wake::Events { inbox, .. } = &self.wake {
                // the agents' notifications are not waited for, only drained
                inbox.try_wait(|_| {}).map_err(|e| BusError::iox("drain world.ev", e))?;
            }
            self.announcer.housekeep();
            self.roster.housekeep();
            self.watch.poll()?;
        }
        self.drain_goals()?;
        let mut rogue = Vec::new();
        self.drain_controls(&mut rogue, |id, c| {
            if c.tick <= tick && newest[id].is_none_or(|have| c.tick > have.tick) {
                newest[id] = Some(c);
            }
        })?;
        self.drain_globals(|g| {
            if g.tick <= tick && globals.is_none_or(|have| g.tick > have.tick) {
                *globals = Some(g);
            }
        })?;
        Ok(rogue)
    }
}

impl Drop for WorldPort {
    /// The run is over when the world leaves: remove the files iceoryx2 would
    /// leave in `/dev/shm` (see [`crate::remove_run`] for the full cleanup). The
    /// futex page is unlinked when `wake` drops.
    fn drop(&mut self) {
        crate::cleanup::remove_global_mgmt_segment(&self.spec.run);
    }
}
