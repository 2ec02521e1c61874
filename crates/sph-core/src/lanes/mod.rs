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
mod avx;

mod rows;

pub(crate) use rows::*;
pub use rows::{Blocks, min_image};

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
