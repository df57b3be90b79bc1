//! Software prefetch, for the kernels whose reads are too far apart for the hardware prefetchers
//! (rows a page or more apart).

/// Hints the CPU to bring the cache lines of `len` values from `start` into L1 (no effect on other
/// targets). Any address is sound: a prefetch never faults and never reads into the program.
#[inline(always)]
pub(crate) fn prefetch_values<T>(start: *const T, len: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let bytes = len * std::mem::size_of::<T>();
        let base = start as *const i8;
        for offset in (0..bytes).step_by(64) {
            // SAFETY: `_mm_prefetch` needs SSE, which every x86-64 CPU has (it is in the target's
            // baseline). A prefetch is only a hint: it never faults and never reads into the
            // program, so any address is sound (`wrapping_add` computes it without UB).
            unsafe { _mm_prefetch::<_MM_HINT_T0>(base.wrapping_add(offset)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (start, len);
}

/// Hints the CPU to bring the cache lines of `data` into L1.
#[inline(always)]
pub(crate) fn prefetch<T>(data: &[T]) {
    prefetch_values(data.as_ptr(), data.len());
}
