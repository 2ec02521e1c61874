//! Penalty contact with Coulomb friction (paper eqs. 25–28).
//!
//! While a particle is in contact (its signed distance below the contact
//! radius `r_c`, so the penetration `δ = r_c − f(p)` is positive), with the
//! deformation `x = −δ λ_N` and its rate `ẋ` (the particle's velocity
//! relative to the surface):
//!
//! - deformation force (26): `f_d = −N (k_s x + b_s ẋ) = (k_s δ − b_s λ_N·ẋ) λ_N`;
//! - Coulomb friction (28): `f_f = −μ_k |f_d| ẋ_T / |ẋ_T|`, regularised as
//!   `−μ_k |f_d| ẋ_T / max(|ẋ_T|, v_ε)`: exact Coulomb friction above the
//!   slip speed `v_ε`, a linear (viscous-like) law below it, so a particle
//!   at rest feels no friction and a slow one does not chatter around zero.
//!
//! Out of contact the force is exactly zero. The spring is conservative and
//! both the damper and the friction only dissipate, so contact never adds
//! energy. As in the paper, the damper acts over the whole contact (a
//! separating particle feels a small pull), which makes the coefficient of
//! restitution exactly that of a linear oscillator,
//! `e = exp(−ζ π / sqrt(1 − ζ²))` with `ζ = b_s / (2 sqrt(k_s m))`.

use crate::Projection;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// How a scene gives the normal contact law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ContactSpec {
    /// Absolute stiffness `k_s` (N/m) and damping `b_s` (N·s/m), eq. (25).
    Stiffness {
        /// Spring constant `k_s`.
        k_s: f64,
        /// Damping coefficient `b_s`.
        b_s: f64,
    },
    /// Per unit particle mass: natural frequency `ω = sqrt(k_s/m)` (rad/s)
    /// and damping ratio `ζ = b_s / (2 sqrt(k_s m))` (the paper asks for
    /// `ζ ≪ 1`). Stays meaningful when the particle count, hence the mass,
    /// changes.
    Frequency {
        /// Natural frequency `ω` (rad/s).
        omega: f64,
        /// Damping ratio `ζ`.
        zeta: f64,
    },
}

impl ContactSpec {
    /// `(k_s, b_s)` for particles of mass `mass`.
    pub fn resolve(self, mass: f64) -> (f64, f64) {
        match self {
            ContactSpec::Stiffness { k_s, b_s } => (k_s, b_s),
            ContactSpec::Frequency { omega, zeta } => {
                (mass * omega * omega, 2.0 * zeta * mass * omega)
            }
        }
    }
}

/// A resolved contact law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Stiffness `k_s` (N/m).
    pub k_s: f64,
    /// Damping `b_s` (N·s/m).
    pub b_s: f64,
    /// Kinetic friction coefficient `μ_k` (0 for a frictionless wall).
    pub mu_k: f64,
    /// Regularisation speed `v_ε` of the friction law (m/s).
    pub slip_eps: f64,
    /// Contact radius `r_c` (m): contact starts when a particle comes within
    /// this distance of the surface (0: the particle is a point).
    pub radius: f64,
}

impl Contact {
    /// A frictionless contact of radius zero from a spec and the particle mass.
    pub fn new(spec: ContactSpec, mass: f64) -> Self {
        let (k_s, b_s) = spec.resolve(mass);
        Self {
            k_s,
            b_s,
            mu_k: 0.0,
            slip_eps: 0.0,
            radius: 0.0,
        }
    }

    /// With Coulomb friction `μ_k`, regularised below `slip_eps`.
    pub fn with_friction(mut self, mu_k: f64, slip_eps: f64) -> Self {
        self.mu_k = mu_k;
        self.slip_eps = slip_eps;
        self
    }

    /// With contact radius `radius`.
    pub fn with_radius(mut self, radius: f64) -> Self {
        self.radius = radius;
        self
    }

    /// The contact force `f_c = f_d + f_f` (25)–(28) for a particle whose
    /// projection onto the surface is `proj` and whose velocity relative to
    /// the surface is `v_rel`. Zero out of contact.
    #[inline(always)]
    pub fn force(&self, proj: &Projection, v_rel: DVec2) -> DVec2 {
        // With no step there is no stick cap: the law itself.
        self.force_stepped(proj, v_rel, 0.0, 0.0)
    }

    /// The contact force as an explicit time step of size `dt` applies it to
    /// a particle of mass `mass`: as [`Contact::force`], except that the
    /// friction is capped at `m |ẋ_T| / dt`, the force that stops the
    /// sliding within the step (the discrete stick condition). Without the
    /// cap, Coulomb friction whose impulse `μ_k |f_d| dt` exceeds the
    /// particle's tangential momentum overshoots and chatters around zero
    /// slip, and on average holds far less than `μ_k |f_d|`. `dt = 0`
    /// gives the uncapped law.
    #[inline(always)]
    pub fn force_stepped(&self, proj: &Projection, v_rel: DVec2, mass: f64, dt: f64) -> DVec2 {
        let delta = self.radius - proj.distance;
        if delta <= 0.0 {
            return DVec2::ZERO;
        }
        let n = proj.normal;
        let vn = n.dot(v_rel);
        let fd = self.k_s * delta - self.b_s * vn;
        let mut f = fd * n;
        if self.mu_k > 0.0 {
            let vt = v_rel - vn * n;
            let speed = vt.length();
            let scale = speed.max(self.slip_eps);
            if scale > 0.0 {
                let mut mag = self.mu_k * fd.abs() * (speed / scale);
                if dt > 0.0 {
                    mag = mag.min(mass * speed / dt);
                }
                if speed > 0.0 {
                    f -= (mag / speed) * vt;
                }
            }
        }
        f
    }

    /// Natural frequency `ω = sqrt(k_s / m)` for a particle of mass `mass`.
    pub fn natural_frequency(&self, mass: f64) -> f64 {
        (self.k_s / mass).sqrt()
    }

    /// Damping ratio `ζ = b_s / (2 sqrt(k_s m))`.
    pub fn damping_ratio(&self, mass: f64) -> f64 {
        self.b_s / (2.0 * (self.k_s * mass).sqrt())
    }

    /// Coefficient of restitution of a normal impact, `e = exp(−ζπ/sqrt(1−ζ²))`
    /// (0 when critically damped or beyond).
    pub fn restitution(&self, mass: f64) -> f64 {
        let z = self.damping_ratio(mass);
        if z >= 1.0 {
            0.0
        } else {
            (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp()
        }
    }

    /// The time-step limit the contact spring sets: `fraction · π sqrt(m/k_s)`,
    /// a fraction of the duration of one contact (`docs/model.md` §3 uses 0.1).
    pub fn max_time_step(&self, mass: f64, fraction: f64) -> f64 {
        fraction * std::f64::consts::PI * (mass / self.k_s).sqrt()
    }

    /// The deepest penetration of an undamped impact at normal speed `v`:
    /// `v sqrt(m / k_s)`. Must stay well under the particle spacing.
    pub fn max_penetration(&self, v: f64, mass: f64) -> f64 {
        v * (mass / self.k_s).sqrt()
    }

    /// Resting penetration under a steady normal load `force`: `force / k_s`.
    pub fn static_penetration(&self, force: f64) -> f64 {
        force / self.k_s
    }
}
