//! Tests of kernels built for one instruction set, which some CPUs cannot run.

/// Whether a test comparing a kernel built for `instructions` (say `"AVX2 + FMA"`) with the
/// baseline build must skip because `available` is false on this CPU: prints why and returns
/// `true`; `false` when the test can run.
///
/// # Panics
/// When the path is unavailable and `CLIP_REQUIRE_SIMD` is `1`: `.ci/run` sets it when the
/// kernel's own `/proc/cpuinfo` lists AVX2 and FMA, so a detection that wrongly says "no" (or a
/// build that compiled the wide path out) fails CI instead of passing as a skip.
pub fn skip_without_instructions(available: bool, instructions: &str) -> bool {
    if available {
        return false;
    }
    let required = std::env::var_os("CLIP_REQUIRE_SIMD").is_some_and(|v| v == "1");
    assert!(
        !required,
        "CLIP_REQUIRE_SIMD=1 but the {instructions} path is unavailable: the CPU lists it, so \
         its detection or its build is wrong"
    );
    eprintln!("skipped: this CPU has no {instructions}, so there is no wide path to compare");
    true
}
