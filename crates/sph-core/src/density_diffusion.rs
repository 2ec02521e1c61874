//! Density diffusion: the δ-SPH term of Molteni & Colagrossi (2009) in the
//! continuity equation (10), with the hydrostatic part of the density
//! taken out of the differences (after Antuono et al. 2010 and Fourtakas et
//! al. 2019, with the equation of state's own compliance):
//!
//! `D_i = δ h c0 Σ_j V_j ψ_ij · ∇_i W_ij`,
//! `ψ_ij = 2 [(ρ_j − ρ_i) − κ̄_ij g·(x_j − x_i)] (x_j − x_i) / |x_j − x_i|²`,
//! `κ̄_ij = (κ_i + κ_j)/2`, `κ = ρ/c(ρ)²`.
//!
//! A weakly compressible liquid's density carries acoustic noise at the
//! spacing's scale: the continuity equation has no dissipation, and its
//! pressure (`c0²` times the density's deviation) grows with the sound
//! speed. Where the flow is sheared or singular (a lid's corners) the noise
//! disorders the particles and damps the flow. `D_i` is a Laplacian of the
//! density (a diffusion of coefficient `δ h c0`), so it removes the noise at
//! the spacing's scale and vanishes to second order in `h` on a smooth
//! field. A liquid at rest under the body force `g` holds `∇p = ρ g`, so
//! its density rises as `∇ρ = κ g` with the compliance `κ = ρ/c(ρ)²` of
//! its equation of state (`ρ0/c0²` only where the equation is linear in
//! the density and the column shallow); that part is taken out, the pair's
//! `κ` at its midpoint, so that the term leaves a hydrostatic column
//! alone to the second order in the spacing under any equation of state
//! (the linearised `ρ0/c0²` would drive Tait's column at `g H/c0² = 1%`
//! toward a floor pressure 2.9% above the column's weight). The sum runs
//! over the liquid only: in the difference form a missing wall side takes
//! nothing from a uniform or hydrostatic field. Molteni & Colagrossi's
//! `δ = 0.1` is the usual choice.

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
    /// The body force `g` (m/s²) of the hydrostatic part.
    pub body: DVec2,
    /// Each particle's compliance `κ_i = ρ_i/c(ρ_i)²` (s²/m²); empty where
    /// the body force is zero.
    pub compliance: &'a [f64],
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
        body,
        compliance,
    } = p;
    let hydrostatic = !compliance.is_empty() && body != DVec2::ZERO;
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
            let mut excess = rho[j] - rho[i];
            if hydrostatic {
                excess += 0.5 * (compliance[i] + compliance[j]) * body.dot(rij);
            }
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
        let run = |rho: &[f64], body: DVec2, compliance: &[f64], out: &mut Vec<f64>| {
            let inputs = DiffusionInputs {
                x: &x,
                m: &m,
                rho,
                coefficient: 1.0,
                body,
                compliance,
            };
            rate(&kernel, &list, &domain, inputs, out);
        };
        run(&vec![1000.0; x.len()], DVec2::ZERO, &[], &mut out);
        assert!(out.iter().all(|d| d.abs() < 1e-9), "uniform");
        // A linear density fall along y under a linear equation's constant
        // compliance, the hydrostatic one of the body force it is told
        // about (away from the periodic seam, where the linear field
        // jumps): no rate.
        let grad = 5.0;
        let rho: Vec<f64> = x.iter().map(|p| 1000.0 - grad * p.y).collect();
        let g = DVec2::new(0.0, -10.0);
        let uniform = vec![grad / -g.y; x.len()];
        run(&rho, g, &uniform, &mut out);
        let inner = |k: usize| (3..n - 3).contains(&(k / n));
        for (k, d) in out.iter().enumerate() {
            if inner(k) {
                assert!(d.abs() < 1e-9, "hydrostatic {d}");
            }
        }
        // Tait's column at rest (γ = 7, ∇p = ρ g, so `(ρ/ρ0)^(γ−1) = 1 +
        // (γ − 1) g (H − y)/c0²`), deep enough that its compliance falls by
        // a quarter down the lattice: with each particle's `κ = ρ/c²` it
        // does not diffuse, to the midpoint rule's second order; with
        // `ρ0/c0²` everywhere it would.
        use crate::eos::EquationOfState;
        let tait = crate::eos::Tait {
            rho0: 1000.0,
            c0: 20.0,
            gamma: 7.0,
            background: 0.0,
        };
        let height = n as f64 * dx;
        let rho: Vec<f64> = (x.iter())
            .map(|p| 1000.0 * (1.0 + 6.0 * 10.0 * (height - p.y) / 400.0).powf(1.0 / 6.0))
            .collect();
        let kappa: Vec<f64> = rho
            .iter()
            .map(|&r| r / tait.sound_speed(r).powi(2))
            .collect();
        run(&rho, g, &kappa, &mut out);
        let exact = out.clone();
        run(&rho, g, &vec![1000.0 / 400.0; x.len()], &mut out);
        let (mut worst, mut linear) = (0.0f64, 0.0f64);
        for k in (0..x.len()).filter(|&k| inner(k)) {
            worst = worst.max(exact[k].abs());
            linear = linear.max(out[k].abs());
        }
        assert!(
            worst < 1e-3 * linear,
            "Tait's column: {worst} against the linear part's {linear}"
        );
        // One particle denser than the rest: it loses density, its
        // neighbours gain it, and the total is conserved (the pair terms
        // are antisymmetric at equal volumes to first order).
        let k = 12 * n + 12;
        let mut rho = vec![1000.0; x.len()];
        rho[k] += 1.0;
        run(&rho, DVec2::ZERO, &[], &mut out);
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
