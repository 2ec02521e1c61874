//! The momentum equation (13) as one gather pass.

use crate::viscosity::{Pair, PairViscosity};
use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// The fields the force pass reads.
#[derive(Debug, Clone, Copy)]
pub struct Fields<'a> {
    /// Positions.
    pub x: &'a [DVec2],
    /// Velocities at which to evaluate the viscous terms.
    pub v: &'a [DVec2],
    /// Densities.
    pub rho: &'a [f64],
    /// Pressures.
    pub p: &'a [f64],
    /// Sound speeds.
    pub c: &'a [f64],
    /// Masses.
    pub m: &'a [f64],
}

/// Accelerations from the momentum equation in the symmetric form that
/// conserves linear and angular momentum (13), with `p/ρ²`:
///
/// `dv_i/dt = − Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij + Σ_j visc_ij + g`,
///
/// where `visc_ij` is the viscous pair term (artificial `Π_ij`, laminar, or
/// none) and `g` the body force per unit mass. Wall contact forces are added
/// by the caller.
pub fn accelerations<K: Kernel, V: PairViscosity>(
    kernel: &K,
    viscosity: &V,
    list: &NeighborList,
    domain: &Domain,
    f: Fields<'_>,
    body_force: DVec2,
    a: &mut [DVec2],
) {
    let h = kernel.h();
    let s2 = kernel.support() * kernel.support();
    par::for_each_mut(a, |i, out| {
        let xi = f.x[i];
        let vi = f.v[i];
        let rho_i = f.rho[i];
        let pi_term = f.p[i] / (rho_i * rho_i);
        let c_i = f.c[i];
        let mut acc = DVec2::ZERO;
        for &j in list.neighbors(i) {
            let j = j as usize;
            let rij = domain.min_image(xi - f.x[j]);
            let r2 = rij.length_squared();
            // Lists may hold pairs beyond the support (a Verlet skin).
            if r2 >= s2 {
                continue;
            }
            let r = r2.sqrt();
            let grad = kernel.grad(rij, r);
            let rho_j = f.rho[j];
            let m_j = f.m[j];
            acc -= (m_j * (pi_term + f.p[j] / (rho_j * rho_j))) * grad;
            acc += viscosity.accel(&Pair {
                rij,
                r2,
                vij: vi - f.v[j],
                grad,
                rho_i,
                rho_j,
                c_i,
                c_j: f.c[j],
                m_j,
                h,
            });
        }
        *out = acc + body_force;
    });
}
