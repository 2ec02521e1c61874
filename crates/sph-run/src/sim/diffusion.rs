//! Density diffusion (δ-SPH, Molteni & Colagrossi 2009;
//! `sph_core::density_diffusion`) as a stage of the step, split from the
//! continuity equation: `ρ_i += dt D_i` at the step's start, on the
//! neighbour list of the current positions.

use glam::DVec2;
use sph_core::density_diffusion::{DiffusionInputs, rate};
use sph_core::{Domain, Kernel, NeighborList, Particles};

/// The diffusion's coefficients and its scratch array.
#[derive(Debug, Clone)]
pub(crate) struct DiffusionStage {
    /// `δ h c0` (m²/s).
    coefficient: f64,
    /// `ρ0 g / c0²`, the hydrostatic density gradient the diffusion leaves
    /// as it is.
    hydrostatic: DVec2,
    /// Each particle's rate.
    rates: Vec<f64>,
}

impl DiffusionStage {
    /// Diffusion of strength `delta` at smoothing length `h`, sound speed
    /// `c0`, reference density `rho0` and body force `body`.
    pub(crate) fn new(delta: f64, h: f64, c0: f64, rho0: f64, body: DVec2) -> Self {
        Self {
            coefficient: delta * h * c0,
            hydrostatic: rho0 * body / (c0 * c0),
            rates: Vec::new(),
        }
    }

    /// `ρ_i += dt D_i` over the step `dt`.
    pub(crate) fn run<K: Kernel>(
        &mut self,
        k: &K,
        list: &NeighborList,
        domain: &Domain,
        p: &mut Particles,
        dt: f64,
    ) {
        rate(
            k,
            list,
            domain,
            DiffusionInputs {
                x: &p.x,
                m: &p.m,
                rho: &p.rho,
                coefficient: self.coefficient,
                hydrostatic: self.hydrostatic,
            },
            &mut self.rates,
        );
        for (r, d) in p.rho.iter_mut().zip(&self.rates) {
            *r += dt * d;
        }
    }
}
