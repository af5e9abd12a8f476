//! The instruction set of the hot loops, chosen at run time.
//!
//! The time loop ([`crate::Stepper::step`]) and the constant-speed engine
//! ([`crate::analysis::run_constant_speed`]) are compiled twice: for the baseline x86-64
//! instruction set and, on x86-64, again with AVX2 and FMA enabled, and the second runs when the
//! processor has them. The results are the same to the last bit: Rust never contracts a product
//! and a sum into a fused multiply-add or reorders floating-point operations, so the wider build
//! performs the same IEEE operations in the same order, only more of them per instruction. (The
//! tests run both builds and compare every metric bit for bit.) Other targets run the baseline
//! build only.

use std::sync::atomic::{AtomicU8, Ordering};

// 0: not yet decided; 1: the baseline build; 2: the AVX2 build.
static MODE: AtomicU8 = AtomicU8::new(0);

/// Whether the hot loops run their AVX2 build: the processor has AVX2 and FMA and
/// [`force_baseline`] has not turned it off.
#[inline]
pub fn wide() -> bool {
    match MODE.load(Ordering::Relaxed) {
        0 => {
            let wide = detect();
            // A concurrent `force_baseline` wins: only an undecided mode is set here.
            let _ = MODE.compare_exchange(0, if wide { 2 } else { 1 }, Ordering::Relaxed, Ordering::Relaxed);
            MODE.load(Ordering::Relaxed) == 2
        }
        m => m == 2,
    }
}

/// Runs the hot loops in their baseline build (`true`) or, where the processor allows it, in
/// their AVX2 build (`false`, the default). For comparisons and benchmarks; the results are the
/// same either way.
pub fn force_baseline(baseline: bool) {
    let wide = !baseline && detect();
    MODE.store(if wide { 2 } else { 1 }, Ordering::Relaxed);
}

#[cfg(target_arch = "x86_64")]
fn detect() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

#[cfg(not(target_arch = "x86_64"))]
fn detect() -> bool {
    false
}
