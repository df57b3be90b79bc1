//! Run-time selection of kernels compiled for AVX2 + FMA, shared by the embodiments whose inner
//! loops are multiply-adds (the lenslet splats, the single-pixel codes).

/// Calls `$self.$method(args..)`, or its copy `$self.$wide(args..)` compiled with AVX2 and FMA
/// enabled when the CPU has them (twice the vector width of the x86-64 baseline).
macro_rules! dispatch_impl {
    ($self:ident . $method:ident / $wide:ident ( $($arg:expr),* )) => {{
        #[cfg(target_arch = "x86_64")]
        let wide = std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
            && !$crate::embodiments::simd_dispatch::FORCE_BASELINE.load(std::sync::atomic::Ordering::Relaxed);
        #[cfg(not(target_arch = "x86_64"))]
        let wide = false;
        if wide {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the only precondition of calling a `#[target_feature]` function is that the
            // CPU supports the enabled features; AVX2 and FMA were detected at run time above.
            unsafe {
                $self.$wide($($arg),*)
            }
        } else {
            $self.$method($($arg),*)
        }
    }};
}

/// Makes [`dispatch!`] take the baseline kernels even where AVX2 + FMA exist, so the tests run
/// the code that CPUs without them run.
pub(crate) static FORCE_BASELINE: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

pub(crate) use dispatch_impl as dispatch;
