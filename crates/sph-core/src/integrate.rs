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
use sph_neighbors::Domain;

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
