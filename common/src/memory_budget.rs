//! What a size costs before anything is allocated: a pipeline states the bytes its parameters
//! imply, and this check refuses them, with the figures, when the machine cannot give them.
//!
//! A `Vec` that cannot be had aborts the process ("memory allocation failed", exit 134) instead of
//! returning an error, so a size a user can type must be checked first. The need is computed in
//! `u64` with checked arithmetic (`None` when it overflows: more than any machine addresses);
//! the memory on hand is Linux's `MemAvailable` (`/proc/meminfo`). Where that is unknown (another
//! OS, a sandbox) only what no address space holds (`isize::MAX` bytes) is refused.

use std::fs;

/// The memory this machine can give now (Linux `MemAvailable`), bytes; `None` where unknown.
pub fn available_memory_bytes() -> Option<u64> {
    let info = fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// `count` values of `bytes_each` bytes, or `None` when the product overflows `u64`.
pub fn bytes_of(count: Option<u64>, bytes_each: u64) -> Option<u64> {
    count?.checked_mul(bytes_each)
}

/// The product of `factors`, or `None` when it overflows `u64`.
pub fn checked_product(factors: &[u64]) -> Option<u64> {
    factors.iter().try_fold(1u64, |p, &f| p.checked_mul(f))
}

/// Why `need` bytes (`None`: beyond `u64`) cannot be allocated here, or `None` when they can:
/// "needs about 1.2 TiB of memory, and 20.3 GiB is available".
pub fn memory_shortfall(need: Option<u64>) -> Option<String> {
    memory_shortfall_against(need, available_memory_bytes())
}

/// [`memory_shortfall`] against `available` bytes (`None`: unknown, so only sizes beyond the
/// address space are refused).
pub fn memory_shortfall_against(need: Option<u64>, available: Option<u64>) -> Option<String> {
    let Some(need) = need else {
        return Some("needs more memory than a 64-bit machine can address".to_string());
    };
    let limit = available.unwrap_or(isize::MAX as u64);
    (need > limit).then(|| match available {
        Some(have) => format!(
            "needs about {} of memory, and {} is available",
            format_bytes(need),
            format_bytes(have)
        ),
        None => format!(
            "needs about {}, more than a 64-bit address space holds",
            format_bytes(need)
        ),
    })
}

/// Bytes in the largest binary unit that keeps the number at least 1: "3.0 GiB".
pub fn format_bytes(b: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    format!("{v:.1} {}", units[u])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_need_is_refused_only_beyond_what_is_available() {
        let gib = 1u64 << 30;
        assert_eq!(memory_shortfall_against(Some(gib), Some(2 * gib)), None);
        let e = memory_shortfall_against(Some(3 * gib), Some(2 * gib)).unwrap();
        assert_eq!(e, "needs about 3.0 GiB of memory, and 2.0 GiB is available");
        assert!(memory_shortfall_against(None, Some(gib))
            .unwrap()
            .contains("64-bit"));
        // Unknown memory: only the address space bounds it.
        assert_eq!(memory_shortfall_against(Some(1 << 40), None), None);
        assert!(memory_shortfall_against(Some(u64::MAX), None).is_some());
    }

    #[test]
    fn products_overflow_to_none() {
        assert_eq!(checked_product(&[7, 1000, 1016]), Some(7_112_000));
        assert_eq!(checked_product(&[1 << 32, 1 << 32]), None);
        assert_eq!(bytes_of(Some(1 << 61), 8), None);
        assert_eq!(bytes_of(Some(3), 8), Some(24));
        assert_eq!(format_bytes(512), "512.0 B");
    }
}
