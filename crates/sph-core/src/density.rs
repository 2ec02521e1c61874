//! Density by summation (8) and its rate by the continuity equation (10).

use crate::lanes::{
    AnyCpu, Lanes, Masses, Portable, RowSum, RowSumBase, min_image, row_sum, scatter_add, sum_of,
};
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, MinImage, NeighborList};

/// Summation density (8): `ρ_i = Σ_j m_j W_ij`, the self term `m_i W(0)`
/// included.
pub fn summation<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    m: &[f64],
    rho: &mut [f64],
) {
    let sum = Summation::new(kernel, domain.image(), x, m);
    par::for_each_mut(rho, |i, out| *out = sum_of(&sum, list, i));
}

/// The summation (8) for one particle: `m_i W(0) + Σ_j m_j W_ij`, the
/// neighbours taken four at a time ([`crate::lanes`]).
#[inline]
pub fn summation_at<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    m: &[f64],
    i: usize,
) -> f64 {
    sum_of(&Summation::new(kernel, domain.image(), x, m), list, i)
}

/// [`summation_at`] on the portable lanes whatever the processor: the
/// reference the AVX2 lanes are checked against (bit for bit).
pub fn summation_at_portable<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    m: &[f64],
    i: usize,
) -> f64 {
    row_sum::<Portable, _>(
        AnyCpu,
        &Summation::new(kernel, domain.image(), x, m),
        list,
        i,
    )
}

/// The summation (8) as a neighbour sum ([`crate::lanes::RowSum`]).
pub(crate) struct Summation<'a, K> {
    kernel: &'a K,
    half: DVec2,
    period: DVec2,
    x: &'a [DVec2],
    m: Masses<'a>,
}

impl<'a, K: Kernel> Summation<'a, K> {
    /// The sum over positions `x` and masses `m` (of equal length).
    pub(crate) fn new(kernel: &'a K, image: MinImage, x: &'a [DVec2], m: &'a [f64]) -> Self {
        assert_eq!(m.len(), x.len(), "fields of unequal length");
        Self {
            kernel,
            half: image.half(),
            period: image.period(),
            x,
            m: Masses::new(m),
        }
    }
}

impl<K: Kernel> RowSumBase for Summation<'_, K> {
    type Acc = f64;
    #[inline(always)]
    fn len(&self) -> usize {
        self.x.len()
    }
    #[inline(always)]
    fn start(&self, i: usize) -> f64 {
        self.m.of(i) * self.kernel.w0()
    }
}

impl<K: Kernel> Summation<'_, K> {
    /// `W_ij` of block `j` (symmetric in the pair).
    ///
    /// # Safety
    /// Every index of `j` is below the fields' length.
    #[inline(always)]
    unsafe fn w<L: Lanes>(&self, own: &(L, L, f64), j: &[usize; 4]) -> L {
        // SAFETY: the caller checked `j` against the fields' length.
        let (xj, yj) = unsafe { L::gather2(own.0.isa(), self.x, j) };
        let rx = min_image(own.0 - xj, self.half.x, self.period.x);
        let ry = min_image(own.1 - yj, self.half.y, self.period.y);
        // Pairs beyond the support (a Verlet skin) add exactly zero.
        self.kernel.w_at((rx * rx + ry * ry).sqrt())
    }
}

impl<L: Lanes, K: Kernel> RowSum<L> for Summation<'_, K> {
    /// `x_i`, `y_i` and `m_i`.
    type Own = (L, L, f64);
    #[inline(always)]
    fn own(&self, isa: L::Isa, i: usize) -> (L, L, f64) {
        let x = self.x[i];
        (L::splat(isa, x.x), L::splat(isa, x.y), self.m.of(i))
    }
    #[inline(always)]
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &(L, L, f64),
        j: &[usize; 4],
        k: usize,
        s: f64,
    ) -> f64 {
        // SAFETY: the caller checked `j` against the fields' length.
        let (w, m_j) = unsafe { (self.w(own, j), self.m.gather::<L>(isa, j)) };
        (m_j * w).add_in_order(s, k)
    }
    #[inline(always)]
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &(L, L, f64),
        j: &[usize; 4],
        k: usize,
        s: f64,
        others: &mut [f64],
    ) -> f64 {
        // SAFETY: the caller checked `j` against both lengths.
        unsafe {
            let (w, m_j) = (self.w(own, j), self.m.gather::<L>(isa, j));
            scatter_add(L::splat(isa, own.2) * w, j, k, others);
            (m_j * w).add_in_order(s, k)
        }
    }
}

/// The continuity sum (10) for one particle: `Σ_j m_j (v_i − v_j)·∇_i W_ij`
/// at the current positions ([`continuity_midpoint_at`] with no half-step
/// shift: the same sum bit for bit for finite velocities).
#[inline(always)]
pub fn continuity_at<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    v: &[DVec2],
    m: &[f64],
    i: usize,
) -> f64 {
    continuity_midpoint_at(kernel, list, domain, (x, v, m), 0.0, i)
}

/// The continuity sum (10) for one particle at the half step of a
/// kick-drift-kick step: `Σ_j m_j (v_i − v_j)·∇_i W(r_ij)` with the
/// half-step velocities `v = v^{n+½}` and the half-step separations
/// `r_ij = x_i − x_j − half (v_i − v_j)` (minimum image), where `x` holds
/// the positions at the end of the step, `x^{n+1} = x^n + 2 half v^{n+½}`.
/// The neighbours are taken four at a time ([`crate::lanes`]).
///
/// Drifting the density with this rate, `ρ^{n+1} = ρ^n + 2 half · dρ/dt`,
/// is the midpoint rule: the density moves with the positions, both from
/// the same half-step velocities, which makes the step the textbook
/// (neutral) velocity Verlet on the linearised acoustic system.
#[inline]
pub fn continuity_midpoint_at<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    (x, v, m): (&[DVec2], &[DVec2], &[f64]),
    half: f64,
    i: usize,
) -> f64 {
    let sum = ContinuityMidpoint::new(kernel, domain.image(), x, v, m, half);
    sum_of(&sum, list, i)
}

