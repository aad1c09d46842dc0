//! glibc malloc settings for training. The autodiff learner allocates and frees tensors of
//! ~0.8 MB (`[128·24, 64]` f32) thousands of times per update; with glibc's defaults each one
//! was a fresh `mmap`/`munmap` or a heap trim, and page faults took 12 of 43 CPU-seconds of a
//! SARL update (`time`: sys). Keeping such blocks in the heap removes that.

/// Blocks below this come from the heap, not `mmap` (glibc `M_MMAP_THRESHOLD`).
pub const MMAP_THRESHOLD: i32 = 64 << 20;
/// Free memory kept at the heap's top instead of returned (`M_TRIM_THRESHOLD`).
pub const TRIM_THRESHOLD: i32 = 256 << 20;
/// Extra memory asked for with each heap growth (`M_TOP_PAD`).
pub const TOP_PAD: i32 = 64 << 20;

/// Applies the settings (glibc only; elsewhere nothing to do). The same arithmetic runs either
/// way: only where memory comes from changes.
pub fn tune_for_training() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called before the worker threads start.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
        libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD);
        libc::mallopt(libc::M_TOP_PAD, TOP_PAD);
    }
}
