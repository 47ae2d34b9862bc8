//! How the allocator treats a mission's freed traces.
//!
//! A 150 s AUV mission's trace is two blocks of about 6 MB (states and applied fields).
//! glibc's allocator serves blocks that large by `mmap` or trims them off the heap when
//! they are freed, so every mission faulted its trace's pages in again: 200,000 page faults
//! and about a tenth of a campaign's time in the kernel for 60 missions (docs/PERFORMANCE.md).

/// Keeps freed memory for the next allocation instead of handing it back to the kernel:
/// blocks up to 32 MB come from the heap, and the heap is not trimmed. The process's
/// resident memory stays at its peak (one mission's per worker), not its current use.
/// `cfbs` calls it at start; a program that runs campaigns through the library may too.
/// Without glibc it does nothing.
pub fn retain_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets two of the allocator's tunables; it takes its own lock.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
    }
}
