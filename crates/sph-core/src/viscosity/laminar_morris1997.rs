//! The laminar viscosity of Morris, Fox & Zhu (1997), normalised on the
//! particle lattice.

use super::{Neighbour, Pair, PairViscosity, lattice_sum};
use crate::Kernel;
use crate::lanes::Num;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Laminar viscosity of Morris, Fox & Zhu (1997), with kinematic viscosity
/// `ν` (dynamic `μ = ρ ν`), normalised on the particle lattice:
/// `Σ_j m_j (μ_i + μ_j) F_ij v_ij / (ρ_i ρ_j K)`, `F_ij = (∂W/∂r)/r`
/// (`docs/model.md` §4).
///
/// Morris's form is `r_ij·∇_i W_ij / (r² + η²)`; since `r_ij·∇_i W_ij =
/// F_ij r²` and `F_ij` stays finite as `r → 0` for every kernel here, the
/// division needs no guard and `η` is dropped: with the usual `η² = 0.01 h²`
/// it removes 1–1.7% of the viscosity at nearest-neighbour distances, a
/// bias that does not shrink with resolution at fixed `h/dx`.
///
/// `K = −½ Σ_j V_j F(r_j) r_j²` is the operator's own sum on the initial
/// lattice ([`laminar_lattice_sum`]); its continuum value is 1, on a
/// lattice it differs by up to a few percent depending on the kernel and
/// `h/dx`. Dividing by it makes the operator turn a parabolic or shear
/// field on the lattice into exactly `ν ∇²v`. The factor is one constant
/// for all pairs, so the term stays antisymmetric in `i ↔ j` and conserves
/// linear momentum; like Morris's term it acts along `v_ij`, not `r_ij`, so
/// it does not conserve angular momentum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Laminar {
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
    /// The lattice normalisation `1/K` (1: Morris's operator unnormalised).
    pub norm: f64,
}

impl Laminar {
    /// Morris's operator without lattice normalisation (`1/K = 1`).
    pub fn new(nu: f64) -> Self {
        Self { nu, norm: 1.0 }
    }

    /// The operator normalised on a rectangular lattice of spacings
    /// `spacing` (the scene's initial lattice) for `kernel`.
    pub fn on_lattice<K: Kernel>(nu: f64, kernel: &K, spacing: DVec2) -> Self {
        Self {
            nu,
            norm: 1.0 / laminar_lattice_sum(kernel, spacing),
        }
    }

    /// The coefficient the pair terms carry, `ν / K` (m²/s).
    #[inline(always)]
    pub fn coefficient(&self) -> f64 {
        self.nu * self.norm
    }
}

impl PairViscosity for Laminar {
    #[inline(always)]
    fn accel<N: Num, J: Neighbour<N>>(&self, p: &Pair<N, J>) -> (N, N) {
        let k = morris_coefficient(p.m_j, self.coefficient(), p.inv_rho_i, p.j.inv_rho(), p.f);
        (k * p.vx, k * p.vy)
    }
}

/// The coefficient `K_ij` of the laminar term written as a linear operator,
/// `dv_i/dt += K_ij (v_i − v_j)`: `K_ij = m_j ν' (1/ρ_i + 1/ρ_j) F_ij`, with
/// `F_ij = (∂W/∂r)/r` and `ν' = ν/K` the normalised coefficient
/// ([`Laminar::coefficient`]). [`Laminar`] adds exactly this term; the
/// implicit operator and the wall models' share of it use it too.
/// For one pair or four at once (`N`, see [`Num`]).
#[inline(always)]
pub fn morris_coefficient<N: Num>(m_j: N, nu_op: f64, inv_rho_i: f64, inv_rho_j: N, f: N) -> N {
    m_j * m_j.lit(nu_op) * (m_j.lit(inv_rho_i) + inv_rho_j) * f
}

/// The laminar operator's lattice sum `K = −½ Σ_j V F(r_j) r_j²` over a
/// rectangular lattice of spacings `spacing` (`V = dx dy`): the factor by
/// which Morris's operator without regulariser scales `ν ∇²v` there (exactly,
/// for a shear or parabolic field on a lattice with the symmetries of a
/// square one). Its continuum value is `−½ ∫ F r² dA = 1`.
pub fn laminar_lattice_sum<K: Kernel>(kernel: &K, spacing: DVec2) -> f64 {
    let v = spacing.x * spacing.y;
    -0.5 * v * lattice_sum(kernel, spacing, |_, r| kernel.dw_dr(r) * r)
}
