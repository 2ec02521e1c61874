//! Density diffusion: the δ-SPH term of Molteni & Colagrossi (2009) in the
//! continuity equation (10), with the hydrostatic part of the density
//! taken out of the differences (after Antuono et al. 2010 and Fourtakas et
//! al. 2019, linearised):
//!
//! `D_i = δ h c0 Σ_j V_j ψ_ij · ∇_i W_ij`,
//! `ψ_ij = 2 [(ρ_j − ρ_i) − (ρ0/c0²) g·(x_j − x_i)] (x_j − x_i) / |x_j − x_i|²`.
//!
//! A weakly compressible liquid's density carries acoustic noise at the
//! spacing's scale: the continuity equation has no dissipation, and its
//! pressure (`c0²` times the density's deviation) grows with the sound
//! speed. Where the flow is sheared or singular (a lid's corners) the noise
//! disorders the particles and damps the flow. `D_i` is a Laplacian of the
//! density (a diffusion of coefficient `δ h c0`), so it removes the noise at
//! the spacing's scale and vanishes to second order in `h` on a smooth
//! field; the hydrostatic part `ρ0 g·x/c0²` of a liquid at rest under the
//! body force `g` is linear, and is taken out so that the term leaves a
//! hydrostatic column alone. The sum runs over the liquid only: in the
//! difference form a missing wall side takes nothing from a uniform or
//! hydrostatic field. Molteni & Colagrossi's `δ = 0.1` is the usual choice.

use crate::{Kernel, par};
use glam::DVec2;
use sph_neighbors::{Domain, NeighborList};

/// What the term reads of the run.
#[derive(Debug, Clone, Copy)]
pub struct DiffusionInputs<'a> {
    /// Positions (m).
    pub x: &'a [DVec2],
    /// Masses.
    pub m: &'a [f64],
    /// Densities.
    pub rho: &'a [f64],
    /// `δ h c0` (m²/s).
    pub coefficient: f64,
    /// `ρ0 g / c0²`: the hydrostatic density gradient (kg/m⁴).
    pub hydrostatic: DVec2,
}

/// Each particle's density rate `D_i` (kg/m³/s).
pub fn rate<K: Kernel>(
    kernel: &K,
    list: &NeighborList,
    domain: &Domain,
    p: DiffusionInputs<'_>,
    out: &mut Vec<f64>,
) {
    let DiffusionInputs {
        x,
        m,
        rho,
        coefficient,
        hydrostatic,
    } = p;
    out.resize(x.len(), 0.0);
    let image = domain.image();
    par::for_each_mut(out, |i, o| {
        let xi = x[i];
        let mut s = 0.0;
        for &j in list.neighbors(i) {
            let j = j as usize;
            // r_ij = x_i − x_j, so x_j − x_i = −r_ij.
            let rij = image.min_image(xi - x[j]);
            let r2 = rij.length_squared();
            if r2 == 0.0 {
                continue;
            }
            let g = kernel.grad(rij, r2.sqrt());
            let excess = (rho[j] - rho[i]) + hydrostatic.dot(rij);
            s += (m[j] / rho[j]) * (-2.0 * excess / r2) * rij.dot(g);
        }
        *o = coefficient * s;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CubicSpline;
    use sph_neighbors::Strategy;

    /// A doubly periodic lattice of `n × n` sites of spacing `dx`.
    fn lattice(n: usize, dx: f64) -> (Domain, Vec<DVec2>, NeighborList, CubicSpline) {
        let domain = Domain::new(DVec2::ZERO, DVec2::splat(n as f64 * dx), [true, true]);
        let x: Vec<DVec2> = (0..n * n)
            .map(|k| DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx)
            .collect();
        let kernel = CubicSpline::new(1.3 * dx);
        let mut list = NeighborList::default();
        Strategy::Grid
            .make()
            .build(&x, kernel.support(), &domain, &mut list)
            .unwrap();
        (domain, x, list, kernel)
    }

    #[test]
    fn a_uniform_or_hydrostatic_density_does_not_diffuse_and_a_bump_flattens() {
        let (n, dx) = (24, 0.1);
        let (domain, x, list, kernel) = lattice(n, dx);
        let m = vec![1000.0 * dx * dx; x.len()];
        let mut out = Vec::new();
        let run = |rho: &[f64], hydrostatic: DVec2, out: &mut Vec<f64>| {
            let inputs = DiffusionInputs {
                x: &x,
                m: &m,
                rho,
                coefficient: 1.0,
                hydrostatic,
            };
            rate(&kernel, &list, &domain, inputs, out);
        };
        run(&vec![1000.0; x.len()], DVec2::ZERO, &mut out);
        assert!(out.iter().all(|d| d.abs() < 1e-9), "uniform");
        // A linear density rise along y, the hydrostatic one of the body
        // force it is told about (away from the periodic seam, where the
        // linear field jumps): no rate.
        let grad = 5.0;
        let rho: Vec<f64> = x.iter().map(|p| 1000.0 + grad * p.y).collect();
        run(&rho, DVec2::new(0.0, grad), &mut out);
        for (k, d) in out.iter().enumerate() {
            if (3..n - 3).contains(&(k / n)) {
                assert!(d.abs() < 1e-9, "hydrostatic {d}");
            }
        }
        // One particle denser than the rest: it loses density, its
        // neighbours gain it, and the total is conserved (the pair terms
        // are antisymmetric at equal volumes to first order).
        let k = 12 * n + 12;
        let mut rho = vec![1000.0; x.len()];
        rho[k] += 1.0;
        run(&rho, DVec2::ZERO, &mut out);
        assert!(out[k] < 0.0);
        assert!(out[k + 1] > 0.0 && out[k + n] > 0.0);
        let total: f64 = out.iter().sum();
        assert!(
            total.abs() < 1e-3 * out[k].abs(),
            "total {total} of {}",
            out[k]
        );
        // The rate is the Laplacian's: for a bump of one, `D_k ≈ −c Σ_j
        // V_j 2 |W'|/r`, negative and of the order of `c/dx²`.
        assert!(
            out[k] < -1.0 / (dx * dx) && out[k] > -100.0 / (dx * dx),
            "{}",
            out[k]
        );
    }
}
