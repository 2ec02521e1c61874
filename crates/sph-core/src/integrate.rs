//! Kick-drift-kick leapfrog (velocity Verlet), symplectic and second order.
//!
//! One step of size `dt`, with `a_n` known:
//! 1. kick: `v ← v + (dt/2) a_n` (and `ρ ← ρ + (dt/2) (dρ/dt)_n` in
//!    continuity mode);
//! 2. drift: `x ← x + dt v`, wrapped into the periodic domain;
//! 3. predict the end-of-step velocity for the velocity-dependent forces,
//!    `v* = v + (dt/2) a_n`, which keeps viscous terms second order;
//! 4. forces at `(x_{n+1}, v*)` give `a_{n+1}`;
//! 5. kick: `v ← v + (dt/2) a_{n+1}` (and the density likewise).

use crate::par;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use sph_neighbors::Domain;

/// How a continuity-density step (10) couples the density to the
/// velocity (summation density (8) has only the Verlet form: the density
/// follows from the positions).
///
/// On the linear acoustic system `dρ/dt = D v`, `dv/dt = B ρ`, with
/// `z = ω dt` for the fastest acoustic mode:
/// - [`Integrator::Verlet`] treats `ρ` as a position: `ρ^{n+1} = ρ^n +
///   dt D v^n + dt²/2 D B ρ^n` exactly as velocity Verlet moves `x`; its
///   amplification matrix has determinant 1 (no growth, no damping) for
///   `z < 2`. The force needs every neighbour's new density, so a step makes
///   two passes over the neighbour pairs (continuity, then forces).
/// - [`Integrator::Heun`] evaluates both rates at the predicted state
///   `(x^{n+1}, v*, ρ*)`, `ρ* = ρ^n + dt dρ^n/dt` like `v*`, and closes with
///   the trapezoidal rule: Heun's method on the acoustic system, second
///   order, one pass over the pairs per step, but with determinant
///   `1 + z⁴/4` (acoustic modes grow unless the viscosity damps them).
///   Measured (`cargo xtask stress`): the same density noise as Verlet at
///   the step rule, 5–40× more at twice the rule, where the dam break fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Velocity Verlet with the density as a position (two pair passes).
    #[default]
    Verlet,
    /// Rates at the predicted state, trapezoidal closing kicks (one pair
    /// pass; continuity density only).
    Heun,
}

impl Integrator {
    /// The name scenes and tables use.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Verlet => "verlet",
            Integrator::Heun => "heun",
        }
    }
}

/// `v ← v + dt_half · a` (steps 1 and 5).
pub fn kick(v: &mut [DVec2], a: &[DVec2], dt_half: f64) {
    par::for_each_mut(v, |i, vi| *vi += dt_half * a[i]);
}

/// `ρ ← ρ + dt_half · dρ/dt` (continuity mode, steps 1 and 5).
pub fn kick_density(rho: &mut [f64], drho: &[f64], dt_half: f64) {
    par::for_each_mut(rho, |i, r| *r += dt_half * drho[i]);
}

/// `x ← wrap(x + dt v)` (step 2).
pub fn drift(x: &mut [DVec2], v: &[DVec2], dt: f64, domain: &Domain) {
    par::for_each_mut(x, |i, xi| *xi = domain.wrap(*xi + dt * v[i]));
}

/// `v* = v + dt_half · a` (step 3).
pub fn predict(v_eval: &mut [DVec2], v: &[DVec2], a: &[DVec2], dt_half: f64) {
    par::for_each_mut(v_eval, |i, o| *o = v[i] + dt_half * a[i]);
}
