//! Density diffusion (δ-SPH, Molteni & Colagrossi 2009;
//! `sph_core::density_diffusion`) as a stage of the step, split from the
//! continuity equation: `ρ_i += dt D_i` at the step's start, on the
//! neighbour list of the current positions.

use glam::DVec2;
use sph_core::density_diffusion::{DiffusionInputs, rate};
use sph_core::{Domain, Eos, EquationOfState, Kernel, NeighborList, Particles};

/// The diffusion's coefficients and its scratch arrays.
#[derive(Debug, Clone)]
pub(crate) struct DiffusionStage {
    /// `δ h c0` (m²/s).
    coefficient: f64,
    /// The body force whose hydrostatic density profile the diffusion
    /// leaves as it is.
    body: DVec2,
    /// The equation of state, for each particle's compliance `ρ/c²`.
    eos: Eos,
    /// Each particle's compliance (empty without a body force).
    compliance: Vec<f64>,
    /// Each particle's rate.
    rates: Vec<f64>,
}

impl DiffusionStage {
    /// Diffusion of strength `delta` at smoothing length `h` under the
    /// equation of state `eos` and body force `body`.
    pub(crate) fn new(delta: f64, h: f64, eos: Eos, body: DVec2) -> Self {
        Self {
            coefficient: delta * h * eos.c0(),
            body,
            eos,
            compliance: Vec::new(),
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
        self.compliance.clear();
        if self.body != DVec2::ZERO {
            let eos = &self.eos;
            self.compliance
                .extend(p.rho.iter().map(|&r| r / eos.sound_speed(r).powi(2)));
        }
        rate(
            k,
            list,
            domain,
            DiffusionInputs {
                x: &p.x,
                m: &p.m,
                rho: &p.rho,
                coefficient: self.coefficient,
                body: self.body,
                compliance: &self.compliance,
            },
            &mut self.rates,
        );
        for (r, d) in p.rho.iter_mut().zip(&self.rates) {
            *r += dt * d;
        }
    }
}
