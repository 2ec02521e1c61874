//! The watchdog: the bounds a step must keep (`scene.watchdog`), the
//! running maxima it reads them from, and the diagnosis it gives when one
//! breaks.

use super::report::Extremes;
use crate::scene::WatchdogSpec;
use serde::Serialize;
use sph_boundary::{BoundarySurface, Surface};
use sph_core::implicit::ImplicitError;
use sph_core::{Domain, Particles, TimeStepLimits};
use sph_neighbors::NeighborError;

/// Why a built simulation could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The neighbour search refused the positions (non-finite, or outside
    /// the periodic range).
    #[error("neighbour search failed: {0}")]
    Neighbors(#[from] NeighborError),
    /// A watchdog bound was broken, a value became NaN or infinite, or
    /// the time step collapsed: the full diagnosis.
    #[error("{0}")]
    Watchdog(Box<Diagnosis>),
    /// The implicit viscous solve failed.
    #[error("{0}")]
    Implicit(#[from] ImplicitError),
    /// The scene cannot be built (a scene that passed validation is
    /// always built).
    #[error("field `{field}`: {message}")]
    Scene {
        /// Field path.
        field: String,
        /// Reason.
        message: String,
    },
}

/// What the watchdog saw when it stopped a run.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Diagnosis {
    /// Step at which the bound broke.
    pub step: u64,
    /// Simulated time (s).
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub time: f64,
    /// The particle's stable id.
    pub particle: u32,
    /// Its position (m).
    pub position: [f64; 2],
    /// Which quantity.
    pub quantity: String,
    /// Its value.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub value: f64,
    /// The bound.
    #[serde(deserialize_with = "sph_core::nonfinite::null_as_nan")]
    pub limit: f64,
    /// The time-step limits of that step.
    pub limits: TimeStepLimits,
    /// The binding limit.
    pub binding: sph_core::Limit,
    /// What to try.
    pub advice: String,
}

impl std::fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let l = &self.limits;
        let what = if self.value.is_nan() {
            self.quantity.clone()
        } else {
            format!(
                "{} = {:.4e} broke the bound {:.4e}",
                self.quantity, self.value, self.limit
            )
        };
        write!(
            f,
            "watchdog: {what} at particle {} ({:.6e}, {:.6e}), step {}, t = {:.6e} s\n  time-step limits then: acoustic {:.3e} s, viscous {:.3e} s, force {:.3e} s, contact {:.3e} s ({:?} binds)\n  {}",
            self.particle,
            self.position[0],
            self.position[1],
            self.step,
            self.time,
            l.acoustic,
            l.viscous,
            l.force,
            l.contact,
            self.binding,
            self.advice
        )
    }
}

/// Where in the run a diagnosis is taken: the step, the time and the
/// step's limits.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Moment {
    /// Steps taken.
    pub(crate) step: u64,
    /// Simulated time (s).
    pub(crate) time: f64,
    /// The limits of the step.
    pub(crate) limits: TimeStepLimits,
}

impl Moment {
    /// The full diagnosis of a failure at particle `i` (storage index) of
    /// `p`.
    pub(crate) fn diagnosis(
        self,
        p: &Particles,
        i: usize,
        quantity: String,
        value: f64,
        limit: f64,
        advice: &str,
    ) -> StepError {
        let i = i.min(p.len().saturating_sub(1));
        StepError::Watchdog(Box::new(Diagnosis {
            step: self.step,
            time: self.time,
            particle: p.id.get(i).copied().unwrap_or(0),
            position: p.x.get(i).map_or([f64::NAN; 2], |x| [x.x, x.y]),
            quantity,
            value,
            limit,
            limits: self.limits,
            binding: self.limits.binding(),
            advice: advice.into(),
        }))
    }

    /// The first non-finite value of `p`, particle by particle, with its
    /// diagnosis.
    pub(crate) fn first_non_finite(self, p: &Particles) -> StepError {
        let found = (0..p.len())
            .find_map(|i| {
                [
                    ("position", p.x[i].is_finite()),
                    ("velocity", p.v[i].is_finite()),
                    ("acceleration", p.a[i].is_finite()),
                    ("density", p.rho[i].is_finite()),
                    ("sound speed", p.c[i].is_finite()),
                ]
                .into_iter()
                .find(|(_, ok)| !ok)
                .map(|(q, _)| (i, q))
            })
            .unwrap_or((0, "sound speed"));
        self.diagnosis(
            p,
            found.0,
            format!("non-finite {}", found.1),
            f64::NAN,
            f64::MAX,
            "a value overflowed: the material's numbers (sound speed, density, Tait exponent) may be out of range for f64, or the step is unstable (shorten timestep.cfl)",
        )
    }
}

