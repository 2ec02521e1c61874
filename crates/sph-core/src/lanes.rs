//! Four neighbour pairs at a time.
//!
//! The pair loops (density (8), continuity (10), momentum (13)) walk each
//! particle's neighbour row in blocks of four pairs. A pair term is
//! written once, over a [`Num`]: one `f64` (the wall models' stand-ins,
//! taken one at a time), or a [`Lanes`] value of four `f64`s, either
//! [`Portable`] (plain arrays, any machine) or, where the processor has
//! AVX2, `Avx4` (one 256-bit register, x86-64 only, chosen at run time by
//! [`avx2`]). All three perform the same IEEE operations in the same order
//! on every lane (no fused multiply-add, `max`/`min`/`select` defined by
//! the same comparisons), so they give bit-identical results: a scene's
//! result does not depend on whether the machine has AVX2, nor on the
//! thread count. An `Avx4` is made only from a proof that the processor
//! has AVX2 ([`Isa`]), so no safe function reaches an AVX2 instruction on
//! a processor without it.
//!
//! Only the pair terms are computed four at a time: each block's terms are
//! then added to the particle's sum one by one, in list order
//! ([`Lanes::add_in_order`]). A neighbour sum is therefore the sequential
//! sum over the row, as a scalar loop would form it, and pairs beyond the
//! support (a Verlet skin), whose terms are exact zeros, change nothing:
//! results do not depend on the skin either.
//!
//! A pair loop is written once as a `RowSum`: what it needs of particle
//! `i` itself, where its sums start, and one block's terms added to them.
//! The passes then walk two particles' rows side by side (`row_sums2`),
//! one block of each in turn: each particle's sums are formed by exactly
//! the operations of one row alone (`row_sum`), but two independent chains
//! are in flight at once, which hides most of the wait at each row's end.

use glam::DVec2;
use sph_neighbors::NeighborList;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A proof that the processor has what a number type's operations need.
///
/// Each [`Num`] type names one: [`AnyCpu`] for `f64` and [`Portable`]
/// (every processor), `Avx2` for the AVX2 lanes, which only
/// `Avx2::detect` makes. Every way of making a value of a number type
/// takes its proof ([`Num::splat`], [`Lanes::gather`]), and a value hands
/// it on ([`Num::isa`]), so a value of the AVX2 type, and with it any of
/// its operations, exists only where AVX2 was detected: no safe function
/// reaches an AVX2 instruction on a processor without it.
pub trait Isa: Copy + Send + Sync + std::fmt::Debug {}

/// The instruction set every processor has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AnyCpu;

impl Isa for AnyCpu {}

/// The numbers a pair term is written in: one `f64` (the wall models'
/// pairs, taken one at a time) or four lanes ([`Lanes`], the fluid's pair
/// loops), so that each term is written once for both.
///
/// Every operation is lane-wise and exactly rounded as in IEEE 754;
/// [`Num::max`], [`Num::min`] and [`Num::select_gt`] are defined by one
/// `>` / `<` comparison, so NaNs and signed zeros behave alike in every
/// implementation.
pub trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// What the processor must have for these operations.
    type Isa: Isa;
    /// The proof this value carries.
    fn isa(self) -> Self::Isa;
    /// The same value in every lane.
    fn splat(isa: Self::Isa, x: f64) -> Self;
    /// `x` in every lane, of the type of `self` (a constant in a formula).
    #[inline(always)]
    fn lit(self, x: f64) -> Self {
        Self::splat(self.isa(), x)
    }
    /// Lane-wise square root.
    fn sqrt(self) -> Self;
    /// Lane-wise `if self > o { self } else { o }`.
    fn max(self, o: Self) -> Self;
    /// Lane-wise `if self < o { self } else { o }`.
    fn min(self, o: Self) -> Self;
    /// Lane-wise `if a > b { x } else { y }`.
    fn select_gt(a: Self, b: Self, x: Self, y: Self) -> Self;
    /// Lane-wise `d − p` where `d > h`, `d + p` where `d < −h`, else `d`
    /// (the minimum image along one axis, half-period `h`, period `p`).
    #[inline(always)]
    fn min_image(self, h: f64, p: f64) -> Self {
        let (hh, pp) = (self.lit(h), self.lit(p));
        Self::select_gt(
            self,
            hh,
            self - pp,
            Self::select_gt(-hh, self, self + pp, self),
        )
    }
}

