//! The futex page: wake-ups of the `Futex` strategy.
//!
//! One 4 KiB POSIX shared-memory page per run, `/dev/shm/cordon.RUN.tick`,
//! created by whichever process comes first (`O_CREAT | O_EXCL`, the others open
//! it and wait until it is initialised), unlinked by the world when it drops its
//! port and by [`crate::remove_run`] / [`crate::remove_tick_page`].
//!
//! Words (each on its own cache line):
//! * `frame_seq` — bumped by the world after every frame publish, followed by one
//!   `FUTEX_WAKE(all)`: coordinator and agents sleep on it.
//! * `globals_seq` — bumped by the coordinator after every globals publish, one
//!   `FUTEX_WAKE(all)`: agents in central mode sleep on it.
//! * `done` = `(tick & 0xffff) << 16 | count` and `target` — the world stores
//!   `(tick, 0)` and the number of expected controls (+1 if it needs globals)
//!   *before* publishing frame(tick). After publishing its control (coordinator:
//!   its globals) each process increments `count` with a CAS that only succeeds
//!   while the tick still matches (a control that arrives after the world moved
//!   on cannot count for the next tick), and the one that brings `count` to
//!   `target` (or beyond) issues `FUTEX_WAKE` on `done`: the world sleeps on it.
//!
//! * per core slot (pinning, [`crate::BusSpec::pin_cores`], see `pinning.rs`):
//!   `core_seq` — the agents of the slot except its current leader (the lowest
//!   expected agent id of the slot, chosen by the world each tick) sleep on it;
//!   the leader bumps it as soon as it has seen a new frame or globals, the
//!   world bumps it when a slot's leader changed, and after a slice without
//!   progress. A `(tick, count)` word and a target per slot tell the world when
//!   its own slot is done, so that it spins (not sleeps) for the rest.
//!
//! No lost wake-up: a waiter loads the word *before* draining pub/sub and
//! sleeps with `FUTEX_WAIT(word, loaded)`, which returns at once if the word
//! moved meanwhile; publishers publish *before* they bump the word. The words are
//! only hints: every waiter re-drains pub/sub after waking, and every sleep is a
//! bounded slice, so a dead peer or a stale page can cost latency, never
//! correctness or a hang.

use std::ffi::CString;
use std::ptr;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use crate::error::BusError;
use crate::names::RunId;

const PAGE_SIZE: usize = 4096;
const MAGIC: u32 = 0xC0D0_0B05;

/// Most cores the per-core fan-out uses.
pub(crate) const MAX_CORES: usize = 32;

#[repr(C, align(64))]
struct Line {
    a: AtomicU32,
    b: AtomicU32,
    c: AtomicU32,
    d: AtomicU32,
}

/// `leader` value of a core without leader.
pub(crate) const NO_LEADER: u32 = u32::MAX;

#[repr(C)]
struct Layout {
    /// `a` = magic, `b` = number of agents, `c` = number of cores (1: no pinning).
    header: Line,
    /// CPU id of each core slot, as seen by the page's creator.
    cpus: [AtomicU32; MAX_CORES],
    /// `a` = frame_seq.
    frame: Line,
    /// `a` = globals_seq.
    globals: Line,
    /// `a` = done word, `b` = target, `c` = 1 if the target counts the globals.
    done: Line,
    /// Per core: `a` = core_seq (followers sleep on it), `b` = core done word,
    /// `c` = core target, `d` = leader (agent id, [`NO_LEADER`]).
    cores: [Line; MAX_CORES],
}

const _: () = assert!(core::mem::size_of::<Layout>() <= PAGE_SIZE);

/// Mapping of the futex page.
pub(crate) struct TickPage {
    ptr: *mut Layout,
    name: CString,
    unlink_on_drop: bool,
}

/// Result of a futex wait (only informative: callers re-check their data anyway).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Woke {
    /// Woken by `FUTEX_WAKE` (or spuriously).
    Woken,
    /// The word had already moved.
    Changed,
    /// The slice elapsed.
    TimedOut,
    /// A signal interrupted the wait.
    Interrupted,
}

