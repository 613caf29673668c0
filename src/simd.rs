//! f64 vectors for the modal track loops (four lanes: the modes of a chunk) and the batched kernel
//! (`crate::batch`, eight lanes: the realisations of a batch, [`Pair`] and [`Avx512`]).
//!
//! Four lanes have two implementations of [`Vector`]`<4>` and [`F4`]: [`wide::f64x4`] (portable:
//! SSE2 on x86_64, NEON on aarch64, scalar elsewhere) and [`Avx`] (x86_64 AVX2 with FMA, used only
//! after runtime detection). Both round every lane exactly as scalar IEEE arithmetic would, so
//! results do not depend on which implementation ran: `+`, `-` and `*` are single IEEE operations
//! (never contracted into fused multiply-adds), and [`Vector::mul_add`], the one fused operation,
//! is the correctly rounded IEEE fusedMultiplyAdd in both (the FMA instruction, or `f64::mul_add`
//! lane by lane), used only where a caller asks for it explicitly. The lane-wise comparisons,
//! blends, `abs` and `sqrt` (correctly rounded, IEEE 754) of the batched kernel are exact too, so
//! a lane gives the bits of the scalar code that performs the same operations.
//!
//! A mask is a vector whose lanes are all ones (true) or all zeros (false), as the AVX compare
//! instructions produce; [`Vector::bits`] packs its lanes' signs into bits 0..N.
//!
//! Safety invariant: an [`Avx`] method runs AVX2 and FMA instructions, so it may only be called
//! where the CPU has both. The module is crate-private (`pub(crate)` in `lib.rs`), so no code
//! outside the crate can name `Avx` or call `<Avx as F4>::splat`; inside the crate, the only
//! instantiations with `Avx` are in the AVX2 functions that `step::simd_dispatch!` writes for
//! the scalar loops (`integrate/companion.rs`, `integrate/modal.rs`), in
//! `batch::lanes::Model::run_lanes_avx2` and the batched pass it calls (`track::LaneVector` for
//! `Pair<Avx>`, which takes `Pair<Avx>` values, so it runs only where they exist), and in this
//! module's test: functions compiled with `#[target_feature(enable = "avx2,fma")]` and called only
//! after `is_x86_feature_detected!` has found both "avx2" and "fma". Keep it so: never make this
//! module or [`Avx`] public.

use std::ops::{Add, AddAssign, Mul, Sub};

mod eight;
#[cfg(target_arch = "x86_64")]
pub use eight::Avx512;
pub use eight::Pair;

/// A vector of `N` f64 lanes: every operation is the scalar IEEE operation lane by lane.
pub trait Vector<const N: usize>:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + AddAssign
{
    /// All lanes `x`.
    fn splat(x: f64) -> Self;
    /// Load `N` values.
    fn load(x: &[f64; N]) -> Self;
    /// Store `N` values.
    fn store(self, x: &mut [f64; N]);
    /// The mask of `self > o`, lane-wise (false where either is NaN, as the scalar `>`).
    fn gt(self, o: Self) -> Self;
    /// The mask of `self < o`, lane-wise (false where either is NaN).
    fn lt(self, o: Self) -> Self;
    /// With `self` a mask: `a` where it is set, `b` elsewhere.
    fn select(self, a: Self, b: Self) -> Self;
    /// Lane-wise bitwise or (of masks).
    fn or(self, o: Self) -> Self;
    /// |x| lane-wise (the sign bit cleared, as `f64::abs`).
    fn abs(self) -> Self;
    /// The correctly rounded square root lane-wise (as `f64::sqrt`).
    fn sqrt(self) -> Self;
    /// Bit l set where lane l of the mask `self` is set (its sign bit).
    fn bits(self) -> u32;
    /// self * a + b with a single rounding per lane (IEEE fusedMultiplyAdd).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// The correctly rounded quotient self / o lane-wise (as the scalar `/`).
    fn div(self, o: Self) -> Self;
    /// The `N` values.
    #[inline(always)]
    fn to_array(self) -> [f64; N] {
        let mut a = [0.0; N];
        self.store(&mut a);
        a
    }
}

