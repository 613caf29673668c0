//! A scalar step loop compiled for the widest SIMD the CPU offers, with the rigid or the flexible
//! wheel: the one place that picks the instantiation.
//!
//! The loop is the same code either way; AVX2 only widens the vectors, and the FMA it is compiled
//! with runs only the explicit fused multiply-adds (`Vector::mul_add` and `f64::mul_add`: the
//! passes, the stage outputs, the wheel and small-mass stage arguments; docs/model.md, "Fused
//! multiply-adds"), which the portable path computes as the correctly rounded library fma; no
//! other product and sum is fused, so every result is bit-identical to the baseline SSE2 build.

/// `fn $name<generics>(args..., wheel: Option<&WheelStep>, portable: bool) -> $ret` running the
/// `#[inline(always)]` loop `$lp::<generics..., S, W>(args..., w)` with S the AVX2 vector (in a
/// function compiled for AVX2 and FMA, where the CPU has them and `portable` is false) or the
/// portable one, and `w` the wheel's part ([`Rigid`](super::Rigid) for None, else
/// [`Flexible`](super::Flexible)). The AVX2 function takes the loop's references as its own
/// parameters, so that the compiler knows them unaliased inside it (a struct of them, passed
/// through, lost that: the modal loop reloaded the step's constants every step, ~15 % more
/// instructions).
macro_rules! simd_dispatch {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident<$($g:ident: $bound:path),*>($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty
            => $lp:ident;
    ) => {
        $(#[$meta])*
        #[allow(clippy::too_many_arguments)]
        $vis fn $name<$($g: $bound),*>(
            $($arg: $ty,)*
            wheel: Option<&$crate::wheel::WheelStep>,
            portable: bool,
        ) -> $ret {
            use $crate::step::{Flexible, Rigid};
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,fma")]
                #[allow(clippy::too_many_arguments)]
                fn avx2<$($g: $bound),*>(
                    $($arg: $ty,)*
                    wheel: Option<&$crate::wheel::WheelStep>,
                ) -> $ret {
                    type S = $crate::simd::Avx;
                    match wheel {
                        None => $lp::<$($g,)* S, _>($($arg,)* Rigid),
                        Some(w) => $lp::<$($g,)* S, _>($($arg,)* Flexible::<S>::new(w)),
                    }
                }
                if !portable
                    && std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                    return unsafe { avx2::<$($g),*>($($arg,)* wheel) };
                }
            }
            type S = wide::f64x4;
            match wheel {
                None => $lp::<$($g,)* S, _>($($arg,)* Rigid),
                Some(w) => $lp::<$($g,)* S, _>($($arg,)* Flexible::<S>::new(w)),
            }
        }
    };
}
pub(crate) use simd_dispatch;