fn futex_wait(word: &AtomicU32, expected: u32, timeout: Duration) -> Woke {
    let ts = libc::timespec {
        tv_sec: timeout.as_secs().min(i32::MAX as u64) as libc::time_t,
        tv_nsec: timeout.subsec_nanos() as libc::c_long,
    };
    // SAFETY: `word` points into a live shared mapping; the kernel only reads it.
    // Not FUTEX_PRIVATE_FLAG: waiters and wakers live in different processes.
    let r = unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAIT,
            expected,
            &ts as *const libc::timespec,
            ptr::null::<u32>(),
            0u32,
        )
    };
    if r == 0 {
        return Woke::Woken;
    }
    match std::io::Error::last_os_error().raw_os_error() {
        Some(libc::EAGAIN) => Woke::Changed,
        Some(libc::ETIMEDOUT) => Woke::TimedOut,
        _ => Woke::Interrupted,
    }
}

fn futex_wake(word: &AtomicU32, n: i32) {
    // SAFETY: as above. The return value (number woken) is not needed.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAKE,
            n,
            ptr::null::<libc::timespec>(),
            ptr::null::<u32>(),
            0u32,
        );
    }
}

/// Increments the count of a `(tick, count)` word if its tick matches; returns
/// the new count.
fn tagged_increment(word: &AtomicU32, tick: u64) -> Option<u32> {
    let tag = pack(tick, 0);
    let mut w = word.load(Ordering::Acquire);
    loop {
        if w & 0xffff_0000 != tag {
            return None;
        }
        match word.compare_exchange_weak(w, w + 1, Ordering::AcqRel, Ordering::Acquire) {
            Ok(_) => return Some(done_count(w) + 1),
            Err(now) => w = now,
        }
    }
}

fn pack(tick: u64, count: u32) -> u32 {
    ((tick as u32 & 0xffff) << 16) | (count & 0xffff)
}

/// Count part of a `done` word.
pub(crate) fn done_count(word: u32) -> u32 {
    word & 0xffff
}

impl core::fmt::Debug for TickPage {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("TickPage").field("name", &self.name).finish_non_exhaustive()
    }
}

