"""One agent's side of a cordon run over iceoryx2 (docs/protocol.md): the run's domain
config, the services with the run's exact limits, registration, and the waits of the
lockstep with either wake strategy."""

import ctypes
import math
import os
import time

import iceoryx2 as iox2
import numpy as np

from . import wire
from .futex import TickPage

IOX_ROOT = "/dev/shm/cordon-iceoryx2/"
EXTRA_PORTS = 4
EXPIRED_CONNECTION_BUFFER = 8
CONTROL_SHARD = 64
EVENT_FRAME, EVENT_GLOBALS, EVENT_CONTROL, EVENT_DEAD_NOTIFIER, EVENT_ID_MAX = 1, 2, 3, 4, 7
SETUP_TIMEOUT_S = 20.0

# one frame slot as numpy sees it (40 bytes, VehicleState)
SLOT = np.dtype([("pos", "<f8", (2,)), ("vel", "<f8", (2,)), ("flags", "<u4"), ("id", "<u4")])
assert SLOT.itemsize == ctypes.sizeof(wire.VehicleState)


class BusError(Exception):
    pass


class Stopped(Exception):
    """The world sent the stop frame: the run is over."""


class Superseded(Exception):
    """A newer tick arrived while waiting: this agent fell behind."""


def config(run_id: str):
    """The run's iceoryx2 config (bus/src/domain.rs `bus_config`)."""
    c = iox2.config.default()
    c.global_cfg.prefix = iox2.FileName.new(f"cordon.{run_id}.")
    c.global_cfg.root_path = iox2.Path.new(IOX_ROOT)
    c.global_cfg.node.cleanup_dead_nodes_on_creation = False
    c.global_cfg.node.cleanup_dead_nodes_on_destruction = False
    c.global_cfg.service.cleanup_dead_nodes_on_open = False
    c.defaults.publish_subscribe.subscriber_expired_connection_buffer = EXPIRED_CONNECTION_BUFFER
    return c


def limits(n_ugv: int, n_uav: int) -> dict:
    """Every static limit of the services an agent opens (bus/src/limits.rs `Limits::new`):
    (max_publishers, max_subscribers, max_nodes, history, buffer, borrowed, loaned)."""
    n = n_ugv + n_uav
    x = EXTRA_PORTS
    nodes = n + 2 + x

    def one_to_all(buf, borrowed, history=0):
        return (1 + x, n + 1 + x, nodes, history, buf, borrowed, 2)

    return {
        "frame": one_to_all(2, 3),
        "globals": one_to_all(2, 2),
        "messages": one_to_all(2, 2),
        "control": (min(n, CONTROL_SHARD) + x, 1 + x, nodes, 0, 4, 2, 2),
        "goals": one_to_all(2, 1, history=1),
        "lifecycle": (2 + x, 1 + x, nodes, 2, 4, 1, 1),  # world + coordinator; agents announce on control
        "roster": (1, n + 1 + x, nodes, 1, 1, 1, 1),
        # events: (max_notifiers, max_listeners, max_nodes, dead-notifier event)
        "frame.ev": (1 + x, n + 1 + x, nodes, None),
        "globals.ev": (1 + x, n + 1 + x, nodes, None),
        "world.ev": (n + 1 + x, 1 + x, nodes, EVENT_DEAD_NOTIFIER),
    }


def _retry(what, f, budget_s=SETUP_TIMEOUT_S):
    """open_or_create while another process creates the same service fails transiently."""
    end = time.monotonic() + budget_s
    attempt = 0
    while True:
        try:
            return f()
        except Exception as e:  # iceoryx2's typed errors
            text = f"{type(e).__name__}: {e}"
            if "Permission" in text or time.monotonic() > end or not any(
                    k in text for k in ("DoesNotExist", "InCreation", "Flux", "AlreadyExists", "Corrupted",
                                        "BeingCreated", "MarkedForDestruction")):
                raise BusError(f"open_or_create {what} (after {attempt} retries): {text}") from None
            attempt += 1
            time.sleep(0.001 * (1 + min(attempt, 20)))


