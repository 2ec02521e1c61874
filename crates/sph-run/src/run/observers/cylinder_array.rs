//! Stokes flow through a square array of cylinders: the superficial
//! velocity over the last tenth of the run and the drag coefficient it
//! implies, against Sangani & Acrivos (1982) (`summary.array_drag`).

use super::wall_forces::WallLoadSummary;
use super::{End, Observer};
use crate::probes::Sample;
use crate::run::summary::Summary;
use crate::sim::Simulation;
use serde::Serialize;

/// A cylinder array's drag: the superficial velocity `U` averaged over the
/// last tenth of the time series, the drag coefficient `K = g L² / (ν U)`
/// it implies against Sangani & Acrivos's, and the cylinder's own load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ArrayDrag {
    /// Solid fraction `c = π a² / L²`.
    pub solid_fraction: f64,
    /// The cylinder's radius in lattice spacings.
    pub radius_over_dx: f64,
    /// Superficial velocity, the mean over the last tenth (m/s).
    pub superficial_velocity: f64,
    /// `g L² / (ν K_ref)` (m/s).
    pub reference_superficial_velocity: f64,
    /// `K = g L² / (ν U)` measured.
    pub drag_coefficient: f64,
    /// Sangani & Acrivos's `K(c)`.
    pub reference_drag_coefficient: f64,
    /// `K / K_ref − 1`.
    pub relative_error: f64,
    /// The cylinder's mean x load over the last tenth against the liquid's
    /// weight along the flow, `M g` (one when the liquid is steady: the
    /// cylinder alone holds it back).
    pub load_balance: f64,
    /// Reynolds number on the diameter, `U 2a / ν`, measured.
    pub reynolds: f64,
    /// Samples in the mean.
    pub samples: usize,
}

impl ArrayDrag {
    fn of(
        a: &sph_core::analytic::CylinderArray,
        samples: &[Sample],
        loads: &[WallLoadSummary],
        sim: &Simulation,
    ) -> Option<ArrayDrag> {
        let (first, last) = (samples.first()?, samples.last()?);
        let from = last.t - 0.1 * (last.t - first.t);
        let tail: Vec<f64> = samples
            .iter()
            .filter(|s| s.t >= from)
            .map(|s| s.u_centre)
            .collect();
        let u = tail.iter().sum::<f64>() / tail.len() as f64;
        let k = a.implied_drag_coefficient(u);
        let k_ref = a.drag_coefficient()?;
        let weight: f64 = sim.particles.m.iter().sum::<f64>() * a.force;
        Some(ArrayDrag {
            solid_fraction: a.solid_fraction(),
            radius_over_dx: a.radius / sim.derived.dx,
            superficial_velocity: u,
            reference_superficial_velocity: a.superficial_velocity(),
            drag_coefficient: k,
            reference_drag_coefficient: k_ref,
            relative_error: k / k_ref - 1.0,
            load_balance: loads
                .first()
                .map_or(f64::NAN, |l| l.mean_last_tenth.force[0] / weight),
            reynolds: u.abs() * 2.0 * a.radius / a.nu,
            samples: tail.len(),
        })
    }
}

/// The drag of a cylinder array's run.
pub(crate) struct CylinderArray {
    array: sph_core::analytic::CylinderArray,
}

impl CylinderArray {
    /// The drag of array `array`.
    pub(crate) fn new(array: sph_core::analytic::CylinderArray) -> Self {
        Self { array }
    }
}

impl Observer for CylinderArray {
    fn name(&self) -> &'static str {
        "cylinder_array"
    }

    fn finish(&mut self, sim: &Simulation, end: &End<'_>, summary: &mut Summary) {
        if !end.failed {
            summary.array_drag = ArrayDrag::of(&self.array, end.samples, &summary.wall_loads, sim);
        }
    }
}
