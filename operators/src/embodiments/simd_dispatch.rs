//! Run-time selection of kernels compiled for AVX2 + FMA, shared by the embodiments whose inner
//! loops are multiply-adds (the lenslet splats, the single-pixel codes).
//!
//! The path is an explicit argument of the kernels ([`KernelPath`]): `apply` passes
//! [`KernelPath::detect`], and the tests that compare the two paths pass each one by name, so no
//! global switch can make a parallel test compare the baseline with itself.

/// Which build of a kernel runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum KernelPath {
    /// The x86-64 baseline (SSE2) build: what every CPU runs.
    Baseline,
    /// The copy compiled with AVX2 and FMA enabled (twice the vector width), where the CPU has
    /// them; elsewhere it runs the baseline.
    Wide,
}

impl KernelPath {
    /// Whether this CPU has AVX2 and FMA (detected once by the standard library, then cached).
    #[inline]
    pub(crate) fn wide_available() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// The fastest path this CPU runs.
    #[inline]
    pub(crate) fn detect() -> Self {
        if Self::wide_available() {
            KernelPath::Wide
        } else {
            KernelPath::Baseline
        }
    }
}

/// Calls `$self.$method(args..)`, or its copy `$self.$wide(args..)` compiled with AVX2 and FMA
/// when `$path` is [`KernelPath::Wide`] and the CPU has them.
macro_rules! dispatch_impl {
    ($path:expr, $self:ident . $method:ident / $wide:ident ( $($arg:expr),* )) => {{
        let wide = $path == $crate::embodiments::simd_dispatch::KernelPath::Wide
            && $crate::embodiments::simd_dispatch::KernelPath::wide_available();
        if wide {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the only precondition of calling a `#[target_feature]` function is that the
            // CPU supports the enabled features; AVX2 and FMA were detected at run time just above.
            unsafe {
                $self.$wide($($arg),*)
            }
            #[cfg(not(target_arch = "x86_64"))]
            $self.$method($($arg),*)
        } else {
            $self.$method($($arg),*)
        }
    }};
}

pub(crate) use dispatch_impl as dispatch;
