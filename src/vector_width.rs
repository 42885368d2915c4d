//! Hot loops at the CPU's full vector width.
//!
//! The crate builds for the x86-64 baseline, whose vectors hold two f64. The per-load loops
//! over the frequency grid (the basis functions, the delay-class products) and the speed-only
//! class sums (the phasor rotations) are independent lanes of plain adds, multiplies and
//! divides, so on a CPU with AVX2 they run twice as wide when compiled for it: [`at_avx2_width`] runs a body so compiled, if the CPU has AVX2. The
//! results are the same bits either way (IEEE operations lane by lane, no fused multiply-add:
//! the FMA feature is not enabled), so a report does not depend on the machine.

/// `body()`, compiled for AVX2 and run so when the CPU has it. The body must be inlined into
/// this call for that to happen: mark the functions it calls `#[inline(always)]`.
#[inline(always)]
pub(crate) fn at_avx2_width<R>(body: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above), the only feature `avx2_call` enables.
        return unsafe { avx2_call(body) };
    }
    body()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn avx2_call<R>(body: impl FnOnce() -> R) -> R {
    body()
}
