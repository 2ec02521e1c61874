//! The lid-driven cavity's centrelines averaged over the last quarter of
//! the run (`crate::cavity`), against Ghia et al. and the converged
//! solution (`cavity.csv`, `cavity.svg`, `summary.cavity`).

use super::{End, Observer, Tick, decode, encode};
use crate::cavity::{CavityResult, CavitySums, WINDOW};
use crate::run::summary::Summary;
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use sph_core::analytic::LidCavity;

/// The averaged centrelines against both references.
pub(crate) const CAVITY_CSV: &str = "cavity.csv";
/// The same, plotted.
pub(crate) const CAVITY_SVG: &str = "cavity.svg";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[CAVITY_CSV, CAVITY_SVG];

/// The centreline sums of a cavity run.
pub(crate) struct Cavity {
    cavity: LidCavity,
    /// Samples from this time on are averaged.
    from: f64,
    sums: CavitySums,
}

impl Cavity {
    /// The centrelines of a run of `sim` in cavity `cavity`.
    pub(crate) fn new(sim: &Simulation, cavity: LidCavity) -> Self {
        let end = sim.scene.time.end;
        Self {
            cavity,
            from: (1.0 - WINDOW) * end - 1e-12 * end,
            sums: CavitySums::default(),
        }
    }
}

impl Observer for Cavity {
    fn name(&self) -> &'static str {
        "cavity"
    }

    fn observe(&mut self, sim: &Simulation, tick: &Tick<'_>, _: &Writer) -> Result<(), WriteError> {
        if tick.sample.is_some() && !tick.closing && sim.time >= self.from {
            self.sums.add(sim, &self.cavity);
        }
        Ok(())
    }

    fn finish(&mut self, sim: &Simulation, end: &End<'_>, summary: &mut Summary) {
        if !end.failed {
            summary.cavity = CavityResult::of(&self.sums, &self.cavity, sim.time);
        }
    }

    fn write(&self, sim: &Simulation, summary: &Summary, out: &Writer) -> Result<(), WriteError> {
        if summary.cavity.is_none() {
            return Ok(());
        }
        let c = &self.cavity;
        out.put(
            CAVITY_CSV,
            crate::cavity::cavity_csv(&self.sums, c).as_bytes(),
        )?;
        if sim.scene.output.plots {
            let title = format!(
                "{}: centrelines, N = {}, averaged over t = {:.3}–{:.3} s",
                sim.scene.name, sim.derived.particles, self.sums.from, sim.time
            );
            let data = crate::cavity::plot_data(&self.sums, c);
            let svg = crate::plots::cavity_svg(&data, &title)
                .map_err(|e| WriteError::at(&out.path(CAVITY_SVG), e))?;
            out.put(CAVITY_SVG, svg.as_bytes())?;
        }
        Ok(())
    }

    fn save(&self) -> Vec<u8> {
        encode(&self.sums)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.sums = decode(bytes)?;
        Ok(())
    }
}
