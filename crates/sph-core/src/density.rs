//! Density by summation (8) and its rate by the continuity equation (10).

use crate::lanes::{Blocks, Lanes, Portable, min_image};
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
    par::for_each_mut(rho, |i, out| {
        *out = summation_at(kernel, list, domain, x, m, i);
    });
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
    let image = domain.image();
    #[cfg(target_arch = "x86_64")]
    if crate::lanes::avx2() {
        // SAFETY: the processor has AVX2 (checked just above).
        return unsafe { summation_avx2(kernel, list, image, x, m, i) };
    }
    summation_lanes::<Portable, K>(kernel, list, image, x, m, i)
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
    summation_lanes::<Portable, K>(kernel, list, domain.image(), x, m, i)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn summation_avx2<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    image: MinImage,
    x: &[DVec2],
    m: &[f64],
    i: usize,
) -> f64 {
    summation_lanes::<crate::lanes::Avx4, K>(kernel, list, image, x, m, i)
}

#[inline(always)]
fn summation_lanes<L: Lanes, K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    image: MinImage,
    x: &[DVec2],
    m: &[f64],
    i: usize,
) -> f64 {
    let n = x.len();
    assert_eq!(m.len(), n, "fields of unequal length");
    let (half, period) = (image.half(), image.period());
    let (xix, xiy) = (L::splat(x[i].x), L::splat(x[i].y));
    let mut s = m[i] * kernel.w0();
    for (j, k) in Blocks::new(list.neighbors(i), n) {
        // SAFETY: `Blocks::new` checked every index against `n`.
        let ((xj, yj), m_j) = unsafe { (L::gather2(x, &j), L::gather(m, &j)) };
        let rx = min_image(xix - xj, half.x, period.x);
        let ry = min_image(xiy - yj, half.y, period.y);
        // Pairs beyond the support (a Verlet skin) add exactly zero.
        s = (m_j * kernel.w_lanes((rx * rx + ry * ry).sqrt())).add_in_order(s, k);
    }
    s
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
    continuity_midpoint_at(kernel, list, domain, x, v, m, 0.0, i)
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
#[allow(clippy::too_many_arguments)]
pub fn continuity_midpoint_at<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    v: &[DVec2],
    m: &[f64],
    half: f64,
    i: usize,
) -> f64 {
    let image = domain.image();
    #[cfg(target_arch = "x86_64")]
    if crate::lanes::avx2() {
        // SAFETY: the processor has AVX2 (checked just above).
        return unsafe { continuity_avx2(kernel, list, image, x, v, m, half, i) };
    }
    continuity_lanes::<Portable, K>(kernel, list, image, x, v, m, half, i)
}

/// [`continuity_midpoint_at`] on the portable lanes whatever the
/// processor: the reference the AVX2 lanes are checked against.
#[allow(clippy::too_many_arguments)]
pub fn continuity_midpoint_at_portable<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    v: &[DVec2],
    m: &[f64],
    half: f64,
    i: usize,
) -> f64 {
    continuity_lanes::<Portable, K>(kernel, list, domain.image(), x, v, m, half, i)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn continuity_avx2<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    image: MinImage,
    x: &[DVec2],
    v: &[DVec2],
    m: &[f64],
    half: f64,
    i: usize,
) -> f64 {
    continuity_lanes::<crate::lanes::Avx4, K>(kernel, list, image, x, v, m, half, i)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn continuity_lanes<L: Lanes, K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    image: MinImage,
    x: &[DVec2],
    v: &[DVec2],
    m: &[f64],
    half: f64,
    i: usize,
) -> f64 {
    let n = x.len();
    assert!(v.len() == n && m.len() == n, "fields of unequal length");
    let (hp, period) = (image.half(), image.period());
    let (xix, xiy) = (L::splat(x[i].x), L::splat(x[i].y));
    let (vix, viy) = (L::splat(v[i].x), L::splat(v[i].y));
    let (dt2, zero) = (L::splat(half), L::splat(0.0));
    let mut s = 0.0;
    for (j, k) in Blocks::new(list.neighbors(i), n) {
        // SAFETY: `Blocks::new` checked every index against `n`.
        let ((xj, yj), (vxj, vyj), m_j) =
            unsafe { (L::gather2(x, &j), L::gather2(v, &j), L::gather(m, &j)) };
        let (vx, vy) = (vix - vxj, viy - vyj);
        let rx = min_image(xix - xj - dt2 * vx, hp.x, period.x);
        let ry = min_image(xiy - yj - dt2 * vy, hp.y, period.y);
        let r = (rx * rx + ry * ry).sqrt();
        // ∇W = r_ij (∂W/∂r)/r, zero at r = 0.
        let g = L::select_gt(r, zero, kernel.dw_dr_lanes(r) / r, zero);
        s = (m_j * (vx * (rx * g) + vy * (ry * g))).add_in_order(s, k);
    }
    s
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
    par::for_each_mut(drho, |i, out| {
        *out = continuity_at(kernel, list, domain, x, v, m, i);
    });
}

/// Shepard-type kernel sum `Σ_j (m_j/ρ_j) W_ij` (self included): one on a
/// full, uniform neighbourhood; below one near a free surface or a wall.
pub fn kernel_sum<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    m: &[f64],
    rho: &[f64],
    out: &mut [f64],
) {
    let w0 = kernel.w0();
    par::for_each_mut(out, |i, o| {
        let domain = domain.image();
        let xi = x[i];
        let mut s = m[i] / rho[i] * w0;
        for &j in list.neighbors(i) {
            let j = j as usize;
            let r = domain.min_image(xi - x[j]).length();
            s += m[j] / rho[j] * kernel.w(r);
        }
        *o = s;
    });
}
