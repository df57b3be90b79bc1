//! The process's peak resident memory, per measured section (Linux): the kernel's high-water
//! mark `VmHWM` of `/proc/self/status`, reset between sections by writing `5` to
//! `/proc/self/clear_refs` (Linux 4.0 and later). Where either file is missing (another OS, a
//! sandbox) the measurement is `None`, never an error: it is a figure for tables, not a control.
//!
//! glibc keeps freed heap pages resident and raises its mmap threshold as large buffers come
//! and go, so a section that reuses an earlier section's freed memory shows no rise; run the
//! measuring process with `MALLOC_MMAP_THRESHOLD_=65536` (large buffers mapped and unmapped
//! each time) for figures that do not depend on what ran before.

use std::fs;

/// Resets the high-water mark to the current resident size; `false` where that is not possible.
pub fn reset_peak_memory() -> bool {
    fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// The resident high-water mark since the last reset (or the start), bytes.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Runs `f` and returns its result with how far its peak resident memory rose above the
/// resident size when it started, bytes: the section's own working memory at its peak (`None`
/// where the high-water mark cannot be reset or read).
pub fn with_peak_memory<T>(f: impl FnOnce() -> T) -> (T, Option<u64>) {
    let baseline = if reset_peak_memory() {
        peak_memory_bytes()
    } else {
        None
    };
    let value = f();
    let rise = baseline.and_then(|b| Some(peak_memory_bytes()?.saturating_sub(b)));
    (value, rise)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 64 MB allocation, touched, raises the peak by about that much (where measurable).
    #[test]
    fn a_large_allocation_shows_in_the_peak() {
        let (len, rise) = with_peak_memory(|| {
            let v = vec![1u8; 64 << 20];
            std::hint::black_box(&v);
            v.len()
        });
        assert_eq!(len, 64 << 20);
        match rise {
            // Other test threads may allocate meanwhile: at least the 64 MB, not far above.
            Some(rise) => assert!((60 << 20..1 << 30).contains(&rise), "{rise}"),
            None => eprintln!("skipped: /proc/self/clear_refs or VmHWM not available"),
        }
    }
}
