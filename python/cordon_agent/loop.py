"""The agent loop: wait frame(t) -> [globals(t)] -> goals in force -> your law ->
publish control(t), until the stop frame (docs/protocol.md "An agent's loop")."""

import argparse
import json
import math
import re
import signal
import sys
import time
from dataclasses import dataclass

import numpy as np

from . import scenario as sc
from . import wire
from .bus import AgentPort, BusError, Stopped, Superseded

WORLD_SILENCE_S = 60.0  # bus/src/deadlines.rs world_silence


@dataclass
class UgvStep:
    """What a UGV law is given on one tick (all positions in metres, ids within the kind)."""

    tick: int
    t: float
    id: int
    pos: np.ndarray  # own position (2,)
    vel: np.ndarray
    goal: np.ndarray  # own goal (2,)
    goals: np.ndarray  # every UGV's goal (n_ugv, 2)
    ugv_pos: np.ndarray  # every UGV's position by id (n_ugv, 2)
    ugv_alive: np.ndarray  # (n_ugv,) bool
    phase: tuple  # (code, column) of frame(t)
    globals: object  # wire.Globals of tick t, or None (a law that needs none)


def parse_args(argv=None, description="a cordon UGV agent in Python"):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--run-id", required=True, help="the run id (cordon run --run-id NAME)")
    p.add_argument("--scenario", required=True, help="the scenario file the run was started with")
    p.add_argument("--id", type=int, required=True, help="UGV id (0-based)")
    p.add_argument("--kind", default="ugv", choices=["ugv"], help="only ugv")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override, as cordon run")
    p.add_argument("--strategy", default="futex", choices=["futex", "events"], help="wake strategy of the run")
    p.add_argument("--world-pid", type=int, help="exit as soon as this pid is gone")
    p.add_argument("--stats", help="write the agent's step times (JSON) here at the end")
    p.add_argument("--no-pin", action="store_true", help="futex: do not pin to the core slot's CPU")
    return p.parse_args(argv)


def fail_input(msg: str):
    print(f"error: {msg}", file=sys.stderr)
    sys.exit(2)


def _world_alive(pid):
    if pid is None:
        return True
    try:
        import os

        os.kill(pid, 0)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:
        return True


def run_ugv(make, argv=None):
    """Runs UGV `--id` of the run until the stop frame. `make(scenario) -> (law,
    needs_globals)`: `law(step: UgvStep) -> (vx, vy)` is called once a tick;
    `needs_globals`: it reads the coordinator's globals of the tick (central laws)."""
    a = parse_args(argv)
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,40}", a.run_id):
        fail_input(f"--run-id {a.run_id!r}: allowed [A-Za-z0-9_-]{{1,40}}")
    try:
        s = sc.load(a.scenario, a.set)
    except sc.ScenarioError as e:
        fail_input(str(e))
    if s.messages:
        fail_input(f"{a.scenario}: comm.messages / run.decentralised: this loop sends no neighbour messages")
    if not 0 <= a.id < s.n_ugv:
        fail_input(f"--id {a.id}: allowed 0..{s.n_ugv} for --kind ugv")
    law, needs_globals = make(s)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    try:
        port = AgentPort(a.run_id, s.n_ugv, s.n_uav, a.id, a.strategy, needs_globals, goals=True,
                         pin=not a.no_pin)
    except (BusError, TimeoutError, ValueError) as e:
        print(f"error: ugv {a.id}: {e}", file=sys.stderr)
        sys.exit(1)
    port.announce(wire.STATE_READY)
    steps, loops = [], []
    try:
        _loop(port, s, a, law, needs_globals, steps, loops)
    except (BusError, TimeoutError) as e:
        print(f"error: ugv {a.id}: {e}", file=sys.stderr)
        sys.exit(1)
    finally:
        port.close()
        _report(a, steps, loops)


def _loop(port, s, a, law, needs_globals, steps, loops):
    n_ugv = s.n_ugv
    last, goals = None, None
    assigned, generation, central = None, 0, 0
    nan8 = (math.nan,) * wire.MSG_WORDS
    while True:
        try:
            deadline = time.monotonic() + WORLD_SILENCE_S
            while True:  # in slices of 1 s, so a dead world (--world-pid) is noticed
                try:
                    h, slots = port.wait_frame(last, min(deadline, time.monotonic() + 1.0))
                    break
                except TimeoutError:
                    if time.monotonic() >= deadline or not _world_alive(a.world_pid):
                        raise
        except Stopped:
            return
        t0 = time.perf_counter_ns()
        tick = h.tick
        g = None
        if needs_globals:
            try:
                g = port.wait_globals(tick, time.monotonic() + WORLD_SILENCE_S)
            except Stopped:
                return
            except Superseded:
                last = tick
                continue
        # the goal set in force: the newest, never ahead of the generation the globals name
        need = max(g.goal_generation, 1) if g is not None else 1
        latest = port.poll_goals()
        if latest is not None and (goals is None or latest[0] > goals[0]) and (g is None or latest[0] <= g.goal_generation):
            goals = latest
        if goals is None or goals[0] < need:
            goals = port.wait_goals(need, time.monotonic() + WORLD_SILENCE_S)
        # every UGV by id (slots are in the world's index order)
        u = slots[:n_ugv]
        ids = u["id"].astype(np.int64)
        if ids.max(initial=-1) >= n_ugv or np.bincount(ids, minlength=n_ugv).max(initial=0) != 1:
            port.dropped += 1
            continue
        pos = np.empty((n_ugv, 2))
        pos[ids] = u["pos"]
        vel = np.empty((n_ugv, 2))
        vel[ids] = u["vel"]
        alive = np.empty(n_ugv, dtype=bool)
        alive[ids] = (u["flags"] & wire.FLAG_ALIVE) != 0
        # the agent's count of coordinator samples after the assignment (Control.central)
        if goals[0] > 0:
            if assigned is None:
                assigned = goals[0]
            elif goals[0] != generation:
                central += 1
            generation = goals[0]
        if g is not None and tick > 0:
            central += 1
        me = a.id
        value = (0.0, 0.0)
        if alive[me]:
            step = UgvStep(tick, h.t, me, pos[me], vel[me], goals[1][me], goals[1], pos, alive, (h.phase, h.column), g)
            ts = time.perf_counter_ns()
            vx, vy = law(step)
            steps.append(time.perf_counter_ns() - ts)
            value = (float(vx), float(vy))
        if s.compute_delay_us > 0:
            time.sleep(s.compute_delay_us / 1e6)
        c = wire.Control(tick=tick, id=me, value=value, msg=nan8, phase=h.phase, column=h.column, heard=0, central=central)
        port.publish_control(c)
        loops.append(time.perf_counter_ns() - t0)
        last = tick


def _pct(xs, q):
    if not xs:
        return None
    ys = sorted(xs)
    return ys[min(len(ys) - 1, int(q * len(ys)))] / 1000.0


def _report(a, steps, loops):
    r = {
        "agent": f"ugv {a.id}",
        "ticks": len(loops),
        "step_us": {"p50": _pct(steps, 0.5), "p99": _pct(steps, 0.99)},
        "frame_to_control_us": {"p50": _pct(loops, 0.5), "p99": _pct(loops, 0.99)},
    }
    print(f"python agent ugv {a.id}: {r['ticks']} ticks, law step p50 {r['step_us']['p50']} us, "
          f"frame -> control p50 {r['frame_to_control_us']['p50']} us", file=sys.stderr)
    if a.stats:
        with open(a.stats, "w") as f:
            json.dump(r, f)
