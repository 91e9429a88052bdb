"""The run's payloads as ctypes structures (docs/protocol.md "Payloads").

Every type carries the iceoryx2 type name of its Rust twin (`bus/src/wire.rs`), so the
type check iceoryx2 makes when a service is opened (name, size, alignment) passes.
"""

import ctypes

MSG_WORDS = 8

FLAG_ALIVE = 1 << 0
FLAG_ACTIVE = 1 << 1

KIND_UGV = 0
KIND_UAV = 1
KIND_COORDINATOR = 2
KIND_WORLD = 3

STATE_READY = 1
STATE_EXITING = 2
STATE_ASSIGNING = 3

# phase codes of FrameHeader.phase / Globals.phase / Control.phase
PHASE_ASSIGN = 0
PHASE_CONVERGE = 1
PHASE_SWEEP = 2
PHASE_DONE = 3
PHASE_TRANSIT = 4


class _Named(ctypes.Structure):
    _iox_name = ""

    @classmethod
    def type_name(cls) -> str:
        return cls._iox_name


class VehicleState(_Named):
    _iox_name = "cordon_bus::VehicleState"
    _fields_ = [
        ("pos", ctypes.c_double * 2),
        ("vel", ctypes.c_double * 2),
        ("flags", ctypes.c_uint32),
        ("id", ctypes.c_uint32),
    ]


class FrameHeader(_Named):
    _iox_name = "cordon_bus::FrameHeader"
    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("t", ctypes.c_double),
        ("origin", ctypes.c_double * 2),
        ("cell", ctypes.c_double),
        ("n_ugv", ctypes.c_uint32),
        ("n_uav", ctypes.c_uint32),
        ("phase", ctypes.c_uint32),
        ("column", ctypes.c_uint32),
        ("stop", ctypes.c_uint32),
        ("_pad", ctypes.c_uint32),
    ]


class Globals(_Named):
    _iox_name = "cordon_bus::Globals"
    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("gamma", ctypes.c_double),
        ("log_beta", ctypes.c_double),
        ("phi_g", ctypes.c_double),
        ("gamma_a", ctypes.c_double),
        ("log_beta_a", ctypes.c_double),
        ("phase", ctypes.c_uint32),
        ("column", ctypes.c_uint32),
        ("goal_generation", ctypes.c_uint32),
        ("dropped", ctypes.c_uint32),
    ]


class Control(_Named):
    _iox_name = "cordon_bus::Control"
    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("id", ctypes.c_uint32),
        ("dropped", ctypes.c_uint32),
        ("value", ctypes.c_double * 2),
        ("msg", ctypes.c_double * MSG_WORDS),
        ("phase", ctypes.c_uint32),
        ("column", ctypes.c_uint32),
        ("heard", ctypes.c_uint32),
        ("central", ctypes.c_uint32),
        # 0: a control; STATE_READY / STATE_EXITING: the agent's announcement (its
        # registration is the publisher of its ready sample; docs/protocol.md section 4)
        ("state", ctypes.c_uint32),
        ("pid", ctypes.c_uint32),
    ]


class MessagesHeader(_Named):
    _iox_name = "cordon_bus::MessagesHeader"
    _fields_ = [("tick", ctypes.c_uint64), ("n", ctypes.c_uint32), ("_pad", ctypes.c_uint32)]


class GoalsHeader(_Named):
    _iox_name = "cordon_bus::GoalsHeader"
    _fields_ = [("generation", ctypes.c_uint32), ("n", ctypes.c_uint32)]


class Lifecycle(_Named):
    _iox_name = "cordon_bus::Lifecycle"
    _fields_ = [
        ("id", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),
        ("pid", ctypes.c_uint32),
        ("state", ctypes.c_uint32),
        ("publishers", (ctypes.c_uint64 * 2) * 2),
    ]


class Roster(_Named):
    _iox_name = "cordon_bus::Roster"
    _fields_ = [
        ("frame", ctypes.c_uint64 * 2),
        ("globals", ctypes.c_uint64 * 2),
        ("goals", ctypes.c_uint64 * 2),
        ("messages", ctypes.c_uint64 * 2),
    ]


class Point(_Named):
    """One goal, `[f64; 2]` in Rust (the element of the goals slice)."""

    _iox_name = "[f64; 2]"
    _fields_ = [("xy", ctypes.c_double * 2)]


class Message(_Named):
    """One neighbour message, `[f64; 8]` in Rust (the element of the messages slice)."""

    _iox_name = "[f64; 8]"
    _fields_ = [("w", ctypes.c_double * MSG_WORDS)]


ALL = [VehicleState, FrameHeader, Globals, Control, MessagesHeader, GoalsHeader, Lifecycle, Roster, Point, Message]


def split_id(v: int) -> tuple:
    """A u128 iceoryx2 port id as two u64 words, low first."""
    return (v & 0xFFFF_FFFF_FFFF_FFFF, v >> 64)


def join_id(w) -> int:
    return int(w[0]) | (int(w[1]) << 64)


def check_doc(text: str) -> list:
    """Differences between these structures and the layout tables of docs/protocol.md
    (`### `Name` — S bytes, alignment A` and its `| offset | field | type |` rows); [] when
    equal. tests/python_agent.rs runs it."""
    import re

    ours = {t.__name__: t for t in ALL}
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        m = re.match(r"### `(\w+)` — (\d+) bytes, alignment (\d+)", lines[i])
        i += 1
        if not m or m.group(1) not in ours:
            continue
        t, size, align = ours[m.group(1)], int(m.group(2)), int(m.group(3))
        if (ctypes.sizeof(t), ctypes.alignment(t)) != (size, align):
            out.append(f"{t.__name__}: {ctypes.sizeof(t)} bytes, alignment {ctypes.alignment(t)}; documented {size}, {align}")
        doc = []
        while i < len(lines) and (lines[i].startswith("|") or not lines[i].strip()) and not (doc and not lines[i].strip()):
            cells = [c.strip().strip("`") for c in lines[i].split("|")]
            if len(cells) > 3 and cells[1].isdigit():
                doc.append((int(cells[1]), cells[2], cells[3]))
            i += 1
        fields = [(getattr(t, f).offset, f, getattr(t, f).size) for f, _ in t._fields_]
        if [(o, f) for o, f, _ in doc] != [(o, f) for o, f, _ in fields]:
            out.append(f"{t.__name__}: fields {[(o, f) for o, f, _ in fields]}, documented {[(o, f) for o, f, _ in doc]}")
    return out
