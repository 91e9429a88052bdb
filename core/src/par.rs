//! How a computation runs its independent pieces: in order on the calling thread
//! ([`Serial`]), or on a thread pool the caller owns (the in-process runner's
//! `--threads`). The core starts no threads itself: an agent process or `cordon sweep`
//! (one mission per core) passes [`Serial`].
//!
//! Every piece writes only its own output and the results are put together in a fixed
//! order, so a computation gives the same bits on any executor.

/// An executor of independent pieces.
pub trait Par: Sync {
    /// Calls `job(k)` exactly once for every k in `0..n`, in any order, possibly at once.
    fn run(&self, n: usize, job: &(dyn Fn(usize) + Sync));

    /// How many pieces a computation should split into to keep this executor busy.
    fn pieces(&self) -> usize;
}

/// Every piece in order on the calling thread.
#[derive(Debug, Clone, Copy, Default)]
pub struct Serial;

impl Par for Serial {
    fn run(&self, n: usize, job: &(dyn Fn(usize) + Sync)) {
        (0..n).for_each(job);
    }

    fn pieces(&self) -> usize {
        1
    }
}
