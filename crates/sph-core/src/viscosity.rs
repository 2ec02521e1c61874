//! Viscous pair terms for the momentum equation.
//!
//! A [`PairViscosity`] adds, for one neighbour `j`, its contribution to
//! `dv_i/dt`. Every term here is antisymmetric under `i ↔ j` (for equal
//! pair data), so it conserves total linear momentum; the artificial term
//! acts along `r_ij` and also conserves angular momentum.

use crate::forces::Fields;
use crate::lanes::Lanes;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Everything a pair term may need about the pair `(i, j)`.
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    /// `r_ij = x_i − x_j` (minimum image).
    pub rij: DVec2,
    /// `|r_ij|²`.
    pub r2: f64,
    /// `v_ij = v_i − v_j`.
    pub vij: DVec2,
    /// `F_ij = (∂W/∂r)/r`, so that `∇_i W_ij = F_ij r_ij`.
    pub f: f64,
    /// `1 / (|r_ij|² + 0.01 h²)`.
    pub inv_r2e: f64,
    /// `ρ_i`.
    pub rho_i: f64,
    /// `ρ_j`.
    pub rho_j: f64,
    /// `1/ρ_i`.
    pub inv_rho_i: f64,
    /// `1/ρ_j`.
    pub inv_rho_j: f64,
    /// `c_i`.
    pub c_i: f64,
    /// `c_j`.
    pub c_j: f64,
    /// `m_j`.
    pub m_j: f64,
    /// Smoothing length `h`.
    pub h: f64,
}

/// [`Pair`] for four neighbours at once (the pair loops' form, see
/// [`crate::lanes`]); the neighbours' own fields are gathered only by the
/// terms that read them.
#[derive(Debug, Clone, Copy)]
pub struct PairLanes<'a, L: Lanes> {
    /// `r_ij` components.
    pub rx: L,
    /// `r_ij` components.
    pub ry: L,
    /// `|r_ij|²`.
    pub r2: L,
    /// `v_ij` components.
    pub vx: L,
    /// `v_ij` components.
    pub vy: L,
    /// `F_ij = (∂W/∂r)/r`.
    pub f: L,
    /// `1 / (|r_ij|² + 0.01 h²)`.
    pub inv_r2e: L,
    /// `m_j`.
    pub m_j: L,
    /// `ρ_i`.
    pub rho_i: f64,
    /// `1/ρ_i`.
    pub inv_rho_i: f64,
    /// `c_i`.
    pub c_i: f64,
    /// Smoothing length `h`.
    pub h: f64,
    /// The four neighbours, each checked to be below the fields' length.
    pub(crate) j: &'a [usize; 4],
    /// The fields the neighbours' values come from, all of one length.
    pub(crate) fields: &'a Fields<'a>,
}

impl<L: Lanes> PairLanes<'_, L> {
    /// The neighbours' `ρ_j`.
    #[inline(always)]
    pub fn rho_j(&self) -> L {
        // SAFETY: the pair loops build a PairLanes only from a checked
        // block of indices into fields of one length.
        unsafe { L::gather(self.fields.rho, self.j) }
    }
    /// The neighbours' `1/ρ_j`.
    #[inline(always)]
    pub fn inv_rho_j(&self) -> L {
        // SAFETY: as for `rho_j`.
        unsafe { L::gather(self.fields.inv_rho, self.j) }
    }
    /// The neighbours' `c_j`.
    #[inline(always)]
    pub fn c_j(&self) -> L {
        // SAFETY: as for `rho_j`.
        unsafe { L::gather(self.fields.c, self.j) }
    }
}