/// What the watchdog reads of the run besides its own maxima.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scan<'a> {
    /// The liquid.
    pub(crate) particles: &'a Particles,
    /// The walls.
    pub(crate) walls: &'a [BoundarySurface],
    /// Domain and periodic axes.
    pub(crate) domain: &'a Domain,
    /// Lattice spacing (m).
    pub(crate) dx: f64,
    /// Reference density.
    pub(crate) rho0: f64,
    /// The material's sound speed.
    pub(crate) sound_speed: f64,
    /// Whether wall particles stand behind the walls (the advice on a
    /// leak differs).
    pub(crate) wall_particles: bool,
    /// The farthest a particle lies outside the domain along an open axis.
    pub(crate) outside: f64,
}

/// The watchdog's bounds and the maxima over the run it keeps.
#[derive(Debug, Clone, Copy)]
pub struct Watchdog {
    /// The scene's bounds.
    bounds: WatchdogSpec,
    /// Largest `max |ρ/ρ0 − 1|` seen over the run.
    pub max_density_deviation: f64,
    /// Deepest wall penetration seen, in units of `dx`.
    pub max_penetration: f64,
    /// Deepest wall penetration of the last step, in units of `dx`.
    pub step_penetration: f64,
}

impl Watchdog {
    /// A watchdog of the scene's bounds that has seen nothing yet.
    pub(crate) fn new(bounds: WatchdogSpec) -> Self {
        Self {
            bounds,
            max_density_deviation: 0.0,
            max_penetration: 0.0,
            step_penetration: 0.0,
        }
    }

    /// The contact pass of a step found particles `deepest` spacings past
    /// a wall.
    pub(crate) fn saw_penetration(&mut self, deepest: f64) {
        self.step_penetration = deepest;
        self.max_penetration = self.max_penetration.max(deepest);
    }

    /// A step ended with `max |ρ/ρ0 − 1| = dev`.
    pub(crate) fn saw_density(&mut self, dev: f64) {
        self.max_density_deviation = self.max_density_deviation.max(dev);
    }

    /// Checks the bounds from the maxima the passes already reduced; only
    /// a trip scans for the culprit.
    pub(crate) fn check(&self, s: Scan<'_>, e: &Extremes, at: Moment) -> Result<(), StepError> {
        let w = self.bounds;
        let p = s.particles;
        let argmax = |f: &dyn Fn(usize) -> f64| -> usize {
            (0..p.len())
                .max_by(|&a, &b| f(a).total_cmp(&f(b)))
                .unwrap_or(0)
        };
        let trip = |i: usize, quantity: &str, value: f64, limit: f64, advice: &str| {
            Err(at.diagnosis(p, i, quantity.into(), value, limit, advice))
        };
        if e.density_dev > w.max_density_deviation {
            let i = argmax(&|i| (p.rho[i] / s.rho0 - 1.0).abs());
            return trip(
                i,
                "density deviation",
                e.density_dev,
                w.max_density_deviation,
                "the liquid compresses more than a weakly compressible model allows: raise the sound speed, or shorten the step (timestep.cfl)",
            );
        }
        if self.step_penetration > w.max_penetration {
            let i = argmax(&|i| {
                s.walls
                    .iter()
                    .map(|wall| -wall.signed_distance(p.x[i]))
                    .fold(f64::NEG_INFINITY, f64::max)
            });
            let advice = if s.wall_particles {
                "the particle is leaking through the wall: neither the dummy particles behind it nor the contact guard on the surface held it back; use more particles (a curved wall wants a radius of four spacings or more), a stiffer guard (walls[k].contact), or a shorter step (timestep.cfl)"
            } else {
                "the particle is leaking through the wall: the contact is too soft for this impact (raise the contact frequency or stiffness, keeping the contact time-step limit in mind)"
            };
            return trip(
                i,
                "wall penetration / dx",
                self.step_penetration,
                w.max_penetration,
                advice,
            );
        }
        if s.outside > 0.5 * s.dx {
            let d = s.domain;
            let i = argmax(&|i| {
                (0..2)
                    .filter(|&a| !d.periodic[a])
                    .map(|a| (d.min[a] - p.x[i][a]).max(p.x[i][a] - d.max[a]))
                    .fold(f64::NEG_INFINITY, f64::max)
            });
            return trip(
                i,
                "distance outside the domain / dx",
                s.outside / s.dx,
                0.5,
                "a particle has left the domain along an axis that is not periodic: a wall is missing or too soft",
            );
        }
        let mach = e.v_max / s.sound_speed;
        if mach > w.max_mach {
            let i = argmax(&|i| p.v[i].length());
            return trip(
                i,
                "speed over sound speed (runaway kinetic energy)",
                mach,
                w.max_mach,
                "the flow outruns the sound speed: the step is unstable or the forcing too strong for this sound speed",
            );
        }
        Ok(())
    }
}
