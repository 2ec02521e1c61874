//! The momentum equation (13): pressure and viscous pair terms.

use crate::viscosity::{Pair, PairViscosity};
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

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
/// skin) contribute exactly zero, since the kernels vanish there.
#[inline(always)]
pub fn particle_accel<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> DVec2 {
    // The continuity half of the shared loop is dead here and compiled away.
    particle_rates(kernel, viscosity, list, domain, f, i).1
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
#[inline(always)]
pub fn particle_rates<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: &Fields<'_>,
    i: usize,
) -> (f64, DVec2) {
    let h = kernel.h();
    let eps = 0.01 * h * h;
    // Every field cut to one length, so that the one check `j < n` below
    // covers all seven gathers (the compiler drops the other six).
    let n = f.x.len();
    let (x, v, m, pr2) = (&f.x[..n], &f.v[..n], &f.m[..n], &f.pr2[..n]);
    let (rho, inv_rho, c) = (&f.rho[..n], &f.inv_rho[..n], &f.c[..n]);
    let domain = domain.image();
    let xi = x[i];
    let vi = v[i];
    let rho_i = rho[i];
    let inv_rho_i = inv_rho[i];
    let pri = pr2[i];
    let c_i = c[i];
    let mut acc = DVec2::ZERO;
    let mut drho = 0.0;
    for &j in list.neighbors(i) {
        let j = j as usize;
        assert!(j < n, "neighbour index out of range");
        let rij = domain.min_image(xi - x[j]);
        let r2 = rij.length_squared();
        let r = r2.sqrt();
        let d = 1.0 / (r * (r2 + eps)).max(f64::MIN_POSITIVE);
        let inv_r = (r2 + eps) * d;
        let fij = kernel.dw_dr(r) * inv_r;
        let m_j = m[j];
        let vij = vi - v[j];
        drho += m_j * fij * vij.dot(rij);
        acc -= (m_j * (pri + pr2[j]) * fij) * rij;
        acc += viscosity.accel(&Pair {
            rij,
            r2,
            vij,
            f: fij,
            inv_r2e: r * d,
            rho_i,
            rho_j: rho[j],
            inv_rho_i,
            inv_rho_j: inv_rho[j],
            c_i,
            c_j: c[j],
            m_j,
            h,
        });
    }
    (drho, acc)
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
