//! A scalar step loop compiled for the widest SIMD the CPU offers, with the rigid or the flexible
//! wheel: the one place that picks the instantiation.
//!
//! The loop is the same code either way; AVX2 only widens the vectors, and the FMA it is compiled
//! with runs only the explicit fused multiply-adds (`Vector::mul_add` and `f64::mul_add`: the
//! passes, the stage outputs, the wheel and small-mass stage arguments; docs/model.md, "Fused
//! multiply-adds"), which the portable path computes as the correctly rounded library fma; no
//! other product and sum is fused, so every result is bit-identical to the baseline SSE2 build.

use crate::simd::F4;
use crate::step::{Flexible, Rigid, WheelPart};
use crate::wheel::WheelStep;

/// A scalar step loop, generic over the SIMD vector of the track's (and the wheel's) passes and
/// over the wheel's part. Implementations mark [`StepLoop::run`] `#[inline(always)]`, so that
/// it is compiled inside [`dispatch`]'s AVX2 function with the AVX2 and FMA instructions.
pub(crate) trait StepLoop {
    /// What the loop returns.
    type Output;
    /// The loop with vectors `S` and the wheel `w`.
    fn run<S: F4, W: WheelPart<S>>(self, w: W) -> Self::Output;
}

/// Run `l` with the wheel's closed-form step `wheel` (None: the rigid wheel), compiled for AVX2
/// and FMA where the CPU has them and `portable` is false, for the portable SIMD otherwise.
#[inline(always)]
pub(crate) fn dispatch<L: StepLoop>(l: L, wheel: Option<&WheelStep>, portable: bool) -> L::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if !portable
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            return unsafe { dispatch_avx2(l, wheel) };
        }
    }
    with_wheel::<wide::f64x4, L>(l, wheel)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn dispatch_avx2<L: StepLoop>(l: L, wheel: Option<&WheelStep>) -> L::Output {
    with_wheel::<crate::simd::Avx, L>(l, wheel)
}

#[inline(always)]
fn with_wheel<S: F4, L: StepLoop>(l: L, wheel: Option<&WheelStep>) -> L::Output {
    match wheel {
        None => l.run::<S, _>(Rigid),
        Some(w) => l.run::<S, _>(Flexible::<S>::new(w)),
    }
}
