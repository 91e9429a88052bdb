//! glibc's allocator settings for the in-process runner.
//!
//! A tick allocates and frees the same few large blocks (neighbour lists, frames, sort
//! buffers: hundreds of KB each at 10k vehicles). By default glibc serves blocks above
//! its mmap threshold with fresh `mmap`s and trims the heap top back to the kernel, so
//! every tick faults the same memory in again (~600 page faults a tick at 10k vehicles).
//! Keeping freed memory in the heap removes that; RSS stays bounded by the largest
//! tick's working set, and still does not grow with ticks. Measured in
//! docs/benchmarks.md section 3.

/// Serve large blocks from the heap and never trim it below 256 MiB of free top; idempotent,
/// process-wide (the process's allocator), a no-op outside glibc.
pub fn retain_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            // SAFETY: mallopt only changes the allocator's thresholds; it takes the
            // arena lock itself. 32 MiB is glibc's largest mmap threshold on 64-bit.
            unsafe {
                libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
                libc::mallopt(libc::M_TRIM_THRESHOLD, 256 << 20);
            }
        });
    }
}