/// One number: the pairs the wall models take one at a time.
impl Num for f64 {
    type Isa = AnyCpu;
    #[inline(always)]
    fn isa(self) -> AnyCpu {
        AnyCpu
    }
    #[inline(always)]
    fn splat(_: AnyCpu, x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self > o { self } else { o }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        if self < o { self } else { o }
    }
    #[inline(always)]
    fn select_gt(a: Self, b: Self, x: Self, y: Self) -> Self {
        if a > b { x } else { y }
    }
    #[inline(always)]
    fn min_image(self, h: f64, p: f64) -> Self {
        if self > h {
            self - p
        } else if self < -h {
            self + p
        } else {
            self
        }
    }
}

/// Four `f64` lanes: [`Num`] plus what a block of four neighbours needs.
pub trait Lanes: Num {
    /// `f[j[k]]` in lane `k`.
    ///
    /// # Safety
    /// Every `j[k] < f.len()` ([`Blocks::new`] checks a row once for this).
    unsafe fn gather(isa: Self::Isa, f: &[f64], j: &[usize; 4]) -> Self;
    /// The `x` and `y` components of `f[j[k]]` in lane `k`.
    ///
    /// # Safety
    /// Every `j[k] < f.len()`.
    unsafe fn gather2(isa: Self::Isa, f: &[DVec2], j: &[usize; 4]) -> (Self, Self);
    /// The four lanes, in order.
    fn to_array(self) -> [f64; 4];
    /// `acc` plus the first `n` lanes (all four when `n ≥ 4`), one after
    /// the other: `(((acc + l₀) + l₁) + l₂) + l₃`.
    #[inline(always)]
    fn add_in_order(self, acc: f64, n: usize) -> f64 {
        let a = self.to_array();
        if n >= 4 {
            (((acc + a[0]) + a[1]) + a[2]) + a[3]
        } else {
            a[..n].iter().fold(acc, |s, &x| s + x)
        }
    }
}

/// Four lanes as a plain array: runs anywhere, and defines the results
/// that `Avx4` reproduces bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Portable(pub [f64; 4]);