/// [`continuity_midpoint_at`] on the portable lanes whatever the
/// processor: the reference the AVX2 lanes are checked against.
pub fn continuity_midpoint_at_portable<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    (x, v, m): (&[DVec2], &[DVec2], &[f64]),
    half: f64,
    i: usize,
) -> f64 {
    let sum = ContinuityMidpoint::new(kernel, domain.image(), x, v, m, half);
    row_sum::<Portable, _>(AnyCpu, &sum, list, i)
}

/// The continuity sum (10) at the half step as a neighbour sum
/// ([`crate::lanes::RowSum`]; [`continuity_midpoint_at`] says what it
/// sums).
pub(crate) struct ContinuityMidpoint<'a, K> {
    kernel: &'a K,
    half_period: DVec2,
    period: DVec2,
    x: &'a [DVec2],
    v: &'a [DVec2],
    m: Masses<'a>,
    half: f64,
}

impl<'a, K: Kernel> ContinuityMidpoint<'a, K> {
    /// The sum over positions `x` (at the end of the step), velocities `v`
    /// (at the half step) and masses `m`, all of one length.
    pub(crate) fn new(
        kernel: &'a K,
        image: MinImage,
        x: &'a [DVec2],
        v: &'a [DVec2],
        m: &'a [f64],
        half: f64,
    ) -> Self {
        assert!(
            v.len() == x.len() && m.len() == x.len(),
            "fields of unequal length"
        );
        Self {
            kernel,
            half_period: image.half(),
            period: image.period(),
            x,
            v,
            m: Masses::new(m),
            half,
        }
    }
}

impl<K: Kernel> RowSumBase for ContinuityMidpoint<'_, K> {
    type Acc = f64;
    #[inline(always)]
    fn len(&self) -> usize {
        self.x.len()
    }
    #[inline(always)]
    fn start(&self, _: usize) -> f64 {
        0.0
    }
}

impl<K: Kernel> ContinuityMidpoint<'_, K> {
    /// `(v_i − v_j)·∇_i W_ij` of block `j`, the same number for `(j, i)`
    /// (both factors change sign).
    ///
    /// # Safety
    /// Every index of `j` is below the fields' length.
    #[inline(always)]
    unsafe fn dot<L: Lanes>(&self, own: &([L; 4], f64), j: &[usize; 4]) -> L {
        let [xix, xiy, vix, viy] = own.0;
        let isa = xix.isa();
        let (dt2, zero) = (L::splat(isa, self.half), L::splat(isa, 0.0));
        let (hp, period) = (self.half_period, self.period);
        // SAFETY: the caller checked `j` against the fields' length.
        let ((xj, yj), (vxj, vyj)) =
            unsafe { (L::gather2(isa, self.x, j), L::gather2(isa, self.v, j)) };
        let (vx, vy) = (vix - vxj, viy - vyj);
        let rx = min_image(xix - xj - dt2 * vx, hp.x, period.x);
        let ry = min_image(xiy - yj - dt2 * vy, hp.y, period.y);
        let r = (rx * rx + ry * ry).sqrt();
        // ∇W = r_ij (∂W/∂r)/r, zero at r = 0.
        let g = L::select_gt(r, zero, self.kernel.dw_dr_at(r) / r, zero);
        vx * (rx * g) + vy * (ry * g)
    }
}

impl<L: Lanes, K: Kernel> RowSum<L> for ContinuityMidpoint<'_, K> {
    /// `x_i`, `v_i` (splat) and `m_i`.
    type Own = ([L; 4], f64);
    #[inline(always)]
    fn own(&self, isa: L::Isa, i: usize) -> ([L; 4], f64) {
        let (x, v) = (self.x[i], self.v[i]);
        let l = |a| L::splat(isa, a);
        ([l(x.x), l(x.y), l(v.x), l(v.y)], self.m.of(i))
    }
    #[inline(always)]
    unsafe fn block(
        &self,
        isa: L::Isa,
        own: &([L; 4], f64),
        j: &[usize; 4],
        k: usize,
        s: f64,
    ) -> f64 {
        // SAFETY: the caller checked `j` against the fields' length.
        let (dot, m_j) = unsafe { (self.dot(own, j), self.m.gather::<L>(isa, j)) };
        (m_j * dot).add_in_order(s, k)
    }
    #[inline(always)]
    unsafe fn block_both(
        &self,
        isa: L::Isa,
        own: &([L; 4], f64),
        j: &[usize; 4],
        k: usize,
        s: f64,
        others: &mut [f64],
    ) -> f64 {
        // SAFETY: the caller checked `j` against both lengths.
        unsafe {
            let (dot, m_j) = (self.dot(own, j), self.m.gather::<L>(isa, j));
            scatter_add(L::splat(isa, own.1) * dot, j, k, others);
            (m_j * dot).add_in_order(s, k)
        }
    }
}

/// Continuity equation (10): `dρ_i/dt = Σ_j m_j (v_i − v_j) · ∇_i W_ij`.
pub fn continuity_rate<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    v: &[DVec2],
    m: &[f64],
    drho: &mut [f64],
) {
    let sum = ContinuityMidpoint::new(kernel, domain.image(), x, v, m, 0.0);
    par::for_each_mut(drho, |i, out| *out = sum_of(&sum, list, i));
}