impl TickPage {
    /// Opens the run's page, creating and initialising it if it does not exist
    /// (with `cpus` as the core slots; one entry or none disables pinning). A page
    /// created for another number of agents is rejected.
    pub(crate) fn open_or_create(
        run: &RunId,
        n_agents: u32,
        cpus: &[u32],
        timeout: Duration,
    ) -> Result<Self, BusError> {
        let name = CString::new(run.tick_page_name())
            .map_err(|_| BusError::InvalidSize { what: "tick page name", detail: "contains NUL".into() })?;
        let start = Instant::now();
        let (fd, created) = loop {
            // SAFETY: plain libc calls on a valid C string.
            let fd = unsafe { libc::shm_open(name.as_ptr(), libc::O_RDWR | libc::O_CREAT | libc::O_EXCL, 0o600) };
            if fd >= 0 {
                // SAFETY: fd is ours.
                if unsafe { libc::ftruncate(fd, PAGE_SIZE as libc::off_t) } != 0 {
                    let e = BusError::errno("ftruncate");
                    // SAFETY: undo our own creation.
                    unsafe {
                        libc::close(fd);
                        libc::shm_unlink(name.as_ptr());
                    }
                    return Err(e);
                }
                break (fd, true);
            }
            if std::io::Error::last_os_error().raw_os_error() != Some(libc::EEXIST) {
                return Err(BusError::errno("shm_open(create)"));
            }
            // SAFETY: as above.
            let fd = unsafe { libc::shm_open(name.as_ptr(), libc::O_RDWR, 0) };
            if fd >= 0 {
                break (fd, false);
            }
            if std::io::Error::last_os_error().raw_os_error() != Some(libc::ENOENT) || start.elapsed() > timeout {
                return Err(BusError::errno("shm_open(open)"));
            }
            // unlinked between our two calls: try again
        };
        let close = |fd| {
            // SAFETY: fd is ours.
            unsafe { libc::close(fd) };
        };
        if !created {
            // The creator may not have called ftruncate yet; mapping beyond EOF would SIGBUS.
            loop {
                // SAFETY: zeroed stat is a valid out-parameter.
                let mut st: libc::stat = unsafe { core::mem::zeroed() };
                // SAFETY: fd is ours, st is a valid pointer.
                if unsafe { libc::fstat(fd, &mut st) } != 0 {
                    let e = BusError::errno("fstat");
                    close(fd);
                    return Err(e);
                }
                if st.st_size as usize >= PAGE_SIZE {
                    break;
                }
                if start.elapsed() > timeout {
                    close(fd);
                    return Err(BusError::TickPage {
                        op: "wait for the creator to size the page",
                        errno: libc::ETIMEDOUT,
                    });
                }
                std::thread::sleep(Duration::from_millis(1));
            }
        }
        // SAFETY: mapping a page-sized shared object we hold an fd to.
        let addr = unsafe {
            libc::mmap(ptr::null_mut(), PAGE_SIZE, libc::PROT_READ | libc::PROT_WRITE, libc::MAP_SHARED, fd, 0)
        };
        let mmap_err = (addr == libc::MAP_FAILED).then(|| BusError::errno("mmap"));
        close(fd);
        if let Some(e) = mmap_err {
            return Err(e);
        }
        let page = TickPage { ptr: addr.cast::<Layout>(), name, unlink_on_drop: false };
        let l = page.layout();
        if created {
            l.header.b.store(n_agents, Ordering::Relaxed);
            let n_cores = cpus.len().clamp(1, MAX_CORES);
            for (slot, &cpu) in l.cpus.iter().zip(cpus) {
                slot.store(cpu, Ordering::Relaxed);
            }
            for line in &l.cores {
                line.d.store(NO_LEADER, Ordering::Relaxed);
            }
            l.header.c.store(n_cores as u32, Ordering::Relaxed);
            l.header.a.store(MAGIC, Ordering::Release);
        } else {
            while l.header.a.load(Ordering::Acquire) != MAGIC {
                if start.elapsed() > timeout {
                    return Err(BusError::TickPage {
                        op: "wait for the creator to initialise the page",
                        errno: libc::ETIMEDOUT,
                    });
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            let n = l.header.b.load(Ordering::Relaxed);
            if n != n_agents {
                return Err(BusError::InvalidSize {
                    what: "tick page",
                    detail: format!(
                        "{:?} was created for {n} agents, this process expects {n_agents} \
                         (a stale page of an earlier run? remove_run cleans it)",
                        page.name
                    ),
                });
            }
        }
        Ok(page)
    }

    fn layout(&self) -> &Layout {
        // SAFETY: ptr is a live mapping of PAGE_SIZE bytes, zero-initialised by
        // ftruncate; Layout is only atomics, valid for any bit pattern.
        unsafe { &*self.ptr }
    }

    /// The world owns the page's lifetime: unlink it when the world's port drops.
    pub(crate) fn unlink_on_drop(&mut self) {
        self.unlink_on_drop = true;
    }

    pub(crate) fn frame_seq(&self) -> u32 {
        self.layout().frame.a.load(Ordering::Acquire)
    }

    /// World: after publishing a frame.
    pub(crate) fn bump_frame(&self) {
        let w = &self.layout().frame.a;
        w.fetch_add(1, Ordering::Release);
        futex_wake(w, i32::MAX);
    }

    pub(crate) fn wait_frame(&self, seen: u32, timeout: Duration) -> Woke {
        futex_wait(&self.layout().frame.a, seen, timeout)
    }

    pub(crate) fn globals_seq(&self) -> u32 {
        self.layout().globals.a.load(Ordering::Acquire)
    }

    /// Coordinator: after publishing globals. The world also calls it with the
    /// stop frame, so that agents waiting for globals see the stop at once.
    pub(crate) fn bump_globals(&self) {
        let w = &self.layout().globals.a;
        w.fetch_add(1, Ordering::Release);
        futex_wake(w, i32::MAX);
    }

    pub(crate) fn wait_globals(&self, seen: u32, timeout: Duration) -> Woke {
        futex_wait(&self.layout().globals.a, seen, timeout)
    }

    /// Number of core slots (1: no pinning, no per-core fan-out).
    pub(crate) fn n_cores(&self) -> u32 {
        self.layout().header.c.load(Ordering::Relaxed).clamp(1, MAX_CORES as u32)
    }

    /// CPU id of core slot `core`.
    pub(crate) fn cpu_of(&self, core: u32) -> u32 {
        self.layout().cpus[core as usize % MAX_CORES].load(Ordering::Relaxed)
    }

    /// World: before publishing frame(tick), expecting `target` completions in
    /// total, `core_targets[c]` agents on core `c`, led by `leaders[c]`.
    pub(crate) fn begin_tick(&self, tick: u64, target: u32, core_targets: &[u32], leaders: &[u32]) {
        let l = self.layout();
        for (line, &t) in l.cores.iter().zip(core_targets) {
            line.c.store(t, Ordering::Relaxed);
            line.b.store(pack(tick, 0), Ordering::Relaxed);
        }
        for (line, &leader) in l.cores.iter().zip(leaders) {
            line.d.store(leader, Ordering::Relaxed);
        }
        l.done.b.store(target, Ordering::Relaxed);
        l.done.a.store(pack(tick, 0), Ordering::Release);
    }

    /// World: the per-core targets changed after the frame was published.
    pub(crate) fn set_core_targets(&self, core_targets: &[u32]) {
        for (line, &t) in self.layout().cores.iter().zip(core_targets) {
            line.c.store(t, Ordering::Release);
        }
    }

    /// True if every expected agent of `core` has answered frame(tick).
    pub(crate) fn core_complete(&self, core: u32, tick: u64) -> bool {
        let line = &self.layout().cores[core as usize % MAX_CORES];
        let w = line.b.load(Ordering::Acquire);
        w & 0xffff_0000 == pack(tick, 0) && done_count(w) >= line.c.load(Ordering::Acquire)
    }

    /// True if every expected answer to frame(tick) arrived (by the count).
    pub(crate) fn all_complete(&self, tick: u64) -> bool {
        let l = self.layout();
        let w = l.done.a.load(Ordering::Acquire);
        w & 0xffff_0000 == pack(tick, 0) && done_count(w) >= l.done.b.load(Ordering::Acquire)
    }

    /// The agent that currently leads `core` ([`NO_LEADER`] if none).
    pub(crate) fn leader(&self, core: u32) -> u32 {
        self.layout().cores[core as usize % MAX_CORES].d.load(Ordering::Acquire)
    }

    pub(crate) fn core_seq(&self, core: u32) -> u32 {
        self.layout().cores[core as usize % MAX_CORES].a.load(Ordering::Acquire)
    }

    /// Core leader (or the world, for a core without leader): wake the core's followers.
    pub(crate) fn bump_core(&self, core: u32) {
        let w = &self.layout().cores[core as usize % MAX_CORES].a;
        w.fetch_add(1, Ordering::Release);
        futex_wake(w, i32::MAX);
    }

    pub(crate) fn wait_core(&self, core: u32, seen: u32, timeout: Duration) -> Woke {
        futex_wait(&self.layout().cores[core as usize % MAX_CORES].a, seen, timeout)
    }

    /// World: the expectation changed after the frame was published.
    pub(crate) fn set_target(&self, target: u32) {
        self.layout().done.b.store(target, Ordering::Release);
    }

    /// World: whether the coordinator's globals count towards the target.
    pub(crate) fn set_needs_globals(&self, needed: bool) {
        self.layout().done.c.store(u32::from(needed), Ordering::Release);
    }

    /// Coordinator: count my globals only if the world waits for them.
    pub(crate) fn needs_globals(&self) -> bool {
        self.layout().done.c.load(Ordering::Acquire) != 0
    }

    pub(crate) fn done_word(&self) -> u32 {
        self.layout().done.a.load(Ordering::Acquire)
    }

    pub(crate) fn wait_done(&self, seen: u32, timeout: Duration) -> Woke {
        futex_wait(&self.layout().done.a, seen, timeout)
    }

    /// Agent / coordinator: after publishing its answer to frame(tick). Returns
    /// false if the world has already moved past `tick`.
    ///
    /// With pinning, an agent also counts for its `core`; the agent completing
    /// the world's core (`world_core`) wakes the world too, which then spins for
    /// the other cores instead of letting its core go idle.
    pub(crate) fn mark_done(&self, tick: u64, core: Option<u32>, world_core: u32) -> bool {
        let l = self.layout();
        let Some(count) = tagged_increment(&l.done.a, tick) else {
            return false;
        };
        let mut wake = count >= l.done.b.load(Ordering::Acquire);
        if let Some(c) = core {
            let line = &l.cores[c as usize % MAX_CORES];
            if let Some(cc) = tagged_increment(&line.b, tick) {
                wake |= c == world_core && cc >= line.c.load(Ordering::Acquire);
            }
        }
        if wake {
            futex_wake(&l.done.a, 1);
        }
        true
    }
}

impl Drop for TickPage {
    fn drop(&mut self) {
        // SAFETY: our own mapping / name.
        unsafe {
            libc::munmap(self.ptr.cast(), PAGE_SIZE);
            if self.unlink_on_drop {
                libc::shm_unlink(self.name.as_ptr());
            }
        }
    }
}

/// Unlinks the futex page of `run`. Returns whether it existed.
pub fn remove_tick_page(run: &RunId) -> Result<bool, BusError> {
    let name = CString::new(run.tick_page_name())
        .map_err(|_| BusError::InvalidSize { what: "tick page name", detail: "contains NUL".into() })?;
    // SAFETY: plain libc call.
    if unsafe { libc::shm_unlink(name.as_ptr()) } == 0 {
        return Ok(true);
    }
    match std::io::Error::last_os_error().raw_os_error() {
        Some(libc::ENOENT) => Ok(false),
        _ => Err(BusError::errno("shm_unlink")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_page_is_this_layout() {
        use core::mem::offset_of;
        let t = crate::protocol_doc::tables();
        let d = t.get("The futex page").expect("docs/protocol.md: no table for the futex page");
        assert_eq!((d.size, d.align), (PAGE_SIZE, core::mem::align_of::<Layout>()));
        assert!(core::mem::size_of::<Layout>() <= d.size);
        let (a, b, c, dd) = (offset_of!(Line, a), offset_of!(Line, b), offset_of!(Line, c), offset_of!(Line, d));
        let h = offset_of!(Layout, header);
        let cores = offset_of!(Layout, cores);
        let ours = [
            ("magic", h + a, 4),
            ("n_agents", h + b, 4),
            ("n_cores", h + c, 4),
            ("cpus", offset_of!(Layout, cpus), 4 * MAX_CORES),
            ("frame_seq", offset_of!(Layout, frame) + a, 4),
            ("globals_seq", offset_of!(Layout, globals) + a, 4),
            ("done", offset_of!(Layout, done) + a, 4),
            ("done_target", offset_of!(Layout, done) + b, 4),
            ("done_globals", offset_of!(Layout, done) + c, 4),
            ("core_seq", cores + a, 4),
            ("core_done", cores + b, 4),
            ("core_target", cores + c, 4),
            ("core_leader", cores + dd, 4),
        ];
        crate::protocol_doc::check("The futex page", PAGE_SIZE, core::mem::align_of::<Layout>(), &ours);
        assert_eq!(core::mem::size_of::<Line>(), 64, "core slot c is at 384 + 64 c");
        assert_eq!(MAGIC, 0xC0D0_0B05);
    }

    #[test]
    fn pack_and_count() {
        assert_eq!(done_count(pack(5, 3)), 3);
        assert_eq!(pack(0x1_0005, 0), pack(5, 0));
    }

    #[test]
    fn page_round_trip() {
        let run = RunId::new(&format!("ut-page-{}", std::process::id())).unwrap();
        let _ = remove_tick_page(&run);
        let mut a = TickPage::open_or_create(&run, 3, &[0, 1], Duration::from_secs(1)).unwrap();
        a.unlink_on_drop();
        let b = TickPage::open_or_create(&run, 3, &[], Duration::from_secs(1)).unwrap();
        assert_eq!(b.n_cores(), 2, "openers take the creator's cores");
        assert_eq!(b.cpu_of(1), 1);
        assert!(TickPage::open_or_create(&run, 4, &[], Duration::from_secs(1)).is_err());

        let s = b.frame_seq();
        assert_eq!(b.wait_frame(s, Duration::from_millis(5)), Woke::TimedOut);
        a.bump_frame();
        assert_eq!(b.wait_frame(s, Duration::from_millis(5)), Woke::Changed);

        assert_eq!(b.leader(1), NO_LEADER);
        a.begin_tick(7, 2, &[1, 1], &[0, 1]);
        assert_eq!(b.leader(1), 1);
        assert!(b.mark_done(7, Some(1), 0));
        assert!(!b.mark_done(6, Some(0), 0));
        assert_eq!(done_count(a.done_word()), 1);
        assert!(a.core_complete(1, 7));
        assert!(!a.core_complete(0, 7));
        assert!(!a.all_complete(7));
        assert!(b.mark_done(7, Some(0), 0));
        assert_eq!(done_count(a.done_word()), 2);
        assert!(a.core_complete(0, 7));
        assert!(a.all_complete(7));
        assert!(!a.all_complete(8));
        drop(b);
        drop(a);
        assert!(!remove_tick_page(&run).unwrap());
    }
}
