//! The momentum equation (13): pressure and viscous pair terms.

use crate::lanes::{Blocks, Lanes, Portable, min_image};
use crate::viscosity::{PairLanes, PairViscosity};
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, MinImage, NeighborList};

/// The per-particle fields the momentum equation reads.
#[derive(Debug, Clone, Copy)]
pub struct Fields<'a> {
    /// Positions.
    pub x: &'a [DVec2],
    /// Velocities at which the viscous terms are evaluated.
    pub v: &'a [DVec2],
    /// Densities `ρ_i`.
    pub rho: &'a [f64],
    /// `1/ρ_i`.
    pub inv_rho: &'a [f64],
    /// `P_i = p_i / ρ_i²`.
    pub pr2: &'a [f64],
    /// Sound speeds.
    pub c: &'a [f64],
    /// Masses.
    pub m: &'a [f64],
}

impl<'a> Fields<'a> {
    /// The fields of `p` at its evaluation state (densities
    /// [`crate::Particles::rho_eval`] and the pressure fields kept for
    /// them), with `v` as the velocities the viscous terms see.
    pub fn of(p: &'a crate::Particles, v: &'a [DVec2]) -> Self {
        Self {
            x: &p.x,
            v,
            rho: &p.rho_eval,
            inv_rho: &p.inv_rho,
            pr2: &p.pr2,
            c: &p.c,
            m: &p.m,
        }
    }
}

/// `1/ρ_i` and `p_i/ρ_i²` from densities and pressures, for callers that
/// hold only those (the step loop gets them from its density pass).
pub fn pressure_fields(rho: &[f64], p: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let inv: Vec<f64> = rho.iter().map(|r| 1.0 / r).collect();
    let pr2 = p.iter().zip(&inv).map(|(p, i)| p * i * i).collect();
    (inv, pr2)
}

/// The neighbour sum of the momentum equation for particle `i`:
/// `− Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + Σ_j visc_ij` (13).
///
/// Per pair it takes one square root and one division: with
/// `d = 1/(r (r² + 0.01 h²))`, both `1/r = (r² + 0.01h²) d` (for
/// `∇W = (∂W/∂r / r) r_ij`) and `1/(r² + 0.01 h²) = r d` (for the viscous
/// terms) follow by multiplication. Pairs beyond the support (a Verlet
/// skin) contribute exactly zero, since the kernels vanish there. The pairs
/// are taken four at a time ([`crate::lanes`]), each pair's pressure and
/// viscous terms added to its lane together.
#[inline]
pub fn particle_accel<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> DVec2 {
    dispatch_rates::<K, V, false>(kernel, viscosity, list, domain, f, i).1
}

/// Both neighbour sums of a continuity-density step for particle `i`, from
/// one pass over its neighbours: the continuity rate
/// `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij` (10) and the momentum sum of
/// [`particle_accel`] (13). Each pair's geometry (minimum image, `r`,
/// `∇W`) is computed once and serves both (one square root and one
/// division per pair, as [`particle_accel`] describes); the momentum sum is
/// [`particle_accel`]'s bit for bit, the continuity sum
/// [`crate::density::continuity_at`]'s up to rounding (`1/r` is taken by
/// multiplication here).
#[inline]
pub fn particle_rates<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    dispatch_rates::<K, V, true>(kernel, viscosity, list, domain, f, i)
}

/// [`particle_rates`] on the portable lanes whatever the processor: the
/// reference the AVX2 lanes are checked against (bit for bit).
pub fn particle_rates_portable<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    rates_lanes::<Portable, K, V, true>(kernel, viscosity, list, domain.image(), f, i)
}

#[inline(always)]
fn dispatch_rates<K: Kernel, V: PairViscosity, const DENSITY: bool>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    let image = domain.image();
    #[cfg(target_arch = "x86_64")]
    if crate::lanes::avx2() {
        // SAFETY: the processor has AVX2 (checked just above).
        return unsafe { rates_avx2::<K, V, DENSITY>(kernel, viscosity, list, image, f, i) };
    }
    rates_lanes::<Portable, K, V, DENSITY>(kernel, viscosity, list, image, f, i)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rates_avx2<K: Kernel, V: PairViscosity, const DENSITY: bool>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    image: MinImage,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    rates_lanes::<crate::lanes::Avx4, K, V, DENSITY>(kernel, viscosity, list, image, f, i)
}

/// The pair loop of [`particle_rates`] on lanes `L`; the continuity sum
/// only when `DENSITY`.
#[inline(always)]
fn rates_lanes<L: Lanes, K: Kernel, V: PairViscosity, const DENSITY: bool>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    image: MinImage,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    let h = kernel.h();
    let eps = L::splat(0.01 * h * h);
    let (half, period) = (image.half(), image.period());
    let (xi, vi) = (f.x[i], f.v[i]);
    let (xix, xiy) = (L::splat(xi.x), L::splat(xi.y));
    let (vix, viy) = (L::splat(vi.x), L::splat(vi.y));
    let pri = L::splat(f.pr2[i]);
    let one = L::splat(1.0);
    let tiny = L::splat(f64::MIN_POSITIVE);
    let (mut ax, mut ay, mut dr) = (0.0, 0.0, 0.0);
    let n = f.x.len();
    assert!(
        [
            f.v.len(),
            f.rho.len(),
            f.inv_rho.len(),
            f.pr2.len(),
            f.c.len(),
            f.m.len()
        ] == [n; 6],
        "fields of unequal length"
    );
    for (j, k) in Blocks::new(list.neighbors(i), n) {
        let j = &j;
        // SAFETY: `Blocks::new` checked every index against `n`, the length of
        // every field.
        let (xj, yj) = unsafe { L::gather2(f.x, j) };
        let rx = min_image(xix - xj, half.x, period.x);
        let ry = min_image(xiy - yj, half.y, period.y);
        let r2 = rx * rx + ry * ry;
        let r = r2.sqrt();
        let d = one / (r * (r2 + eps)).max(tiny);
        let fij = kernel.dw_dr_lanes(r) * ((r2 + eps) * d);
        let (m_j, (vxj, vyj)) = unsafe { (L::gather(f.m, j), L::gather2(f.v, j)) };
        let (vx, vy) = (vix - vxj, viy - vyj);
        if DENSITY {
            dr = (m_j * fij * (vx * rx + vy * ry)).add_in_order(dr, k);
        }
        let p = m_j * (pri + unsafe { L::gather(f.pr2, j) }) * fij;
        let (qx, qy) = viscosity.accel_lanes(&PairLanes {
            rx,
            ry,
            r2,
            vx,
            vy,
            f: fij,
            inv_r2e: r * d,
            m_j,
            rho_i: f.rho[i],
            inv_rho_i: f.inv_rho[i],
            c_i: f.c[i],
            h,
            j,
            fields: f,
        });
        ax = (qx - p * rx).add_in_order(ax, k);
        ay = (qy - p * ry).add_in_order(ay, k);
    }
    (dr, DVec2::new(ax, ay))
}

/// Accelerations from the momentum equation (13) plus a body force `g`:
/// `dv_i/dt = − Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + Σ_j visc_ij + g`,
/// the symmetric form that conserves linear and angular momentum. Wall
/// contact is added by the caller. (The step loop uses the same sum through
/// [`crate::fused::forces_and_kick`].)
pub fn accelerations<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: Fields<'_>,
    body_force: DVec2,
    a: &mut [DVec2],
) {
    par::for_each_mut(a, |i, out| {
        *out = particle_accel(kernel, viscosity, list, domain, &f, i) + body_force;
    });
}
