//! The particles at the end of a run: their state (`particles.csv`, or
//! `particles_at_failure.csv` for the state a failed run stopped at, for
//! diagnosis, not a result) and their picture with the walls.

use super::{End, Observer};
use crate::output;
use crate::run::summary::{Status, Summary};
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};

/// The final state, `id,x,y,vx,vy,rho,p,m`.
pub(crate) const PARTICLES: &str = "particles.csv";
/// The state a failed run stopped at.
pub(crate) const AT_FAILURE: &str = "particles_at_failure.csv";
/// The particles coloured by speed, with the walls.
pub(crate) const PARTICLES_SVG: &str = "particles.svg";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[PARTICLES, AT_FAILURE, PARTICLES_SVG];

/// The particle files of a run.
pub(crate) struct ParticleFiles {
    failed: bool,
}

impl ParticleFiles {
    /// The particle files of a run of `_sim`.
    pub(crate) fn new(_sim: &Simulation) -> Self {
        Self { failed: false }
    }
}

impl Observer for ParticleFiles {
    fn name(&self) -> &'static str {
        "particles"
    }

    fn finish(&mut self, _: &Simulation, end: &End<'_>, _: &mut Summary) {
        self.failed = end.failed;
    }

    fn write(&self, sim: &Simulation, summary: &Summary, out: &Writer) -> Result<(), WriteError> {
        let scene = &sim.scene;
        if summary.status == Status::Failed {
            out.put(AT_FAILURE, output::particles_csv(sim).as_bytes())?;
        } else if scene.output.particles && !self.failed {
            out.put(PARTICLES, output::particles_csv(sim).as_bytes())?;
        }
        if scene.output.plots {
            let title = format!(
                "{}: particles at t = {} s, coloured by speed",
                scene.name,
                crate::plots::log_tick(sim.time)
            );
            let svg = crate::plots::particles_svg(sim, &title)
                .map_err(|e| WriteError::at(&out.path(PARTICLES_SVG), e))?;
            out.put(PARTICLES_SVG, svg.as_bytes())?;
        }
        Ok(())
    }
}
