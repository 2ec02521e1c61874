//! The lid-driven cavity's centrelines averaged over the last quarter of
//! the run (`crate::cavity`), against Ghia et al. and the converged
//! solution (`cavity.csv`, `cavity.svg`, `summary.cavity`).

use super::{End, Observer, Tick, decode, encode};
use crate::cavity::{CavityResult, CavitySums, WINDOW};
use crate::run::summary::Summary;
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};
use sph_core::analytic::{CavityConverged, LidCavity};

/// The averaged centrelines against both references.
pub(crate) const CAVITY_CSV: &str = "cavity.csv";
/// The same, plotted.
pub(crate) const CAVITY_SVG: &str = "cavity.svg";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[CAVITY_CSV, CAVITY_SVG];

/// The centreline sums of a cavity run.
pub(crate) struct Cavity {
    cavity: LidCavity,
    /// The converged solution at its Reynolds number; `None` where it
    /// could not be had (the summary then has no cavity result).
    converged: Option<CavityConverged>,
    /// Samples from this time on are averaged.
    from: f64,
    sums: CavitySums,
}

impl Cavity {
    /// The centrelines of a run of `sim` in cavity `cavity`. Its converged
    /// solution was made ready before the run started ([`prepare`]), so
    /// this reads it back from the process's memory or the cache.
    pub(crate) fn new(sim: &Simulation, cavity: LidCavity) -> Self {
        let end = sim.scene.time.end;
        let converged = match crate::cavity::reference::converged(cavity.reynolds()) {
            Ok((c, _)) => Some(c),
            Err(e) => {
                tracing::warn!("no converged cavity reference: {e}");
                None
            }
        };
        Self {
            cavity,
            converged,
            from: (1.0 - WINDOW) * end - 1e-12 * end,
            sums: CavitySums::default(),
        }
    }
}

/// Makes the converged solution of `sim`'s cavity ready, if its scene is
/// a cavity: shipped, read from the cache or solved now (about a minute,
/// once per Reynolds number), logging where it came from. Called before a
/// run claims its folder, so a reference that cannot be had stops the run
/// with nothing written.
pub(crate) fn prepare(sim: &Simulation) -> Result<(), String> {
    let Some(crate::reference::Analytic::LidCavity(c)) =
        crate::reference::Analytic::resolved(&sim.scene, sim.derived.nu)
    else {
        return Ok(());
    };
    let (_, source) = crate::cavity::reference::converged(c.reynolds())?;
    use crate::cavity::reference::Source;
    match source {
        Source::Solved(seconds, Some(file)) => tracing::info!(
            seconds,
            cache = %file.display(),
            "the cavity's converged reference solved and cached"
        ),
        Source::Solved(seconds, None) => {
            tracing::info!(seconds, "the cavity's converged reference solved")
        }
        Source::Cached(file) => tracing::info!(
            cache = %file.display(),
            "the cavity's converged reference read from the cache"
        ),
        Source::Shipped | Source::Memory => {}
    }
    Ok(())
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
        if let (false, Some(conv)) = (end.failed, &self.converged) {
            summary.cavity = CavityResult::of(&self.sums, &self.cavity, conv, sim.time);
        }
    }

    fn write(&self, sim: &Simulation, summary: &Summary, out: &Writer) -> Result<(), WriteError> {
        let (Some(_), Some(conv)) = (&summary.cavity, &self.converged) else {
            return Ok(());
        };
        let c = &self.cavity;
        out.put(
            CAVITY_CSV,
            crate::cavity::cavity_csv(&self.sums, c, conv).as_bytes(),
        )?;
        if sim.scene.output.plots {
            let title = format!(
                "{}: centrelines, N = {}, averaged over t = {:.3}–{:.3} s",
                sim.scene.name, sim.derived.particles, self.sums.from, sim.time
            );
            let data = crate::cavity::plot_data(&self.sums, c, conv);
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
