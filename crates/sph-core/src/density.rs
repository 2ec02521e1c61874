//! Density by summation (8) and its rate by the continuity equation (10).

use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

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

/// The summation (8) for one particle: `m_i W(0) + Σ_j m_j W_ij`.
#[inline(always)]
pub fn summation_at<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    x: &[DVec2],
    m: &[f64],
    i: usize,
) -> f64 {
    let n = x.len();
    let m = &m[..n];
    let domain = domain.image();
    let xi = x[i];
    let mut s = m[i] * kernel.w0();
    for &j in list.neighbors(i) {
        let j = j as usize;
        assert!(j < n, "neighbour index out of range");
        // Pairs beyond the support (a Verlet skin) add exactly zero.
        s += m[j] * kernel.w(domain.min_image(xi - x[j]).length());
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
///
/// Drifting the density with this rate, `ρ^{n+1} = ρ^n + 2 half · dρ/dt`,
/// is the midpoint rule: the density moves with the positions, both from
/// the same half-step velocities, which makes the step the textbook
/// (neutral) velocity Verlet on the linearised acoustic system.
#[inline(always)]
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
    // One length for every field: one bounds check per neighbour.
    let n = x.len();
    let (v, m) = (&v[..n], &m[..n]);
    let domain = domain.image();
    let xi = x[i];
    let vi = v[i];
    let mut s = 0.0;
    for &j in list.neighbors(i) {
        let j = j as usize;
        assert!(j < n, "neighbour index out of range");
        let vij = vi - v[j];
        let rij = domain.min_image(xi - x[j] - half * vij);
        s += m[j] * vij.dot(kernel.grad(rij, rij.length()));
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