macro_rules! portable_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Portable {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let (a, b) = (self.0, o.0);
                Portable([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
portable_binop!(Add, add, +);
portable_binop!(Sub, sub, -);
portable_binop!(Mul, mul, *);
portable_binop!(Div, div, /);

impl Neg for Portable {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Portable(self.0.map(|a| -a))
    }
}

impl Num for Portable {
    type Isa = AnyCpu;
    #[inline(always)]
    fn isa(self) -> AnyCpu {
        AnyCpu
    }
    #[inline(always)]
    fn splat(_: AnyCpu, x: f64) -> Self {
        Portable([x; 4])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Portable(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self::select_gt(self, o, self, o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self::select_gt(o, self, self, o)
    }
    #[inline(always)]
    fn select_gt(a: Self, b: Self, x: Self, y: Self) -> Self {
        Portable(std::array::from_fn(|k| {
            if a.0[k] > b.0[k] { x.0[k] } else { y.0[k] }
        }))
    }
    #[inline(always)]
    fn min_image(self, h: f64, p: f64) -> Self {
        // Branches, well predicted in a scalar loop: the same values as
        // the selects.
        Portable(self.0.map(|d| d.min_image(h, p)))
    }
}

impl Lanes for Portable {
    #[inline(always)]
    unsafe fn gather(_: AnyCpu, f: &[f64], j: &[usize; 4]) -> Self {
        debug_assert!(j.iter().all(|&j| j < f.len()));
        // SAFETY: the caller guarantees every index is in bounds.
        Portable(j.map(|j| unsafe { *f.get_unchecked(j) }))
    }
    #[inline(always)]
    unsafe fn gather2(_: AnyCpu, f: &[DVec2], j: &[usize; 4]) -> (Self, Self) {
        debug_assert!(j.iter().all(|&j| j < f.len()));
        // SAFETY: the caller guarantees every index is in bounds.
        let p = j.map(|j| unsafe { *f.get_unchecked(j) });
        (Portable(p.map(|p| p.x)), Portable(p.map(|p| p.y)))
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        self.0
    }
}

/// Whether this processor runs the AVX2 lanes (checked once, cached).
/// Setting the environment variable `SPH_PORTABLE=1` forces the portable
/// lanes (for benchmarks of the difference; results are the same either
/// way).
#[inline]
pub fn avx2() -> bool {
    sph_neighbors::simd::avx2()
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::{Avx2, Avx4};

#[cfg(target_arch = "x86_64")]
mod avx {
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
}

/// A neighbour row cut into blocks of four indices: full blocks, then the
/// last short one padded with its last index (whose lanes are computed and
/// not added), each with the number of real pairs in it. [`Blocks::new`] checks once that every index is below
/// `n`, so that a block may gather from fields of length `n` unchecked.
#[derive(Debug, Clone)]
pub struct Blocks<'a> {
    row: &'a [u32],
}

impl<'a> Blocks<'a> {
    /// The blocks of `row`, whose indices must all be below `n` (checked).
    #[inline(always)]
    pub fn new(row: &'a [u32], n: usize) -> Self {
        // A max fold (vectorised, no early exit) rather than `all`.
        let top = row.iter().fold(0u32, |a, &j| a.max(j));
        assert!(
            row.is_empty() || (top as usize) < n,
            "neighbour index out of range"
        );
        Self { row }
    }
}

impl Iterator for Blocks<'_> {
    type Item = ([usize; 4], usize);
    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        let r = self.row;
        if r.len() >= 4 {
            self.row = &r[4..];
            Some((
                [r[0] as usize, r[1] as usize, r[2] as usize, r[3] as usize],
                4,
            ))
        } else if let Some(&last) = r.last() {
            let mut j = [last as usize; 4];
            for (k, &x) in r.iter().enumerate() {
                j[k] = x as usize;
            }
            self.row = &[];
            Some((j, r.len()))
        } else {
            None
        }
    }
}

/// Lane-wise minimum image (as [`sph_neighbors::MinImage::min_image`]):
/// `d − L` where `d > L/2`, `d + L` where `d < −L/2`, else `d`, per axis
/// with half-period `half` and period `period` (∞ and 0 on open axes).
/// Along an open axis (`period == 0`) that is `d` itself, without the
/// comparisons.
#[inline(always)]
pub fn min_image<L: Lanes>(d: L, half: f64, period: f64) -> L {
    if period == 0.0 {
        return d;
    }
    L::min_image(d, half, period)
}

/// A neighbour sum taken a block of four pairs at a time: the part of a
/// pair loop that does not depend on the lanes (what is summed, and where
/// the sum starts).
pub(crate) trait RowSumBase {
    /// The sums of one particle (one or several `f64`s).
    type Acc: Copy;
    /// The length of every field the neighbours' values are gathered from
    /// (each row is checked against it once).
    fn len(&self) -> usize;
    /// The sums before the first neighbour (zero, or a self term).
    fn start(&self, i: usize) -> Self::Acc;
}

/// The lane-dependent part of a neighbour sum: what the loop needs of
/// particle `i` itself, and one block's pairs added to the sums in list
/// order ([`Lanes::add_in_order`]).
pub(crate) trait RowSum<L: Lanes>: RowSumBase {
    /// Particle `i`'s own values, splat across the lanes.
    type Own;
    /// Particle `i`'s own values.
    fn own(&self, isa: L::Isa, i: usize) -> Self::Own;
    /// `acc` plus the terms of the first `k` pairs of block `j`.
    ///
    /// # Safety
    /// Every index of `j` is below [`RowSumBase::len`].
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &Self::Own,
        j: &[usize; 4],
        k: usize,
        acc: Self::Acc,
    ) -> Self::Acc;
    /// [`RowSum::block`] for particle `i` (whose own values are `own`),
    /// and besides, for each of the first `k` pairs, the term that the
    /// neighbour's own row adds for `i`, added to `others[j[q]]`, pair after
    /// pair: each pair's geometry and kernel are evaluated once for both
    /// particles ([`half_row`]).
    ///
    /// The neighbour's term must be the one its row would form, bit for
    /// bit (up to the sign of a zero, which no sum starting at `+0` can
    /// tell): the pair terms are written so that exchanging `i` and `j`
    /// negates `r_ij` and `v_ij` exactly and leaves every symmetric
    /// combination (`P_i + P_j`, `c_i + c_j`, `ρ_i + ρ_j`, `|r_ij|²`) the
    /// same number, IEEE addition and multiplication being commutative.
    ///
    /// # Safety
    /// Every index of `j` is below [`RowSumBase::len`] and below
    /// `others.len()`.
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &Self::Own,
        j: &[usize; 4],
        k: usize,
        acc: Self::Acc,
        others: &mut [Self::Acc],
    ) -> Self::Acc;
}

