//! Eight-lane f64 vectors for the batched kernel (`crate::batch`): a [`Pair`] of four-lane
//! vectors (AVX2 or portable: two independent instruction streams per operation, which the
//! processor overlaps) or one AVX-512 register ([`Avx512`]). Every operation is the scalar IEEE
//! operation lane by lane in all of them (`+`, `-`, `*` never contracted; [`Vector::mul_add`] the
//! correctly rounded fusedMultiplyAdd), so a lane gives the same bits whichever type ran it.
//!
//! Safety invariant: an [`Avx512`] method runs AVX-512F and AVX-512DQ instructions, so it may only
//! be called where the CPU has both; `Pair<Avx>` runs AVX2 (the invariant of [`super::Avx`]). The
//! only instantiations are in `batch::Model::run_lanes_avx512` (compiled with
//! `#[target_feature(enable = "avx512f,avx512dq,avx2,fma")]`, called after
//! `is_x86_feature_detected!` has found "avx512f" and "avx512dq") and
//! `batch::Model::run_lanes_avx2`, the batched pass they call (`track::LaneVector`, compiled
//! with the same features and reached only with values of the type), and in this module's test.
//! Keep this module crate-private.

use std::ops::{Add, AddAssign, Mul, Sub};

use super::Vector;

/// Two four-lane vectors as one of eight lanes: lanes 0-3 in `.0`, 4-7 in `.1`.
#[derive(Clone, Copy)]
pub struct Pair<T>(T, T);

impl<T: Vector<4>> Add for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Pair(self.0 + o.0, self.1 + o.1)
    }
}

impl<T: Vector<4>> Sub for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Pair(self.0 - o.0, self.1 - o.1)
    }
}

impl<T: Vector<4>> Mul for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Pair(self.0 * o.0, self.1 * o.1)
    }
}

impl<T: Vector<4>> AddAssign for Pair<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.0 += o.0;
        self.1 += o.1;
    }
}

/// The halves of an eight-lane array.
#[inline(always)]
fn halves(x: &[f64; 8]) -> (&[f64; 4], &[f64; 4]) {
    let (a, b) = x.split_at(4);
    (
        a.try_into().expect("four lanes"),
        b.try_into().expect("four lanes"),
    )
}

