//! Monaghan's artificial viscosity (1992; the paper's eq. 14), and the
//! kinematic viscosity it represents on a lattice.

use super::{Neighbour, Pair, PairViscosity, lattice_sum};
use crate::Kernel;
use crate::lanes::Num;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Monaghan's artificial viscosity (14), active only for approaching pairs
/// (`v_ij · r_ij < 0`):
/// `Π_ij = (−α c̄_ij μ_ij + β μ_ij²) / ρ̄_ij`,
/// `μ_ij = h v_ij·r_ij / (|r_ij|² + ε h²)`, `ε = 0.01`,
/// contributing `−m_j Π_ij ∇_i W_ij`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Artificial {
    /// Linear coefficient `α` (the paper quotes 0.01–0.1).
    pub alpha: f64,
    /// Quadratic coefficient `β`.
    pub beta: f64,
}

impl PairViscosity for Artificial {
    #[inline(always)]
    fn accel<N: Num, J: Neighbour<N>>(&self, p: &Pair<N, J>) -> (N, N) {
        let l = |x| p.rx.lit(x);
        // min(v·r, 0): zero for separating pairs, without a branch.
        let vr = (p.vx * p.rx + p.vy * p.ry).min(l(0.0));
        let mu = l(p.h) * vr * p.inv_r2e;
        let half = l(0.5);
        let c = half * (l(p.c_i) + p.j.c());
        let rho = half * (l(p.rho_i) + p.j.rho());
        let pi = (l(-self.alpha) * c * mu + l(self.beta) * mu * mu) / rho;
        let s = -(p.m_j * pi * p.f);
        (s * p.rx, s * p.ry)
    }
}

/// The constant `C` in `ν = α h c / C`, the kinematic viscosity Monaghan's
/// linear artificial term (14) represents in a simple shear flow, measured
/// on a rectangular lattice of spacings `spacing` with the term as written
/// (`ε = 0.01`, active only for approaching pairs).
///
/// In a shear flow `u(y)` a pair approaches when `(u_i − u_j)(x_i − x_j) <
/// 0`: half the pairs, symmetric under `r → −r`, so the term contributes
/// `ν u''` with `ν = −(α c h/4) Σ_j V F_j x_j² y_j² / (r_j² + ε h²)`. In the
/// continuum (`ε → 0`) the sum is `−1/4` and `C = 16`; the usual 2D figure
/// of 8 (Monaghan 2005) counts every pair, approaching or not. On a lattice
/// `C` depends on the kernel and `h/dx` (about 18.5 for the cubic spline at
/// `h = 1.3 dx`).
pub fn artificial_lattice_constant<K: Kernel>(kernel: &K, spacing: DVec2) -> f64 {
    let v = spacing.x * spacing.y;
    let e = 0.01 * kernel.h() * kernel.h();
    let s = lattice_sum(kernel, spacing, |r, len| {
        kernel.dw_dr(len) / len * r.x * r.x * r.y * r.y / (len * len + e)
    });
    -4.0 / (v * s)
}

/// Kinematic viscosity that Monaghan's linear term represents in 2D,
/// `ν = α h c / C`, with `C` the lattice constant of
/// [`artificial_lattice_constant`].
pub fn artificial_effective_nu(alpha: f64, h: f64, c: f64, constant: f64) -> f64 {
    alpha * h * c / constant
}

/// The `α` whose artificial viscosity represents kinematic viscosity `ν` in
/// 2D: `α = C ν / (h c)`, the rule that replaces the paper's hand tuning.
pub fn alpha_for_nu(nu: f64, h: f64, c: f64, constant: f64) -> f64 {
    constant * nu / (h * c)
}