/// The particles' masses as the pair loops read them: gathered per
/// neighbour, or, where every particle has the same mass (a scene filled at
/// one spacing and density), that one number in every lane (no gather;
/// the same values bit for bit).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Masses<'a> {
    m: &'a [f64],
    uniform: Option<f64>,
}

impl<'a> Masses<'a> {
    /// The masses `m`, checked once for a common value.
    #[inline]
    pub(crate) fn new(m: &'a [f64]) -> Self {
        let uniform = m.first().copied().filter(|&m0| {
            let b = m0.to_bits();
            m.iter().fold(true, |all, x| all & (x.to_bits() == b))
        });
        Self { m, uniform }
    }
    /// Whether every particle has the same mass.
    #[inline(always)]
    pub(crate) fn uniform(&self) -> bool {
        self.uniform.is_some()
    }
    /// Particle `i`'s mass.
    #[inline(always)]
    pub(crate) fn of(&self, i: usize) -> f64 {
        self.m[i]
    }
    /// `m[j[k]]` in lane `k`.
    ///
    /// # Safety
    /// Every `j[k] < m.len()`.
    #[inline(always)]
    pub(crate) unsafe fn gather<L: Lanes>(&self, isa: L::Isa, j: &[usize; 4]) -> L {
        match self.uniform {
            Some(m0) => L::splat(isa, m0),
            // SAFETY: the caller checked the indices.
            None => unsafe { L::gather(isa, self.m, j) },
        }
    }
}

/// `others[j[q]] += t[q]` for the first `k` lanes, in order.
///
/// # Safety
/// Every `j[q] < others.len()` for `q < k`.
#[inline(always)]
pub(crate) unsafe fn scatter_add<L: Lanes>(t: L, j: &[usize; 4], k: usize, others: &mut [f64]) {
    let t = t.to_array();
    each_lane(k, |q| {
        debug_assert!(j[q] < others.len());
        // SAFETY: the caller checked the indices.
        unsafe { *others.get_unchecked_mut(j[q]) += t[q] };
    });
}

/// `f(0), …, f(k − 1)` (all four lanes when `k ≥ 4`), a full block
/// unrolled, without a loop.
#[inline(always)]
pub(crate) fn each_lane(k: usize, mut f: impl FnMut(usize)) {
    if k >= 4 {
        f(0);
        f(1);
        f(2);
        f(3);
    } else {
        (0..k).for_each(f);
    }
}

/// A neighbour sum that runs on every lane type this build has.
#[cfg(target_arch = "x86_64")]
pub(crate) trait AnyLanes: RowSum<Portable> + RowSum<Avx4> {}
#[cfg(target_arch = "x86_64")]
impl<T: RowSum<Portable> + RowSum<Avx4>> AnyLanes for T {}
/// A neighbour sum that runs on every lane type this build has.
#[cfg(not(target_arch = "x86_64"))]
pub(crate) trait AnyLanes: RowSum<Portable> {}
#[cfg(not(target_arch = "x86_64"))]
impl<T: RowSum<Portable>> AnyLanes for T {}

/// Particle `i`'s sums over its row of `list`, block after block.
#[inline(always)]
pub(crate) fn row_sum<L: Lanes, S: RowSum<L>>(
    isa: L::Isa,
    s: &S,
    list: &NeighborList,
    i: usize,
) -> S::Acc {
    let own = s.own(isa, i);
    let mut acc = s.start(i);
    for (j, k) in Blocks::new(list.neighbors(i), s.len()) {
        // SAFETY: `Blocks::new` checked every index against `s.len()`.
        acc = unsafe { s.block(isa, &own, &j, k, acc) };
    }
    acc
}

