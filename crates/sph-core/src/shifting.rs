//! Particle shifting: Fick's-law regularisation of the particle
//! distribution (Lind, Xu, Stansby & Rogers 2012, with the velocity-scaled
//! diffusion coefficient of Skillen et al. 2013).
//!
//! Particles that follow a sheared or straining flow exactly gather along
//! its streamlines and open gaps elsewhere (the stagnation points of a
//! vortex, a lid's corners), and the SPH operators lose accuracy on the
//! disordered set. Shifting moves each particle, after its step, down the
//! gradient of the particle concentration `C_i = Σ_j V_j W_ij`:
//!
//! `δr_i = −D_i ∇C_i`, `D_i = A h |v_i| dt`,
//! `∇C_i = Σ_j V_j (1 + R (W_ij / W(Δx))^n) ∇_i W_ij`, `R = 0.2`, `n = 4`,
//!
//! (the second term, after Monaghan's tensile correction, also pushes apart
//! pairs that close up). The shift is at most a fraction of the spacing per
//! step. Beside a wall the sum misses the wall's side, so the shift's
//! component along the wall's normal is removed there: particles slide
//! along the wall but are neither pushed into it nor drawn away from it.
//! At a free surface (a concentration well below one away from any wall)
//! the particle is not shifted. The velocity and density are carried with
//! the particle unchanged (the shift is a small fraction of the spacing).

use crate::Kernel;
use crate::par;
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// The tensile term's weight `R`.
pub const TENSILE_WEIGHT: f64 = 0.2;
/// The tensile term's exponent `n`.
pub const TENSILE_EXPONENT: i32 = 4;
/// Below this concentration a particle away from walls is taken to be at a
/// free surface and is not shifted.
pub const FREE_SURFACE_CONCENTRATION: f64 = 0.85;

/// The liquid's particles as the concentration sees them: positions,
/// masses and densities (so volumes `V_j = m_j/ρ_j`).
#[derive(Debug, Clone, Copy)]
pub struct Volumes<'a> {
    /// Positions (m).
    pub x: &'a [DVec2],
    /// Masses.
    pub m: &'a [f64],
    /// Densities.
    pub rho: &'a [f64],
}

/// Each particle's concentration `C_i` (self term included) and its
/// gradient `∇C_i` with the tensile term, from fluid neighbours only;
/// `dx` is the lattice spacing of the tensile term's `W(Δx)`.
pub fn concentration<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    p: Volumes<'_>,
    dx: f64,
    out: &mut Vec<(f64, DVec2)>,
) {
    let Volumes { x, m, rho } = p;
    out.resize(x.len(), (0.0, DVec2::ZERO));
    let w_dx = kernel.w(dx);
    let image = domain.image();
    par::for_each_mut(out, |i, o| {
        let xi = x[i];
        let mut c = kernel.w0() * m[i] / rho[i];
        let mut g = DVec2::ZERO;
        for &j in list.neighbors(i) {
            let j = j as usize;
            let rij = image.min_image(xi - x[j]);
            let r = rij.length();
            let w = kernel.w(r);
            if w == 0.0 {
                continue;
            }
            let v = m[j] / rho[j];
            c += v * w;
            let f = 1.0 + TENSILE_WEIGHT * (w / w_dx).powi(TENSILE_EXPONENT);
            g += v * f * kernel.grad(rij, r);
        }
        *o = (c, g);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CubicSpline;
    use sph_neighbors::Strategy;

    #[test]
    fn a_regular_lattice_has_unit_concentration_and_no_gradient() {
        let dx = 0.1;
        let n = 20;
        let domain = Domain::new(DVec2::ZERO, DVec2::splat(n as f64 * dx), [true, true]);
        let x: Vec<DVec2> = (0..n * n)
            .map(|k| DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx)
            .collect();
        let m = vec![1000.0 * dx * dx; x.len()];
        let rho = vec![1000.0; x.len()];
        let kernel = CubicSpline::new(1.3 * dx);
        let mut list = NeighborList::default();
        Strategy::Grid
            .make()
            .build(&x, kernel.support(), &domain, &mut list)
            .unwrap();
        let mut out = Vec::new();
        let vols = |x| Volumes {
            x,
            m: &m,
            rho: &rho,
        };
        concentration(&kernel, &list, &domain, vols(&x), dx, &mut out);
        for (c, g) in &out {
            assert!((c - 1.0).abs() < 0.01, "C = {c}");
            assert!(g.length() * dx < 1e-12, "∇C = {g}");
        }
        // Displace one particle: the gradient at it points back towards
        // the crowd it moved into, so −∇C moves it back.
        let mut y = x.clone();
        let k = 10 * n + 10;
        y[k].x += 0.2 * dx;
        concentration(&kernel, &list, &domain, vols(&y), dx, &mut out);
        assert!(out[k].1.x > 0.0, "∇C = {}", out[k].1);
    }
}
