//! A neighbour row in blocks of four, and the pair loops over rows: one
//! row, two side by side, half rows.

use super::*;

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
    row_sum_from(isa, s, list, i, s.start(i))
}

/// [`row_sum`] from the sums `acc` instead of [`RowSumBase::start`]: a
/// second list's terms (a wall's particles) added after a first's, in
/// order.
#[inline(always)]
pub(crate) fn row_sum_from<L: Lanes, S: RowSum<L>>(
    isa: L::Isa,
    s: &S,
    list: &NeighborList,
    i: usize,
    acc: S::Acc,
) -> S::Acc {
    let own = s.own(isa, i);
    let mut acc = acc;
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

/// [`row_sum_from`] on the fastest lanes this processor has.
#[inline]
pub(crate) fn sum_from_of<S: AnyLanes>(
    s: &S,
    list: &NeighborList,
    i: usize,
    acc: S::Acc,
) -> S::Acc {
    #[cfg(target_arch = "x86_64")]
    if let Some(isa) = Avx2::detect() {
        // SAFETY: `isa` proves the processor has AVX2.
        return unsafe { sum_from_avx2(isa, s, list, i, acc) };
    }
    row_sum_from::<Portable, S>(AnyCpu, s, list, i, acc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sum_from_avx2<S: RowSum<Avx4>>(
    isa: Avx2,
    s: &S,
    list: &NeighborList,
    i: usize,
    acc: S::Acc,
) -> S::Acc {
    row_sum_from::<Avx4, S>(isa, s, list, i, acc)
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