/// The sums of particles `i0` and `i1`, their rows walked side by side,
/// one block of each in turn, then the rest of the longer row.
///
/// Each particle's sum is formed by exactly the operations of
/// [`row_sum`], in the same order (bit for bit the same result); what
/// changes is only that two independent sums are in flight at once. A
/// row's pair terms end in a chain of dependent additions and its loop in
/// a branch whose outcome varies with the row's length; with one row at a
/// time the processor waits at every row's end for that chain (square
/// root, division, additions) before the next row's loads can overlap it.
/// Two rows keep the arithmetic units busy through those waits. More rows
/// gain nothing: with sixteen AVX2 registers, four rows' own values spill
/// (`docs/performance.md`).
#[inline(always)]
pub(crate) fn row_sums2<L: Lanes, S: RowSum<L>>(
    isa: L::Isa,
    s: &S,
    list: &NeighborList,
    i0: usize,
    i1: usize,
) -> (S::Acc, S::Acc) {
    let (o0, o1) = (s.own(isa, i0), s.own(isa, i1));
    let (mut a0, mut a1) = (s.start(i0), s.start(i1));
    let n = s.len();
    let (mut b0, mut b1) = (
        Blocks::new(list.neighbors(i0), n),
        Blocks::new(list.neighbors(i1), n),
    );
    // SAFETY (every `block` call): `Blocks::new` checked both rows against
    // `s.len()`.
    loop {
        match (b0.next(), b1.next()) {
            (Some((j0, k0)), Some((j1, k1))) => unsafe {
                a0 = s.block(isa, &o0, &j0, k0, a0);
                a1 = s.block(isa, &o1, &j1, k1, a1);
            },
            (Some((j0, k0)), None) => {
                a0 = unsafe { s.block(isa, &o0, &j0, k0, a0) };
                for (j0, k0) in b0 {
                    a0 = unsafe { s.block(isa, &o0, &j0, k0, a0) };
                }
                break;
            }
            (None, Some((j1, k1))) => {
                a1 = unsafe { s.block(isa, &o1, &j1, k1, a1) };
                for (j1, k1) in b1 {
                    a1 = unsafe { s.block(isa, &o1, &j1, k1, a1) };
                }
                break;
            }
            (None, None) => break,
        }
    }
    (a0, a1)
}

/// Particle `i`'s sums by the upper half of its row: the pairs `(i, j)`
/// with `j > i` are evaluated once for both particles
/// ([`RowSum::block_both`]), their terms added to `i`'s sums, which start
/// from `others[i]`, and to `others[j]`.
///
/// Called for `i = 0, 1, …, n − 1` in turn, with `others[i]` set to
/// [`RowSumBase::start`] before the first call, this gives every particle
/// the sums of [`row_sum`] bit for bit: a row is sorted, so particle `j`'s
/// sums first receive the terms of its neighbours below it, in increasing
/// order (from their rows, taken in that order), then those of its own
/// upper half, in order, which is its row's order. The list is symmetric
/// (one exact predicate on `|r_ij|²`), so every pair is met once. Half the
/// pair evaluations of [`row_sum`]; one particle after another, so for one
/// thread only.
///
/// # Panics
/// If `others` is not of the fields' length or the row holds an index out
/// of range.
#[inline(always)]
pub(crate) fn half_row<L: Lanes, S: RowSum<L>>(
    isa: L::Isa,
    s: &S,
    list: &NeighborList,
    i: usize,
    others: &mut [S::Acc],
) -> S::Acc {
    assert_eq!(others.len(), s.len(), "sums of the wrong length");
    let row = list.neighbors(i);
    debug_assert!(row.windows(2).all(|w| w[0] < w[1]), "row {i} is not sorted");
    // The row is sorted: its upper half is what follows the indices below
    // `i` (counted without branches).
    let lower = row.iter().filter(|&&j| (j as usize) < i).count();
    let own = s.own(isa, i);
    let mut acc = others[i];
    for (j, k) in Blocks::new(&row[lower..], s.len()) {
        // SAFETY: `Blocks::new` checked every index against `s.len()`,
        // which is `others.len()`.
        acc = unsafe { s.block_both(isa, &own, &j, k, acc, others) };
    }
    acc
}

