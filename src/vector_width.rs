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
        #[cfg(test)]
        tests::AVX2_CALLS.with(|n| n.set(n.get() + 1));
        // SAFETY: the CPU has AVX2 (checked just above), the only feature `avx2_call` enables.
        return unsafe { avx2_call(body) };
    }
    body()
}

#[cfg(test)]
pub(crate) mod tests {
    use std::cell::Cell;

    thread_local! {
        /// Bodies run through the AVX2 build on this thread: the same-bits tests check that
        /// their wide side really took that path (on a CPU without AVX2 they fail, rather than
        /// compare the baseline with itself).
        pub(crate) static AVX2_CALLS: Cell<usize> = const { Cell::new(0) };
    }

    /// Runs `f` and says whether exactly one body went through the AVX2 build meanwhile.
    pub(crate) fn took_avx2_path<R>(f: impl FnOnce() -> R) -> (R, bool) {
        let before = AVX2_CALLS.with(Cell::get);
        let r = f();
        (r, AVX2_CALLS.with(Cell::get) == before + 1)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn avx2_call<R>(body: impl FnOnce() -> R) -> R {
    body()
}