/// One lane: the scalar f64 as a [`Vector`], so that lane-wise code written once (the creep
/// force's saturation, [`crate::contact::saturate`]) serves the scalar loops with the same
/// operations. A mask is an f64 whose bits are all ones or all zeros, as for the wider types.
impl Vector<1> for f64 {
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn load(x: &[f64; 1]) -> f64 {
        x[0]
    }
    #[inline(always)]
    fn store(self, x: &mut [f64; 1]) {
        x[0] = self;
    }
    #[inline(always)]
    fn gt(self, o: f64) -> f64 {
        mask(self > o)
    }
    #[inline(always)]
    fn lt(self, o: f64) -> f64 {
        mask(self < o)
    }
    #[inline(always)]
    fn select(self, a: f64, b: f64) -> f64 {
        if self.to_bits() >> 63 == 1 {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn or(self, o: f64) -> f64 {
        f64::from_bits(self.to_bits() | o.to_bits())
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn bits(self) -> u32 {
        (self.to_bits() >> 63) as u32
    }
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64) -> f64 {
        f64::mul_add(self, a, b)
    }
    #[inline(always)]
    fn div(self, o: f64) -> f64 {
        self / o
    }
}

/// A vector of four f64 lanes (the modal track's chunks of four modes).
pub trait F4: Vector<4> {
    /// (l0 + l1) + (l2 + l3).
    fn hsum(self) -> f64;
    /// The four horizontal sums [a.hsum(), b.hsum(), c.hsum(), d.hsum()], same rounding.
    #[inline(always)]
    fn hsum4(a: Self, b: Self, c: Self, d: Self) -> Self {
        Self::load(&[a.hsum(), b.hsum(), c.hsum(), d.hsum()])
    }
}

impl F4 for wide::f64x4 {
    #[inline(always)]
    fn hsum(self) -> f64 {
        let a = self.to_array();
        (a[0] + a[1]) + (a[2] + a[3])
    }
}

impl Vector<4> for wide::f64x4 {
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        // Lane by lane: `wide`'s own mul_add rounds twice where the target has no FMA, and the
        // result must match the AVX2 path's FMA bit for bit.
        let (x, a, b) = (self.to_array(), a.to_array(), b.to_array());
        wide::f64x4::from(std::array::from_fn::<f64, 4, _>(|i| {
            x[i].mul_add(a[i], b[i])
        }))
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        wide::f64x4::splat(x)
    }
    #[inline(always)]
    fn load(x: &[f64; 4]) -> Self {
        wide::f64x4::from(*x)
    }
    #[inline(always)]
    fn store(self, x: &mut [f64; 4]) {
        *x = wide::f64x4::to_array(self);
    }
    // The portable comparisons and blends go lane by lane through arrays: what they compute is
    // then plainly the scalar operation (only the AVX2 path is meant to be fast).
    #[inline(always)]
    fn gt(self, o: Self) -> Self {
        let (a, b) = (self.to_array(), o.to_array());
        wide::f64x4::from(std::array::from_fn::<f64, 4, _>(|i| mask(a[i] > b[i])))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self {
        let (a, b) = (self.to_array(), o.to_array());
        wide::f64x4::from(std::array::from_fn::<f64, 4, _>(|i| mask(a[i] < b[i])))
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        let (m, a, b) = (self.to_array(), a.to_array(), b.to_array());
        wide::f64x4::from(std::array::from_fn::<f64, 4, _>(|i| {
            if m[i].to_bits() >> 63 == 1 {
                a[i]
            } else {
                b[i]
            }
        }))
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        let (a, b) = (self.to_array(), o.to_array());
        wide::f64x4::from(std::array::from_fn::<f64, 4, _>(|i| {
            f64::from_bits(a[i].to_bits() | b[i].to_bits())
        }))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let a = self.to_array();
        wide::f64x4::from(a.map(f64::abs))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let a = self.to_array();
        wide::f64x4::from(a.map(f64::sqrt))
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let (a, b) = (self.to_array(), o.to_array());
        wide::f64x4::from(std::array::from_fn::<f64, 4, _>(|i| a[i] / b[i]))
    }
    #[inline(always)]
    fn bits(self) -> u32 {
        let a = self.to_array();
        (0..4).map(|i| ((a[i].to_bits() >> 63) as u32) << i).sum()
    }
}

/// The mask lane of a comparison's result: all ones or all zeros.
#[inline(always)]
fn mask(t: bool) -> f64 {
    f64::from_bits(if t { u64::MAX } else { 0 })
}

/// AVX vector of four f64.
///
/// Its operations execute AVX and FMA instructions: values of this type are only created inside
/// functions compiled with `#[target_feature(enable = "avx2,fma")]`, which the kernel calls only
/// after `is_x86_feature_detected!` has found "avx2" and "fma" (see `step::simd_dispatch!` and
/// `batch::lanes`).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub struct Avx(std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Avx, Vector, F4};
    use std::arch::x86_64::*;
    use std::ops::{Add, AddAssign, Mul, Sub};

    // reason: operator impls of one intrinsic each, alike in every vector type (`eight.rs`'s too).
    // SAFETY (every block below): see the type's documentation; AVX is available wherever an
    // `Avx` value exists.
    impl Add for Avx {
        type Output = Avx;
        #[inline(always)]
        fn add(self, o: Avx) -> Avx {
            unsafe { Avx(_mm256_add_pd(self.0, o.0)) }
        }
    }
    impl Sub for Avx {
        type Output = Avx;
        #[inline(always)]
        fn sub(self, o: Avx) -> Avx {
            unsafe { Avx(_mm256_sub_pd(self.0, o.0)) }
        }
    }
    impl Mul for Avx {
        type Output = Avx;
        #[inline(always)]
        fn mul(self, o: Avx) -> Avx {
            unsafe { Avx(_mm256_mul_pd(self.0, o.0)) }
        }
    }
    impl AddAssign for Avx {
        #[inline(always)]
        fn add_assign(&mut self, o: Avx) {
            *self = *self + o;
        }
    }
    impl F4 for Avx {
        #[inline(always)]
        fn hsum(self) -> f64 {
            let mut a = [0.0; 4];
            self.store(&mut a);
            (a[0] + a[1]) + (a[2] + a[3])
        }
        #[inline(always)]
        fn hsum4(a: Avx, b: Avx, c: Avx, d: Avx) -> Avx {
            // [a0+a1, b0+b1, a2+a3, b2+b3] and [c0+c1, d0+d1, c2+c3, d2+d3]; the low and high
            // halves then add pairwise: the (l0 + l1) + (l2 + l3) of `hsum` for each argument.
            unsafe {
                let ab = _mm256_hadd_pd(a.0, b.0);
                let cd = _mm256_hadd_pd(c.0, d.0);
                let lo = _mm256_permute2f128_pd(ab, cd, 0x20);
                let hi = _mm256_permute2f128_pd(ab, cd, 0x31);
                Avx(_mm256_add_pd(lo, hi))
            }
        }
    }
    impl Vector<4> for Avx {
        #[inline(always)]
        fn mul_add(self, a: Avx, b: Avx) -> Avx {
            unsafe { Avx(_mm256_fmadd_pd(self.0, a.0, b.0)) }
        }
        #[inline(always)]
        fn splat(x: f64) -> Avx {
            unsafe { Avx(_mm256_set1_pd(x)) }
        }
        #[inline(always)]
        fn load(x: &[f64; 4]) -> Avx {
            unsafe { Avx(_mm256_loadu_pd(x.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, x: &mut [f64; 4]) {
            unsafe { _mm256_storeu_pd(x.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn gt(self, o: Avx) -> Avx {
            // Ordered, non-signalling: false where either lane is NaN, as the scalar `>`.
            unsafe { Avx(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn lt(self, o: Avx) -> Avx {
            unsafe { Avx(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn select(self, a: Avx, b: Avx) -> Avx {
            // blendv takes the lane from its second operand where the mask's sign bit is set.
            unsafe { Avx(_mm256_blendv_pd(b.0, a.0, self.0)) }
        }
        #[inline(always)]
        fn or(self, o: Avx) -> Avx {
            unsafe { Avx(_mm256_or_pd(self.0, o.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Avx {
            unsafe { Avx(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Avx {
            unsafe { Avx(_mm256_sqrt_pd(self.0)) }
        }
        #[inline(always)]
        fn div(self, o: Avx) -> Avx {
            unsafe { Avx(_mm256_div_pd(self.0, o.0)) }
        }
        #[inline(always)]
        fn bits(self) -> u32 {
            unsafe { _mm256_movemask_pd(self.0) as u32 }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::F4;

    /// Lane-wise ops of `S` on awkward values: NaN, infinities, signed zeros, negatives.
    #[inline(always)]
    fn ops<S: F4>() -> [[u64; 4]; 7] {
        let a = S::load(&[f64::NAN, -0.0, 2.0, f64::NEG_INFINITY]);
        let b = S::load(&[1.0, 0.0, -3.0, f64::INFINITY]);
        let gt = a.gt(b);
        let lt = a.lt(b);
        let bits = |v: S| v.to_array().map(f64::to_bits);
        [
            bits(gt),
            bits(lt),
            bits(gt.select(a, b)),
            bits(lt.or(gt)),
            bits(a.abs()),
            bits(b.sqrt()),
            [u64::from(gt.bits()), u64::from(lt.bits()), 0, 0],
        ]
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn ops_avx2() -> [[u64; 4]; 7] {
        ops::<super::Avx>()
    }

    #[test]
    fn comparisons_blends_and_roots_are_the_scalar_operations() {
        let p = ops::<wide::f64x4>();
        let t = u64::MAX;
        // NaN compares false both ways; -0 and 0 are equal; -inf < inf.
        assert_eq!(p[0], [0, 0, t, 0]);
        assert_eq!(p[1], [0, 0, 0, t]);
        assert_eq!(p[2], [1.0f64, 0.0, 2.0, f64::INFINITY].map(f64::to_bits));
        assert_eq!(p[3], [0, 0, t, t]);
        assert_eq!(
            p[4],
            [f64::NAN, 0.0, 2.0, f64::INFINITY].map(|v| v.abs().to_bits())
        );
        assert_eq!(
            p[5],
            [1.0f64, 0.0, -3.0, f64::INFINITY].map(|v| v.sqrt().to_bits())
        );
        assert_eq!(p[6], [0b0100, 0b1000, 0, 0]);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            assert_eq!(unsafe { ops_avx2() }, p);
        }
    }
}