/// A viscous contribution of neighbour `j` to `dv_i/dt`.
pub trait PairViscosity: Copy + Send + Sync + std::fmt::Debug {
    /// The contribution (m/s²).
    fn accel(&self, pair: &Pair) -> DVec2;
    /// The contributions of four neighbours: `(x, y)` components, the same
    /// formula as [`PairViscosity::accel`] in the same operation order.
    fn accel_lanes<L: Lanes>(&self, pair: &PairLanes<'_, L>) -> (L, L);
}

/// No viscosity (inviscid Euler equations).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct NoViscosity;

impl PairViscosity for NoViscosity {
    #[inline(always)]
    fn accel(&self, _: &Pair) -> DVec2 {
        DVec2::ZERO
    }
    #[inline(always)]
    fn accel_lanes<L: Lanes>(&self, _: &PairLanes<'_, L>) -> (L, L) {
        (L::splat(0.0), L::splat(0.0))
    }
}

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
    fn accel(&self, p: &Pair) -> DVec2 {
        // min(v·r, 0): zero for separating pairs, without a branch.
        let vr = p.vij.dot(p.rij).min(0.0);
        let mu = p.h * vr * p.inv_r2e;
        let c = 0.5 * (p.c_i + p.c_j);
        let rho = 0.5 * (p.rho_i + p.rho_j);
        let pi = (-self.alpha * c * mu + self.beta * mu * mu) / rho;
        -(p.m_j * pi * p.f) * p.rij
    }
    #[inline(always)]
    fn accel_lanes<L: Lanes>(&self, p: &PairLanes<'_, L>) -> (L, L) {
        let vr = (p.vx * p.rx + p.vy * p.ry).min(L::splat(0.0));
        let mu = L::splat(p.h) * vr * p.inv_r2e;
        let half = L::splat(0.5);
        let c = half * (L::splat(p.c_i) + p.c_j());
        let rho = half * (L::splat(p.rho_i) + p.rho_j());
        let pi = (L::splat(-self.alpha) * c * mu + L::splat(self.beta) * mu * mu) / rho;
        let s = -(p.m_j * pi * p.f);
        (s * p.rx, s * p.ry)
    }
}

/// Laminar viscosity of Morris, Fox & Zhu (1997), with kinematic viscosity
/// `ν` (dynamic `μ = ρ ν`):
/// `Σ_j m_j (μ_i + μ_j) r_ij·∇_i W_ij / (ρ_i ρ_j (|r_ij|² + 0.01 h²)) v_ij`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Laminar {
    /// Kinematic viscosity `ν` (m²/s).
    pub nu: f64,
}

impl PairViscosity for Laminar {
    #[inline(always)]
    fn accel(&self, p: &Pair) -> DVec2 {
        // (μ_i + μ_j)/(ρ_i ρ_j) = ν (1/ρ_i + 1/ρ_j), and r_ij·∇W = F r².
        let f = p.m_j * self.nu * (p.inv_rho_i + p.inv_rho_j) * p.f * p.r2 * p.inv_r2e;
        f * p.vij
    }
    #[inline(always)]
    fn accel_lanes<L: Lanes>(&self, p: &PairLanes<'_, L>) -> (L, L) {
        let inv_rho = L::splat(p.inv_rho_i) + p.inv_rho_j();
        let f = p.m_j * L::splat(self.nu) * inv_rho * p.f * p.r2 * p.inv_r2e;
        (f * p.vx, f * p.vy)
    }
}

/// The coefficient `K_ij` of Morris's laminar term written as a linear
/// operator, `dv_i/dt += K_ij (v_i − v_j)`:
/// `K_ij = m_j ν (1/ρ_i + 1/ρ_j) F_ij r² / (r² + 0.01 h²)`, with
/// `F_ij = (∂W/∂r)/r` (the same term [`Laminar`] adds, for the implicit
/// operator and the wall models' share of it).
#[inline(always)]
pub fn morris_coefficient(
    m_j: f64,
    nu: f64,
    inv_rho_i: f64,
    inv_rho_j: f64,
    f: f64,
    r2: f64,
    h: f64,
) -> f64 {
    m_j * nu * (inv_rho_i + inv_rho_j) * f * r2 / (r2 + 0.01 * h * h)
}

/// Two terms together (for example laminar viscosity plus a little
/// artificial viscosity for stability).
impl<A: PairViscosity, B: PairViscosity> PairViscosity for (A, B) {
    #[inline(always)]
    fn accel(&self, p: &Pair) -> DVec2 {
        self.0.accel(p) + self.1.accel(p)
    }
    #[inline(always)]
    fn accel_lanes<L: Lanes>(&self, p: &PairLanes<'_, L>) -> (L, L) {
        let (a, b) = (self.0.accel_lanes(p), self.1.accel_lanes(p));
        (a.0 + b.0, a.1 + b.1)
    }
}

/// Kinematic viscosity that Monaghan's linear term represents in 2D,
/// `ν ≈ α h c / 8` (MODEL.md §4; 3D: `/10`).
pub fn artificial_effective_nu(alpha: f64, h: f64, c: f64) -> f64 {
    alpha * h * c / 8.0
}

/// The `α` whose artificial viscosity represents kinematic viscosity `ν` in
/// 2D: `α = 8 ν / (h c)`, the rule that replaces the paper's hand tuning.
pub fn alpha_for_nu(nu: f64, h: f64, c: f64) -> f64 {
    8.0 * nu / (h * c)
}
