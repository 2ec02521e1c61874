//! Kick-drift-kick leapfrog (velocity Verlet): symplectic in positions and
//! velocities, second order.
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
/// Both are second order. On the undamped linear acoustic system
/// `dρ/dt = D v`, `dv/dt = B ρ`, with `z = ω dt` for an acoustic mode:
/// - [`Integrator::Verlet`] kicks and drifts the density like a position
///   (`ρ^{n+1} = ρ^{n+½} + dt/2 D v*`, the force then taken at `ρ^{n+1}`),
///   so the force needs every neighbour's new density and a step makes two
///   passes over the neighbour pairs (continuity, then forces). Its first
///   half-kick uses the rate of the previous evaluation (at that step's
///   predicted velocity), not one at `v^n` as textbook velocity Verlet
///   would, so it is not exactly neutral: the growth factor per step is
///   1.0005 at `z = 0.25`, 1.009 at 0.5, 1.14 at 1 (computed from the
///   step's amplification matrix), which the viscosity damps.
/// - [`Integrator::Heun`] evaluates both rates at the predicted state
///   `(x^{n+1}, v*, ρ*)`, `ρ* = ρ^{n+½} + dt/2 dρ^n/dt` like `v*`, and
///   closes with the trapezoidal rule: Heun's method on the acoustic
///   system, one pass over the pairs per step, growth factor 1.0011 at
///   `z = 0.25`, 1.027 at 0.5, 1.52 at 1: two to four times Verlet's
///   growth rate, so its margin above the step rule is smaller.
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
