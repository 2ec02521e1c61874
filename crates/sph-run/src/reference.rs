//! The analytic solution a scene names, resolved against the scene.

use crate::scene::{Reference, Scene};
use sph_core::analytic::{Couette, Hydrostatic, Poiseuille};

/// A resolved analytic reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Analytic {
    /// Plane Poiseuille flow between the domain's y walls (`y0` = lower wall).
    Poiseuille(Poiseuille, f64),
    /// Plane Couette flow, lower wall fixed at `y0`, upper wall moving.
    Couette(Couette, f64),
    /// Hydrostatic pressure below the initial free surface.
    Hydrostatic(Hydrostatic),
}

impl Analytic {
    /// The reference of `scene` with the run's (effective) viscosity `nu`.
    pub fn of(scene: &Scene, nu: f64) -> Option<Analytic> {
        let y0 = scene.domain.min[1];
        let width = scene.domain.max[1] - y0;
        match scene.reference {
            Reference::None => None,
            Reference::Poiseuille => Some(Analytic::Poiseuille(
                Poiseuille {
                    width,
                    force: scene.body_force[0],
                    nu,
                },
                y0,
            )),
            Reference::Couette => {
                let lid = scene
                    .walls
                    .iter()
                    .map(|w| w.velocity[0])
                    .fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
                Some(Analytic::Couette(
                    Couette {
                        width,
                        lid_speed: lid,
                        nu,
                    },
                    y0,
                ))
            }
            Reference::Hydrostatic => Some(Analytic::Hydrostatic(Hydrostatic {
                rho0: scene.material.rho0,
                g: -scene.body_force[1],
                top: scene
                    .fluid
                    .iter()
                    .map(|r| r.max[1])
                    .fold(f64::NEG_INFINITY, f64::max),
                background: scene.material.background_pressure,
            })),
        }
    }

    /// Axial velocity at height `y` and time `t`, for flow references.
    pub fn velocity(&self, y: f64, t: f64) -> Option<f64> {
        match self {
            Analytic::Poiseuille(p, y0) => Some(p.transient(y - y0, t)),
            Analytic::Couette(c, y0) => Some(c.transient(y - y0, t)),
            Analytic::Hydrostatic(_) => None,
        }
    }

    /// Centre velocity at time `t`, for flow references.
    pub fn centre_velocity(&self, t: f64) -> Option<f64> {
        match self {
            Analytic::Poiseuille(p, _) => Some(p.transient(0.5 * p.width, t)),
            Analytic::Couette(c, _) => Some(c.transient(0.5 * c.width, t)),
            Analytic::Hydrostatic(_) => None,
        }
    }

    /// Pressure at height `y`, for the hydrostatic reference.
    pub fn pressure(&self, y: f64) -> Option<f64> {
        match self {
            Analytic::Hydrostatic(h) => Some(h.pressure(y)),
            _ => None,
        }
    }

    /// The scale errors are normalised by: the peak velocity, the lid speed,
    /// or the hydrostatic pressure at the bottom, `ρ0 g H`.
    pub fn scale(&self) -> f64 {
        match self {
            Analytic::Poiseuille(p, _) => p.peak(),
            Analytic::Couette(c, _) => c.lid_speed.abs(),
            Analytic::Hydrostatic(h) => h.rho0 * h.g * h.top,
        }
    }

    /// Analytic settling time of the centre velocity.
    pub fn settling_time(&self, band: f64) -> Option<f64> {
        match self {
            Analytic::Poiseuille(p, _) => Some(p.settling_time(band)),
            Analytic::Couette(c, _) => Some(c.settling_time(band)),
            Analytic::Hydrostatic(_) => None,
        }
    }

    /// Reynolds number `U L / ν` of a flow reference.
    pub fn reynolds(&self) -> Option<f64> {
        match self {
            Analytic::Poiseuille(p, _) => Some(p.reynolds()),
            Analytic::Couette(c, _) => Some(c.lid_speed.abs() * c.width / c.nu),
            Analytic::Hydrostatic(_) => None,
        }
    }
}
