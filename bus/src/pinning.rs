//! CPU pinning for the `Futex` strategy's per-core fan-out ([`crate::BusSpec::pin_cores`]).
//!
//! On this 2-core VM a wake-up that crosses cores costs ~30 µs (the idle vCPU has
//! to be scheduled by the host; `cordon bench latency` measures a futex ping-pong at
//! ~2-3 µs round trip on one core and ~65 µs across cores). With pinning, agent
//! `id` runs on core slot `id % n_cores`, the world on slot 0 and the coordinator
//! on the last slot. Agent `c` (the lowest id of slot `c`) is that core's
//! *leader*: it alone sleeps on the frame / globals words; the other agents of the
//! slot sleep on the slot's own word, which the leader bumps as soon as it has
//! seen new data. A tick then needs one cross-core wake per core instead of one
//! per agent. The world, once every agent of its own core has answered, spins
//! (bounded by [`crate::BusSpec::world_spin`]) instead of letting its core idle
//! until the other core's last agent wakes it across cores.

/// The CPUs this process may run on (ascending), at most `max`.
pub(crate) fn allowed_cpus(max: usize) -> Vec<u32> {
    // SAFETY: zeroed cpu_set_t is a valid out-parameter of sched_getaffinity.
    let mut set: libc::cpu_set_t = unsafe { core::mem::zeroed() };
    // SAFETY: pid 0 = this thread; the size matches the set.
    let r = unsafe { libc::sched_getaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &mut set) };
    if r != 0 {
        return Vec::new();
    }
    (0..libc::CPU_SETSIZE as usize)
        // SAFETY: cpu < CPU_SETSIZE.
        .filter(|&cpu| unsafe { libc::CPU_ISSET(cpu, &set) })
        .take(max)
        .map(|c| c as u32)
        .collect()
}

/// Pins the calling thread (the process's only thread that waits on the bus) to
/// `cpu`. Best effort: returns false if the kernel refused.
pub(crate) fn pin_to(cpu: u32) -> bool {
    // SAFETY: plain libc calls on a zeroed cpu_set_t.
    unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        libc::CPU_SET(cpu as usize, &mut set);
        libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &set) == 0
    }
}