impl<T: Vector<4>> Vector<8> for Pair<T> {
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Pair(self.0.mul_add(a.0, b.0), self.1.mul_add(a.1, b.1))
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Pair(T::splat(x), T::splat(x))
    }
    #[inline(always)]
    fn load(x: &[f64; 8]) -> Self {
        let (a, b) = halves(x);
        Pair(T::load(a), T::load(b))
    }
    #[inline(always)]
    fn store(self, x: &mut [f64; 8]) {
        let (a, b) = x.split_at_mut(4);
        self.0.store(a.try_into().expect("four lanes"));
        self.1.store(b.try_into().expect("four lanes"));
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self {
        Pair(self.0.gt(o.0), self.1.gt(o.1))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self {
        Pair(self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        Pair(self.0.select(a.0, b.0), self.1.select(a.1, b.1))
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        Pair(self.0.or(o.0), self.1.or(o.1))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Pair(self.0.abs(), self.1.abs())
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Pair(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Pair(self.0.div(o.0), self.1.div(o.1))
    }
    #[inline(always)]
    fn bits(self) -> u32 {
        self.0.bits() | (self.1.bits() << 4)
    }
}

/// An AVX-512 vector of eight f64.
///
/// Its operations execute AVX-512F and AVX-512DQ instructions: values of this type are only
/// created inside functions compiled with those target features, which the kernel calls only
/// after `is_x86_feature_detected!` has found both (see the module's safety invariant). A mask is
/// a vector (all ones or all zeros per lane) as for the four-lane types, converted to and from
/// the AVX-512 mask registers where an instruction needs one.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub struct Avx512(std::arch::x86_64::__m512d);

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::Avx512;
    use crate::simd::Vector;
    use std::arch::x86_64::*;
    use std::ops::{Add, AddAssign, Mul, Sub};

    // reason: operator impls of one intrinsic each, alike in every vector type (`simd.rs`'s too).
    // SAFETY (every block below): see the type's documentation; AVX-512F and AVX-512DQ are
    // available wherever an `Avx512` value exists.
    impl Add for Avx512 {
        type Output = Avx512;
        #[inline(always)]
        fn add(self, o: Avx512) -> Avx512 {
            unsafe { Avx512(_mm512_add_pd(self.0, o.0)) }
        }
    }
    impl Sub for Avx512 {
        type Output = Avx512;
        #[inline(always)]
        fn sub(self, o: Avx512) -> Avx512 {
            unsafe { Avx512(_mm512_sub_pd(self.0, o.0)) }
        }
    }
    impl Mul for Avx512 {
        type Output = Avx512;
        #[inline(always)]
        fn mul(self, o: Avx512) -> Avx512 {
            unsafe { Avx512(_mm512_mul_pd(self.0, o.0)) }
        }
    }
    impl AddAssign for Avx512 {
        #[inline(always)]
        fn add_assign(&mut self, o: Avx512) {
            *self = *self + o;
        }
    }

    /// The mask vector of a mask register (lane j all ones where bit j is set).
    #[inline(always)]
    fn vector(k: __mmask8) -> Avx512 {
        unsafe { Avx512(_mm512_castsi512_pd(_mm512_movm_epi64(k))) }
    }

    /// The mask register of a mask vector (bit j: the sign of lane j).
    #[inline(always)]
    fn register(m: Avx512) -> __mmask8 {
        unsafe { _mm512_movepi64_mask(_mm512_castpd_si512(m.0)) }
    }

    impl Vector<8> for Avx512 {
        #[inline(always)]
        fn mul_add(self, a: Avx512, b: Avx512) -> Avx512 {
            unsafe { Avx512(_mm512_fmadd_pd(self.0, a.0, b.0)) }
        }
        #[inline(always)]
        fn splat(x: f64) -> Avx512 {
            unsafe { Avx512(_mm512_set1_pd(x)) }
        }
        #[inline(always)]
        fn load(x: &[f64; 8]) -> Avx512 {
            unsafe { Avx512(_mm512_loadu_pd(x.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, x: &mut [f64; 8]) {
            unsafe { _mm512_storeu_pd(x.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn gt(self, o: Avx512) -> Avx512 {
            // Ordered, non-signalling: false where either lane is NaN, as the scalar `>`.
            vector(unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn lt(self, o: Avx512) -> Avx512 {
            vector(unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn select(self, a: Avx512, b: Avx512) -> Avx512 {
            // mask_blend takes the lane from its third operand where the mask bit is set.
            unsafe { Avx512(_mm512_mask_blend_pd(register(self), b.0, a.0)) }
        }
        #[inline(always)]
        fn or(self, o: Avx512) -> Avx512 {
            unsafe { Avx512(_mm512_or_pd(self.0, o.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Avx512 {
            unsafe { Avx512(_mm512_abs_pd(self.0)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Avx512 {
            unsafe { Avx512(_mm512_sqrt_pd(self.0)) }
        }
        #[inline(always)]
        fn div(self, o: Avx512) -> Avx512 {
            unsafe { Avx512(_mm512_div_pd(self.0, o.0)) }
        }
        #[inline(always)]
        fn bits(self) -> u32 {
            u32::from(register(self))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Pair;
    use crate::simd::Vector;
    use std::hint::black_box;

    /// The bits of `x`, every NaN but a mask's all-ones lane as one value: IEEE 754 leaves the
    /// sign and payload of a NaN result open (the SSE2 and AVX paths of one machine differ in
    /// it), and the kernel only ever asks whether a value is finite.
    fn key(x: f64) -> u64 {
        if x.is_nan() && x.to_bits() != u64::MAX {
            f64::NAN.to_bits()
        } else {
            x.to_bits()
        }
    }

    /// Lane-wise ops of `S` on awkward values: NaN, infinities, signed zeros, negatives,
    /// subnormals.
    #[inline(always)]
    fn ops<S: Vector<8>>() -> [[u64; 8]; 9] {
        let a = S::load(&[
            f64::NAN,
            -0.0,
            2.0,
            f64::NEG_INFINITY,
            5e-324,
            -1.5,
            3.0,
            0.1,
        ]);
        let b = S::load(&[1.0, 0.0, -3.0, f64::INFINITY, 0.0, -1.5, f64::NAN, 0.3]);
        let gt = a.gt(b);
        let lt = a.lt(b);
        let bits = |v: S| v.to_array().map(key);
        let mut m = [0; 8];
        (m[0], m[1]) = (u64::from(gt.bits()), u64::from(lt.bits()));
        [
            bits(gt),
            bits(lt),
            bits(gt.select(a, b)),
            bits(lt.or(gt)),
            bits(a.abs()),
            bits(b.sqrt()),
            bits((a + b) * b - a),
            bits(S::splat(-2.5)),
            m,
        ]
    }

    /// The scalar operations, lane by lane: the reference. (Through `black_box`: a NaN that the
    /// compiler folds at compile time may get another sign than the hardware's.)
    fn scalar() -> [[u64; 8]; 9] {
        let a = std::hint::black_box([
            f64::NAN,
            -0.0,
            2.0,
            f64::NEG_INFINITY,
            5e-324,
            -1.5,
            3.0,
            0.1,
        ]);
        let b = black_box([1.0, 0.0, -3.0, f64::INFINITY, 0.0, -1.5, f64::NAN, 0.3]);
        let mask = |t: bool| if t { u64::MAX } else { 0 };
        let lanes = |f: &dyn Fn(usize) -> u64| std::array::from_fn::<u64, 8, _>(f);
        let gt = |i: usize| a[i] > b[i];
        let lt = |i: usize| a[i] < b[i];
        let bits = |t: &dyn Fn(usize) -> bool| (0..8).map(|i| u64::from(t(i)) << i).sum::<u64>();
        let mut m = [0; 8];
        (m[0], m[1]) = (bits(&gt), bits(&lt));
        [
            lanes(&|i| mask(gt(i))),
            lanes(&|i| mask(lt(i))),
            lanes(&|i| key(if gt(i) { a[i] } else { b[i] })),
            lanes(&|i| mask(lt(i) || gt(i))),
            lanes(&|i| key(a[i].abs())),
            lanes(&|i| key(b[i].sqrt())),
            lanes(&|i| key((a[i] + b[i]) * b[i] - a[i])),
            lanes(&|_| key(-2.5f64)),
            m,
        ]
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn ops_avx2() -> [[u64; 8]; 9] {
        ops::<Pair<crate::simd::Avx>>()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx2,fma")]
    fn ops_avx512() -> [[u64; 8]; 9] {
        ops::<super::Avx512>()
    }

    #[test]
    fn every_eight_lane_type_performs_the_scalar_operations() {
        let want = scalar();
        assert_eq!(ops::<Pair<wide::f64x4>>(), want);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                assert_eq!(unsafe { ops_avx2() }, want);
            }
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports all four, checked just above.
                assert_eq!(unsafe { ops_avx512() }, want);
            }
        }
    }
}
