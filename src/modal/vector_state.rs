//! Leaves the CPU's vector registers clean after faer has run.
//!
//! faer's kernels (gemm, pulp) pick AVX / AVX-512 code at run time, and some of them return with
//! the upper halves of the vector registers still in use. This crate is built for the x86-64
//! baseline (SSE), and glibc's libm dispatches to its FMA (VEX-encoded) variants: with dirty
//! upper state every switch between the two encodings pays for it (libm's `sin_cos` several
//! times slower; the speed-only benchmark shows it). `VZEROUPPER` after each faer call restores
//! the clean state: [`cleaned`] wraps the call's result.

/// `value`, with the upper vector state cleared: wrap every faer call's result in it.
pub(super) fn cleaned<T>(value: T) -> T {
    clear_upper_state();
    value
}

#[cfg(target_arch = "x86_64")]
fn clear_upper_state() {
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above), all VZEROUPPER needs. It zeroes only the
        // bits above 128 of the vector registers, which baseline (SSE) code never holds values
        // in.
        unsafe { zero_upper() }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn zero_upper() {
    std::arch::x86_64::_mm256_zeroupper();
}

#[cfg(not(target_arch = "x86_64"))]
fn clear_upper_state() {}