/// [`half_row`] on the fastest lanes this processor has.
#[inline]
pub(crate) fn half_of<S: AnyLanes>(
    s: &S,
    list: &NeighborList,
    i: usize,
    others: &mut [S::Acc],
) -> S::Acc {
    #[cfg(target_arch = "x86_64")]
    if let Some(isa) = Avx2::detect() {
        // SAFETY: `isa` proves the processor has AVX2.
        return unsafe { half_avx2(isa, s, list, i, others) };
    }
    half_row::<Portable, S>(AnyCpu, s, list, i, others)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn half_avx2<S: RowSum<Avx4>>(
    isa: Avx2,
    s: &S,
    list: &NeighborList,
    i: usize,
    others: &mut [S::Acc],
) -> S::Acc {
    half_row::<Avx4, S>(isa, s, list, i, others)
}

/// [`row_sum`] on the fastest lanes this processor has.
#[inline]
pub(crate) fn sum_of<S: AnyLanes>(s: &S, list: &NeighborList, i: usize) -> S::Acc {
    #[cfg(target_arch = "x86_64")]
    if let Some(isa) = Avx2::detect() {
        // SAFETY: `isa` proves the processor has AVX2.
        return unsafe { sum_avx2(isa, s, list, i) };
    }
    row_sum::<Portable, S>(AnyCpu, s, list, i)
}

/// [`row_sums2`] on the fastest lanes this processor has.
#[inline]
pub(crate) fn sums2_of<S: AnyLanes>(
    s: &S,
    list: &NeighborList,
    i0: usize,
    i1: usize,
) -> (S::Acc, S::Acc) {
    #[cfg(target_arch = "x86_64")]
    if let Some(isa) = Avx2::detect() {
        // SAFETY: `isa` proves the processor has AVX2.
        return unsafe { sums2_avx2(isa, s, list, i0, i1) };
    }
    row_sums2::<Portable, S>(AnyCpu, s, list, i0, i1)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sum_avx2<S: RowSum<Avx4>>(isa: Avx2, s: &S, list: &NeighborList, i: usize) -> S::Acc {
    row_sum::<Avx4, S>(isa, s, list, i)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sums2_avx2<S: RowSum<Avx4>>(
    isa: Avx2,
    s: &S,
    list: &NeighborList,
    i0: usize,
    i1: usize,
) -> (S::Acc, S::Acc) {
    row_sums2::<Avx4, S>(isa, s, list, i0, i1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn specials() -> Vec<f64> {
        vec![
            0.0,
            -0.0,
            1.0,
            -2.5,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-310,
            3.0,
        ]
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx_lanes_match_portable_lanes_bit_for_bit() {
        let Some(isa) = Avx2::detect() else {
            eprintln!("no AVX2 here (or SPH_PORTABLE set): nothing to compare");
            return;
        };
        let s = specials();
        let idx: Vec<[usize; 4]> = (0..s.len())
            .flat_map(|a| (0..s.len()).map(move |b| [a, b, (a + b) % 9, (a * b) % 9]))
            .collect();
        let v2: Vec<DVec2> = s.iter().map(|&x| DVec2::new(x, -x * 0.5)).collect();
        let bits = |a: [f64; 4]| a.map(f64::to_bits);
        for ja in &idx {
            for jb in idx.iter().step_by(7) {
                // SAFETY: every index is below 9 = s.len().
                let (pa, qa) = unsafe {
                    (
                        Portable::gather(AnyCpu, &s, ja),
                        Portable::gather(AnyCpu, &s, jb),
                    )
                };
                let (xa, xb) = unsafe { (Avx4::gather(isa, &s, ja), Avx4::gather(isa, &s, jb)) };
                let check = |p: Portable, x: Avx4, what: &str| {
                    assert_eq!(
                        bits(p.to_array()),
                        bits(x.to_array()),
                        "{what} {ja:?} {jb:?}"
                    );
                };
                check(pa + qa, xa + xb, "+");
                check(pa - qa, xa - xb, "-");
                check(pa * qa, xa * xb, "*");
                check(pa / qa, xa / xb, "/");
                check(-pa, -xa, "neg");
                check(pa.sqrt(), xa.sqrt(), "sqrt");
                check(pa.max(qa), xa.max(xb), "max");
                check(pa.min(qa), xa.min(xb), "min");
                check(
                    Portable::select_gt(pa, qa, qa, pa),
                    Avx4::select_gt(xa, xb, xb, xa),
                    "select",
                );
                check(
                    min_image(pa, 1.5, 3.0),
                    min_image(xa, 1.5, 3.0),
                    "min_image",
                );
                for n in 0..=4 {
                    let (p, x) = (pa.add_in_order(0.5, n), xa.add_in_order(0.5, n));
                    assert_eq!(p.to_bits(), x.to_bits());
                }
                let (px, py) = unsafe { Portable::gather2(AnyCpu, &v2, ja) };
                let (ax, ay) = unsafe { Avx4::gather2(isa, &v2, ja) };
                check(px, ax, "gather2 x");
                check(py, ay, "gather2 y");
            }
        }
    }

    /// The one-number form is each lane of the portable one, bit for bit:
    /// a pair term written over [`Num`] gives the wall models' pairs and
    /// the fluid's blocks the same numbers.
    #[test]
    fn one_number_matches_each_portable_lane_bit_for_bit() {
        let s = specials();
        for &a in &s {
            for &b in &s {
                let (pa, pb) = (Portable::splat(AnyCpu, a), Portable::splat(AnyCpu, b));
                let lanes = [
                    (a + b, pa + pb),
                    (a - b, pa - pb),
                    (a * b, pa * pb),
                    (a / b, pa / pb),
                    (-a, -pa),
                    (Num::sqrt(a), pa.sqrt()),
                    (Num::max(a, b), pa.max(pb)),
                    (Num::min(a, b), pa.min(pb)),
                    (
                        f64::select_gt(a, b, b, a),
                        Portable::select_gt(pa, pb, pb, pa),
                    ),
                    (a.min_image(1.5, 3.0), min_image(pa, 1.5, 3.0)),
                ];
                for (k, (x, p)) in lanes.iter().enumerate() {
                    for lane in p.to_array() {
                        assert_eq!(x.to_bits(), lane.to_bits(), "op {k} on {a}, {b}");
                    }
                }
            }
        }
    }

    #[test]
    fn masses_gather_or_splat_the_same_values() {
        let equal = vec![2.5; 9];
        let mut unequal = equal.clone();
        unequal[7] = 2.5000000000000004;
        assert!(Masses::new(&equal).uniform());
        assert!(!Masses::new(&unequal).uniform());
        assert!(!Masses::new(&[]).uniform());
        // The same number, not merely equal values: -0 is not 0.
        assert!(!Masses::new(&[0.0, -0.0]).uniform());
        let j = [0, 7, 3, 8];
        for m in [&equal, &unequal] {
            // SAFETY: every index is below 9.
            let (got, want) = unsafe {
                (
                    Masses::new(m).gather::<Portable>(AnyCpu, &j),
                    Portable::gather(AnyCpu, m, &j),
                )
            };
            assert_eq!(got.0.map(f64::to_bits), want.0.map(f64::to_bits));
        }
    }

    #[test]
    fn blocks_cover_a_row_in_order_with_a_padded_tail() {
        for len in 0..11u32 {
            let row: Vec<u32> = (0..len).map(|k| 10 + k).collect();
            let mut seen = Vec::new();
            for (j, n) in Blocks::new(&row, 100) {
                assert!((1..=4).contains(&n));
                seen.extend(j[..n].iter().map(|&j| j as u32));
                // Padding repeats the last real index.
                assert!(j[n..].iter().all(|&p| p == j[n - 1]));
            }
            assert_eq!(seen, row);
        }
    }

    #[test]
    fn min_image_lanes_match_the_domain() {
        let d = sph_neighbors::Domain {
            min: DVec2::ZERO,
            max: DVec2::new(2.0, 3.0),
            periodic: [true, false],
        };
        let xs = [-1.9, -1.0, -0.3, 0.0, 0.7, 1.0, 1.2, 1.9];
        let l = Portable([xs[0], xs[1], xs[2], xs[3]]);
        let got = min_image(l, 1.0, 2.0).to_array();
        for k in 0..4 {
            let want = d.min_image(DVec2::new(xs[k], 0.0)).x;
            assert_eq!(got[k].to_bits(), want.to_bits(), "{}", xs[k]);
        }
    }
}