class AgentPort:
    """The ports of agent number `number` (fleet order: UGVs first)."""

    def __init__(self, run_id: str, n_ugv: int, n_uav: int, number: int, strategy: str,
                 globals_: bool, goals: bool, pin: bool = True):
        self.run, self.n_ugv, self.n_uav, self.id = run_id, n_ugv, n_uav, number
        n = n_ugv + n_uav
        self.n = n
        self.slice_s = max(0.020, 100e-6 * n)
        self.lim = limits(n_ugv, n_uav)
        self.node = iox2.NodeBuilder.new().name(iox2.NodeName.new(f"cordon/{run_id}/agent/{number}")).config(
            config(run_id)).signal_handling_mode(iox2.SignalHandlingMode.Disabled).create(iox2.ServiceType.Ipc)
        self.strategy = strategy
        self.page = None
        self.core = None
        if strategy == "futex":
            self.page = TickPage(run_id, n, SETUP_TIMEOUT_S)
            if self.page.n_cores > 1:
                self.core = number % self.page.n_cores
                if pin:
                    try:
                        os.sched_setaffinity(0, {self.page.cpu_of(self.core)})
                    except OSError:
                        pass  # best effort, as in Rust
        elif strategy == "events":
            self.frame_listener = self._event("frame.ev").listener_builder().create()
            self.globals_listener = self._event("globals.ev").listener_builder().create()
            self.world_notifier = self._event("world.ev").notifier_builder().default_event_id(
                iox2.EventId.new(EVENT_CONTROL)).create()
        else:
            raise BusError(f'--strategy: {strategy!r} is neither "futex" nor "events"')
        self.frames = self._pubsub("frame", iox2.Slice[wire.VehicleState], wire.FrameHeader).subscriber_builder().create()
        self.globals = (self._pubsub("globals", wire.Globals, None).subscriber_builder().create() if globals_ else None)
        self.goals = (self._pubsub("goals", iox2.Slice[wire.Point], wire.GoalsHeader).subscriber_builder().create()
                      if goals else None)
        control = self._pubsub(f"control.{number // CONTROL_SHARD}", wire.Control, None, limits_of="control")
        self.control = control.publisher_builder().max_loaned_samples(self.lim["control"][6]).create()
        self.roster_sub = None
        self.roster = None  # (frame, globals, goals) publisher ids (the Python agent reads no messages)
        self.stash = None  # (header copy, slots) of the newest frame not yet taken
        self.newest_goals = None  # (generation, points)
        self.dropped = 0
        self.state = 0  # the last state announced
        self.exiting_sent = False

    # -- services --------------------------------------------------------------------
    def _name(self, topic):
        return iox2.ServiceName.new(f"cordon/{self.run}/{topic}")

    def _pubsub(self, topic, payload, header, limits_of=None, open_only=False):
        mp, ms, nodes, hist, buf, borrowed, _ = self.lim[limits_of or topic]

        def build():
            b = self.node.service_builder(self._name(topic)).publish_subscribe(payload)
            if header is not None:
                b = b.user_header(header)
            b = (b.max_publishers(mp).max_subscribers(ms).max_nodes(nodes).history_size(hist)
                 .subscriber_max_buffer_size(buf).subscriber_max_borrowed_samples(borrowed).enable_safe_overflow(True))
            return b.open() if open_only else b.open_or_create()

        if open_only:
            return build()
        return _retry(f"cordon/{self.run}/{topic}", build)

    def _event(self, topic):
        notifiers, listeners, nodes, dead = self.lim[topic]

        def build():
            b = (self.node.service_builder(self._name(topic)).event().max_notifiers(notifiers)
                 .max_listeners(listeners).max_nodes(nodes).event_id_max_value(EVENT_ID_MAX))
            b = b.notifier_dead_event(iox2.EventId.new(dead)) if dead is not None else b.disable_notifier_dead_event()
            return b.open_or_create()

        return _retry(f"cordon/{self.run}/{topic}", build)

    # -- registration ----------------------------------------------------------------
    def announce(self, state: int) -> None:
        """Announce `state` on the control service: the publisher of the ready sample is
        this agent's registration (bus/src/lifecycle.rs)."""
        self.state = state
        self.exiting_sent |= state == wire.STATE_EXITING
        self.control.send_copy(wire.Control(id=self.id, pid=os.getpid(), state=state, dropped=self.dropped,
                                            msg=(math.nan,) * wire.MSG_WORDS))

    def housekeep(self) -> None:
        """Repeat `ready` until the roster shows the world took it (controls keep no
        history for a world that subscribed after the announcement)."""
        if self.state == wire.STATE_READY and self.roster is None:
            try:
                self.announce(wire.STATE_READY)
            except Exception:
                pass  # only delays the announcement to the next slice

    def poll_roster(self):
        if self.roster is None:
            if self.roster_sub is None:
                try:
                    svc = self._pubsub("roster", wire.Roster, None, open_only=True)
                    self.roster_sub = svc.subscriber_builder().create()
                except Exception:
                    return None  # not created by the world yet
            while (s := self.roster_sub.receive()) is not None:
                r = s.payload().contents
                self.roster = (wire.join_id(r.frame), wire.join_id(r.globals), wire.join_id(r.goals))
                s.delete()
        return self.roster

    # -- waits -----------------------------------------------------------------------
    def _token(self, seq_off):
        p = self.page
        if p is None:
            return 0, None
        if self.core is not None and p.load(p.core_off(self.core) + 12) != self.id:
            off = p.core_off(self.core)
            return p.load(off), off
        return p.load(seq_off), seq_off

    def _fan_out(self):
        p = self.page
        if p is not None and self.core is not None and p.load(p.core_off(self.core) + 12) == self.id:
            p.bump(p.core_off(self.core))

    def _sleep(self, word, seen, slice_s, listener):
        if self.page is not None:
            self.page.wait(word, seen, slice_s)
        else:
            listener.timed_wait(iox2.Duration.from_secs_f64(slice_s))
        self.housekeep()

    def _bounded(self, what, deadline, seq_off, listener, poll):
        while True:
            seen, word = self._token(seq_off)
            v = poll()
            if v is not None:
                self._fan_out()
                return v
            now = time.monotonic()
            if now >= deadline:
                raise TimeoutError(f"{what}: nothing for {self.slice_s:.3f} s slices until the deadline")
            self._sleep(word, seen, min(self.slice_s, deadline - now), listener)

    def _drain_frames(self):
        reg = self.poll_roster()
        if reg is None:
            return  # samples wait in the subscriber until the world's publisher is known
        while (s := self.frames.receive()) is not None:
            h = wire.FrameHeader.from_buffer_copy(s.user_header().contents)
            # the element count from iceoryx2's header: Slice.len() of a received sample
            # is its length in bytes in the 0.10.0 bindings
            count = s.header.number_of_elements
            ok = s.header.publisher_id.value == reg[0] and h.n_ugv == self.n_ugv and h.n_uav == self.n_uav \
                and count == (0 if h.stop else self.n)
            if ok and not h.stop:
                raw = (ctypes.c_char * (count * SLOT.itemsize)).from_address(s.payload().as_ptr())
                slots = np.frombuffer(raw, dtype=SLOT).copy()
                ok = math.isfinite(h.t) and bool(np.isfinite(slots["pos"]).all() and np.isfinite(slots["vel"]).all())
            else:
                slots = None
            s.delete()
            if not ok:
                self.dropped += 1
                continue
            if self.stash is not None and self.stash[0].stop:
                continue  # the stop is final
            if self.stash is None or h.stop or h.tick >= self.stash[0].tick:
                self.stash = (h, slots)

    def wait_frame(self, after, deadline):
        """The newest frame with tick > `after` (any if None): (header, slots). Raises Stopped."""
        page_seq = 192  # futex OFF_FRAME_SEQ

        def poll():
            self._drain_frames()
            if self.stash is None:
                return None
            h, slots = self.stash
            if h.stop:
                raise Stopped()
            if after is not None and h.tick <= after:
                return None
            self.stash = None
            return h, slots

        return self._bounded("frame", deadline, page_seq, getattr(self, "frame_listener", None), poll)

    def wait_globals(self, tick, deadline):
        """globals(tick) from the registered coordinator. Raises Superseded, Stopped."""
        page_seq = 256  # futex OFF_GLOBALS_SEQ

        def poll():
            reg = self.poll_roster()
            found, newest = None, None
            while (s := self.globals.receive()) is not None:
                g = wire.Globals.from_buffer_copy(s.payload().contents)
                from_ = s.header.publisher_id.value
                s.delete()
                if not all(math.isfinite(v) for v in (g.gamma, g.log_beta, g.phi_g, g.gamma_a, g.log_beta_a)) \
                        or reg is None or from_ != reg[1]:
                    self.dropped += 1
                    continue
                if g.tick == tick:
                    found = g
                elif g.tick > tick:
                    newest = g.tick
            if found is not None:
                return found
            if newest is not None:
                raise Superseded()
            self._drain_frames()
            if self.stash is not None:
                if self.stash[0].stop:
                    raise Stopped()
                if self.stash[0].tick > tick:
                    raise Superseded()
            return None

        return self._bounded("globals", deadline, page_seq, getattr(self, "globals_listener", None), poll)

    def poll_goals(self):
        """The newest goal set from the registered coordinator: (generation, points n_ugv x 2) or None."""
        reg = self.poll_roster()
        if reg is not None:
            while (s := self.goals.receive()) is not None:
                h = s.user_header().contents
                gen, n = h.generation, h.n
                ok = s.header.publisher_id.value == reg[2] and n == self.n_ugv and s.header.number_of_elements == n
                pts = None
                if ok:
                    raw = (ctypes.c_char * (n * 16)).from_address(s.payload().as_ptr())
                    pts = np.frombuffer(raw, dtype="<f8").reshape(n, 2).copy()
                    ok = bool(np.isfinite(pts).all())
                s.delete()
                if not ok:
                    self.dropped += 1
                elif self.newest_goals is None or gen >= self.newest_goals[0]:
                    self.newest_goals = (gen, pts)
        return self.newest_goals

    def wait_goals(self, min_generation, deadline):
        while True:
            self.housekeep()
            g = self.poll_goals()
            if g is not None and g[0] >= min_generation:
                return g
            if time.monotonic() >= deadline:
                raise TimeoutError(f"goals of generation >= {min_generation}")
            time.sleep(0.001)

    def publish_control(self, c: wire.Control) -> None:
        c.dropped = self.dropped
        self.control.send_copy(c)
        if self.page is not None:
            self.page.mark_done(c.tick, self.core, 0)
        else:
            self.world_notifier.notify()

    def close(self) -> None:
        if not self.exiting_sent and self.state == wire.STATE_READY:
            try:
                self.announce(wire.STATE_EXITING)
            except Exception:
                pass
