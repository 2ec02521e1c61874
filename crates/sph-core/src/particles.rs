//! Particle state as a struct of arrays.

use glam::DVec2;

/// The fluid particles, one array per field (struct of arrays), all of the
/// same length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Positions `x_i` (m).
    pub x: Vec<DVec2>,
    /// Velocities `v_i` (m/s).
    pub v: Vec<DVec2>,
    /// Velocities at which forces are evaluated (predicted to the end of the
    /// step by the integrator) (m/s).
    pub v_eval: Vec<DVec2>,
    /// Accelerations `dv_i/dt` (m/s²).
    pub a: Vec<DVec2>,
    /// Densities `ρ_i` (kg/m³, per unit depth in 2D: kg/m²·m⁻¹ by convention).
    pub rho: Vec<f64>,
    /// Density rates `dρ_i/dt` (continuity mode).
    pub drho: Vec<f64>,
    /// Densities at which the force pass is evaluated (kg/m³): under
    /// [`crate::integrate::Integrator::Heun`] predicted to the end of the
    /// step like [`Self::v_eval`] (`ρ_i + dt/2 dρ_i/dt` after the first
    /// half-kick); under Verlet and with summation density the end-of-step
    /// density itself, a copy of [`Self::rho`].
    pub rho_eval: Vec<f64>,
    /// Local sound speeds `c_i = sqrt(dp/dρ)` at the evaluation density
    /// (m/s).
    pub c: Vec<f64>,
    /// `1 / ρ_i` at the evaluation density, for the pair sums.
    pub inv_rho: Vec<f64>,
    /// `p_i / ρ_i²` at the evaluation density, for the pair sums. (The
    /// pressure itself is not stored: outputs take `p(ρ_i)` from the
    /// equation of state.)
    pub pr2: Vec<f64>,
    /// Masses `m_i` (kg per unit depth).
    pub m: Vec<f64>,
    /// Stable identifiers (the index at creation), kept through reorderings.
    pub id: Vec<u32>,
}

impl Particles {
    /// Particles at `x`, at rest, each of mass `mass` and density `rho0`.
    pub fn at_rest(x: Vec<DVec2>, mass: f64, rho0: f64) -> Self {
        let n = x.len();
        Self {
            x,
            v: vec![DVec2::ZERO; n],
            v_eval: vec![DVec2::ZERO; n],
            a: vec![DVec2::ZERO; n],
            rho: vec![rho0; n],
            drho: vec![0.0; n],
            rho_eval: vec![rho0; n],
            c: vec![0.0; n],
            inv_rho: vec![1.0 / rho0; n],
            pr2: vec![0.0; n],
            m: vec![mass; n],
            id: (0..n as u32).collect(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Total linear momentum `Σ m_i v_i`.
    pub fn momentum(&self) -> DVec2 {
        self.m.iter().zip(&self.v).map(|(m, v)| *m * *v).sum()
    }

    /// Total kinetic energy `Σ m_i |v_i|² / 2` (summed in index order, so it
    /// is the same on any thread count).
    pub fn kinetic_energy(&self) -> f64 {
        self.m
            .iter()
            .zip(&self.v)
            .map(|(m, v)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Bytes held by the arrays (capacity).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        (self.x.capacity() + self.v.capacity() + self.v_eval.capacity() + self.a.capacity())
            * size_of::<DVec2>()
            + (self.rho.capacity()
                + self.drho.capacity()
                + self.rho_eval.capacity()
                + self.c.capacity()
                + self.pr2.capacity()
                + self.inv_rho.capacity()
                + self.m.capacity())
                * size_of::<f64>()
            + self.id.capacity() * size_of::<u32>()
    }
}
