//! The AVX2 lanes: four `f64`s in one 256-bit register, made only from a
//! proof that the processor has AVX2.

use super::{Isa, Lanes, Num};
use glam::DVec2;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The proof that this processor has AVX2: made only by
/// [`Avx2::detect`], on a processor that has it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(());

impl Isa for Avx2 {}

impl Avx2 {
    /// The proof, where the processor has AVX2 and the portable lanes
    /// are not forced ([`super::avx2`]).
    #[inline]
    pub(crate) fn detect() -> Option<Self> {
        super::avx2().then_some(Avx2(()))
    }
}

/// Four lanes in one AVX register. A value is made only from an
/// [`Avx2`] proof ([`Num::splat`], [`Lanes::gather`]) or from other
/// values, so one exists only on a processor with AVX2, and its
/// operations may use AVX2 instructions. They run at full speed inside
/// functions compiled with `#[target_feature(enable = "avx2")]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx4(__m256d);

macro_rules! avx_binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Avx4 {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                // SAFETY: an Avx4 exists only where AVX2 was detected.
                Avx4(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
avx_binop!(Add, add, _mm256_add_pd);
avx_binop!(Sub, sub, _mm256_sub_pd);
avx_binop!(Mul, mul, _mm256_mul_pd);
avx_binop!(Div, div, _mm256_div_pd);

impl Neg for Avx4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // Flip the sign bit, as scalar negation does (also for 0 and NaN).
        // SAFETY: an Avx4 exists only where AVX2 was detected.
        Avx4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

// SAFETY (every `unsafe` block of the two impls below): an `Avx4` or
// an `Avx2` exists only where AVX2 was detected; the gathers' indices
// are the caller's to check.
impl Num for Avx4 {
    type Isa = Avx2;
    #[inline(always)]
    fn isa(self) -> Avx2 {
        Avx2(())
    }
    #[inline(always)]
    fn splat(_: Avx2, x: f64) -> Self {
        Avx4(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Avx4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        // MAXPD is defined as `if a > b { a } else { b }`, lane-wise.
        Avx4(unsafe { _mm256_max_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        // MINPD is defined as `if a < b { a } else { b }`, lane-wise.
        Avx4(unsafe { _mm256_min_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn select_gt(a: Self, b: Self, x: Self, y: Self) -> Self {
        // Ordered, non-signalling `a > b`: false when either is NaN,
        // like the scalar comparison.
        unsafe {
            let m = _mm256_cmp_pd::<_CMP_GT_OQ>(a.0, b.0);
            Avx4(_mm256_blendv_pd(y.0, x.0, m))
        }
    }
}

impl Lanes for Avx4 {
    #[inline(always)]
    unsafe fn gather(_: Avx2, f: &[f64], j: &[usize; 4]) -> Self {
        debug_assert!(j.iter().all(|&j| j < f.len()));
        unsafe {
            let p = f.as_ptr();
            Avx4(_mm256_set_pd(
                *p.add(j[3]),
                *p.add(j[2]),
                *p.add(j[1]),
                *p.add(j[0]),
            ))
        }
    }
    #[inline(always)]
    unsafe fn gather2(_: Avx2, f: &[DVec2], j: &[usize; 4]) -> (Self, Self) {
        debug_assert!(j.iter().all(|&j| j < f.len()));
        // DVec2 is two packed f64s.
        unsafe {
            let p = f.as_ptr().cast::<f64>();
            let a = _mm_loadu_pd(p.add(2 * j[0]));
            let b = _mm_loadu_pd(p.add(2 * j[1]));
            let c = _mm_loadu_pd(p.add(2 * j[2]));
            let d = _mm_loadu_pd(p.add(2 * j[3]));
            let ab = _mm256_set_m128d(b, a); // x0 y0 x1 y1
            let cd = _mm256_set_m128d(d, c); // x2 y2 x3 y3
            let lo = _mm256_permute2f128_pd::<0x20>(ab, cd); // x0 y0 x2 y2
            let hi = _mm256_permute2f128_pd::<0x31>(ab, cd); // x1 y1 x3 y3
            let xs = _mm256_unpacklo_pd(lo, hi); // x0 x1 x2 x3
            let ys = _mm256_unpackhi_pd(lo, hi); // y0 y1 y2 y3
            (Avx4(xs), Avx4(ys))
        }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut a = [0.0; 4];
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
}
