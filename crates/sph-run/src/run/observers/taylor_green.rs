//! The Taylor–Green vortex's kinetic energy decay, fitted over the time
//! series and against the analytic rate (`decay.svg`, `summary.decay`).

use super::{End, Observer};
use crate::probes::Sample;
use crate::run::summary::Summary;
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use serde::Serialize;
use sph_core::analytic::TaylorGreen as Vortex;

/// The kinetic energy against time, with the analytic decay.
pub(crate) const DECAY_SVG: &str = "decay.svg";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[DECAY_SVG];

/// How fast the kinetic energy decayed, against the analytic rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Decay {
    /// The rate `λ` of the least-squares fit `ln E(t) = ln E0 − λ t` over
    /// the time series (1/s).
    pub rate: f64,
    /// The analytic rate (1/s).
    pub expected_rate: f64,
    /// `rate / expected_rate − 1`.
    pub relative_error: f64,
    /// `E(t_end) / E(0)` measured, and analytic.
    pub final_ratio: f64,
    /// `exp(−expected_rate · t_end)`.
    pub expected_final_ratio: f64,
    /// Samples in the fit.
    pub samples: usize,
}

impl Decay {
    /// Fits the kinetic energy series; `None` with fewer than three samples
    /// of positive energy.
    pub fn fit(samples: &[Sample], expected_rate: f64) -> Option<Decay> {
        let pts: Vec<(f64, f64)> = samples
            .iter()
            .filter(|s| s.kinetic_energy > 0.0 && s.kinetic_energy.is_finite())
            .map(|s| (s.t, s.kinetic_energy.ln()))
            .collect();
        if pts.len() < 3 {
            return None;
        }
        let n = pts.len() as f64;
        let (mt, me) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let stt: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
        let ste: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - me)).sum();
        if stt <= 0.0 {
            return None;
        }
        let rate = -ste / stt;
        let (first, last) = (pts[0], pts[pts.len() - 1]);
        Some(Decay {
            rate,
            expected_rate,
            relative_error: rate / expected_rate - 1.0,
            final_ratio: (last.1 - first.1).exp(),
            expected_final_ratio: (-expected_rate * (last.0 - first.0)).exp(),
            samples: pts.len(),
        })
    }
}

/// The decay of a Taylor–Green run.
pub(crate) struct TaylorGreen {
    vortex: Vortex,
    /// The samples the fit was made over, for the plot.
    samples: Vec<Sample>,
}

impl TaylorGreen {
    /// The decay of vortex `vortex`.
    pub(crate) fn new(vortex: Vortex) -> Self {
        Self {
            vortex,
            samples: Vec::new(),
        }
    }
}

impl Observer for TaylorGreen {
    fn name(&self) -> &'static str {
        "taylor_green"
    }

    fn finish(&mut self, _: &Simulation, end: &End<'_>, summary: &mut Summary) {
        if !end.failed {
            summary.decay = Decay::fit(end.samples, self.vortex.energy_decay_rate());
            self.samples = end.samples.to_vec();
        }
    }

    fn write(&self, sim: &Simulation, summary: &Summary, out: &Writer) -> Result<(), WriteError> {
        let (Some(d), true) = (summary.decay, sim.scene.output.plots) else {
            return Ok(());
        };
        let title = format!(
            "{}: kinetic energy decay, N = {}",
            sim.scene.name, sim.derived.particles
        );
        let svg = crate::plots::decay_svg(&self.samples, d.expected_rate, &title)
            .map_err(|e| WriteError::at(&out.path(DECAY_SVG), e))?;
        out.put(DECAY_SVG, svg.as_bytes())
    }
}
