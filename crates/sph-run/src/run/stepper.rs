//! A run's stop rules without its output folder: for stepping a simulation
//! by hand (the Python bindings, a study's own loop) exactly as
//! [`super::run`] steps it, so that the same scene ends in the same state.

use super::observers::series::Series;
use crate::probes::Sample;
use crate::reference::Analytic;
use crate::sim::{Simulation, StepError};
use std::time::Instant;

/// Why a hand-stepped run is over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Finished {
    /// It reached the scene's `time.end`.
    End,
    /// It took the scene's `time.max_steps`.
    MaxSteps,
    /// Under `time.until_settled`, the centre velocity settled.
    Settled,
}

/// The rules [`super::run`]'s loop steps by: each step is cut to land on
/// the next of the scene's `probes.error_times` and on `time.end`; the run
/// is over at the end, at `time.max_steps`, or once settled under
/// `time.until_settled` (judged on the same time series, sampled every
/// `probes.sample_interval`). A simulation stepped through a `Stepper`
/// takes the very steps a run of its scene takes, so it ends with the same
/// [`Simulation::state_digest`].
pub struct Stepper {
    series: Series,
    /// The scene's `probes.error_times`.
    times: Vec<f64>,
    end: f64,
    max_steps: u64,
    /// Times closer than this count as equal.
    eps: f64,
    /// When the stepper was made (the samples' wall-clock times).
    started: Instant,
}

impl Stepper {
    /// The stop rules of `sim`'s scene, its time series starting with a
    /// sample of the present state.
    pub fn new(sim: &Simulation) -> Stepper {
        let s = &sim.scene;
        let reference = Analytic::resolved(s, sim.derived.nu);
        Stepper {
            series: Series::new(sim, reference),
            times: s.probes.error_times.clone(),
            end: s.time.end,
            max_steps: s.time.max_steps.unwrap_or(u64::MAX),
            eps: 1e-12 * s.time.end,
            started: Instant::now(),
        }
    }

    /// The time the next step must not pass: the next error time not yet
    /// reached, or the end.
    pub fn next_stop(&self, sim: &Simulation) -> f64 {
        (self.times.iter())
            .find(|&&t| t - self.eps > sim.time)
            .map_or(self.end, |&t| t.min(self.end))
    }

    /// Why the run is over, or `None` while it goes on.
    pub fn finished(&self, sim: &Simulation) -> Option<Finished> {
        if self.series.settled() {
            Some(Finished::Settled)
        } else if sim.time >= self.end - self.eps {
            Some(Finished::End)
        } else if sim.steps >= self.max_steps {
            Some(Finished::MaxSteps)
        } else {
            None
        }
    }

    /// Takes one step as the run's loop takes it (nothing once the run is
    /// over) and samples the time series when a sample is due; returns why
    /// the run is over after it, if it is.
    pub fn step(&mut self, sim: &mut Simulation) -> Result<Option<Finished>, StepError> {
        if let Some(f) = self.finished(sim) {
            return Ok(Some(f));
        }
        sim.step(self.next_stop(sim))?;
        self.series.take(sim, self.started.elapsed().as_secs_f64());
        Ok(self.finished(sim))
    }

    /// The time series so far (the centre velocity, kinetic energy and
    /// density deviation at every `probes.sample_interval`).
    pub fn samples(&self) -> &[Sample] {
        self.series.samples()
    }
}
