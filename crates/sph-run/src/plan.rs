//! The scene's numerical choices resolved once, when the run is built.
//!
//! A run's kernel and viscous pair term are chosen by its scene; the
//! step is monomorphised for each pair of them. `Viscous::plan`
//! (`crate::viscosity`) makes that choice once and returns the step's
//! `Plan`: each step then makes one dynamic call into code compiled for
//! its kernel and viscosity, instead of matching on the scene's choices at
//! every pass. The wall model (an
//! enum with its state, `sph_core::walls::AnyWallModel`), the density
//! scheme and the equation of state are matched inside, once per pass.

use sph_core::{Kernel, PairViscosity};

/// The step and its parts, generic over the kernel and the viscous terms
/// (the simulation implements them; a [`Plan`] calls them with its
/// choices).
pub(crate) trait Passes {
    /// Why a step failed.
    type Error;
    /// One step, cut so as not to pass `t_max`; returns its size.
    fn step_with<K: Kernel, V: PairViscosity, R: PairViscosity>(
        &mut self,
        terms: &Resolved<K, V, R>,
        t_max: f64,
    ) -> Result<f64, Self::Error>;
    /// Neighbours, density, pressure, accelerations and the walls' loads
    /// at the current positions; `half` is the half step.
    fn evaluate_with<K: Kernel, V: PairViscosity, R: PairViscosity>(
        &mut self,
        terms: &Resolved<K, V, R>,
        half: f64,
    ) -> Result<(), Self::Error>;
}

/// The step's passes for one kernel and one viscous term, on a run `S`.
pub(crate) trait Plan<S: Passes>: Send + Sync {
    /// [`Passes::step_with`] with this plan's terms.
    fn step(&self, sim: &mut S, t_max: f64) -> Result<f64, S::Error>;
    /// [`Passes::evaluate_with`] with this plan's terms.
    fn evaluate(&self, sim: &mut S, half: f64) -> Result<(), S::Error>;
}

/// A [`Plan`] for kernel `K`, the force pass's viscous term `V` and the
/// scene's viscous term `R` (the same as `V` unless an implicit solve
/// takes the laminar term out of the force pass, where `V` is none; the
/// walls' loads are taken with `R`).
pub(crate) struct Resolved<K, V, R> {
    /// The kernel.
    pub(crate) kernel: K,
    /// The force pass's viscous term.
    pub(crate) force: V,
    /// The scene's viscous term.
    pub(crate) scene: R,
}

impl<S: Passes, K: Kernel, V: PairViscosity, R: PairViscosity> Plan<S> for Resolved<K, V, R> {
    fn step(&self, sim: &mut S, t_max: f64) -> Result<f64, S::Error> {
        sim.step_with(self, t_max)
    }
    fn evaluate(&self, sim: &mut S, half: f64) -> Result<(), S::Error> {
        sim.evaluate_with(self, half)
    }
}
