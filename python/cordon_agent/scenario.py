"""The few scenario keys an external agent needs, read from the same TOML file and the
same `--set` overrides the Rust processes read, with the defaults of README "Scenario
keys". The Rust processes validate the whole file; this module checks only what it uses
and refuses what it cannot do (a clear error naming the file and key, exit 2)."""

import math
import tomllib
from dataclasses import dataclass


class ScenarioError(Exception):
    """Bad input: the message names the file and the key."""


@dataclass
class Scenario:
    file: str
    seed: int
    dt: float
    n_ugv: int
    n_uav: int
    columns: int
    max_speed: float
    sensing_zone: float
    protected_radius: float
    length_unit: float
    k: float
    gain: float
    nav: str  # "central" | "local"
    messages: bool
    compute_delay_us: int = 0  # comm.compute_delay_us: slept after each step (docs/realtime.md)


def _set(doc: dict, file: str, kv: str) -> None:
    if "=" not in kv:
        raise ScenarioError(f"{file}: --set {kv!r}: expected section.key=value")
    key, value = kv.split("=", 1)
    parts = key.strip().split(".")
    if len(parts) < 2 or not all(parts):
        raise ScenarioError(f"{file}: --set {kv!r}: expected section.key=value")
    try:
        v = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{file}: --set {key}: not a TOML value ({e})") from None
    d = doc
    for p in parts[:-1]:
        d = d.setdefault(p, {})
        if not isinstance(d, dict):
            raise ScenarioError(f"{file}: --set {key}: {p} is not a section")
    d[parts[-1]] = v


def load(path: str, overrides=()) -> Scenario:
    try:
        with open(path, "rb") as f:
            raw = f.read((1 << 20) + 1)
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read: {e.strerror}") from None
    if len(raw) > 1 << 20:
        raise ScenarioError(f"{path}: more than 1 MiB: not a scenario")
    try:
        doc = tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise ScenarioError(f"{path}: not a TOML scenario: {e}") from None
    for kv in overrides:
        _set(doc, path, kv)

    def get(section, key, default, kind=float):
        v = doc.get(section, {}).get(key, default)
        if v is None:
            raise ScenarioError(f"{path}: {section}.{key} is required")
        if kind is float and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        if not isinstance(v, kind) or (isinstance(v, bool) and kind is not bool):
            raise ScenarioError(f"{path}: {section}.{key}: expected {kind.__name__}, found {v!r}")
        if kind is float and not math.isfinite(v):
            raise ScenarioError(f"{path}: {section}.{key}: not a finite number")
        return v

    eps = get("ugv", "sensing_zone", 200.0)
    s = Scenario(
        file=path,
        seed=get("run", "seed", 0, int),
        dt=get("run", "dt", 0.05),
        n_ugv=get("ugv", "count", None, int),
        n_uav=get("uav", "count", None, int),
        columns=get("area", "columns", 0, int) if doc.get("area", {}).get("layout", "columns") == "columns" else 0,
        max_speed=get("ugv", "max_speed", 11.11),
        sensing_zone=eps,
        protected_radius=get("ugv", "protected_radius", 100.0),
        length_unit=get("ugv", "length_unit", eps / 2.0),
        k=get("ugv", "k", 4.0),
        gain=get("ugv", "gain", 0.5),
        nav=get("comm", "nav", "central", str),
        messages=get("comm", "messages", False, bool) or get("run", "decentralised", False, bool),
        compute_delay_us=get("comm", "compute_delay_us", 0, int),
    )
    if not 0 <= s.compute_delay_us <= 10_000_000:
        raise ScenarioError(f"{path}: comm.compute_delay_us: allowed [0, 10000000]")
    if s.nav not in ("central", "local"):
        raise ScenarioError(f'{path}: comm.nav: expected "central" or "local", found {s.nav!r}')
    if not 0 < s.protected_radius < s.sensing_zone or s.length_unit <= 0:
        raise ScenarioError(f"{path}: ugv.protected_radius: allowed 0 < R < ugv.sensing_zone")
    if s.n_ugv < 1 or s.n_uav < 0 or s.n_ugv + s.n_uav > 8192:
        raise ScenarioError(f"{path}: ugv.count + uav.count: allowed 1..=8192 vehicles")
    # what this agent's perception does not model: refuse rather than differ
    comm = doc.get("comm", {})
    for key, perfect in (("delay_ticks", 0), ("drop_prob", 0), ("range", math.inf)):
        v = comm.get(key, perfect)
        if v != perfect:
            raise ScenarioError(f"{path}: comm.{key} = {v!r}: the Python agent sees the frame as it is (only {perfect})")
    if get("ugv", "assignment", "hungarian", str) == "auction":
        raise ScenarioError(f'{path}: ugv.assignment = "auction": the Python agent takes no part in the UGVs\' auction')
    return s


def shell(s: Scenario):
    """(eps^2, R^2, b0) in the scaled frame, as `Shell::new` computes them."""
    eps2 = (s.sensing_zone / s.length_unit) * (s.sensing_zone / s.length_unit)
    r2 = (s.protected_radius / s.length_unit) * (s.protected_radius / s.length_unit)
    return eps2, r2, beta(eps2, r2)


def beta(eps2: float, s: float) -> float:
    """beta_ij(s) of DESIGN 2.1 (`Shell::beta`)."""
    if s >= eps2:
        return 1.0
    if s <= 0.0:
        return 0.0
    a = eps2 - s
    return 1.0 / (1.0 + math.exp(1.0 / (s * s) - 1.0 / (a * a)))
