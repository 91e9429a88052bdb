"""The futex page of the `futex` wake strategy (docs/protocol.md "The futex page"),
driven from Python: the page is mmap'd from /dev/shm, the words are read as ctypes
u32, sleeps and wake-ups are `syscall(SYS_futex)`, and the two read-modify-writes a
participant needs (the tagged increment of `done`, the bump of a core word) go through
libatomic (`__atomic_compare_exchange_4`, `__atomic_fetch_add_4`): Python has no atomics.

An external agent only opens the page (the Rust processes of the run create it); it
waits for it to appear and be initialised, like a Rust opener."""

import ctypes
import ctypes.util
import errno
import mmap
import os
import time

PAGE_SIZE = 4096
MAGIC = 0xC0D00B05
MAX_CORES = 32
NO_LEADER = 0xFFFFFFFF

# byte offsets in the page (docs/protocol.md; checked against bus/src/futex.rs)
OFF_MAGIC, OFF_N_AGENTS, OFF_N_CORES = 0, 4, 8
OFF_CPUS = 64
OFF_FRAME_SEQ = 192
OFF_GLOBALS_SEQ = 256
OFF_DONE, OFF_DONE_TARGET, OFF_DONE_GLOBALS = 320, 324, 328
OFF_CORES, CORE_STRIDE = 384, 64  # + 0 core_seq, + 4 core done, + 8 core target, + 12 leader

SYS_FUTEX = {"x86_64": 202, "aarch64": 98}.get(os.uname().machine)
FUTEX_WAIT, FUTEX_WAKE = 0, 1
SEQ_CST = 5


class FutexUnavailable(Exception):
    pass


class _Timespec(ctypes.Structure):
    _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]


def _libs():
    if SYS_FUTEX is None:
        raise FutexUnavailable(f"no futex syscall number for {os.uname().machine}")
    libc = ctypes.CDLL(None, use_errno=True)
    name = ctypes.util.find_library("atomic") or "libatomic.so.1"
    try:
        atomic = ctypes.CDLL(name)
    except OSError as e:
        raise FutexUnavailable(f"libatomic not found ({e}); use --strategy events") from None
    libc.syscall.restype = ctypes.c_long
    cas = getattr(atomic, "__atomic_compare_exchange_4")
    cas.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint32), ctypes.c_uint32, ctypes.c_int, ctypes.c_int]
    cas.restype = ctypes.c_bool
    add = getattr(atomic, "__atomic_fetch_add_4")
    add.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_int]
    add.restype = ctypes.c_uint32
    return libc, cas, add


def _pack(tick: int, count: int) -> int:
    return ((tick & 0xFFFF) << 16) | (count & 0xFFFF)


class TickPage:
    def __init__(self, run_id: str, n_agents: int, timeout_s: float):
        self._libc, self._cas, self._add = _libs()
        path = f"/dev/shm/cordon.{run_id}.tick"
        end = time.monotonic() + timeout_s
        while True:
            try:
                fd = os.open(path, os.O_RDWR)
                try:
                    if os.fstat(fd).st_size >= PAGE_SIZE:
                        self._mm = mmap.mmap(fd, PAGE_SIZE, mmap.MAP_SHARED, mmap.PROT_READ | mmap.PROT_WRITE)
                        break
                finally:
                    os.close(fd)
            except FileNotFoundError:
                pass
            if time.monotonic() > end:
                raise TimeoutError(f"{path}: the futex page did not appear within {timeout_s:.0f} s (no run of this id, or it uses --strategy events)")
            time.sleep(0.001)
        self._base = ctypes.addressof(ctypes.c_char.from_buffer(self._mm))
        while self.load(OFF_MAGIC) != MAGIC:
            if time.monotonic() > end:
                raise TimeoutError(f"{path}: not initialised within {timeout_s:.0f} s")
            time.sleep(0.001)
        n = self.load(OFF_N_AGENTS)
        if n != n_agents:
            raise ValueError(f"{path} was created for {n} agents, this scenario has {n_agents} (a stale page?)")
        self.n_cores = max(1, min(MAX_CORES, self.load(OFF_N_CORES)))

    def load(self, off: int) -> int:
        # an aligned 4-byte load is atomic (x86-64, aarch64)
        return ctypes.c_uint32.from_address(self._base + off).value

    def cpu_of(self, core: int) -> int:
        return self.load(OFF_CPUS + 4 * (core % MAX_CORES))

    def core_off(self, core: int) -> int:
        return OFF_CORES + CORE_STRIDE * (core % MAX_CORES)

    def wait(self, off: int, seen: int, timeout_s: float) -> None:
        ts = _Timespec(int(timeout_s), int((timeout_s % 1.0) * 1e9))
        self._libc.syscall(SYS_FUTEX, ctypes.c_void_p(self._base + off), FUTEX_WAIT, ctypes.c_uint32(seen),
                           ctypes.byref(ts), None, 0)

    def wake(self, off: int, n: int) -> None:
        self._libc.syscall(SYS_FUTEX, ctypes.c_void_p(self._base + off), FUTEX_WAKE, n, None, None, 0)

    def bump(self, off: int) -> None:
        self._add(self._base + off, 1, SEQ_CST)
        self.wake(off, 0x7FFFFFFF)

    def _tagged_increment(self, off: int, tick: int):
        tag = _pack(tick, 0)
        w = ctypes.c_uint32(self.load(off))
        while True:
            if w.value & 0xFFFF0000 != tag:
                return None
            old = w.value
            if self._cas(self._base + off, ctypes.byref(w), old + 1, SEQ_CST, SEQ_CST):
                return (old & 0xFFFF) + 1
            # w now holds the current value

    def mark_done(self, tick: int, core, world_core: int = 0) -> bool:
        """After publishing control(tick): count it, wake the world if it completes the tick."""
        count = self._tagged_increment(OFF_DONE, tick)
        if count is None:
            return False
        wake = count >= self.load(OFF_DONE_TARGET)
        if core is not None:
            c = self.core_off(core)
            cc = self._tagged_increment(c + 4, tick)
            if cc is not None:
                wake |= core == world_core and cc >= self.load(c + 8)
        if wake:
            self.wake(OFF_DONE, 1)
        return True

    def close(self) -> None:
        self._mm.close()
